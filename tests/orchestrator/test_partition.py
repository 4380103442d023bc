"""A real network partition: two hosts made of network namespaces and a veth pair.

The head (``graspcamp serve --ray-head-port``: a Ray head with no CPUs, and the
campaign's driver) lives in one namespace; a worker node (``graspcamp worker
start``) with the only CPU and the station ``arm`` (``graspcamp station emulate``
behind it, on that host's loopback) in the other; their addresses exist only
inside those namespaces. Mid-campaign the worker's link goes down and stays down
past Ray's declaring the node dead; then it comes back and the node is restarted.
Checked: nothing runs while the only CPU and the station are cut off; the station
shows as unreachable, with a reason, in ``graspcamp status --format json`` and its
trials wait (pending, not errored); the trials in flight on the cut node run again
exactly once; every trial is recorded exactly once, none as a failed grasp or an
error; the campaign completes; and once ``graspcamp serve`` and the worker are
stopped, no process of their Ray is left on either host. Needs root and iproute2;
skips with the reason otherwise. Everything it made (namespaces, processes) is
removed at the end, whatever happened.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from tests.orchestrator.partition_driver import CPU_TRIALS, STATION, STATION_TRIALS, TRIALS

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[2]
HEAD_IP, WORKER_IP, PORT = "10.231.20.1", "10.231.20.2", 6391
# GCS declares a silent node dead after ~3 s instead of the default ~30 s.
HEALTH = {"RAY_health_check_period_ms": "500", "RAY_health_check_timeout_ms": "500",
          "RAY_health_check_failure_threshold": "4", "RAY_health_check_initial_delay_ms": "1000"}  # fmt: skip


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["ip", *args], capture_output=True, text=True, timeout=30, check=check)


def _why_not() -> str | None:
    if not sys.platform.startswith("linux"):
        return "network namespaces are Linux only"
    if os.geteuid() != 0:
        return "needs root to create network namespaces (ip netns add)"
    if shutil.which("ip") is None:
        return "needs iproute2's 'ip' command"
    probe = f"gcprobe{os.getpid()}"
    made = _ip("netns", "add", probe, check=False)
    if made.returncode:
        return f"cannot create a network namespace here: {made.stderr.strip()}"
    _ip("netns", "del", probe, check=False)
    return None


class Hosts:
    """Two namespaces joined by a veth pair; ``kill_all`` and ``remove`` undo everything."""

    def __init__(self, tag: str) -> None:
        self.head, self.worker = f"gc20h{tag}", f"gc20w{tag}"
        self.head_link, self.worker_link = f"gch{tag}", f"gcw{tag}"

    def create(self) -> None:
        for ns in (self.head, self.worker):
            _ip("netns", "add", ns)
            _ip("-n", ns, "link", "set", "lo", "up")
        _ip("link", "add", self.head_link, "netns", self.head, "type", "veth",
            "peer", "name", self.worker_link, "netns", self.worker)  # fmt: skip
        _ip("-n", self.head, "addr", "add", f"{HEAD_IP}/30", "dev", self.head_link)
        _ip("-n", self.worker, "addr", "add", f"{WORKER_IP}/30", "dev", self.worker_link)
        _ip("-n", self.head, "link", "set", self.head_link, "up")
        _ip("-n", self.worker, "link", "set", self.worker_link, "up")

    def pids(self, ns: str) -> list[int]:
        return [int(p) for p in _ip("netns", "pids", ns, check=False).stdout.split()]

    def kill_all(self) -> None:
        for ns in (self.worker, self.head):
            for pid in self.pids(ns):
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGKILL)

    def remove(self) -> None:
        self.kill_all()
        for ns in (self.head, self.worker):
            _ip("netns", "del", ns, check=False)


@pytest.fixture
def hosts() -> Iterator[Hosts]:
    reason = _why_not()
    if reason:
        pytest.skip(reason)
    h = Hosts(str(os.getpid() % 100000))
    h.remove()  # a previous run killed before its cleanup
    try:
        h.create()
        yield h
    finally:
        h.remove()


def _graspcamp(ns: str, env: dict[str, str], *args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        ["ip", "netns", "exec", ns, sys.executable, "-m", "orchestrator.cli", *args], env=env, cwd=ROOT,
        text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
    )  # fmt: skip


class Lines:
    """Collects a process's output lines in a thread (so its pipe never fills)."""

    def __init__(self, stream: Any) -> None:
        self.lines: list[str] = []
        self._thread = threading.Thread(target=lambda: self.lines.extend(iter(stream.readline, "")), daemon=True)
        self._thread.start()

    def wait_for(self, text: str, timeout_s: float) -> str:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for line in list(self.lines):
                if text in line:
                    return line
            time.sleep(0.1)
        raise AssertionError(f"no {text!r} within {timeout_s:.0f} s: {''.join(self.lines)[-2000:]}")


def _leftovers(hosts: Hosts, keep: set[int], timeout_s: float) -> list[str]:
    """Processes still in either host after ``timeout_s`` (``keep`` excepted), as command lines."""
    deadline = time.monotonic() + timeout_s
    while True:
        left = [p for ns in (hosts.head, hosts.worker) for p in hosts.pids(ns) if p not in keep]
        if not left or time.monotonic() > deadline:
            break
        time.sleep(0.5)
    out = []
    for pid in left:
        with contextlib.suppress(OSError):
            out.append(Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()[:120])
    return out


def test_a_partitioned_worker_reruns_its_trials_in_flight_exactly_once_and_its_station_waits(
    hosts: Hosts, tmp_path: Path
) -> None:
    env = {**os.environ, **HEALTH, "PYTHONPATH": str(ROOT), "RAY_ADDRESS": "",
           "GRASPCAMP_HOME": str(tmp_path / "serve")}  # fmt: skip
    env.pop("GRASPCAMP_SERVER", None)
    head = f"{HEAD_IP}:{PORT}"
    procs: list[subprocess.Popen[str]] = []
    try:
        emulator = _graspcamp(hosts.worker, env, "station", "emulate", STATION, "--pace", "0")
        procs.append(emulator)
        serve = _graspcamp(hosts.head, env, "serve", "--port", "8471", "--ray-head-port", str(PORT),
                           "--ray-head-cpus", "0", "--node-ip", HEAD_IP)  # fmt: skip
        procs.append(serve)
        assert emulator.stdout is not None and serve.stderr is not None
        port = json.loads(emulator.stdout.readline())["port"]
        for stream in (emulator.stdout, emulator.stderr, serve.stdout):
            Lines(stream)  # drained, so that no pipe fills up
        t0 = time.monotonic()
        Lines(serve.stderr).wait_for("graspcamp serve: http://", timeout_s=150)
        serve_up_s = round(time.monotonic() - t0, 1)
        worker_cmd = ["ip", "netns", "exec", hosts.worker, sys.executable, "-m", "orchestrator.cli", "worker",
                      "start", "--head", head, "--node-ip", WORKER_IP, "--cpus", "1", "--station", STATION,
                      "--driver", "tcp-v1", "--driver-opt", f"port={port}", "--block"]  # fmt: skip
        procs.append(subprocess.Popen(worker_cmd, env=env, cwd=ROOT, start_new_session=True,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))  # type: ignore[arg-type]
        try:
            driver = subprocess.run(
                ["ip", "netns", "exec", hosts.head, sys.executable, "-m", "tests.orchestrator.partition_driver",
                 str(tmp_path / "home"), head, hosts.worker, hosts.worker_link, json.dumps(worker_cmd),
                 str(emulator.pid)],
                env=env, capture_output=True, text=True, timeout=300, check=False, cwd=ROOT,
            )  # fmt: skip
        except subprocess.TimeoutExpired as e:
            raise AssertionError(f"the driver ran past 300 s: {(e.stderr or b'')[-3000:]!r}") from None
        assert driver.returncode == 0, driver.stdout[-3000:] + driver.stderr[-3000:]
        got = json.loads(driver.stdout.strip().splitlines()[-1])
        got["marks_s"] = {"serve_up": serve_up_s, **{k: v + serve_up_s for k, v in got["marks_s"].items()}}
        # Stop the node the driver restarted (Ctrl-C) and the service (a plain `kill`): all
        # of their Ray goes with them; only the emulator (no Ray) may remain.
        with contextlib.suppress(ProcessLookupError):
            os.killpg(got["new_worker_pid"], signal.SIGINT)
        serve.send_signal(signal.SIGTERM)
        t1 = time.monotonic()
        left = _leftovers(hosts, {emulator.pid}, timeout_s=45)
        got["marks_s"]["ray_gone_after_stop"] = round(time.monotonic() - t1, 1)
    finally:
        for p in procs:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(p.pid, signal.SIGKILL)
        hosts.kill_all()
    print(json.dumps(got))
    assert left == [], left
    assert got["desk_on_head"], "the operator's desk was placed on the node about to be cut"

    # While cut: nothing ran (the only CPU and the station were behind the cut), nothing
    # errored, and the station showed as unreachable, with why, its trials pending.
    assert got["done_while_cut"] == got["done_at_cut"]
    cpu, arm = got["states_while_cut"]["cpu"], got["states_while_cut"]["station"]
    assert cpu.get("errored", 0) == arm.get("errored", 0) == 0
    assert arm.get("pending", 0) == STATION_TRIALS - got["done_at_cut"]["station"] > 0, arm
    status = got["status_while_cut"]
    assert status["errored"] == 0 and status["done"] == sum(got["done_at_cut"].values())
    [wait] = [w for w in status["waiting"] if w["station"] == STATION]
    assert "unreachable" in wait["reason"] and "declared dead" in wait["reason"], wait
    # Afterwards: every trial recorded once, none errored or failed for the cut, done.
    assert got["counts"] == {"campaign": "cut", "total": TRIALS, "pending": 0, "running": 0,
                             "done": TRIALS, "errored": 0, "cancelled": 0}  # fmt: skip
    assert got["summary"]["state"] == "done" and got["summary"]["recorded"] == TRIALS
    assert got["status_after"]["waiting"] == []
    # Not a failed grasp: each outcome is the trial's own (test-counted: success on even
    # seeds; the station stand-in always succeeds), and no attempt was charged for the cut.
    for key, row in got["recorded"].items():
        assert row["attempts"] == 1, (key, row)
        assert bool(row["success"]) == (key.startswith("arm-") or row["seed"] % 2 == 0), (key, row)
    # Exactly once: a trial in flight on the cut node ran twice (the cut run, its re-run);
    # every other trial once.
    in_flight = set(got["in_flight_at_cut"])
    assert any(k.startswith("cut-") for k in in_flight), "the cut came between trials: nothing was in flight"
    expected = {k: 2 if k in in_flight else 1 for k in got["executions"]}
    assert got["executions"] == expected
    assert set(got["executions"]) == {f"cut-{i:05d}" for i in range(CPU_TRIALS)} | {
        f"arm-{i:05d}" for i in range(STATION_TRIALS)
    }
    assert "node_lost" in got["events"]
    assert len(got["nodes"]) == 2  # trials ran on the cut node, then on its restart
