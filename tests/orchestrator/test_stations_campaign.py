"""Station trials through the real scheduler: emulator subprocess, agent and desk actors, MCAP.

The session Ray node offers ``station:test-arm`` (tests/conftest.py); the
emulator is a separate process with the MuJoCo sim behind it, flat out.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from tests.conftest import TEST_STATION
from tests.workers.stations.harness import ConsoleThread, EmulatorProcess
from workers.contract import TrialSpec

pytestmark = pytest.mark.slow


def station_spec(campaign: str, i: int, **kw: Any) -> TrialSpec:
    fields: dict[str, Any] = {
        "key": f"{campaign}-{i:02d}".ljust(24, "0"), "campaign": campaign, "spec_hash": "h",
        "block": "hw", "policy": "hold", "policy_type": "noop-v1", "object": "navel_orange",
        "index": i, "seed": 100 + i, "backend": f"station:{TEST_STATION}",
        "success": {"min_prehensile": 3.0, "min_quality": 2.0},
        "logging": {"enabled": True, "rate_hz": 25.0}, "sim": {"duration_s": 1.0},
    }  # fmt: skip
    fields.update(kw)
    return TrialSpec(**fields)


@pytest.fixture
def store(graspcamp_home: Path) -> Iterator[Any]:
    from orchestrator.store.sqlite import Store

    with Store() as s:
        yield s


class Emulated:
    """An emulator process plus the station agent that points at it."""

    def __init__(self, faults: tuple[str, ...] = (), pace: float = 0.0) -> None:
        from workers.stations import start_station_agent

        self.emulator = EmulatorProcess(TEST_STATION, faults, lease_ttl_s=2.0, pace=pace)
        start_station_agent(
            TEST_STATION, "tcp-v1",
            {"port": self.emulator.port, "reply_timeout_s": 2.0, "lease_wait_s": 20.0},
            probe_interval_s=0.2,
        )  # fmt: skip

    def close(self) -> None:
        from workers.stations.agent import stop_agent

        stop_agent(TEST_STATION)
        self.emulator.stop()


@pytest.fixture
def emulate(ray_local: None) -> Iterator[Any]:
    """``emulate(*faults)`` starts the station; it is stopped after the test."""
    started: list[Emulated] = []

    def start(*faults: str, pace: float = 0.0) -> Emulated:
        started.append(Emulated(faults, pace))
        return started[-1]

    yield start
    for station in started:
        station.close()


class NoteWatcher:
    """Records every distinct campaign note (what `graspcamp status` shows) while a run goes on."""

    def __init__(self, store_path: Path, campaign: str) -> None:
        self.notes: list[str] = []
        self.waiting: list[list[dict[str, str]]] = []  # what `status --format json` shows
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, args=(store_path, campaign), daemon=True)
        self._thread.start()

    def _watch(self, path: Path, campaign: str) -> None:
        from orchestrator.store.sqlite import Store

        with Store(path) as store:
            while not self._stop.wait(0.05):
                record = store.campaign(campaign)
                note = record.note
                if note and (not self.notes or self.notes[-1] != note):
                    self.notes.append(note)
                    self.waiting.append(record.waiting)

    def stop(self) -> list[str]:
        self._stop.set()
        self._thread.join(5)
        return self.notes


def _create(store: Any, name: str, specs: list[TrialSpec]) -> None:
    store.create_campaign(name, spec_hash="h", spec_yaml=f"name: {name}\n", trials=specs, retries=0)


def run_bounded(store: Any, name: str, limit_s: float = 240.0) -> Any:
    """run_campaign, stopped at once after ``limit_s`` so a broken station cannot hang the suite
    (generous: a loaded 2-core machine runs these trials several times slower)."""
    from orchestrator.run.scheduler import StopSignal, run_campaign

    stop = StopSignal()
    timer = threading.Timer(limit_s, stop.set_immediate)
    timer.start()
    try:
        return run_campaign(store, name, stop=stop)
    finally:
        timer.cancel()


def test_heartbeat_loss_requeues_and_completes_exactly_once(store: Any, emulate: Any) -> None:
    from workers.mcap_log import read_summary

    emulated = emulate("disconnect:trial=2,step=20,down_s=1.5")
    specs = [station_spec("hb", i) for i in range(3)]
    _create(store, "hb", specs)
    scores = [("4", "4", ""), None, ("3", "2.5", "a small mark"), ("1.5", "3.75", "slipped off")]
    lines = [x for s in scores for x in (("y", *s) if s else ("y",))]
    console = ConsoleThread(TEST_STATION, lines, max_trials=3)
    watcher = NoteWatcher(store.path, "hb")
    summary = run_bounded(store, "hb")
    notes = watcher.stop()
    transcript = console.join()
    # The operator was told of the trial cut off mid-run, not left looking at "Running...".
    assert transcript.count("was withdrawn while it ran") == 1, transcript

    assert summary.state == "done"
    counts = store.counts("hb")
    assert (counts["done"], counts["errored"], counts["pending"]) == (3, 0, 0)
    rows = {s.key: store.trial(s.key) for s in specs}
    assert all(r["attempts"] == 1 for r in rows.values()), "an interruption counted as an attempt"

    history = emulated.emulator.history()
    assert [(e["kind"], e["trial"]) for e in history["events"]][:1] == [("fault", 2)]
    ended = [lease["ended"] for lease in history["leases"]]
    assert ended.count("disconnect") == 1 and ended.count("released") == 3
    resets = [run["key"] for run in history["runs"]]
    finished = [run["key"] for run in history["runs"] if run["finished_at"]]
    assert len(resets) == 4 and sorted(finished) == sorted(s.key for s in specs)
    (lost_key,) = {k for k in resets if resets.count(k) == 2}
    assert resets[1] == lost_key  # the second trial was the one cut off mid-run

    # While the station was down, the campaign said why its station trials waited,
    # in its note and, per station, in the structured form of `status --format json`.
    assert any("lost" in n and TEST_STATION in n for n in notes), notes
    assert any(w and w[0]["station"] == TEST_STATION and "lost" in w[0]["reason"]
               for w in watcher.waiting), watcher.waiting  # fmt: skip

    # Scores are the operator's, per trial, in the order the trials finished on the robot.
    given = [s for s in scores if s]
    for key, (p, q, note) in zip(finished, given, strict=True):
        row = rows[key]
        assert (row["prehensile_score"], row["quality_score"]) == (float(p), float(q))
        assert row["success"] is (float(p) >= 3.0 and float(q) >= 2.0)
        assert row["extras"]["scored_by"] == "operator" and row["extras"]["operator"] == "ana"
        assert row["extras"].get("operator_note") == (note or None)
        assert "station_scores" not in row["extras"] or set(row["extras"]["station_scores"]) == {
            "prehensile", "quality"
        }
        log = read_summary(row["mcap_path"])
        assert log["metadata"]["key"] == key and log["metadata"]["station"] == TEST_STATION
        assert log["channels"]["/hand/state"] >= 20  # 1 s at 25 Hz, logged as for sim
        assert log["outcome"]["prehensile_score"] == float(p)


def test_emergency_stop_aborts_the_run_safely_and_requeues_it(store: Any, emulate: Any) -> None:
    from tests.workers.stations.harness import ScriptedIO

    emulated = emulate(pace=1.0)
    spec = station_spec("estop", 0, sim={"duration_s": 3.0})
    _create(store, "estop", [spec])
    # Confirm, press the emergency stop at once; the trial comes back: confirm and score it.
    io = ScriptedIO(["y", "y", "3", "4", ""], keys=["s"])
    console = ConsoleThread(TEST_STATION, [], io, max_trials=1)
    summary = run_bounded(store, "estop")
    transcript = console.join()

    assert summary.state == "done"
    row = store.trial(spec.key)
    assert (row["state"], row["attempts"], row["prehensile_score"]) == ("done", 1, 3.0)
    assert "EMERGENCY STOP sent" in transcript and "was withdrawn while it ran" in transcript
    history = emulated.emulator.history()
    assert [lease["ended"] for lease in history["leases"]].count("released") >= 1
    assert len(history["runs"]) == 2  # the stopped run, then the one that was scored
    assert history["runs"][0]["finished_at"] is None and history["runs"][1]["finished_at"]
    assert [e["kind"] for e in history["events"]] == ["estop"]  # the driver stopped the robot


def test_station_ready_says_why(ray_local: None) -> None:
    """``station_ready`` gives each reason a station is held, in turn (no agent, no operator,
    a lost trial, ready); the agent is started the way `worker start` does."""
    import subprocess
    import sys

    import ray

    from workers.stations import report_station_lost, station_ready, stations_overview
    from workers.stations.agent import stop_agent

    def wait_ready(expect: bool, fragment: str) -> None:
        deadline = time.monotonic() + 20
        while True:
            ok, reason = station_ready(TEST_STATION)
            if ok is expect and fragment in reason:
                return
            assert time.monotonic() < deadline, (ok, reason)
            time.sleep(0.1)

    stop_agent(TEST_STATION)
    wait_ready(False, "no worker serves station 'test-arm'")
    with EmulatorProcess(TEST_STATION, lease_ttl_s=2.0) as emulator:
        # A separate process starts the agent and exits; the agent (detached) stays.
        code = (
            "from workers.stations import start_station_agent\n"
            f"start_station_agent({TEST_STATION!r}, 'tcp-v1', {{'port': {emulator.port}}},"
            f" ray_address={ray.get_runtime_context().gcs_address!r}, probe_interval_s=0.2)\n"
        )
        subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
        try:
            wait_ready(False, "no operator attached to station 'test-arm'")
            console = ConsoleThread(TEST_STATION, [])  # attached, idle until stopped
            wait_ready(True, "ready")
            (row,) = [r for r in stations_overview() if r["station"] == TEST_STATION]
            assert row["driver"] == "tcp-v1" and row["options"] == {"port": emulator.port}
            assert row["ready"] is True and row["operator"] == "ana"
            report_station_lost(TEST_STATION, "heartbeat lost")
            ok, reason = station_ready(TEST_STATION)
            # Unhealthy until a probe that started after the loss succeeds (or already one did).
            assert ok or "lost a trial" in reason
            wait_ready(True, "ready")
            emulator.stop()
            wait_ready(False, "unreachable")
        finally:
            stop_agent(TEST_STATION)
    console.stop()
    console.join()
    wait_ready(False, "no worker serves")


class PtyOperator:
    """``graspcamp station attach`` on a real pseudo-terminal, answered by a script of
    ``(text to wait for, line to type)`` pairs in a thread; keeps all it printed."""

    def __init__(self, args: list[str], script: list[tuple[str, str]]) -> None:
        import os
        import pty
        import subprocess
        import sys

        master, slave = pty.openpty()
        root = Path(__file__).resolve().parents[2]
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "orchestrator.cli", *args], stdin=slave, stdout=slave, stderr=slave,
            cwd=root, env={**os.environ, "PYTHONPATH": str(root), "COLUMNS": "200"}, close_fds=True,
        )  # fmt: skip
        os.close(slave)
        self.master = master
        self.output = ""
        self.error: str | None = None
        self._thread = threading.Thread(target=self._drive, args=(script,), daemon=True)
        self._thread.start()

    def _read(self, timeout_s: float) -> None:
        import os
        import select

        ready, _, _ = select.select([self.master], [], [], timeout_s)
        if ready:
            with contextlib.suppress(OSError):  # OSError: the console exited, the pty is closed
                self.output += os.read(self.master, 65536).decode(errors="replace")

    def _drive(self, script: list[tuple[str, str]]) -> None:
        import os

        seen = 0
        for wait_for, line in script:
            deadline = time.monotonic() + 60
            while wait_for not in self.output[seen:]:
                if time.monotonic() > deadline or self.proc.poll() is not None:
                    self.error = f"never saw {wait_for!r}"
                    return
                self._read(0.1)
            seen = self.output.index(wait_for, seen) + len(wait_for)
            os.write(self.master, (line + "\n").encode())

    def finish(self, timeout_s: float = 60) -> str:
        self._thread.join(timeout_s)
        deadline = time.monotonic() + timeout_s
        while self.proc.poll() is None and time.monotonic() < deadline:
            self._read(0.1)
        if self.proc.poll() is None:
            self.proc.kill()
        self._read(0.1)
        import os

        os.close(self.master)
        assert self.error is None, f"{self.error}; the console printed:\n{self.output}"
        return self.output


def test_the_operator_console_on_a_terminal_end_to_end(store: Any, emulate: Any) -> None:
    """The real `graspcamp station attach` on a pseudo-terminal: blinded prompt, an
    emergency stop typed while the robot runs, the retried trial confirmed and scored."""
    import ray

    emulate(pace=1.0)  # real time: the robot still moves when the operator hits the stop
    spec = station_spec("pty", 0, sim={"duration_s": 3.0})
    _create(store, "pty", [spec])
    address = ray.get_runtime_context().gcs_address
    operator = PtyOperator(
        ["station", "attach", TEST_STATION, "--operator", "ana", "--ray-address", address, "--trials", "1"],
        [("Reset done", "y"), ("emergency stop)", "s"), ("Reset done", "y"),
         ("Prehensile move score:", "3.5"), ("score:", "4"), ("Note", "fine")],
    )  # fmt: skip
    summary = run_bounded(store, "pty", limit_s=120)
    out = operator.finish()
    assert summary.state == "done", out
    assert "Policy: (blinded)" in out and "hold" not in out.split("Policy:")[1].split("\n")[0]
    assert "EMERGENCY STOP sent" in out and "was withdrawn while it ran" in out
    assert "Scores sent" in out and operator.proc.returncode == 0, out
    row = store.trial(spec.key)
    assert (row["prehensile_score"], row["quality_score"], row["attempts"]) == (3.5, 4.0, 1)
    assert row["extras"]["operator"] == "ana" and row["extras"]["operator_note"] == "fine"
