"""Markdown and JSON of a :class:`~results.crosstab.CrossTab` and its comparison with a reference.

The Markdown follows seed 004's Table II: the two-way table (successes / trials per
cell, with both margins), then each margin as ``successes, failures, success %``,
then, with a reference, ours against theirs per entry.
"""

from __future__ import annotations

from typing import Any

from results.crosstab import Compared, Comparison, CrossTab, Tally


def _pct(t: Tally) -> str:
    return "-" if t.rate is None else f"{100 * t.rate:.2f}%"


def _cell(t: Tally | None) -> str:
    return "" if t is None or not t.n else f"{t.successes}/{t.n}"


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header),
            *("| " + " | ".join(r) + " |" for r in rows)]


def render_crosstab(tab: CrossTab) -> list[str]:
    out = [f"### Successes by {tab.row_field} x {tab.col_field}"
           + (f" ({', '.join(f'{k}={v}' for k, v in tab.filters.items())})" if tab.filters else ""), ""]
    header = [tab.row_field, *tab.cols, "all"]
    rows = [[r, *(_cell(tab.cells.get((r, c))) for c in tab.cols), _cell(tab.row_margins[r])] for r in tab.rows]
    rows.append(["all", *(_cell(tab.col_margins[c]) for c in tab.cols), _cell(tab.total)])
    out += _table(header, rows)
    for name, margin in ((tab.row_field, tab.row_margins), (tab.col_field, tab.col_margins)):
        out += ["", f"### Results by {name}", ""]
        out += _table([name, "Successes", "Failures", "Success %"],
                      [[k, str(t.successes), str(t.n - t.successes), _pct(t)] for k, t in margin.items()])
    out += ["", f"Overall: {tab.total.successes} / {tab.total.n} = {_pct(tab.total)}"]
    return out


def _row(c: Compared) -> list[str]:
    ci = c.ours_ci
    diff = c.difference
    return [c.key, _cell(c.ours), _pct(c.ours), "-" if ci is None else f"{100 * ci[0]:.0f}-{100 * ci[1]:.0f}%",
            _cell(c.theirs), _pct(c.theirs), "-" if diff is None else f"{100 * diff:+.1f}",
            "-" if c.p_value is None else f"{c.p_value:.3g}"]


def render_comparison(cmp: Comparison) -> list[str]:
    header = ["entry", "ours", "ours %", "ours 95% CI", "theirs", "theirs %", "diff (pp)", "Fisher p"]
    out = ["", f"### Against {cmp.against}", ""]
    if cmp.total is not None:
        out += _table(header, [_row(cmp.total)])
    for name, entries in cmp.margins.items():
        rho = cmp.rank_correlation(name)
        out += ["", f"By {name}" + ("" if rho is None else f" (Spearman rank correlation of the rates: {rho:+.2f})"),
                ""]
        out += _table([name, *header[1:]], [_row(c) for c in entries])
    if cmp.cells:
        out += ["", "By cell", "", *_table(["cell", *header[1:]], [_row(c) for c in cmp.cells])]
    return out


def render_markdown(tab: CrossTab, comparisons: tuple[Comparison, ...] = ()) -> str:
    lines = render_crosstab(tab)
    for cmp in comparisons:
        lines += render_comparison(cmp)
    return "\n".join(lines) + "\n"


def _tally_json(t: Tally) -> dict[str, Any]:
    return {"successes": t.successes, "n": t.n, "rate": t.rate}


def _compared_json(c: Compared) -> dict[str, Any]:
    return {"key": c.key, "ours": _tally_json(c.ours), "theirs": _tally_json(c.theirs),
            "difference": c.difference, "p_value": c.p_value}


def render_json(tab: CrossTab, comparisons: tuple[Comparison, ...] = ()) -> dict[str, Any]:
    return {
        "rows": tab.row_field, "cols": tab.col_field, "filters": dict(tab.filters),
        "cells": [{tab.row_field: a, tab.col_field: b, **_tally_json(t)} for (a, b), t in tab.cells.items()],
        "by_" + tab.row_field: {k: _tally_json(t) for k, t in tab.row_margins.items()},
        "by_" + tab.col_field: {k: _tally_json(t) for k, t in tab.col_margins.items()},
        "total": _tally_json(tab.total),
        "comparisons": [{
            "against": c.against, "total": None if c.total is None else _compared_json(c.total),
            "margins": {n: [_compared_json(e) for e in es] for n, es in c.margins.items()},
            "rank_correlation": {n: c.rank_correlation(n) for n in c.margins},
            "cells": [_compared_json(e) for e in c.cells],
        } for c in comparisons],
    }
