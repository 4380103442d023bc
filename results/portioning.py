"""Portioning results (seed 003): grasped-weight tables, histograms, paired error tests.

Pure analysis of trial records: each record is a mapping with at least
``policy``, ``object``, ``grasped_weight_g`` and, for pairing, ``seed`` and
``condition`` (a mapping; ``trial_set`` groups the paper's trials). Records
without a grasped weight (errored trials) are skipped.

- :func:`weight_table`: per (policy, object, trial_set) the mean grasped weight,
  its sample standard deviation and the percent error |mean - target| / target
  (the paper's Table 3 / Table 4 columns).
- :func:`weight_histogram`: counts per bin of grasped weight around the target.
- :func:`paired_error_test`: Wilcoxon signed-rank test of |w - target| between two
  policies, paired by scene (object, condition, seed).
- :func:`beside_reference`: our rows next to the paper's published numbers.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True, slots=True)
class WeightRow:
    """One row of the paper's table: a policy on an object in one trial set."""

    policy: str
    object: str
    trial_set: str
    n: int
    mean_g: float
    sd_g: float
    percent_error: float
    success_rate: float


def _weight(record: Mapping[str, Any]) -> float | None:
    w = record.get("grasped_weight_g")
    if w is None:
        w = (record.get("extras") or {}).get("grasped_weight_g")
    return None if w is None else float(w)


def _trial_set(record: Mapping[str, Any]) -> str:
    cond = record.get("condition") or {}
    value = cond.get("trial_set") if isinstance(cond, Mapping) else None
    return "all" if value is None else str(value)


def weight_table(
    records: Iterable[Mapping[str, Any]], target_g: float, tolerance_g: float, *, by_trial_set: bool = True
) -> list[WeightRow]:
    """Mean, sample SD and percent error of the grasped weight per group, in first-seen order."""
    groups: dict[tuple[str, str, str], list[float]] = {}
    for r in records:
        w = _weight(r)
        if w is None:
            continue
        key = (str(r["policy"]), str(r["object"]), _trial_set(r) if by_trial_set else "all")
        groups.setdefault(key, []).append(w)
    rows = []
    for (policy, obj, tset), ws in groups.items():
        n = len(ws)
        mean = sum(ws) / n
        sd = math.sqrt(sum((w - mean) ** 2 for w in ws) / (n - 1)) if n > 1 else float("nan")
        ok = sum(1 for w in ws if abs(w - target_g) <= tolerance_g) / n
        rows.append(WeightRow(policy, obj, tset, n, mean, sd, abs(mean - target_g) / target_g * 100.0, ok))
    return rows


def weight_histogram(
    records: Iterable[Mapping[str, Any]], edges: Sequence[float]
) -> dict[str, list[int]]:
    """Counts of grasped weights per policy in the bins ``[edges[i], edges[i+1])`` (last bin closed)."""
    out: dict[str, list[int]] = {}
    for r in records:
        w = _weight(r)
        if w is None:
            continue
        counts = out.setdefault(str(r["policy"]), [0] * (len(edges) - 1))
        for i in range(len(edges) - 1):
            last = i == len(edges) - 2
            if edges[i] <= w < edges[i + 1] or (last and w == edges[-1]):
                counts[i] += 1
                break
    return out


@dataclass(frozen=True, slots=True)
class PairedErrorTest:
    """Wilcoxon signed-rank test of |w - target|, a vs b, paired by scene."""

    a: str
    b: str
    pairs: int
    mean_abs_error_a: float
    mean_abs_error_b: float
    statistic: float
    p_value: float


def paired_error_test(
    records: Iterable[Mapping[str, Any]], a: str, b: str, target_g: float, *, object: str | None = None
) -> PairedErrorTest:
    """Pair a's and b's trials on the same scene (object, condition, seed) and test |error|."""
    from scipy.stats import wilcoxon

    errors: dict[str, dict[tuple[Any, ...], float]] = {a: {}, b: {}}
    for r in records:
        policy = str(r["policy"])
        w = _weight(r)
        if policy not in errors or w is None or (object is not None and r["object"] != object):
            continue
        cond = r.get("condition") or {}
        scene = (str(r["object"]), tuple(sorted(dict(cond).items())), int(r["seed"]))
        errors[policy][scene] = abs(w - target_g)
    shared = sorted(set(errors[a]) & set(errors[b]))
    ea = [errors[a][s] for s in shared]
    eb = [errors[b][s] for s in shared]
    if not shared or all(x == y for x, y in zip(ea, eb, strict=True)):
        stat, p = float("nan"), 1.0
    else:
        res = wilcoxon(ea, eb)
        stat, p = float(res.statistic), float(res.pvalue)
    def mean(xs):
        return (sum(xs) / len(xs) if xs else float("nan"))
    return PairedErrorTest(a, b, len(shared), mean(ea), mean(eb), stat, p)


def beside_reference(rows: Sequence[WeightRow], reference: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Each paper row (Tables 3 and 4 of the reference file) with ours for the same cell."""
    ours = {(r.policy, r.object, r.trial_set): r for r in rows}
    out = []
    for ref in reference.get("table3", []):
        key = (ref["policy"], "spaghetti", str(ref["trial_set"]))
        out.append({"table": 3, **ref, "ours": ours.get(key)})
    for ref in reference.get("table4", []):
        key = (ref["policy"], ref["object"], "all")
        out.append({"table": 4, **ref, "ours": ours.get(key)})
    return out


def markdown_report(
    rows: Sequence[WeightRow],
    histogram: Mapping[str, Sequence[int]],
    edges: Sequence[float],
    tests: Sequence[PairedErrorTest],
    reference: Sequence[Mapping[str, Any]],
) -> str:
    """The portioning section of a report: our table, the paper's beside it, histogram, tests."""
    lines = ["| policy | object | trial set | n | mean (g) | SD (g) | % error | within tolerance |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r.policy} | {r.object} | {r.trial_set} | {r.n} | {r.mean_g:.1f} | {r.sd_g:.1f} | "
                     f"{r.percent_error:.1f} | {r.success_rate:.0%} |")
    lines += ["", "Beside the paper (Tables 3 and 4):", "",
              "| table | policy | cell | paper mean +- SD (g), % error | ours mean +- SD (g), % error |",
              "|---|---|---|---|---|"]
    for ref in reference:
        cell = f"trial {ref['trial_set']}" if ref["table"] == 3 else ref["object"]
        o = ref["ours"]
        mine = f"{o.mean_g:.1f} +- {o.sd_g:.1f}, {o.percent_error:.1f}% (n={o.n})" if o else "not run"
        lines.append(f"| {ref['table']} | {ref['policy']} | {cell} | "
                     f"{ref['mean_g']:.1f} +- {ref['sd_g']:.1f}, {ref['percent_error']:.1f}% | {mine} |")
    bins = [f"{edges[i]:g}-{edges[i + 1]:g}" for i in range(len(edges) - 1)]
    lines += ["", "Grasped weight histogram (g):", "", "| policy | " + " | ".join(bins) + " |",
              "|---|" + "---|" * len(bins)]
    for policy, counts in histogram.items():
        lines.append(f"| {policy} | " + " | ".join(str(c) for c in counts) + " |")
    lines += ["", "Paired tests of |w - target| (Wilcoxon signed-rank, pairs = same scene):", ""]
    for t in tests:
        lines.append(f"- {t.a} vs {t.b}: {t.pairs} pairs, mean |error| {t.mean_abs_error_a:.1f} g vs "
                     f"{t.mean_abs_error_b:.1f} g, W = {t.statistic:g}, p = {t.p_value:.3g}")
    return "\n".join(lines) + "\n"


__all__ = [
    "PairedErrorTest", "WeightRow", "beside_reference", "markdown_report", "paired_error_test",
    "weight_histogram", "weight_table",
]
