"""A campaign's report from the store: records + the spec's ``analysis`` -> files.

``graspcamp run`` calls ``write_campaign_reports`` when a campaign ends, the HTTP
service calls it for ``GET /campaigns/{name}/report``, and ``graspcamp report``
builds the same ``Report`` with the command line's grouping and comparisons.
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from orchestrator.errors import GraspcampError
from orchestrator.store.durable_files import write_atomic

if TYPE_CHECKING:
    from orchestrator.store.sqlite import Store
    from results.compare import ComparisonSpec
    from results.learning import TrainingRun
    from results.records import TrialRecord
    from results.reference_file import Reference
    from results.report import AnalysisPlan, Report

# write_campaign_reports' keys: the three forms, then one per plot (file name without .png).
REPORT_FILES = {"md": "report.md", "html": "report.html", "json": "report.json"}


def comparisons_from_analysis(analysis: Any, spec: Any = None) -> tuple[ComparisonSpec, ...]:
    """The spec's ``analysis.comparisons`` (orchestrator.campaign.spec.Comparison) as results' specs.

    A comparison's ``blocks`` restricts both sides to those blocks. With the whole ``spec``,
    a side naming a swept policy or some of its variants pools those variants' trials
    (``orchestrator.campaign.sweeps.selections``); one variant is just its own trials.
    """
    from orchestrator.campaign.sweeps import selections
    from results.compare import ComparisonSpec

    chosen = selections(spec) if spec is not None else {}

    def members(name: str) -> tuple[str, ...] | None:
        variants = chosen.get(name)
        return tuple(variants) if variants and variants != [name] else None

    out = []
    for c in analysis.comparisons:
        blocks = tuple(c.blocks) if c.blocks else None
        out.append(
            ComparisonSpec(
                a=c.a,
                b=c.b,
                test=c.test,
                pair_by=c.pair_by,
                metric=c.metric,
                a_blocks=blocks,
                b_blocks=blocks,
                a_policies=members(c.a),
                b_policies=members(c.b),
            )
        )
    return tuple(out)


def stored_spec(spec_yaml: str, campaign: str) -> tuple[Any | None, str | None]:
    """The campaign's stored spec, or (None, why) when the campaign has none.

    Imported campaigns have no spec; a spec that no longer validates (written for an older
    graspcamp) gives a note rather than no report at all.
    """
    if not spec_yaml.strip():
        return None, None
    from orchestrator.campaign.spec import load_text

    try:
        return load_text(spec_yaml, f"<spec of {campaign}>"), None
    except GraspcampError as e:
        first = str(e).splitlines()[0] if str(e) else type(e).__name__
        return (
            None,
            f"the campaign's stored spec does not load any more ({first}); no comparisons from it",
        )


def campaign_plan(
    store: Store,
    campaign: str,
    *,
    group_by: str | Sequence[str] | None = None,
    compare: Sequence[str] = (),
    pair_by: str | None = None,
) -> tuple[AnalysisPlan, list[str]]:
    """The analysis plan of a report: the command line's choices over the spec's ``analysis``.

    ``compare`` (``A:B`` strings) replaces the spec's comparisons and makes them strict (a
    typo is an error, not a note); ``pair_by`` applies to those (``trial`` means McNemar).

    Returns:
        (plan, notes about where it came from).
    """
    from results.aggregate import DEFAULT_GROUP_BY, parse_group_by
    from results.compare import ComparisonSpec
    from results.report import AnalysisPlan

    record = store.campaign(campaign)
    spec, why = stored_spec(record.spec_yaml, campaign)
    analysis = spec.analysis if spec is not None else None
    notes = [why] if why else []
    alpha = float(analysis.alpha) if analysis is not None else 0.05
    correction = "holm" if analysis is None or analysis.holm else "none"
    grouping = DEFAULT_GROUP_BY if group_by is None else parse_group_by(group_by)
    if compare:
        specs = tuple(ComparisonSpec.parse(text, pair_by=pair_by or "object") for text in compare)
        return AnalysisPlan(grouping, specs, alpha, correction, strict=True), notes
    if pair_by is not None:
        raise GraspcampError(
            "--pair-by applies to the comparisons given with --compare",
            hint="add --compare A:B, or set pair_by in the spec's analysis section",
        )
    specs = comparisons_from_analysis(analysis, spec) if analysis is not None else ()
    return AnalysisPlan(grouping, specs, alpha, correction, strict=False), notes


def campaign_records(store: Store, campaign: str) -> list[TrialRecord]:
    """The campaign's trials as records (every state: the report counts them apart).

    Each gets its trial index within its cell (``trial_rows`` is in expansion order), so
    McNemar can pair trial i of one policy with trial i of another.
    """
    from results.records import number_trials, records_from_rows

    return number_trials(records_from_rows(store.trial_rows(campaign)))


def build_campaign_report(
    store: Store,
    campaign: str,
    *,
    group_by: str | Sequence[str] | None = None,
    compare: Sequence[str] = (),
    pair_by: str | None = None,
) -> Report:
    """The campaign's report; see ``campaign_plan`` for the options.

    Raises:
        UnknownCampaignError: no such campaign (with a "did you mean").
        ResultsError: a bad grouping or a ``--compare`` that cannot run.
    """
    from results.report import build_report

    plan, notes = campaign_plan(
        store, campaign, group_by=group_by, compare=compare, pair_by=pair_by
    )
    runs = training_runs(store, campaign)
    return build_report(
        campaign, campaign_records(store, campaign), plan, notes=notes,
        training_runs=runs, provenance=campaign_provenance(store, campaign),
        reference=campaign_reference(campaign, store.campaign(campaign).spec_yaml),
        sections=seed_sections(store, campaign, runs),
    )


def seed_sections(store: Store, campaign: str, runs: Sequence[TrainingRun]) -> list[Any]:
    """A seed's own report sections: seed 001's Fig. 8 and DCNN (none for other campaigns)."""
    from results.seed001 import q_runs, rlmp_sections

    if not q_runs(runs):
        return []
    return rlmp_sections(runs, rlmp_dcnn_summaries(store, campaign, runs))


def rlmp_dcnn_summaries(store: Store, campaign: str, runs: Sequence[TrainingRun]) -> dict[str, Any]:
    """Policy name -> the DCNN evaluation inside its RLMP artifact (the held-out predictions)."""
    from orchestrator.store.artifacts import ArtifactStore
    from workers.errors import WorkerError
    from workers.policies.rlmp import read_meta

    artifacts = ArtifactStore(store.layout.artifacts)
    out: dict[str, Any] = {}
    for run in runs:
        if run.state != "done" or not artifacts.has(run.job):
            continue
        try:
            dcnn = read_meta(artifacts.get(run.job)).get("dcnn")
        except WorkerError:
            continue  # not an RLMP artifact
        if dcnn:
            out[run.policy] = dcnn
    return out


def campaign_provenance(store: Store, campaign: str) -> dict[str, Any]:
    """What made the campaign's numbers: this process's software, the spec hash, the
    artifact key each policy loaded (``policy@trained_on``) and the hosts that ran trials."""
    from workers.provenance import software

    record = store.campaign(campaign)
    artifacts: dict[str, str] = {}
    hosts: set[str] = set()
    for policy, trained_on, key, node in store.trial_origins(campaign):
        if key:
            artifacts[f"{policy}@{trained_on}" if trained_on else policy] = key
        if node:
            hosts.add(node.rsplit(":", 1)[0])  # hostname:pid -> hostname
    origin = {"trials": "imported"} if record.state == "imported" else {}
    return {
        **software(), **origin, "spec_hash": record.spec_hash,
        "artifacts": dict(sorted(artifacts.items())), "nodes": sorted(hosts),
    }


def training_runs(store: Store, campaign: str) -> list[TrainingRun]:
    """The learning curve of each rl job of the campaign, under each policy variant it trains."""
    import json

    from orchestrator.store.job_curves import curve, job_policies
    from results.learning import TrainingRun

    names = job_policies(store, campaign)
    runs = []
    for job in store.jobs(campaign):
        if job["kind"] != "rl":
            continue
        points = tuple(curve(store, job["key"]))
        seed = int(json.loads(job["job_json"]).get("seed", 0))
        for policy in names.get(job["key"], [job["policy_type"] or job["key"]]):
            runs.append(TrainingRun(policy, job["key"], seed, points, job["state"]))
    return runs


def write_tensorboard(store: Store, campaign: str) -> list[Path]:
    """Event files of the campaign's rl jobs that the run's sink did not write, beside the
    ones it did (``store.layout.tensorboard_dir(campaign)``)."""
    from orchestrator.run.tensorboard_logs import write_missing

    written = []
    directory = store.layout.tensorboard_dir(campaign)
    for run in training_runs(store, campaign):
        path = write_missing(directory, run.policy, run.job, list(run.points))
        if path is not None:
            written.append(path)
    return written


REFERENCE_DIR = Path(__file__).resolve().parent.parent / "campaigns" / "reference"


def campaign_reference(campaign: str, spec_yaml: str = "") -> Reference | None:
    """The paper's published numbers shipped for ``campaign``: the file of
    ``campaigns/reference/`` whose ``campaigns`` list names it (a reduced campaign shares its
    full one's), or None. A campaign run ``--as`` another name is found by the name its
    spec gives (``spec_yaml``, as stored: the text before the rename).

    Raises:
        ResultsError: a shipped reference file does not load (file:line, field path).
    """
    from results.reference_file import reference_for

    found = reference_for(campaign, REFERENCE_DIR)
    spec_name = _spec_name(spec_yaml)
    if found is None and spec_name and spec_name != campaign:
        found = reference_for(spec_name, REFERENCE_DIR)
    return found


def _spec_name(spec_yaml: str) -> str | None:
    import yaml

    try:
        doc = yaml.safe_load(spec_yaml) if spec_yaml else None
    except yaml.YAMLError:  # stored specs were valid when stored; an import has none
        return None
    name = doc.get("name") if isinstance(doc, dict) else None
    return name if isinstance(name, str) else None


def write_files(files: Mapping[str, bytes], out_dir: Path) -> dict[str, Path]:
    """Write each file atomically (temporary name, fsync, rename); file name -> path.

    A reader never sees half a report, and an interrupted write leaves the previous one.
    """
    out_dir = Path(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise GraspcampError(f"cannot create report directory {out_dir}: {e.strerror}") from e
    return {name: write_atomic(out_dir / name, data) for name, data in files.items()}


def write_campaign_reports(store: Store, campaign: str, out_dir: Path) -> dict[str, Path]:
    """Write ``report.md``, ``report.html``, ``report.json`` and the PNG plots under ``out_dir``.

    Uses the spec's ``analysis`` section for the comparisons; a comparison that cannot run
    is reported with a note, so a finished campaign always gets its report.

    Returns:
        ``{"md": ..., "html": ..., "json": ..., "<plot>": ...}`` with one key per plot
        written (``success_rates``, ``transfer``, ``scores``), values the paths.
    """
    from results.plots import PLOT_TITLES
    from results.report_render import render_files

    report = build_campaign_report(store, campaign)
    files = render_files(report)
    write_tensorboard(store, campaign)
    written = write_files(files, Path(out_dir))
    for stale in set(PLOT_TITLES) - set(files):
        # A plot the previous report had and this one has not (e.g. no transfer any more).
        with contextlib.suppress(FileNotFoundError):
            (Path(out_dir) / stale).unlink()
    by_name = {v: k for k, v in REPORT_FILES.items()}
    return {by_name.get(name, name.removesuffix(".png")): path for name, path in written.items()}
