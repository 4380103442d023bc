"""``graspcamp station attach|list|emulate`` and ``graspcamp trial rescore``."""

from __future__ import annotations

import json
from typing import Annotated, Any

import typer
from rich.console import Console

from orchestrator.cli.options import DataFormat, FormatOption

# Added to the app by orchestrator.cli.app.build_app.
commands = typer.Typer()
station_commands = typer.Typer()
trial_commands = typer.Typer()
GROUP_COMMANDS: dict[str, typer.Typer] = {"station": station_commands, "trial": trial_commands}



_out = Console(highlight=False, soft_wrap=True)


class TerminalIO:
    """The operator console on a terminal (or on piped, scripted standard input).

    Lines are read from the file descriptor with ``select``, never blocking for more
    than a poll interval, so that a withdrawal is announced while a prompt is open and
    an emergency stop can be typed while a trial runs.
    """

    POLL_S = 0.2

    def __init__(self) -> None:
        self._buffer = b""
        self._eof = False

    def show(self, text: str) -> None:
        _out.print(text, markup=False)

    def ask(self, prompt: str, cancelled: Any = lambda: False) -> str | None:
        from workers.stations.console import INTERRUPTED

        _out.print(prompt, end="", markup=False)
        _out.file.flush()
        while True:
            line = self._line(self.POLL_S)
            if line is not None or self._eof:
                return line
            if cancelled():
                _out.print("", markup=False)
                return INTERRUPTED

    def estop_pressed(self, timeout_s: float) -> bool:
        from workers.stations.console import ESTOP

        self._fill(timeout_s)
        line, newline, rest = self._buffer.partition(b"\n")
        if newline and line.decode(errors="replace").strip().lower() in ESTOP:
            self._buffer = rest
            return True
        return False  # anything else typed ahead is the answer to the next prompt

    def _fill(self, timeout_s: float) -> None:
        import os
        import select
        import sys

        if b"\n" not in self._buffer and not self._eof:
            fd = sys.stdin.fileno()
            ready, _, _ = select.select([fd], [], [], timeout_s)
            if ready:
                chunk = os.read(fd, 4096)
                self._buffer += chunk
                self._eof = not chunk

    def _line(self, timeout_s: float) -> str | None:
        self._fill(timeout_s)
        if b"\n" in self._buffer:
            line, _, self._buffer = self._buffer.partition(b"\n")
            return line.decode(errors="replace").rstrip("\r")
        if self._eof and self._buffer:
            line, self._buffer = self._buffer, b""
            return line.decode(errors="replace")
        return None


@station_commands.command()
def attach(
    name: Annotated[str, typer.Argument(help="Station name (as in backend station:NAME).")],
    ray_address: Annotated[
        str | None, typer.Option("--ray-address", help="Head node HOST:PORT (default: auto).")
    ] = None,
    operator: Annotated[str, typer.Option("--operator", help="Your name, stored with the scores.")] = "",
    trials: Annotated[
        int | None, typer.Option("--trials", min=1, help="Detach after scoring this many trials.")
    ] = None,
) -> None:
    """Attend a station: place the produce, confirm each reset, score each grasp.

    While no console is attached, the station's trials wait (sim trials go on)
    and `graspcamp status` says why. Policy labels stay hidden unless the
    campaign unblinds them.
    """
    from workers.stations.console import OperatorConsole

    console = OperatorConsole(name, TerminalIO(), operator=operator, ray_address=ray_address)
    try:
        console.run(max_trials=trials)
    except KeyboardInterrupt:
        _out.print(f"\nDetached from station {name} ({console.scored} trials scored).")


@station_commands.command("list")
def list_stations(
    ray_address: Annotated[
        str | None, typer.Option("--ray-address", help="Head node HOST:PORT (default: auto).")
    ] = None,
    fmt: FormatOption = DataFormat.text,
) -> None:
    """The stations of the cluster: driver, whether they are ready, who attends them."""
    from workers.stations import stations_overview
    from workers.stations.desk import join_ray

    join_ray(ray_address)
    rows = stations_overview()
    if fmt == "json":
        typer.echo(json.dumps(rows, indent=2, default=str))
        return
    if not rows:
        _out.print("no station agent runs (graspcamp worker start --station NAME --driver ID)")
        return
    for r in rows:
        state = "ready" if r["ready"] else "waiting"
        options = ",".join(f"{k}={v}" for k, v in sorted((r.get("options") or {}).items()))
        _out.print(
            f"{r['station']}  {r.get('driver', '?')} {options}  {state}  operator: {r['operator'] or '-'}"
            + ("" if r["ready"] else f"  ({r['reason']})"),
            markup=False,
        )


@station_commands.command()
def emulate(
    name: Annotated[str, typer.Argument(help="Station name the emulator answers to.")],
    port: Annotated[int, typer.Option("--port", help="TCP port on 127.0.0.1 (0: any free one).")] = 0,
    pace: Annotated[
        float, typer.Option("--pace", help="Sim seconds per wall second: 1 real time, 0 flat out.")
    ] = 1.0,
    fault: Annotated[
        list[str] | None,
        typer.Option("--fault", help="Inject a fault, e.g. disconnect:trial=2,step=20,down_s=1."),
    ] = None,
    lease_ttl: Annotated[
        float, typer.Option("--lease-ttl", help="Seconds a lease survives without a heartbeat.")
    ] = 1.0,
) -> None:
    """Run a station emulator (the MuJoCo sim behind a robot controller) on 127.0.0.1.

    Join it to a cluster with `graspcamp worker start --station NAME --driver tcp-v1
    --driver-opt port=PORT`.
    """
    from workers.stations.emulator import serve

    emulator = serve(name, pace=pace, faults=fault or [], lease_ttl_s=lease_ttl, port=port)
    host, bound = emulator.address
    _out.print(json.dumps({"station": name, "host": host, "port": bound}))
    try:
        emulator.serve_forever()
    except KeyboardInterrupt:
        _out.print("emulator stopped")


@trial_commands.command()
def rescore(
    key: Annotated[str, typer.Argument(help="Trial key (a unique prefix of >= 6 characters).")],
    prehensile: Annotated[
        float | None, typer.Option("--prehensile", help="Corrected prehensile score, 0-4.")
    ] = None,
    quality: Annotated[float | None, typer.Option("--quality", help="Corrected quality score, 0-4.")] = None,
    note: Annotated[str | None, typer.Option("--note", help="Why the score changed.")] = None,
    by: Annotated[str, typer.Option("--by", help="Who corrects it.")] = "",
    history: Annotated[bool, typer.Option("--history", help="Only show the score history.")] = False,
) -> None:
    """Correct a trial's operator scores; every earlier score stays in its history."""
    from orchestrator.run.station_state import rescore as apply_rescore
    from orchestrator.run.station_state import score_history
    from orchestrator.store.sqlite import Store

    with Store() as store:
        if history:
            full = store.trial(key)["key"]
            _print_history(full, score_history(store, full))
            return
        result = apply_rescore(store, key, prehensile=prehensile, quality=quality, note=note, by=by)
    _out.print(
        f"trial {result['key'][:12]}: prehensile {result['prehensile_score']:g},"
        f" quality {result['quality_score']:g}, success {result['success']}"
    )
    _print_history(result["key"], result["history"])


def _print_history(key: str, rows: list[dict[str, Any]]) -> None:
    import time

    if not rows:
        _out.print(f"trial {key[:12]} has never been rescored")
        return
    for r in rows:
        when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(float(r["at"])))
        note = f"  note: {r['note']}" if r.get("note") else ""
        by = f" by {r['by']}" if r.get("by") else ""
        _out.print(
            f"  {when}  {r['source']:8}  prehensile {r['prehensile_score']}  quality"
            f" {r['quality_score']}  success {r['success']}{by}{note}",
            markup=False,
        )
