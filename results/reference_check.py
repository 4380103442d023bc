"""Each published number of a reference file beside ours, and whether ours reproduces it.

For every finding of a :class:`~results.reference_file.Reference` this module computes
our figure from the campaign's trial records (or its comparisons, or its training
curves) with a 95% interval, and states the comparison plainly:

- **reproduced**: a number (or range) the paper prints lies within our interval; a
  direction the paper states (``at_least`` / ``at_most``) holds for our whole interval;
- **not reproduced**: our interval excludes the paper's number, or lies wholly on the
  other side of its direction;
- **inconclusive**: a stated direction that our interval straddles (too few trials to
  say), or a mean of one value (no interval);
- **not comparable**: the finding is marked so (other units, another setting), it has
  no counterpart in our trials, or this campaign did not run the trials it needs.

Intervals: Wilson for rates (as the report's cells), chi-square for a standard
deviation, Student t for means and for the
mean over objects or training seeds, Welch for a difference of means, z +- 1.96 for a
Wilcoxon z (unit variance under its normal approximation). A paper's p is compared by
significance at 0.05. "Reproduced" means "consistent at 95%": with few trials an
interval is wide, so read the interval beside the verdict.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from results.aggregate import wilson_interval
from results.records import TrialRecord
from results.reference_file import Finding, Ours, Paper, Reference, Section

REPRODUCED, NOT_REPRODUCED, INCONCLUSIVE, NOT_COMPARABLE = (
    "reproduced", "not reproduced", "inconclusive", "not comparable")
VERDICTS = (REPRODUCED, NOT_REPRODUCED, INCONCLUSIVE, NOT_COMPARABLE)
ALPHA = 0.05
RATE_METRICS = ("success_rate", "damage_rate", "mean_gain")


@dataclass(frozen=True, slots=True)
class Figure:
    """Our figure: the estimate, its 95% interval, how many values it rests on, their spread."""

    estimate: float | None
    ci: tuple[float, float] | None = None
    n: int = 0
    sd: float | None = None


@dataclass(frozen=True, slots=True)
class Checked:
    """One finding: the paper's figure, ours, and the verdict with the reason in words."""

    section: Section
    finding: Finding
    ours: Figure
    verdict: str
    why: str

    def as_dict(self) -> dict[str, Any]:
        f = self.finding
        return {
            "section": self.section.id, "id": f.id, "claim": f.claim, "where": (f.where or self.section.where).label(),
            "line": f.line, "quote": f.quote, "paper": f.paper.model_dump(exclude_none=True),
            "metric": f.ours.metric, "ours": self.ours.estimate,
            "ci_low": None if self.ours.ci is None else self.ours.ci[0],
            "ci_high": None if self.ours.ci is None else self.ours.ci[1],
            "n": self.ours.n, "sd": self.ours.sd, "verdict": self.verdict, "why": self.why,
        }


# ---------------------------------------------------------------------------- our figures


def condition_values(label: str) -> dict[str, str]:
    """``"contact=D1,trial_set=1"`` -> ``{"contact": "D1", "trial_set": "1"}``."""
    return dict(p.split("=", 1) for p in label.split(",") if "=" in p)


def _same(value: str, wanted: Any) -> bool:
    if str(value) == str(wanted):
        return True
    try:
        return float(value) == float(wanted)
    except (TypeError, ValueError):
        return False


def matching(records: Iterable[TrialRecord], ours: Ours, policy: str | None) -> list[TrialRecord]:
    """The done trials of ``policy`` that ``ours``' filters select."""
    out = []
    for r in records:
        if r.state != "done" or (policy is not None and r.policy != policy):
            continue
        if ours.blocks and r.block not in ours.blocks:
            continue
        if ours.objects and r.object not in ours.objects:
            continue
        if ours.trained_on is not None and r.trained_on != ours.trained_on:
            continue
        if ours.condition:
            cond = condition_values(r.condition)
            if not all(k in cond and _same(cond[k], v) for k, v in ours.condition.items()):
                continue
        out.append(r)
    return out


def field_values(records: Iterable[TrialRecord], name: str) -> list[float]:
    """An outcome field (``grasped_weight_g``, ``peak_force_n``...) or extra, where finite."""
    out = []
    for r in records:
        value = getattr(r, name, None) if name in TrialRecord.__dataclass_fields__ else None
        if value is None:
            value = r.extras.get(name)
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            continue
        out.append(float(value))
    return out


def _t_interval(values: Sequence[float]) -> tuple[float, float] | None:
    if len(values) < 2:
        return None
    from scipy.stats import t

    m, se = statistics.fmean(values), statistics.stdev(values) / math.sqrt(len(values))
    half = float(t.ppf(0.975, len(values) - 1)) * se
    return m - half, m + half


def _mean(values: Sequence[float]) -> Figure:
    if not values:
        return Figure(None)
    sd = statistics.stdev(values) if len(values) > 1 else None
    return Figure(statistics.fmean(values), _t_interval(values), len(values), sd)


def _sd(values: Sequence[float]) -> Figure:
    """The sample standard deviation with its chi-square interval (normal values)."""
    if len(values) < 2:
        return Figure(None)
    from scipy.stats import chi2

    n, sd = len(values), statistics.stdev(values)
    lo, hi = (math.sqrt((n - 1) * sd**2 / float(chi2.ppf(q, n - 1))) for q in (0.975, 0.025))
    return Figure(sd, (lo, hi), n)


def _rate(records: Sequence[TrialRecord], ours: Ours, damage: bool) -> Figure:
    chosen = matching(records, ours, ours.policy)
    if damage:
        values = [r.quality_score < 4.0 for r in chosen if r.quality_score is not None]
    else:
        values = [bool(r.success) for r in chosen if r.success is not None]
    if not values:
        return Figure(None)
    k, n = sum(values), len(values)
    return Figure(k / n, wilson_interval(k, n), n)


def _welch(a: Sequence[float], b: Sequence[float]) -> Figure:
    if not a or not b:
        return Figure(None)
    diff = statistics.fmean(a) - statistics.fmean(b)
    if len(a) < 2 or len(b) < 2:
        return Figure(diff, None, len(a) + len(b))
    from scipy.stats import t

    va, vb = statistics.variance(a) / len(a), statistics.variance(b) / len(b)
    se = math.sqrt(va + vb)
    if se == 0:
        return Figure(diff, (diff, diff), len(a) + len(b))
    dof = (va + vb) ** 2 / (va**2 / (len(a) - 1) + vb**2 / (len(b) - 1))
    half = float(t.ppf(0.975, dof)) * se
    return Figure(diff, (diff - half, diff + half), len(a) + len(b))


def _mean_gain(records: Sequence[TrialRecord], ours: Ours) -> Figure:
    objects = ours.objects or sorted({r.object for r in records if r.state == "done"})
    gains = []
    for obj in objects:
        per = ours.model_copy(update={"objects": (obj,)})
        base = _rate(records, per.model_copy(update={"policy": ours.baseline}), False)
        for policy in ours.policies or ():
            rate = _rate(records, per.model_copy(update={"policy": policy}), False)
            if rate.estimate is not None and base.estimate is not None:
                gains.append(rate.estimate - base.estimate)
    return _mean(gains)


def _seed_mean(records: Sequence[TrialRecord], ours: Ours, training_runs: Sequence[Any]) -> Figure:
    per_seed = []
    for policy in ours.policies or ():
        if ours.field == "final_return":
            finals = [f for f in (run.final() for run in training_runs if run.policy == policy) if f is not None]
            if finals:
                per_seed.append(statistics.fmean(finals))
        else:
            values = field_values(matching(records, ours, policy), str(ours.field))
            if values:
                per_seed.append(statistics.fmean(values))
    return _mean(per_seed)


def _comparison(comparisons: Sequence[Any], ours: Ours, what: str) -> Figure:
    for c in comparisons:
        if c.spec.a == ours.a and c.spec.b == ours.b and c.result is not None:
            # The paper's p (seed 000: z = 1.997, p = 0.046) is the normal approximation of its z.
            value = c.result.z if what == "z" else c.result.p_normal
            if value is None:
                return Figure(None)
            ci = (value - 1.96, value + 1.96) if what == "z" else None
            return Figure(float(value), ci, int(c.result.n_pairs))
    return Figure(None)


def our_figure(records: Sequence[TrialRecord], ours: Ours, comparisons: Sequence[Any] = (),
               training_runs: Sequence[Any] = ()) -> Figure:
    """Our figure for ``ours`` (see :data:`results.reference_file.METRIC_FIELDS`)."""
    metric = ours.metric
    if metric in ("success_rate", "damage_rate"):
        return _rate(records, ours, metric == "damage_rate")
    if metric == "mean":
        return _mean(field_values(matching(records, ours, ours.policy), str(ours.field)))
    if metric == "sd":
        return _sd(field_values(matching(records, ours, ours.policy), str(ours.field)))
    if metric == "mean_difference":
        return _welch(field_values(matching(records, ours, ours.a), str(ours.field)),
                      field_values(matching(records, ours, ours.b), str(ours.field)))
    if metric == "mean_gain":
        return _mean_gain(records, ours)
    if metric == "seed_mean":
        return _seed_mean(records, ours, training_runs)
    if metric in ("wilcoxon_z", "wilcoxon_p"):
        return _comparison(comparisons, ours, "z" if metric == "wilcoxon_z" else "p")
    return Figure(None)


# ---------------------------------------------------------------------------------- verdicts


def fmt_value(x: float | None, rate: bool) -> str:
    if x is None:
        return "–"
    if math.isinf(x):
        return "∞" if x > 0 else "-∞"
    return f"{100 * x:.1f}%" if rate else f"{x:.4g}" if abs(x) < 1000 else f"{x:.0f}"


def paper_text(paper: Paper, rate: bool) -> str:
    """The paper's figure in words: ``58/66 (87.9%)``, ``at least 70%``, ``50.2 +- 5.6 (n=100)``."""
    if paper.words is not None:
        return paper.words
    if paper.count is not None:
        s, n = paper.count
        return f"{s}/{n} ({100 * s / n:.1f}%)"
    if paper.range is not None:
        return f"{fmt_value(paper.range[0], rate)}–{fmt_value(paper.range[1], rate)}"
    if paper.at_least is not None:
        return f"at least {fmt_value(paper.at_least, rate)}"
    if paper.at_most is not None:
        return f"at most {fmt_value(paper.at_most, rate)}"
    if paper.mean is not None:
        text = f"{paper.mean:.4g}" + (f" ± {paper.sd:.4g}" if paper.sd is not None else "")
        text += f" (n={paper.n})" if paper.n else ""
        return text + (f", {paper.percent_error:.2f}% error" if paper.percent_error is not None else "")
    return fmt_value(paper.value, rate)


def ours_text(ours: Figure, spec: Ours, rate: bool) -> str:
    """Our figure in words: estimate [CI] (n), with the spread and percent error where they apply."""
    if ours.estimate is None:
        return "–"
    text = fmt_value(ours.estimate, rate)
    if ours.sd is not None and spec.metric in ("mean", "seed_mean"):
        text += f" ± {ours.sd:.3g}"
    if ours.ci is not None:
        text += f" [{fmt_value(ours.ci[0], rate)}, {fmt_value(ours.ci[1], rate)}]"
    if spec.target and spec.metric == "mean":
        text += f", {abs(ours.estimate - spec.target) / spec.target * 100:.1f}% error"
    return text + f" (n={ours.n})"


def verdict(finding: Finding, ours: Figure) -> tuple[str, str]:
    """(verdict, why) for one finding and our figure; see the module docstring."""
    spec, paper = finding.ours, finding.paper
    rate = spec.metric in RATE_METRICS
    if spec.metric == "none":
        return NOT_COMPARABLE, spec.why or "no counterpart in our trials"
    if paper.words is not None:
        return NOT_COMPARABLE, finding.why or "the paper gives no number and no direction"
    if ours.estimate is None:
        return NOT_COMPARABLE, "no trials of ours match: this campaign did not run them"
    if not finding.comparable:
        return NOT_COMPARABLE, finding.why or ""
    if spec.metric == "wilcoxon_p":
        paper_significant, ours_significant = paper.interval[0] < ALPHA, ours.estimate < ALPHA
        words = {True: "significant", False: "not significant"}
        return (REPRODUCED if paper_significant == ours_significant else NOT_REPRODUCED,
                f"paper {words[paper_significant]}, ours {words[ours_significant]} at {ALPHA:g} "
                f"(p = {ours.estimate:.3g})")
    if ours.ci is None:
        return INCONCLUSIVE, "one value: no interval to judge it by"
    lo, hi = paper.interval
    clo, chi = ours.ci
    ci = f"our 95% interval {fmt_value(clo, rate)}–{fmt_value(chi, rate)}"
    if paper.direction:
        up = paper.at_least is not None
        bound = fmt_value(lo if up else hi, rate)
        if lo <= clo and chi <= hi:
            return REPRODUCED, f"{ci} lies at or {'above' if up else 'below'} {bound}"
        if chi < lo or clo > hi:
            return NOT_REPRODUCED, f"{ci} lies wholly {'below' if up else 'above'} {bound}"
        return INCONCLUSIVE, f"{ci} straddles {bound}"
    theirs = fmt_value(lo, rate) if lo == hi else f"{fmt_value(lo, rate)}–{fmt_value(hi, rate)}"
    if chi < lo:
        return NOT_REPRODUCED, f"the paper's {theirs} is above {ci}"
    if clo > hi:
        return NOT_REPRODUCED, f"the paper's {theirs} is below {ci}"
    return REPRODUCED, f"the paper's {theirs} is within {ci}"


def check_reference(reference: Reference, records: Iterable[TrialRecord], comparisons: Sequence[Any] = (),
                    training_runs: Sequence[Any] = ()) -> tuple[Checked, ...]:
    """Every finding of ``reference`` with our figure and its verdict, in the file's order."""
    records = tuple(records)
    out = []
    for section, finding in reference.findings():
        ours = our_figure(records, finding.ours, comparisons, training_runs)
        word, why = verdict(finding, ours)
        out.append(Checked(section, finding, ours, word, why))
    return tuple(out)


def tally(checked: Iterable[Checked]) -> Mapping[str, int]:
    """How many findings got each verdict (every verdict present, zeros included)."""
    counts = dict.fromkeys(VERDICTS, 0)
    for c in checked:
        counts[c.verdict] += 1
    return counts

__all__ = ["VERDICTS", "Checked", "Figure", "check_reference", "our_figure", "tally", "verdict"]
