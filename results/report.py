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
p (what SPSS-style papers such as seed 000 report), the notes, and the plots.
"""

from __future__ import annotations

import base64
import html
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
from results.learning import TrainingRun, final_return_table, learning_curve_plot
from results.plots import PLOT_TITLES
from results.portioning import campaign_section
from results.records import TrialRecord
from results.reference_file import Reference
from results.reference_report import (
    PLOT_NAME,
    ReferencePart,
    build_reference_part,
    html_parts,
    markdown_lines,
    reference_plot,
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


# --- formatting --------------------------------------------------------------------------


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.1f}%"


def _num(x: float | None, digits: int = 3) -> str:
    return "–" if x is None else f"{x:.{digits}g}" if abs(x) < 1000 else f"{x:.0f}"


def _p(x: float | None) -> str:
    if x is None:
        return "–"
    return "<0.0001" if x < 1e-4 else f"{x:.4f}"


def _score(x: float | None) -> str:
    return "–" if x is None else f"{x:.2f}"


def _name(x: str | None) -> str:
    return "–" if x is None else x


def _cell_rows(report: Report) -> tuple[list[str], list[list[str]]]:
    header = [
        *report.plan.group_by,
        "n",
        "successes",
        "rate",
        "95% CI",
        "prehensile",
        "quality",
        "damage",
        "errors",
    ]
    rows = []
    for c in report.cells:
        ci = (
            "–"
            if c.ci_low is None or c.ci_high is None
            else f"{_pct(c.ci_low)} – {_pct(c.ci_high)}"
        )
        rows.append(
            [
                *(_name(v) for v in c.key),
                str(c.n),
                str(c.successes),
                _pct(c.rate),
                ci,
                _score(c.prehensile_mean),
                _score(c.quality_mean),
                _pct(c.damage_rate),
                str(c.errors),
            ]
        )
    return header, rows


def _comparison_rows(report: Report) -> tuple[list[str], list[list[str]]]:
    header = [
        "comparison",
        "test",
        "paired by",
        "pairs",
        "statistic",
        "z",
        "p",
        "p (normal approx.)",
        "p (Holm)",
        "effect size r",
    ]
    rows = []
    for c in report.comparisons:
        r = c.result
        unit = "/".join(c.unit_fields) if c.unit_fields else c.spec.pair_by
        rows.append(
            [
                c.spec.label,
                _test_name(c.spec),
                unit,
                str(r.n_pairs) if r else "0",
                _num(r.statistic, 4) if r else "–",
                _num(r.z, 4) if r else "–",
                _p(r.p_value) if r else "–",
                _p(r.p_normal) if r else "–",
                _p(c.p_adjusted),
                _num(r.effect_size, 3) if r else "–",
            ]
        )
    return header, rows


def _test_name(spec: ComparisonSpec) -> str:
    if spec.test == "mcnemar":
        return "McNemar (exact)"
    return "Wilcoxon signed-rank" + ("" if spec.metric == "success" else f" on {spec.metric}")


def _comparison_notes(report: Report) -> list[str]:
    notes = []
    for c in report.comparisons:
        r = c.result
        for note in (*c.notes, *(r.notes if r else ())):
            notes.append(f"{c.spec.label}: {note}")
        if r is not None and c.p_adjusted is not None:
            verdict = "significant" if c.p_adjusted < report.plan.alpha else "not significant"
            better = (
                c.spec.a if (r.z or 0) > 0 else c.spec.b if (r.z or 0) < 0 else "neither policy"
            )
            notes.append(
                f"{c.spec.label}: {verdict} at alpha = {report.plan.alpha:g} after "
                f"{report.plan.correction} correction (better: {better})"
            )
    return notes


# How each test's p, z and p (normal approx.) columns are computed (see results.stats).
_METHODS = {
    "wilcoxon": (
        "Wilcoxon: p is scipy.stats.wilcoxon's default (exact or permutation for small samples); "
        "z and p (normal approx.) are the normal approximation (zeros dropped, ties corrected, "
        "no continuity correction)."
    ),
    "mcnemar": (
        "McNemar: p is the exact binomial p on the discordant pairs; z = (only A - only B) / "
        "sqrt(discordant pairs) and p (normal approx.) is the uncorrected chi-square McNemar p."
    ),
}


def _method_note(report: Report) -> str:
    """How the figures of the comparisons that ran were computed, for the tests used only."""
    tests = {c.spec.test for c in report.comparisons if c.result is not None}
    methods = [text for test, text in _METHODS.items() if test in tests]
    return " ".join([*methods, "r = z / sqrt(pairs)."]) if methods else ""


def _transfer_tables(report: Report) -> list[tuple[str, list[str], list[list[str]]]]:
    order = list(dict.fromkeys(r.object for r in report.records))
    tables = []
    for policy in sorted({t.policy for t in report.transfer}):
        entries = [t for t in report.transfer if t.policy == policy]
        cols = [o for o in order if any(t.object == o for t in entries)]
        rows_ = [o for o in order if any(t.trained_on == o for t in entries)]
        rows_ += sorted({t.trained_on for t in entries} - set(rows_))
        found = {(t.trained_on, t.object): t for t in entries}
        body = []
        for src in rows_:
            line = [src]
            for obj in cols:
                t = found.get((src, obj))
                line.append("–" if t is None or t.rate is None else f"{_pct(t.rate)} (n={t.n})")
            body.append(line)
        tables.append((policy, ["trained on \\ tested", *cols], body))
    return tables


def _training_rows(report: Report) -> tuple[list[str], list[list[str]]]:
    header = ["policy", "seeds", "timesteps", "final return (mean ± std)", "IQM [95% CI]", "final success"]
    rows = []
    for t in report.training:
        mean, std = t["final_return_mean"], t["final_return_std"]
        ci = t["iqm_ci"]
        rows.append([
            t["policy"], f"{t['finished']}/{t['runs']}", f"{t['timesteps']:,}",
            "-" if mean is None else (f"{mean:.3f}" + ("" if std is None else f" ± {std:.3f}")),
            "-" if t["final_return_iqm"] is None else (
                f"{t['final_return_iqm']:.3f}" + ("" if ci is None else f" [{ci[0]:.3f}, {ci[1]:.3f}]")),
            _pct(t["final_success_rate"]),
        ])  # fmt: skip
    return header, rows


_TRAINING_NOTE = (
    "Final return: each training run's mean episode return at its last curve point; "
    "mean ± std and the interquartile mean (IQM) across training seeds, with a 95% "
    "stratified-bootstrap interval (Agarwal et al. 2021): with few seeds the IQM and "
    "its interval say more than a mean ± std."
)


def _summary(report: Report) -> str:
    total = report.done + report.errored + report.unfinished
    return (
        f"{total} trials: {report.done} done, {report.errored} errored, "
        f"{report.unfinished} not finished. Grouped by {', '.join(report.plan.group_by) or 'nothing'}."
    )


# --- Markdown ----------------------------------------------------------------------------


def _md_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    def esc(text: str) -> str:
        return text.replace("|", "\\|")

    lines = ["| " + " | ".join(esc(h) for h in header) + " |"]
    lines.append("|" + "|".join("---" for _ in header) + "|")
    lines += ["| " + " | ".join(esc(v) for v in row) + " |" for row in rows]
    return lines


def render_markdown(report: Report, images: Mapping[str, str] | None = None) -> str:
    """The report as Markdown; ``images`` maps plot names (``success_rates.png``...) to the links to use."""
    images = images or {}
    out = [f"# graspcamp report: {report.campaign}", "", _summary(report), ""]
    out += [f"- {n}" for n in report.notes]
    if report.notes:
        out.append("")
    if report.comparisons:
        out += ["## Comparisons", ""]
        out += _md_table(*_comparison_rows(report))
        out.append("")
        out += [f"- {n}" for n in _comparison_notes(report)]
        method = _method_note(report)
        out += ["", method, ""] if method else [""]
    if report.reference is not None:
        out += ["## The paper beside ours", ""]
        out += markdown_lines(report.reference, images.get(PLOT_NAME))
    out += ["## Success rates", ""]
    if "success_rates.png" in images:
        out += [f"![{PLOT_TITLES['success_rates.png']}]({images['success_rates.png']})", ""]
    out += _md_table(*_cell_rows(report))
    out.append("")
    tables = _transfer_tables(report)
    if tables:
        out += ["## Transfer", ""]
        if "transfer.png" in images:
            out += [f"![{PLOT_TITLES['transfer.png']}]({images['transfer.png']})", ""]
        for policy, header, rows in tables:
            out += [f"### {policy}", ""]
            out += _md_table(header, rows)
            out.append("")
    if "scores.png" in images:
        out += ["## Scores", "", f"![{PLOT_TITLES['scores.png']}]({images['scores.png']})", ""]
    portions = campaign_section(report.records)
    if portions:
        out += ["## Grasped weight", "", portions]
    if report.training:
        out += ["## Training", ""]
        if "learning_curves.png" in images:
            out += [f"![{PLOT_TITLES['learning_curves.png']}]({images['learning_curves.png']})", ""]
        out += _md_table(*_training_rows(report))
        out += ["", _TRAINING_NOTE, ""]
    for section in report.sections:
        out += [f"## {section.title}", ""]
        out += [f"![{section.captions.get(n, n)}]({images.get(n, n)})" for n in section.plots] + [""]
        out += [section.markdown, ""]
    prov = provenance_lines(report.provenance)
    if prov:
        out += ["## Provenance", "", "```", *prov, "```", ""]
    return "\n".join(out)


# --- HTML --------------------------------------------------------------------------------

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:2rem auto;max-width:1200px;
padding:0 1rem;color:#222;line-height:1.45}
h1{font-size:1.6rem}h2{font-size:1.25rem;margin-top:2rem;border-bottom:1px solid #ddd}
table{border-collapse:collapse;font-size:.85rem;margin:.5rem 0 1rem}
th,td{border:1px solid #ddd;padding:.25rem .5rem;text-align:right}
th{background:#f4f4f4}td.k,th.k{text-align:left}
img{max-width:100%;height:auto;display:block;margin:.5rem 0}
figcaption{font-size:.85rem;color:#555}.notes li{font-size:.9rem}
.scroll{overflow-x:auto}
"""


def _html_table(header: Sequence[str], rows: Sequence[Sequence[str]], keys: int = 1) -> str:
    def cls(i: int) -> str:
        return ' class="k"' if i < keys else ""

    head = "".join(f"<th{cls(i)}>{html.escape(h)}</th>" for i, h in enumerate(header))
    body = "".join(
        "<tr>" + "".join(f"<td{cls(i)}>{html.escape(v)}</td>" for i, v in enumerate(row)) + "</tr>"
        for row in rows
    )
    return f'<div class="scroll"><table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>'


def _figure(name: str, png: bytes | None) -> str:
    if png is None:
        return ""
    data = base64.b64encode(png).decode("ascii")
    title = html.escape(PLOT_TITLES.get(name, name))
    return f'<figure><img alt="{title}" src="data:image/png;base64,{data}"><figcaption>{title}</figcaption></figure>'


def _notes(items: Sequence[str]) -> str:
    if not items:
        return ""
    return '<ul class="notes">' + "".join(f"<li>{html.escape(n)}</li>" for n in items) + "</ul>"


def render_html(report: Report, plots: Mapping[str, bytes] | None = None) -> str:
    """A self-contained HTML page: tables, notes and the plots embedded as base64 PNG."""
    plots = plots or {}
    title = html.escape(f"graspcamp report: {report.campaign}")
    parts = [
        f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>{title}</title>',
        f'<meta name="viewport" content="width=device-width, initial-scale=1"><style>{_CSS}</style></head><body>',
        f"<h1>{title}</h1><p>{html.escape(_summary(report))}</p>",
        _notes(report.notes),
    ]
    if report.comparisons:
        parts += ["<h2>Comparisons</h2>", _html_table(*_comparison_rows(report), keys=3)]
        parts.append(_notes(_comparison_notes(report)))
        method = _method_note(report)
        if method:
            parts.append(f"<p><small>{html.escape(method)}</small></p>")
    if report.reference is not None:
        parts.append("<h2>The paper beside ours</h2>")
        parts += html_parts(report.reference, _figure(PLOT_NAME, plots.get(PLOT_NAME)))
    parts += [
        "<h2>Success rates</h2>",
        _figure("success_rates.png", plots.get("success_rates.png")),
    ]
    parts.append(_html_table(*_cell_rows(report), keys=len(report.plan.group_by)))
    tables = _transfer_tables(report)
    if tables:
        parts += ["<h2>Transfer</h2>", _figure("transfer.png", plots.get("transfer.png"))]
        for policy, header, rows in tables:
            parts += [f"<h3>{html.escape(policy)}</h3>", _html_table(header, rows)]
    if "scores.png" in plots:
        parts += ["<h2>Scores</h2>", _figure("scores.png", plots["scores.png"])]
    portions = campaign_section(report.records)
    if portions:
        parts += ["<h2>Grasped weight</h2>", f"<pre>{html.escape(portions)}</pre>"]
    if report.training:
        parts += ["<h2>Training</h2>", _figure("learning_curves.png", plots.get("learning_curves.png"))]
        parts += [_html_table(*_training_rows(report)), f"<p><small>{html.escape(_TRAINING_NOTE)}</small></p>"]
    for section in report.sections:
        parts.append(f"<h2>{html.escape(section.title)}</h2>")
        for name, png in section.plots.items():
            title = html.escape(section.captions.get(name, name))
            data = base64.b64encode(png).decode("ascii")
            parts.append(f'<figure><img alt="{title}" src="data:image/png;base64,{data}">'
                         f"<figcaption>{title}</figcaption></figure>")
        parts.append(f"<pre>{html.escape(section.markdown)}</pre>")
    prov = provenance_lines(report.provenance)
    if prov:
        parts += ["<h2>Provenance</h2>", "<pre>" + html.escape("\n".join(prov)) + "</pre>"]
    parts.append("</body></html>\n")
    return "\n".join(p for p in parts if p)


def report_plots(report: Report) -> dict[str, bytes]:
    """Every plot of the report that has data, by file name (``PLOT_TITLES``' names)."""
    from results.plots import render_plots

    plots = render_plots(report.records, report.transfer)
    if report.training_runs:
        curves = learning_curve_plot(report.training_runs)
        if curves is not None:
            plots["learning_curves.png"] = curves
    if report.reference is not None:
        drawn = reference_plot(report.reference, report.records)
        if drawn is not None:
            plots[PLOT_NAME] = drawn
    for section in report.sections:  # a seed's own figures (the HTML embeds them from the section)
        plots.update(section.plots)
    return plots


def render_files(report: Report, formats: Sequence[str] = FORMATS) -> dict[str, bytes]:
    """Every output file of a report, by file name: ``report.md`` (linking the PNGs next to it),
    ``report.html`` (PNGs embedded), ``report.json`` and the PNGs themselves.

    The plots are drawn once and shared by the Markdown and HTML forms.
    """
    plots = report_plots(report) if {"md", "html"} & set(formats) else {}
    files: dict[str, bytes] = {}
    if "md" in formats:
        files["report.md"] = render_markdown(report, {name: name for name in plots}).encode()
    if "html" in formats:
        files["report.html"] = render_html(report, plots).encode()
    if "json" in formats:
        files["report.json"] = render_json(report).encode()
    if "md" in formats:
        files.update(plots)
    return files
