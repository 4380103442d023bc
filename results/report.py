"""A campaign's report: built once from trial records, rendered as JSON, Markdown or HTML.

The JSON form is a contract scripts rely on; its keys are exactly::

    {"campaign", "group_by",
     "cells": [{<each group-by field>, "n", "successes", "rate", "ci_low", "ci_high",
                "prehensile_mean", "quality_mean", "damage_rate", "errors"}],
     "comparisons": [{"a", "b", "test", "pair_by", "n_pairs", "statistic", "z",
                      "p_value", "p_adjusted", "effect_size"}],
     "transfer": [{"policy", "trained_on", "object", "n", "rate"}],
     "training": [{"policy", "runs", "seeds", "finished", "timesteps",
                   "final_return_mean", "final_return_std", "final_return_iqm", "iqm_ci",
                   "final_success_rate"}],
     "reference": null | {"file", "paper", "text", "verdicts": {<verdict>: count},
                          "findings": [{"section", "id", "claim", "where", "line", "quote", "paper",
                                        "metric", "ours", "ci_low", "ci_high", "n", "sd",
                                        "verdict", "why"}]},
     "provenance": {...}}

``training`` has one row per RL policy variant across its training seeds (see
``results.learning``): seed 002's Table 1 form plus the IQM with its 95%
stratified-bootstrap interval. ``reference`` is the paper's published numbers beside
ours with a verdict each (``results.reference_check``), null for a campaign without one.

Undefined figures (a rate of zero trials, a z with no non-zero difference) are ``null``,
never NaN. Markdown and HTML add what a reader needs beyond it: the normal-approximation
p (what SPSS-style papers such as seed 000 report), the notes, and the plots; they are
rendered by ``results.report_render``.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from results.aggregate import (
    DEFAULT_GROUP_BY,
    Cell,
    TransferEntry,
    aggregate,
    parse_group_by,
    transfer_matrix,
)
from results.compare import Comparison, ComparisonSpec, compare_all
from results.learning import TrainingRun, final_return_table
from results.records import TrialRecord
from results.reference_file import Reference
from results.reference_report import (
    ReferencePart,
    build_reference_part,
)
from results.stats import DEFAULT_ALPHA

FORMATS = ("md", "html", "json")


@dataclass(frozen=True, slots=True)
class AnalysisPlan:
    """What to compute: the grouping, the comparisons and how to correct them.

    ``strict`` raises on a comparison that cannot run (the user typed it); otherwise it
    is reported with a note (it came from a spec, at the end of a run).
    """

    group_by: tuple[str, ...] = DEFAULT_GROUP_BY
    comparisons: tuple[ComparisonSpec, ...] = ()
    alpha: float = DEFAULT_ALPHA
    correction: str = "holm"
    strict: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "group_by", parse_group_by(self.group_by))


@dataclass(frozen=True, slots=True)
class ReportSection:
    """A seed's own section of the report: Markdown text and its figures (see
    :func:`results.seed001.rlmp_sections`).

    ``plots`` maps a PNG file name to its bytes, ``captions`` the same names to titles.
    """

    title: str
    markdown: str
    plots: Mapping[str, bytes] = field(default_factory=dict)
    captions: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class Report:
    """Everything the renderers need; ``records`` are kept for the plots."""

    campaign: str
    plan: AnalysisPlan
    cells: tuple[Cell, ...]
    comparisons: tuple[Comparison, ...]
    transfer: tuple[TransferEntry, ...]
    records: tuple[TrialRecord, ...] = field(repr=False)
    done: int = 0
    errored: int = 0
    unfinished: int = 0
    notes: tuple[str, ...] = ()
    training_runs: tuple[TrainingRun, ...] = field(default=(), repr=False)
    training: tuple[dict[str, Any], ...] = ()
    provenance: Mapping[str, Any] = field(default_factory=dict)
    """What made the numbers (versions, commit, spec hash, artifact keys, nodes); see
    ``orchestrator.reporting.campaign_provenance``. Empty for records of unknown origin."""
    reference: ReferencePart | None = None
    """The paper's published numbers beside ours (``results.reference_report``)."""
    sections: tuple[ReportSection, ...] = ()  # a seed's own sections (results.seed001), not in the JSON


def build_report(
    campaign: str,
    records: Iterable[TrialRecord],
    plan: AnalysisPlan | None = None,
    *,
    notes: Sequence[str] = (),
    training_runs: Sequence[TrainingRun] = (),
    provenance: Mapping[str, Any] | None = None,
    reference: Reference | None = None,
    sections: Sequence[ReportSection] = (),
) -> Report:
    """Aggregate, compare and tabulate the transfer matrices of one campaign's trials.

    ``notes`` are shown first (e.g. where the comparisons came from); ``training_runs``
    are the learning curves of the campaign's RL jobs; ``provenance`` is carried to
    every form of the report as given; ``reference`` is the paper's published numbers
    (:func:`results.reference_file.load_reference`), checked against ours.

    Raises:
        ResultsError: a bad grouping, or (with ``plan.strict``) a comparison that cannot run.
    """
    plan = plan or AnalysisPlan()
    records = tuple(records)
    done = sum(r.state == "done" for r in records)
    errored = sum(r.state == "errored" for r in records)
    unfinished = len(records) - done - errored
    notes = list(notes)
    if not records:
        notes.append("the campaign has no trials")
    elif not done:
        notes.append("no trial has finished yet: there is nothing to aggregate")
    if errored:
        notes.append(
            f"{errored} errored trial{'s are' if errored > 1 else ' is'} counted apart "
            "(column errors) and not in n: an error is not a failed grasp"
        )
    if unfinished:
        notes.append(
            f"{unfinished} trials are not finished (pending, running or cancelled) and not counted"
        )
    comparisons = compare_all(
        records,
        plan.comparisons,
        alpha=plan.alpha,
        correction=plan.correction,
        strict=plan.strict,
    )
    return Report(
        campaign=campaign,
        plan=plan,
        cells=tuple(aggregate(records, plan.group_by)),
        comparisons=tuple(comparisons),
        transfer=tuple(transfer_matrix(records)),
        records=records,
        done=done,
        errored=errored,
        unfinished=unfinished,
        notes=tuple(notes),
        training_runs=tuple(training_runs),
        training=tuple(final_return_table(training_runs)),
        provenance=dict(provenance or {}),
        reference=None if reference is None
        else build_reference_part(reference, records, comparisons, training_runs),
        sections=tuple(sections),
    )


def report_json(report: Report) -> dict[str, Any]:
    """The report as the JSON contract (exact keys; see the module docstring)."""
    return {
        "campaign": report.campaign,
        "group_by": list(report.plan.group_by),
        "cells": [c.as_dict() for c in report.cells],
        "comparisons": [c.as_dict() for c in report.comparisons],
        "transfer": [t.as_dict() for t in report.transfer],
        "training": [dict(t) for t in report.training],
        "reference": None if report.reference is None else report.reference.as_dict(),
        "provenance": dict(report.provenance),
    }


def provenance_lines(provenance: Mapping[str, Any]) -> list[str]:
    """The provenance as short ``name: value`` lines, for a paper's appendix."""
    if not provenance:
        return []
    software = {k: v for k, v in provenance.items() if isinstance(v, str | bool | int | float)}
    commit = str(software.pop("commit", "unknown"))
    if software.pop("dirty", False):
        commit += " (dirty checkout)"
    lines = [f"graspcamp {software.pop('graspcamp', '?')}, commit {commit}"]
    if "spec_hash" in software:
        lines.append(f"spec hash: {software.pop('spec_hash')}")
    lines.append("software: " + ", ".join(f"{k} {v}" for k, v in software.items()))
    artifacts = provenance.get("artifacts") or {}
    if artifacts:
        lines.append("policy artifacts: " + ", ".join(f"{k}={v}" for k, v in artifacts.items()))
    nodes = provenance.get("nodes") or []
    if nodes:
        lines.append("trials ran on: " + ", ".join(str(n) for n in nodes))
    return lines


def render_json(report: Report) -> str:
    """The JSON contract as text; ``allow_nan=False`` guarantees no NaN slips through."""
    return json.dumps(report_json(report), indent=2, allow_nan=False) + "\n"
