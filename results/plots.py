"""The report's figures as PNG bytes (matplotlib, Agg canvas, no pyplot state).

- ``success_rates.png``: seed 000's Fig. 6 (left): a bar per policy and object with its
  95% Wilson interval; a red triangle marks the share of grasps that damaged the food
  (quality < 4) on the same 0-100% axis.
- ``transfer.png``: seed 000's Fig. 6 (right): per transfer policy, the success rate of
  the policy trained on each object (rows) grasping each object (columns).
- ``scores.png``: the distribution of prehensile and quality scores (Table II) per policy.

Figures are drawn on ``matplotlib.figure.Figure`` with the Agg canvas directly, so the
module works in threads (the HTTP service) and never touches the global backend.
"""

from __future__ import annotations

import io
import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, TypeVar

from results.aggregate import TransferEntry, aggregate, transfer_blocks
from results.records import TrialRecord

if TYPE_CHECKING:
    from matplotlib.figure import Figure

T = TypeVar("T")

PLOT_TITLES = {
    "success_rates.png": "Success rate per object and policy (95% Wilson intervals; red triangles: damage rate)",
    "transfer.png": "Transfer: success rate by training object and tested object",
    "scores.png": "Prehensile and quality scores per policy",
    "learning_curves.png": "Learning curves per policy variant: mean across training seeds, "
    "band the 95% bootstrap interval of the mean",
    "reference.png": "The paper's figures drawn from our trials (dots: trials; line: mean per setting)",
}

PREHENSILE_LABELS = (
    "0 fails to clutch",
    "1 slips after lift-off",
    "2 slips mid-way",
    "3 slips near landing",
    "4 complete move",
)
QUALITY_LABELS = (
    "0 heavy bruises, tears",
    "1 bruises, small tears",
    "2 mid-sized marks",
    "3 light marks",
    "4 no visible change",
)
DAMAGE_COLOR = "#d62728"
# More bars than this on one row and a reader can no longer tell them apart.
_MAX_BARS_PER_ROW = 44
_DPI = 110


def _png(fig: Figure) -> bytes:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=_DPI, bbox_inches="tight", metadata={"Software": None})
    return buf.getvalue()


def _first_seen(values: Iterable[T]) -> list[T]:
    """Distinct values in the order the trials list them (a spec's order, not the alphabet's)."""
    return list(dict.fromkeys(values))


def bar_records(records: Sequence[TrialRecord]) -> list[TrialRecord]:
    """The trials the success-rate bars show: all but those of transfer blocks tried off their training object.

    Those belong to the transfer heat map; a policy tailored to each object keeps its bars.
    """
    transfer = transfer_blocks(records)
    return [
        r
        for r in records
        if r.block not in transfer or r.trained_on is None or r.trained_on == r.object
    ]


def success_rate_plot(records: Sequence[TrialRecord]) -> bytes | None:
    """Bars with Wilson error bars per (object[, condition]) and policy; None without done trials.

    Long campaigns wrap onto several rows of panels so that bars stay wide enough to read.
    """
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    shown = bar_records(records)
    cells = [c for c in aggregate(shown, ("policy", "object", "condition")) if c.n]
    if not cells:
        return None
    finished = [r for r in shown if r.state == "done"]
    policies = _first_seen(r.policy for r in finished)
    conditions = _first_seen(r.condition for r in finished)
    units = _first_seen((r.object, r.condition) for r in finished)
    by_key = {(c.value("policy"), c.value("object"), c.value("condition")): c for c in cells}
    colors = {p: _qualitative(i) for i, p in enumerate(policies)}

    n_rows = math.ceil(len(units) / max(1, _MAX_BARS_PER_ROW // len(policies)))
    per_row = math.ceil(len(units) / n_rows)  # balanced rows: 4 + 3, not 5 + 2
    rows = [units[i : i + per_row] for i in range(0, len(units), per_row)]
    bars_per_row = min(len(units), per_row) * len(policies)
    fig = Figure(
        figsize=(min(15.0, max(6.5, 0.2 * bars_per_row + 3.0)), 3.6 * len(rows) + 0.6),
        layout="constrained",
    )
    axes = fig.subplots(len(rows), 1, squeeze=False)[:, 0]
    width = 0.8 / len(policies)
    damaged = False
    for ax, row in zip(axes, rows, strict=True):
        damage_x: list[float] = []
        damage_y: list[float] = []
        for j, policy in enumerate(policies):
            xs, ys, lo, hi = [], [], [], []
            for i, (obj, cond) in enumerate(row):
                cell = by_key.get((policy, obj, cond))
                if cell is None or cell.rate is None or cell.ci_low is None or cell.ci_high is None:
                    continue
                x = i - 0.4 + width * (j + 0.5)
                xs.append(x)
                ys.append(100 * cell.rate)
                lo.append(100 * (cell.rate - cell.ci_low))
                hi.append(100 * (cell.ci_high - cell.rate))
                if cell.damage_rate:
                    damage_x.append(x)
                    damage_y.append(100 * cell.damage_rate)
            ax.bar(
                xs,
                ys,
                width * 0.9,
                yerr=[lo, hi],
                color=colors[policy],
                error_kw={"elinewidth": 0.8, "capsize": 1.5, "ecolor": "#333333"},
            )
            # A 0% bar has no height: a stub on the axis tells it from a cell never tried.
            zeros = [x for x, y in zip(xs, ys, strict=True) if y == 0]
            if zeros:
                ax.hlines(
                    [0.0] * len(zeros), [x - width * 0.45 for x in zeros],
                    [x + width * 0.45 for x in zeros], colors=colors[policy], linewidth=4,
                    clip_on=False, zorder=4,
                )  # fmt: skip
        if damage_x:
            damaged = True
            ax.scatter(
                damage_x, damage_y, marker="v", s=36, color=DAMAGE_COLOR, edgecolors="black",
                linewidths=0.5, zorder=5,
            )  # fmt: skip
        tilt = len(row) > 4 or len(conditions) > 1
        ax.set_xticks(
            range(len(row)),
            [
                _label(obj) if len(conditions) < 2 else f"{_label(obj)} / {cond or '-'}"
                for obj, cond in row
            ],
            rotation=25 if tilt else 0,
            ha="right" if tilt else "center",
            fontsize=9,
        )
        ax.set_xlim(-0.6, per_row - 0.4 if len(rows) > 1 else len(row) - 0.4)
        ax.set_ylim(0, 105)
        ax.set_ylabel("success rate (%)")
        ax.yaxis.grid(True, color="#dddddd", linewidth=0.6)
        ax.set_axisbelow(True)
        ax.spines[["top", "right"]].set_visible(False)
    handles: list[Patch | Line2D] = [Patch(color=colors[p], label=p) for p in policies]
    if damaged:
        handles.append(
            Line2D(
                [], [], marker="v", linestyle="", color=DAMAGE_COLOR, markeredgecolor="black",
                label="damage rate (quality < 4)",
            )
        )  # fmt: skip
    axes[0].legend(
        handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, fontsize=8
    )
    n_values = sorted({c.n for c in cells})
    n_text = f"n = {n_values[0]}" if len(n_values) == 1 else f"n = {n_values[0]}-{n_values[-1]}"
    fig.suptitle(
        f"Success rate per object and policy ({n_text} trials per bar, 95% Wilson intervals)",
        fontsize=10,
    )
    return _png(fig)


def transfer_plot(entries: Sequence[TransferEntry], order: Sequence[str] = ()) -> bytes | None:
    """One heat map per transfer policy: rows trained-on object, columns tested object.

    Objects are listed in ``order`` (then the others alphabetically), so the diagonal is the diagonal.
    """
    from matplotlib import colormaps
    from matplotlib.figure import Figure

    entries = [e for e in entries if e.rate is not None]
    if not entries:
        return None
    cmap = colormaps["RdYlGn"]
    policies = sorted({e.policy for e in entries})
    objects = _first_seen(
        [*order, *sorted({e.object for e in entries} | {e.trained_on for e in entries})]
    )
    cols = [o for o in objects if any(e.object == o for e in entries)]
    rows = [o for o in objects if any(e.trained_on == o for e in entries)]
    fig = Figure(
        figsize=(max(4.5, 0.75 * len(cols) + 2.8) * len(policies), 0.55 * len(rows) + 2.4),
        layout="constrained",
    )
    axes = fig.subplots(1, len(policies), squeeze=False)[0]
    image = None
    for ax, policy in zip(axes, policies, strict=True):
        grid = [[math.nan] * len(cols) for _ in rows]
        counts = [[0] * len(cols) for _ in rows]
        for e in entries:
            if e.policy == policy and e.rate is not None:
                grid[rows.index(e.trained_on)][cols.index(e.object)] = 100 * e.rate
                counts[rows.index(e.trained_on)][cols.index(e.object)] = e.n
        image = ax.imshow(grid, cmap=cmap, vmin=0, vmax=100, aspect="auto")
        ax.set_facecolor("#eeeeee")
        for i, row in enumerate(grid):
            for j, value in enumerate(row):
                if math.isnan(value):
                    ax.text(j, i, "–", ha="center", va="center", color="#999999", fontsize=9)
                else:
                    red, green, blue, _ = cmap(value / 100)
                    light = 0.299 * red + 0.587 * green + 0.114 * blue > 0.55
                    ax.text(
                        j, i, f"{value:.0f}%\nn={counts[i][j]}", ha="center", va="center",
                        fontsize=7, color="black" if light else "white",
                    )  # fmt: skip
        ax.set_xticks(
            range(len(cols)), [_label(c) for c in cols], rotation=35, ha="right", fontsize=8
        )
        ax.set_yticks(range(len(rows)), [_label(r) for r in rows], fontsize=8)
        ax.set_xlabel("tested object")
        ax.set_ylabel("trained on")
        ax.set_title(policy, fontsize=10)
    if image is not None:
        bar = fig.colorbar(image, ax=list(axes), fraction=0.04, pad=0.01)
        bar.set_label("success rate (%)")
    return _png(fig)


def score_plot(records: Sequence[TrialRecord]) -> bytes | None:
    """100%-stacked bars of prehensile and quality scores per policy (fractional scores floored to a Table II level)."""
    from matplotlib.figure import Figure

    done = [r for r in records if r.state == "done"]
    kinds = [
        ("prehensile_score", "prehensile move", PREHENSILE_LABELS),
        ("quality_score", "food quality after the move", QUALITY_LABELS),
    ]
    kinds = [k for k in kinds if any(getattr(r, k[0]) is not None for r in done)]
    if not kinds:
        return None
    policies = [p for p in _first_seen([r.policy for r in done]) if p is not None]
    fig = Figure(figsize=(6.0 * len(kinds), 0.36 * len(policies) + 1.9), layout="constrained")
    axes = fig.subplots(1, len(kinds), squeeze=False)[0]
    from matplotlib import colormaps

    cmap = colormaps["RdYlGn"]
    for ax, (name, title, labels) in zip(axes, kinds, strict=True):
        shares = []
        totals = []
        for policy in policies:
            scores = [getattr(r, name) for r in done if r.policy == policy]
            scores = [s for s in scores if s is not None]
            levels = [0] * 5
            for s in scores:
                # Floor, not round: 3.5 is damage (quality < 4) and must not show as level 4.
                levels[min(4, math.floor(s))] += 1
            totals.append(len(scores))
            shares.append([100 * c / len(scores) if scores else 0.0 for c in levels])
        left = [0.0] * len(policies)
        ys = range(len(policies))
        for level in range(5):
            widths = [s[level] for s in shares]
            ax.barh(
                ys,
                widths,
                left=left,
                color=cmap(0.08 + 0.21 * level),
                label=labels[level],
                height=0.75,
            )
            left = [a + b for a, b in zip(left, widths, strict=True)]
        ax.set_yticks(
            list(ys), [f"{p} (n={t})" for p, t in zip(policies, totals, strict=True)], fontsize=8
        )
        ax.invert_yaxis()
        ax.set_xlim(0, 100)
        ax.set_xlabel("share of scored trials (%)")
        ax.set_title(title, fontsize=10)
        ax.spines[["top", "right"]].set_visible(False)
        ax.legend(
            loc="upper center",
            bbox_to_anchor=(0.5, -0.22 if len(policies) > 3 else -0.35),
            ncol=3,
            frameon=False,
            fontsize=7,
        )
    return _png(fig)


def render_plots(
    records: Sequence[TrialRecord], transfer: Sequence[TransferEntry]
) -> dict[str, bytes]:
    """Every figure that has data, by file name (keys of ``PLOT_TITLES``)."""
    plots = {
        "success_rates.png": success_rate_plot(records),
        "transfer.png": transfer_plot(transfer, _first_seen(r.object for r in records)),
        "scores.png": score_plot(records),
    }
    return {name: png for name, png in plots.items() if png is not None}


def _label(name: str | None) -> str:
    return "-" if name is None else name.replace("_", " ")


def png_bytes(fig: Figure) -> bytes:
    """A figure as PNG bytes (the report's size and metadata)."""
    return _png(fig)


def qualitative(i: int) -> str:
    """The report's i-th categorical colour."""
    return _qualitative(i)


def _qualitative(i: int) -> str:
    palette = (
        "#4c72b0", "#dd8452", "#55a868", "#8172b3", "#937860",
        "#da8bc3", "#8c8c8c", "#ccb974", "#64b5cd", "#2f4b7c",
    )  # fmt: skip
    return palette[i % len(palette)]


__all__ = [
    "PLOT_TITLES",
    "bar_records",
    "png_bytes",
    "qualitative",
    "render_plots",
    "score_plot",
    "success_rate_plot",
    "transfer_plot",
]
