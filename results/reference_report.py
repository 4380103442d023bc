"""The "Paper beside ours" part of a report: tables, the paper's figures drawn from our trials, JSON.

:func:`build_reference_part` checks a reference file against a campaign's records
(:mod:`results.reference_check`) and gathers what every form of the report shows:

- one table per section of the paper (a table, a figure, a passage): the quoted
  statement or number with its line in the paper's text, the paper's figure, ours
  with its 95% interval and n, and the verdict with its reason;
- for sections with ``plot`` (seed 002's Fig. 2): the figure in the paper's form, our
  trials' ``y`` against the condition axis ``x`` per policy (``reference.png``), and
  its data as a table of means per ``x``;
- for sections with a ``margin`` (seed 004's Table II): our two-way table in the
  paper's form and the comparison of its margins with the paper's
  (:mod:`results.crosstab`, the same as ``graspcamp table --reference``).

``python -m results.reference_report TRIALS.csv REFERENCE.yaml`` prints the part in
Markdown for trials exported with ``graspcamp results export``.
"""

from __future__ import annotations

import statistics
from collections import defaultdict
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from results.errors import ResultsError
from results.plots import PLOT_TITLES
from results.records import TrialRecord
from results.reference_check import (
    RATE_METRICS,
    Checked,
    check_reference,
    condition_values,
    field_values,
    matching,
    ours_text,
    paper_text,
    tally,
)
from results.reference_file import Reference, Section

PLOT_NAME = "reference.png"
PLOT_TITLE = PLOT_TITLES[PLOT_NAME]
HEADER = ("finding", "the paper says (line)", "paper", "ours [95% CI] (n)", "verdict", "why")


@dataclass(frozen=True, slots=True)
class SectionTable:
    """One section of the paper with its findings checked, as rows of :data:`HEADER`."""

    section: Section
    rows: tuple[tuple[str, ...], ...]
    notes: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class ReferencePart:
    """Everything the renderers show of a reference; ``blocks`` are Markdown (title, text)."""

    reference: Reference
    checked: tuple[Checked, ...]
    tables: tuple[SectionTable, ...]
    blocks: tuple[tuple[str, str], ...] = ()
    plotted: tuple[Section, ...] = field(default=(), repr=False)

    def summary(self) -> str:
        counts = tally(self.checked)
        said = ", ".join(f"{n} {word}" for word, n in counts.items() if n)
        idle = sum(_not_run(c) for c in self.checked)
        if idle:
            said += f" ({idle} of them not run by this campaign)"
        parts = Path(self.reference.path).parts
        shown = "/".join(parts[-3:]) if len(parts) >= 3 and parts[-2] == "reference" else self.reference.path
        return f"{self.reference.paper}. {len(self.checked)} published figures from {shown}: {said}."

    def as_dict(self) -> dict[str, Any]:
        return {
            "file": self.reference.path, "paper": self.reference.paper, "text": self.reference.text,
            "verdicts": dict(tally(self.checked)), "findings": [c.as_dict() for c in self.checked],
        }


def _row(c: Checked) -> tuple[str, ...]:
    f = c.finding
    rate = f.ours.metric in RATE_METRICS
    said = f"“{f.quote}”" + (f" (line {f.line})" if f.line else "")
    paper = paper_text(f.paper, rate) + (f"; {f.paper.reading}" if f.paper.reading else "")
    return (f.claim or f.id, said, paper, ours_text(c.ours, f.ours, rate), c.verdict, c.why)


def _heading(section: Section) -> str:
    """The section's title, with where it is in the paper unless the title says it already."""
    where = section.where.label()
    if not where or all(part in section.title for part in where.split(", ")):
        return section.title
    return f"{section.title} ({where})"


def _markdown_html(text: str) -> str:
    """The Markdown of a block (``###`` headings, pipe tables, paragraphs) as HTML."""
    import html

    out: list[str] = []
    rows: list[list[str]] = []

    def flush() -> None:
        if rows:
            head, *body = rows
            out.append('<div class="scroll"><table><thead><tr>'
                       + "".join(f'<th class="k">{html.escape(c)}</th>' for c in head) + "</tr></thead><tbody>"
                       + "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in body)
                       + "</tbody></table></div>")
            rows.clear()

    for line in text.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if not all(set(c) <= set("-: ") for c in cells):  # the |---| rule
                rows.append(cells)
            continue
        flush()
        if line.startswith("### "):
            out.append(f"<h4>{html.escape(line[4:])}</h4>")
        elif line.strip():
            out.append(f"<p>{html.escape(line)}</p>")
    flush()
    return "\n".join(out)


def _not_run(c: Checked) -> bool:
    return c.ours.estimate is None and c.finding.ours.metric != "none"


def _series(section: Section) -> list[str]:
    ours = section.ours
    # b before a: the papers draw the baseline first (seed 002: blue without, orange with).
    return [p for p in (ours.b, ours.a, ours.policy) if p] + list(ours.policies or ())


def _points(section: Section, records: Sequence[TrialRecord]) -> dict[str, dict[float, list[float]]]:
    """policy -> x -> the y of each trial (empty for a section without ``plot``)."""
    out: dict[str, dict[float, list[float]]] = {}
    if section.plot is None:
        return out
    for policy in _series(section):
        by_x: dict[float, list[float]] = defaultdict(list)
        for r in matching(records, section.ours, policy):
            x = condition_values(r.condition).get(section.plot.x)
            ys = field_values([r], section.plot.y)
            if x is not None and ys:
                try:
                    by_x[float(x)].append(ys[0])
                except ValueError:
                    continue
        if by_x:
            out[policy] = dict(sorted(by_x.items()))
    return out


def _figure_table(x_name: str, y_name: str, points: Mapping[str, Mapping[float, list[float]]]) -> str:
    xs = sorted({x for by_x in points.values() for x in by_x})
    lines = [f"| {y_name}: mean (n) | " + " | ".join(f"{x_name} = {x:g}" for x in xs) + " |",
             "|---|" + "---:|" * len(xs)]
    for policy, by_x in points.items():
        cells = [f"{statistics.fmean(by_x[x]):.3f} ({len(by_x[x])})" if x in by_x else "–" for x in xs]
        lines.append(f"| {policy} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def reference_plot(part: ReferencePart, records: Sequence[TrialRecord]) -> bytes | None:
    """One panel per plotted section: our trials' y against x per policy; None without data."""
    panels = [(s, s.plot, p) for s in part.plotted if s.plot is not None and (p := _points(s, records))]
    if not panels:
        return None
    from matplotlib.figure import Figure

    from results.plots import png_bytes, qualitative

    fig = Figure(figsize=(4.6 * len(panels), 3.6))
    for i, (section, plot, points) in enumerate(panels):
        ax = fig.add_subplot(1, len(panels), i + 1)
        span = max((max(p) - min(p) for p in points.values() if p), default=0.0) or 1.0
        for j, (policy, by_x) in enumerate(points.items()):
            color = qualitative(j)
            offset = (j - (len(points) - 1) / 2) * 0.02 * span  # side by side, not on top
            for x, ys in by_x.items():
                ax.scatter([x + offset] * len(ys), ys, s=10, alpha=0.35, color=color, linewidths=0)
            ax.plot(list(by_x), [statistics.fmean(ys) for ys in by_x.values()], marker="o",
                    color=color, label=policy)
        ax.set_title((section.where.figure or section.id) + ": ours", fontsize=10)
        ax.set_xlabel(plot.x)
        ax.set_ylabel(plot.y)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return png_bytes(fig)


def _margin_blocks(reference: Reference, records: Sequence[TrialRecord]) -> list[tuple[str, str]]:
    """Our Table II (rows x cols of the two margins) and its margins against the paper's."""
    margins = [s for s in reference.sections if s.margin and s.margin != "total"]
    if len(margins) < 2:
        return []
    from results.crosstab import compare_with_reference, crosstab, crosstab_reference
    from results.crosstab_report import render_markdown

    first = margins[0]
    filters = {"policy": first.ours.policy} if first.ours.policy else {}
    if first.ours.blocks and len(first.ours.blocks) == 1:
        filters["block"] = first.ours.blocks[0]
    rows, cols = str(margins[0].margin), str(margins[1].margin)
    try:
        tab = crosstab(records, rows, cols, filters)
    except ResultsError:
        return []  # none of those trials has finished yet: the findings' table says "not run"
    paper = replace(crosstab_reference(reference), source=f"the paper ({reference.text or reference.path})")
    text = render_markdown(tab, (compare_with_reference(tab, paper),))
    title = " and ".join(s.where.table or s.id for s in margins)
    return [(f"Table {title}: ours in the paper's form, its margins against the paper's", text)]


def build_reference_part(reference: Reference, records: Iterable[TrialRecord], comparisons: Sequence[Any] = (),
                         training_runs: Sequence[Any] = ()) -> ReferencePart:
    """Check ``reference`` against the records and gather its tables, figures and blocks."""
    records = tuple(records)
    checked = check_reference(reference, records, comparisons, training_runs)
    by_section: dict[str, list[Checked]] = defaultdict(list)
    for c in checked:
        by_section[c.section.id].append(c)
    tables, blocks = [], []
    for section in reference.sections:
        # A reduced campaign runs a few of a table's cells: the rest are one line, not rows.
        shown = [c for c in by_section[section.id] if not _not_run(c)]
        idle = [c.finding.id for c in by_section[section.id] if _not_run(c)]
        notes = tuple(n for n in (section.note,) if n)
        if idle:
            notes += (f"Not run in this campaign ({len(idle)}): {', '.join(idle)}.",)
        tables.append(SectionTable(section, tuple(_row(c) for c in shown), notes))
        if section.plot is not None and (points := _points(section, records)):
            blocks.append((f"{section.title}: our data",
                           _figure_table(section.plot.x, section.plot.y, points)))
    blocks += _margin_blocks(reference, records)
    plotted = tuple(s for s in reference.sections if s.plot is not None)
    return ReferencePart(reference, checked, tuple(tables), tuple(blocks), plotted)


def markdown_lines(part: ReferencePart, image: str | None = None) -> list[str]:
    """The part as Markdown (``image``: the link of :data:`PLOT_NAME`, when drawn)."""
    def esc(text: str) -> str:
        return text.replace("|", "\\|").replace("\n", " ")

    out = [part.summary(), "", VERDICT_NOTE, ""]
    for t in part.tables:
        out += [f"### {_heading(t.section)}", ""]
        out += [f"- {n}" for n in t.notes] + ([""] if t.notes else [])
        if t.rows:
            out.append("| " + " | ".join(HEADER) + " |")
            out.append("|" + "---|" * len(HEADER))
            out += ["| " + " | ".join(esc(v) for v in row) + " |" for row in t.rows]
            out.append("")
    if image:
        out += [f"![{PLOT_TITLE}]({image})", ""]
    for title, text in part.blocks:
        out += [f"### {title}", "", text.rstrip(), ""]
    return out


VERDICT_NOTE = (
    "Verdicts are computed from our trials: reproduced = the paper's number lies within our "
    "95% interval (a direction it states: our whole interval is on its side); not reproduced = "
    "our interval excludes it; inconclusive = our interval straddles the stated direction; not "
    "comparable = other units or setting, no counterpart in our trials, or not run here. "
    "Intervals: Wilson for rates, t for means, chi-square for SDs, Welch for differences, z ± 1.96."
)


def main(argv: list[str] | None = None) -> None:
    """``python -m results.reference_report TRIALS.csv REFERENCE.yaml``: print the part."""
    import sys
    from pathlib import Path

    from results.csv_import import parse_csv
    from results.reference_file import load_reference

    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        raise SystemExit("usage: python -m results.reference_report TRIALS.csv REFERENCE.yaml")
    try:
        records = parse_csv(Path(args[0]).read_bytes(), source=args[0])
        part = build_reference_part(load_reference(args[1]), records)
    except ResultsError as e:
        print(f"error: {e}", file=sys.stderr)
        raise SystemExit(2) from None
    print("\n".join(markdown_lines(part)))


def html_parts(part: ReferencePart, figure: str = "") -> list[str]:
    """The part as HTML fragments (``figure``: the embedded :data:`PLOT_NAME`, when drawn)."""
    import html

    def table(rows: Sequence[Sequence[str]]) -> str:
        head = "".join(f'<th class="k">{html.escape(h)}</th>' for h in HEADER)
        body = "".join("<tr>" + "".join(f'<td class="k">{html.escape(v)}</td>' for v in row) + "</tr>"
                       for row in rows)
        return f'<div class="scroll"><table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>'

    out = [f"<p>{html.escape(part.summary())}</p>", f"<p><small>{html.escape(VERDICT_NOTE)}</small></p>"]
    for t in part.tables:
        out.append(f"<h3>{html.escape(_heading(t.section))}</h3>")
        out += [f"<p><small>{html.escape(n)}</small></p>" for n in t.notes]
        if t.rows:
            out.append(table(t.rows))
    if figure:
        out.append(figure)
    for title, text in part.blocks:
        out += [f"<h3>{html.escape(title)}</h3>", _markdown_html(text)]
    return out

__all__ = ["PLOT_NAME", "PLOT_TITLE", "VERDICT_NOTE", "ReferencePart", "build_reference_part", "html_parts",
           "markdown_lines", "reference_plot"]

if __name__ == "__main__":
    main()
