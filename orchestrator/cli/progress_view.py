"""The live rich view of a campaign: progress bar, counts, rate, ETA, success per policy.

It draws progress snapshots (``orchestrator.run.progress.Progress.to_dict()``), from
wherever they come: the scheduler's callback during ``graspcamp run``, the store
polled by ``graspcamp watch``, or a server's event stream (``remote.watch``).
rich is imported here, never by the CLI at start-up.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from rich.console import Console, Group, RenderableType
from rich.live import Live
from rich.markup import escape
from rich.progress_bar import ProgressBar
from rich.table import Table
from rich.text import Text


def _duration(seconds: float | None) -> str:
    if seconds is None:
        return "--:--"
    seconds = int(seconds)
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


def render(snapshot: Mapping[str, Any]) -> RenderableType:
    """One frame: header line, bar with counts, the per-policy table, the note."""
    total = int(snapshot.get("total", 0))
    done = int(snapshot.get("done", 0))
    errored = int(snapshot.get("errored", 0))
    cancelled = int(snapshot.get("cancelled", 0))
    finished = done + errored + cancelled
    bar = Table.grid(padding=(0, 1))
    bar.add_row(
        Text(str(snapshot.get("campaign", "")), style="bold"),
        ProgressBar(total=max(total, 1), completed=finished, width=30),
        Text(f"{done}/{total}", no_wrap=True),
        Text(str(snapshot.get("state", "")), style="dim", no_wrap=True),
    )
    stats = Text.assemble(
        (f"{snapshot.get('running', 0)} running", "cyan"), "  ",
        (f"{errored} errored", "red" if errored else "dim"), "  ",
        f"{float(snapshot.get('rate') or 0.0):,.1f} trials/s", "  ",
        f"ETA {_duration(snapshot.get('eta_s'))}", "  ",
        f"elapsed {_duration(snapshot.get('elapsed_s'))}",
    )  # fmt: skip
    parts: list[RenderableType] = [bar, stats]
    states = snapshot.get("training_states") or {}
    if states and any(k != "done" for k in states):
        parts.append(Text("training jobs: " + ", ".join(f"{n} {k}" for k, n in sorted(states.items()))))
    jobs = [j for j in snapshot.get("training") or [] if j.get("state") != "done"]
    if jobs:
        parts.append(_training_table(jobs))
    policies = snapshot.get("policies") or []
    if policies:
        table = Table(box=None, padding=(0, 2), show_edge=False)
        for col, justify in (("policy", "left"), ("done", "right"), ("success", "right"),
                             ("rate", "right"), ("errored", "right")):  # fmt: skip
            table.add_column(col, justify=justify)  # type: ignore[arg-type]
        for p in policies:
            rate = p.get("success_rate")
            table.add_row(
                escape(str(p["policy"])), f"{p['done']}/{p['total']}", str(p["successes"]),
                "-" if rate is None else f"{100 * rate:.1f}%", str(p["errored"]),
            )  # fmt: skip
        parts.append(table)
    if snapshot.get("note"):
        parts.append(Text(f"waiting: {snapshot['note']}", style="yellow"))
    return Group(*parts)


def _number(value: Any, fmt: str) -> str:
    return "-" if value is None else format(value, fmt)


def _training_table(jobs: list[Mapping[str, Any]]) -> Table:
    """Unfinished rl jobs: timesteps done/total, mean return, success, steps/s, ETA."""
    table = Table(box=None, padding=(0, 2), show_edge=False)
    for col in ("training", "state", "timesteps", "return", "success", "steps/s", "ETA"):
        table.add_column(col, justify="left" if col in ("training", "state") else "right")
    for j in jobs:
        total = j.get("total_timesteps")
        rate = j.get("success_rate")
        table.add_row(
            escape(str(j.get("policy"))), str(j.get("state")),
            f"{j.get('timesteps', 0):,}/{total:,}" if total else f"{j.get('timesteps', 0):,}",
            _number(j.get("mean_return"), ".2f"), "-" if rate is None else f"{100 * rate:.0f}%",
            _number(j.get("steps_per_s"), ",.0f"), _duration(j.get("eta_s")),
        )  # fmt: skip
    return table


class LiveView:
    """A context manager that redraws the latest snapshot in place."""

    def __init__(self, console: Console | None = None) -> None:
        self.console = console or Console(stderr=True)
        self._live = Live(Text(""), console=self.console, refresh_per_second=4, transient=False)
        self.last: Mapping[str, Any] | None = None

    def __enter__(self) -> LiveView:
        self._live.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        self._live.__exit__(*exc)
        if not self.console.is_terminal:  # the last frame ends without a newline there
            self.console.line()

    def update(self, snapshot: Mapping[str, Any]) -> None:
        self.last = snapshot
        self._live.update(render(snapshot))


def render_snapshots(
    snapshots: Iterable[Mapping[str, Any]], console: Console | None = None
) -> Mapping[str, Any] | None:
    """Draw every snapshot of the stream live; returns the last one."""
    with LiveView(console) as view:
        for snapshot in snapshots:
            view.update(snapshot)
    return view.last
