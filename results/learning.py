"""Learning curves of RL training runs, aggregated across training seeds.

A :class:`TrainingRun` is one training job's curve (points with ``step``, ``at``,
``mean_return``, ``success_rate``...) under the name of the policy variant it
trained (``ppo[batch_size=64,seed=1]``). Runs whose names differ only in their
``seed=`` item form a group (``ppo[batch_size=64]``), the unit of seed 002's
Table 1: :func:`final_return_table` gives per group the final mean return
(the run's last point) as mean +- std across seeds, and its interquartile mean
(IQM) with a 95% stratified-bootstrap confidence interval, the aggregate that
"Deep RL at the Edge of the Statistical Precipice" (Agarwal et al., 2021)
recommends over a mean +- std of few seeds (the method of ``rliable``,
implemented here with NumPy and SciPy). :func:`learning_curve_plot` draws each
group's mean curve with the bootstrap band of the mean across its seeds.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

BOOTSTRAP_REPS = 2000
CONFIDENCE = 0.95
_SEED_ITEM = re.compile(r"(?:^|,)seed=[^,\]]*")


@dataclass(frozen=True, slots=True)
class TrainingRun:
    """One rl job's learning curve. ``points``: dicts with ``step``, ``at`` and metrics."""

    policy: str
    job: str
    seed: int
    points: tuple[Mapping[str, float], ...] = field(default_factory=tuple)
    state: str = "done"

    @property
    def group(self) -> str:
        """The policy variant without its training seed: the runs it is averaged with."""
        return seed_group(self.policy)

    def final(self, metric: str = "mean_return") -> float | None:
        for p in reversed(self.points):
            value = p.get(metric)
            if value is not None and math.isfinite(float(value)):
                return float(value)
        return None


def seed_group(name: str) -> str:
    """``ppo[batch_size=64,seed=1]`` -> ``ppo[batch_size=64]``; ``ppo[seed=1]`` -> ``ppo``."""
    base, bracket, rest = name.partition("[")
    if not bracket or not rest.endswith("]"):
        return name
    items = _SEED_ITEM.sub("", rest[:-1]).strip(",")
    return f"{base}[{items}]" if items else base


def iqm(values: Any, axis: int | None = None) -> Any:
    """Interquartile mean: the mean of the middle 50% (scipy's 25% trimmed mean)."""
    from scipy.stats import trim_mean

    return trim_mean(values, 0.25, axis=axis)


def stratified_bootstrap_ci(
    scores: Any, statistic: Any = iqm, *, reps: int = BOOTSTRAP_REPS, confidence: float = CONFIDENCE,
    seed: int = 0,
) -> tuple[float, float]:  # fmt: skip
    """Percentile CI of ``statistic`` over a (runs x tasks) score matrix.

    Runs are resampled with replacement within each task (column), as rliable does;
    ``statistic`` takes the resampled matrix flattened per replicate (axis=1).
    """
    x = np.asarray(scores, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    n, tasks = x.shape
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(reps, n, tasks))
    samples = np.take_along_axis(np.broadcast_to(x, (reps, n, tasks)), idx, axis=1).reshape(reps, n * tasks)
    stats = np.asarray(statistic(samples, axis=1), dtype=float)
    alpha = (1 - confidence) / 2
    return float(np.quantile(stats, alpha)), float(np.quantile(stats, 1 - alpha))


def final_return_table(runs: Sequence[TrainingRun]) -> list[dict[str, Any]]:
    """One row per group: seeds, final return mean/std/IQM with CI, final success rate, steps."""
    groups: dict[str, list[TrainingRun]] = {}
    for r in runs:
        groups.setdefault(r.group, []).append(r)
    rows = []
    for group, members in groups.items():
        finals = [f for f in (r.final() for r in members) if f is not None]
        successes = [s for s in (r.final("success_rate") for r in members) if s is not None]
        row: dict[str, Any] = {
            "policy": group,
            "runs": len(members),
            "seeds": sorted(r.seed for r in members),
            "finished": sum(r.state == "done" for r in members),
            "timesteps": max((int(r.points[-1]["step"]) for r in members if r.points), default=0),
            "final_return_mean": float(np.mean(finals)) if finals else None,
            "final_return_std": float(np.std(finals, ddof=1)) if len(finals) > 1 else None,
            "final_return_iqm": float(iqm(np.asarray(finals))) if finals else None,
            "iqm_ci": list(stratified_bootstrap_ci(finals)) if len(finals) > 1 else None,
            "final_success_rate": float(np.mean(successes)) if successes else None,
        }
        rows.append(row)
    return rows


def _grid(members: Sequence[TrainingRun], metric: str) -> tuple[np.ndarray, np.ndarray] | None:
    """(steps, runs x steps values) on the union of steps, each run interpolated within its range."""
    curves = []
    for r in members:
        pts = [(float(p["step"]), float(p[metric])) for p in r.points
               if p.get(metric) is not None and math.isfinite(float(p[metric]))]  # fmt: skip
        if pts:
            curves.append(np.asarray(pts))
    if not curves:
        return None
    steps = np.unique(np.concatenate([c[:, 0] for c in curves]))
    values = np.full((len(curves), len(steps)), np.nan)
    for i, c in enumerate(curves):
        inside = (steps >= c[0, 0]) & (steps <= c[-1, 0])
        values[i, inside] = np.interp(steps[inside], c[:, 0], c[:, 1])
    return steps, values


PANELS = (("mean_return", "eval_return", "mean episode return"), ("success_rate", "eval_success_rate", "success rate"))
"""(training metric, its periodic evaluation's, y label) of each panel of the plot."""


def learning_curve_plot(runs: Sequence[TrainingRun]) -> bytes | None:
    """The PNG of :func:`learning_curve_figure` (None without any curve point)."""
    from results.plots import png_bytes

    fig = learning_curve_figure(runs)
    return png_bytes(fig) if fig is not None else None


def learning_curve_figure(runs: Sequence[TrainingRun]) -> Any:
    """Mean return and success rate against timesteps, one line per group (band: 95% interval
    across its seeds); the periodic evaluations (``eval_every``), where logged, dashed beside them."""
    if not any(r.points for r in runs):
        return None
    from matplotlib.figure import Figure

    from results.plots import qualitative

    logged = {m for r in runs for p in r.points for m, v in p.items() if v is not None}
    panels = [panel for panel in PANELS if logged & set(panel[:2])]
    fig = Figure(figsize=(5.5 * len(panels), 3.6))
    groups: dict[str, list[TrainingRun]] = {}
    for r in runs:
        groups.setdefault(r.group, []).append(r)
    for k, (train_metric, eval_metric, label) in enumerate(panels):
        ax = fig.add_subplot(1, len(panels), k + 1)
        for i, (group, members) in enumerate(groups.items()):
            color = qualitative(i)
            for metric, style in ((train_metric, "-"), (eval_metric, "--")):
                grid = _grid(members, metric)
                if grid is None:
                    continue
                steps, values = grid
                name = f"{group} (n={len(members)})" + (", evaluation" if metric == eval_metric else "")
                ax.plot(steps, np.nanmean(values, axis=0), style, color=color, label=name, linewidth=1.5)
                if values.shape[0] > 1:
                    lo, hi = _band(values)
                    ax.fill_between(steps, lo, hi, color=color, alpha=0.2 if style == "-" else 0.1, linewidth=0)
        ax.set_xlabel("timesteps")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(fontsize=7, frameon=False)
    return fig


def _band(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """95% bootstrap interval of the mean across runs, per step (runs missing a step are skipped)."""
    lo = np.full(values.shape[1], np.nan)
    hi = np.full(values.shape[1], np.nan)
    for j in range(values.shape[1]):
        col = values[:, j][np.isfinite(values[:, j])]
        if len(col) > 1:
            lo[j], hi[j] = stratified_bootstrap_ci(col, statistic=np.mean, reps=500, seed=j)
        elif len(col) == 1:
            lo[j] = hi[j] = col[0]
    return lo, hi


__all__ = [
    "PANELS", "TrainingRun", "final_return_table", "iqm", "learning_curve_figure", "learning_curve_plot", "seed_group",
    "stratified_bootstrap_ci",
]  # fmt: skip
