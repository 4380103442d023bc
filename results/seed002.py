"""Seed 002's results in the paper's form, beside the paper's own numbers.

:func:`paper_tables` turns a ``seed002_drl_hand`` campaign's trial records and its
reference mapping (``campaigns/reference/seed002_drl_hand.yaml``, loaded by the
caller: ``results`` reads no files of the project) into Markdown:

- Table 1: mean +- std over training seeds of the average episode return
  (``extras.episode_return``) per batch size, beside the paper's.
- Table 2: success rate per object of the sphere-trained and the multi-object
  policy, beside the paper's columns.
- Fig. 2a/b: average return and average grip force (``extras.mean_grip_force_n``)
  per tested density; Fig. 2c: average return per observation-noise level. The
  paper published these as scatter plots only, so its findings are quoted.

Returns are in our units (metres of lift per step), the paper's in its own scene
units: compare their order and trends, not their values.
"""

from __future__ import annotations

import statistics
from collections import defaultdict
from collections.abc import Iterable, Mapping
from typing import Any

from results.records import TrialRecord


def _mean(values: list[float]) -> float | None:
    return statistics.fmean(values) if values else None


def _fmt(value: float | None, digits: int = 3) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def _condition_value(label: str, axis: str) -> str | None:
    for part in label.split(","):
        key, _, value = part.partition("=")
        if key == axis:
            return value
    return None


def paper_tables(records: Iterable[TrialRecord], reference: Mapping[str, Any]) -> str:
    """Markdown of Table 1, Table 2 and Fig. 2 (ours beside the paper's)."""
    done = [r for r in records if r.state == "done"]
    by_block: dict[str | None, list[TrialRecord]] = defaultdict(list)
    for r in done:
        by_block[r.block].append(r)
    out: list[str] = []

    t1 = reference.get("table1_batch_size")
    if t1:
        out += ["## Table 1: batch size", "", "| batch size | ours: return, mean +- std over seeds | seeds | "
                "paper: mean +- std |", "|---:|---|---:|---|"]
        returns: dict[str, list[float]] = defaultdict(list)
        for r in by_block.get(t1["block"], []):
            if "episode_return" in r.extras:
                returns[r.policy].append(float(r.extras["episode_return"]))
        for row in t1["rows"]:
            per_seed = [m for p in row["policies"] if (m := _mean(returns.get(p, []))) is not None]
            ours = "–"
            if per_seed:
                sd = statistics.stdev(per_seed) if len(per_seed) > 1 else 0.0
                ours = f"{statistics.fmean(per_seed):.3f} +- {sd:.3f}"
            out.append(f"| {row['batch_size']} | {ours} | {len(per_seed)} | {row['mean']} +- {row['std']} |")
        out += ["", f"Paper: {t1['finding']}.", ""]

    t2 = reference.get("table2_generalization")
    if t2:
        cols = list(t2["columns"])
        head = " | ".join(f"ours {c} | paper {c}" for c in cols)
        out += ["## Table 2: generalization (success rate per object)", "", f"| object | {head} |",
                "|---|" + "---:|" * (2 * len(cols))]
        wins: dict[tuple[str, str], list[bool]] = defaultdict(list)
        for r in by_block.get(t2["block"], []):
            if r.success is not None:
                wins[(r.policy, r.object)].append(bool(r.success))
        for row in t2["rows"]:
            cells = []
            for c in cols:
                w = wins.get((c, row["object"]), [])
                ours = f"{sum(w) / len(w):.2f} (n={len(w)})" if w else "–"
                cells.append(f"{ours} | {row[c]:.2f}")
            out.append(f"| {row['object']} | " + " | ".join(cells) + " |")
        out += ["", f"Paper: {t2['finding']}.", ""]

    for fig, axis, metric, title in (
        ("fig2a_density_return", "density_scale", "episode_return", "Fig. 2a: return vs density"),
        ("fig2b_density_force", "density_scale", "mean_grip_force_n", "Fig. 2b: grip force (N) vs density"),
        ("fig2c_noise", "sensor_noise", "episode_return", "Fig. 2c: return vs observation noise"),
    ):
        ref = reference.get(fig)
        if not ref:
            continue
        points: dict[tuple[str, str], list[float]] = defaultdict(list)
        for r in by_block.get(ref["block"], []):
            x = _condition_value(r.condition, axis)
            if x is not None and metric in r.extras:
                points[(r.policy, x)].append(float(r.extras[metric]))
        policies = sorted({p for p, _ in points})
        xs = sorted({x for _, x in points}, key=float)
        out += [f"## {title}", "", "| policy | " + " | ".join(f"{axis}={x}" for x in xs) + " |",
                "|---|" + "---:|" * len(xs)]
        for p in policies:
            out.append(f"| {p} | " + " | ".join(_fmt(_mean(points.get((p, x), []))) for x in xs) + " |")
        out += ["", f"Paper: {ref['finding']}.", ""]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> None:
    """``python -m results.seed002 TRIALS.csv REFERENCE.yaml``: print the tables.

    ``TRIALS.csv`` is ``graspcamp results export CAMPAIGN --format csv``.
    """
    import sys
    from pathlib import Path

    import yaml

    from results.csv_import import parse_csv

    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        raise SystemExit("usage: python -m results.seed002 TRIALS.csv REFERENCE.yaml")
    records = parse_csv(Path(args[0]).read_bytes(), source=args[0])
    print(paper_tables(records, yaml.safe_load(Path(args[1]).read_text())))


if __name__ == "__main__":
    main()

__all__ = ["paper_tables"]
