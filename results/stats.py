"""Paired tests on plain numbers: Wilcoxon signed-rank, McNemar, Holm correction.

- Wilcoxon (seed 000's "related-samples Wilcoxon signed-rank test"): ``statistic`` and
  ``p_value`` are those of ``scipy.stats.wilcoxon`` with its defaults; ``z`` is the
  normal approximation (zeros dropped, ties corrected, no continuity correction: what
  SPSS reports) signed so that z > 0 means A did better; effect size r = z / sqrt(n_pairs).
- McNemar for per-trial paired designs: exact binomial p on the discordant pairs.
- Holm's step-down correction over the comparisons of one report.

Degenerate data (all differences zero, too few pairs to reach alpha) gives a result with
notes, never NaN; no pairs at all is a ``ResultsError``. Pairing trial records into these
samples is ``results.compare``'s job.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

from results.errors import ResultsError

DEFAULT_ALPHA = 0.05
# Rate differences k1/n1 - k2/n2 carry float noise (1e-16); rounding makes equal differences tie.
_DIFF_DECIMALS = 12


@dataclass(frozen=True, slots=True)
class PairedResult:
    """A paired test's figures; ``z``, ``p_normal`` and ``effect_size`` are None when undefined."""

    test: str
    n_pairs: int
    n_informative: int
    statistic: float
    p_value: float
    z: float | None
    p_normal: float | None
    effect_size: float | None
    notes: tuple[str, ...] = ()


def _small_n_note(n_informative: int, alpha: float, what: str) -> list[str]:
    # With k informative pairs the most extreme outcome has two-sided p = 2 / 2**k.
    best = min(1.0, 2.0 / 2**n_informative)
    if best <= alpha:
        return []
    if n_informative == 1:
        what = what.replace("pairs", "pair", 1)
    return [
        f"only {n_informative} {what}: no two-sided p below {best:.3g} is possible, "
        f"so the test cannot reach alpha = {alpha:g}; pair more objects, cells or trials"
    ]


def _check_pairs(a: Sequence[object], b: Sequence[object], if_empty: str) -> None:
    if len(a) != len(b):
        raise ResultsError(f"paired samples differ in length ({len(a)} vs {len(b)})")
    if not a:
        raise ResultsError(if_empty)


def wilcoxon_signed_rank(
    a: Sequence[float], b: Sequence[float], *, alpha: float = DEFAULT_ALPHA
) -> PairedResult:
    """Wilcoxon signed-rank test of paired values ``a[i]`` vs ``b[i]``.

    ``statistic`` and ``p_value`` are ``scipy.stats.wilcoxon(d)`` with defaults, where
    ``d = a - b`` rounded to 12 decimals (so rate differences that are equal tie; when
    ``a - b`` is exact in floating point this is ``scipy.stats.wilcoxon(a, b)``).

    Raises:
        ResultsError: when there are fewer than two pairs or ``a`` and ``b`` differ in length.
    """
    import numpy as np
    from scipy import stats

    _check_pairs(a, b, "a Wilcoxon test needs at least one pair")
    if len(a) < 2:  # scipy raises a bare ValueError for one pair
        raise ResultsError(
            "a Wilcoxon test needs at least two pairs, got 1",
            hint="pair more objects (or pair by cell)",
        )
    d = np.round(np.asarray(a, dtype=float) - np.asarray(b, dtype=float), _DIFF_DECIMALS)
    nonzero = d[d != 0]
    notes: list[str] = []
    with warnings.catch_warnings(), np.errstate(invalid="ignore", divide="ignore"):
        # scipy computes a z even when every difference is zero (0/0); we do not use it then.
        warnings.simplefilter("ignore", RuntimeWarning)
        res = stats.wilcoxon(d)
        statistic, p_value = float(res.statistic), float(res.pvalue)
        z = p_normal = effect = None
        if nonzero.size:
            approx = stats.wilcoxon(d, method="asymptotic")
            ranks = stats.rankdata(np.abs(nonzero))
            sign = 1.0 if ranks[nonzero > 0].sum() >= ranks[nonzero < 0].sum() else -1.0
            z = sign * abs(float(approx.zstatistic))
            p_normal = float(approx.pvalue)
            effect = z / math.sqrt(len(d))
    if not nonzero.size:
        notes.append(
            f"all {len(d)} pairs have equal success rates: there is no difference to test "
            "(p = 1, z and effect size undefined)"
        )
    else:
        notes += _small_n_note(int(nonzero.size), alpha, "pairs with a non-zero difference")
    if not math.isfinite(p_value):  # defensive: scipy returns NaN only for empty input
        raise ResultsError("the Wilcoxon test gave no p-value for these pairs")
    return PairedResult(
        test="wilcoxon",
        n_pairs=len(d),
        n_informative=int(nonzero.size),
        statistic=statistic,
        p_value=p_value,
        z=z,
        p_normal=p_normal,
        effect_size=effect,
        notes=tuple(notes),
    )


def mcnemar(a: Sequence[bool], b: Sequence[bool], *, alpha: float = DEFAULT_ALPHA) -> PairedResult:
    """Exact McNemar test of paired successes ``a[i]`` vs ``b[i]``.

    ``statistic`` is the smaller discordant count and ``p_value`` the exact two-sided
    ``scipy.stats.binomtest(a_only, a_only + b_only, 0.5)`` p; ``z = (a_only - b_only) /
    sqrt(a_only + b_only)`` is the normal approximation (its ``p_normal`` is the
    uncorrected chi-square McNemar p).

    Raises:
        ResultsError: when there are fewer than two pairs or ``a`` and ``b`` differ in length.
    """
    from scipy import stats

    _check_pairs(a, b, "a McNemar test needs at least one pair of trials")
    a_only = sum(1 for x, y in zip(a, b, strict=True) if x and not y)
    b_only = sum(1 for x, y in zip(a, b, strict=True) if y and not x)
    discordant = a_only + b_only
    notes: list[str] = []
    if discordant == 0:
        notes.append(
            f"no discordant pairs among {len(a)}: both policies succeeded or failed together "
            "on every pair (p = 1, z and effect size undefined)"
        )
        return PairedResult("mcnemar", len(a), 0, 0.0, 1.0, None, None, None, tuple(notes))
    p_value = float(stats.binomtest(a_only, discordant, 0.5).pvalue)
    z = (a_only - b_only) / math.sqrt(discordant)
    p_normal = float(2 * stats.norm.sf(abs(z)))
    notes += _small_n_note(discordant, alpha, "discordant pairs")
    return PairedResult(
        test="mcnemar",
        n_pairs=len(a),
        n_informative=discordant,
        statistic=float(min(a_only, b_only)),
        p_value=p_value,
        z=z,
        p_normal=p_normal,
        effect_size=z / math.sqrt(len(a)),
        notes=tuple(notes),
    )


def holm(p_values: Sequence[float | None]) -> list[float | None]:
    """Holm's step-down adjusted p-values; None entries stay None and are not in the family."""
    family = sorted((p, i) for i, p in enumerate(p_values) if p is not None)
    m = len(family)
    out: list[float | None] = [None] * len(p_values)
    running = 0.0
    for rank, (p, i) in enumerate(family):
        running = max(running, min(1.0, (m - rank) * p))
        out[i] = running
    return out
