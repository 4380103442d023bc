"""The report rendered: Markdown (PNGs beside it), self-contained HTML (PNGs embedded) and
the plots, from a :class:`results.report.Report`; ``render_files`` writes every form."""

from __future__ import annotations

import base64
import html
from collections.abc import Mapping, Sequence

from results.compare import ComparisonSpec
from results.learning import learning_curve_plot
from results.plots import PLOT_TITLES
from results.portioning import campaign_section
from results.reference_report import (
    PLOT_NAME,
    html_parts,
    markdown_lines,
    reference_plot,
)
from results.report import FORMATS, Report, provenance_lines, render_json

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
