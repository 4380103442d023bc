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
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from results.reference_file import Reference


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


def _get(record: Any, name: str) -> Any:
    """A field of a plain mapping or of a :class:`~results.records.TrialRecord`."""
    return record.get(name) if isinstance(record, Mapping) else getattr(record, name, None)


def _weight(record: Any) -> float | None:
    if _get(record, "state") not in (None, "done"):
        return None
    w = _get(record, "grasped_weight_g")
    if w is None:
        w = (_get(record, "extras") or {}).get("grasped_weight_g")
    return None if w is None else float(w)


def _condition(record: Any) -> dict[str, str]:
    """The condition as axis -> value text, from a mapping or a ``a=1,b=x`` label."""
    cond = _get(record, "condition") or {}
    if isinstance(cond, Mapping):
        return {str(k): str(v) for k, v in cond.items()}
    if cond in ("", "-"):
        return {}
    return dict(part.split("=", 1) for part in str(cond).split(",") if "=" in part)


def _trial_set(record: Any) -> str:
    return _condition(record).get("trial_set", "all")


def weight_table(
    records: Iterable[Any], target_g: float, tolerance_g: float, *, by_trial_set: bool = True
) -> list[WeightRow]:
    """Mean, sample SD and percent error of the grasped weight per group, in first-seen order."""
    groups: dict[tuple[str, str, str], list[float]] = {}
    for r in records:
        w = _weight(r)
        if w is None:
            continue
        key = (str(_get(r, "policy")), str(_get(r, "object")), _trial_set(r) if by_trial_set else "all")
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
    records: Iterable[Any], edges: Sequence[float]
) -> dict[str, list[int]]:
    """Counts of grasped weights per policy in the bins ``[edges[i], edges[i+1])`` (last bin closed)."""
    out: dict[str, list[int]] = {}
    for r in records:
        w = _weight(r)
        if w is None:
            continue
        counts = out.setdefault(str(_get(r, "policy")), [0] * (len(edges) - 1))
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
    records: Iterable[Any], a: str, b: str, target_g: float, *, object: str | None = None
) -> PairedErrorTest:
    """Pair a's and b's trials on the same scene (object, condition, seed) and test |error|."""
    from scipy.stats import wilcoxon

    errors: dict[str, dict[tuple[Any, ...], float]] = {a: {}, b: {}}
    for r in records:
        policy = str(_get(r, "policy"))
        w = _weight(r)
        if policy not in errors or w is None or (object is not None and _get(r, "object") != object):
            continue
        scene = (str(_get(r, "object")), tuple(sorted(_condition(r).items())), _get(r, "seed"))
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


def beside_reference(rows: Sequence[WeightRow], reference: Reference) -> list[dict[str, Any]]:
    """Each grasped-weight mean of the paper (its reference file's ``mean`` findings of
    ``grasped_weight_g``: Tables 3 and 4) with our row for the same cell, or None."""
    ours = {(r.policy, r.object, r.trial_set): r for r in rows}
    out = []
    for section, f in reference.findings():
        if f.ours.metric != "mean" or f.ours.field != "grasped_weight_g" or f.paper.mean is None:
            continue
        obj = (f.ours.objects or ("spaghetti",))[0]
        tset = str((f.ours.condition or {}).get("trial_set", "all"))
        out.append({"table": section.where.table or section.id, "policy": f.ours.policy, "object": obj,
                    "trial_set": tset, "mean_g": f.paper.mean, "sd_g": f.paper.sd,
                    "percent_error": f.paper.percent_error, "ours": ours.get((str(f.ours.policy), obj, tset))})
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
    if reference:
        lines += ["", "Beside the paper (Tables 3 and 4):", "",
                  "| table | policy | cell | paper mean +- SD (g), % error | ours mean +- SD (g), % error |",
                  "|---|---|---|---|---|"]
    for ref in reference:
        cell = f"trial {ref['trial_set']}" if ref["trial_set"] != "all" else ref["object"]
        o = ref["ours"]
        mine = f"{o.mean_g:.1f} +- {o.sd_g:.1f}, {o.percent_error:.1f}% (n={o.n})" if o else "not run"
        lines.append(f"| {ref['table']} | {ref['policy']} | {cell} | "
                     f"{ref['mean_g']:.1f} +- {ref['sd_g'] or 0:.1f}, {ref['percent_error'] or 0:.1f}% | {mine} |")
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


HISTOGRAM_EDGES = (0, 10, 20, 30, 40, 45, 50, 55, 60, 70, 80, 100, 200)


def campaign_section(records: Sequence[Any]) -> str | None:
    """The portioning section of a campaign report, or None when no trial grasped a weight.

    The target is read back from the trials themselves (``grasped_weight_g -
    weight_error_g`` of the outcome extras); every pair of policies that met the
    same scenes is tested on |error|.
    """
    weighed = [r for r in records if _weight(r) is not None]
    if not weighed:
        return None
    extras = _get(weighed[0], "extras") or {}
    if "weight_error_g" not in extras:
        return None
    target = float(_weight(weighed[0]) or 0.0) - float(extras["weight_error_g"])
    tolerance = 5.0
    rows = weight_table(weighed, target, tolerance)
    hist = weight_histogram(weighed, HISTOGRAM_EDGES)
    policies = list(dict.fromkeys(str(_get(r, "policy")) for r in weighed))
    tests = [paired_error_test(weighed, a, b, target) for i, a in enumerate(policies) for b in policies[i + 1 :]]
    tests = [t for t in tests if t.pairs]
    return (f"Target {target:g} g; 'within tolerance' is |w - target| <= {tolerance:g} g.\n\n"
            + markdown_report(rows, hist, HISTOGRAM_EDGES, tests, ()))


__all__ = [
    "HISTOGRAM_EDGES",
    "PairedErrorTest",
    "WeightRow",
    "beside_reference",
    "campaign_section",
    "markdown_report",
    "paired_error_test",
    "weight_histogram",
    "weight_table",
]
