"""A real network partition: two hosts made of network namespaces and a veth pair.

The head (Ray head with no CPUs, and the campaign's driver) lives in one
namespace, a worker node with the only CPU in the other; their addresses exist
only inside those namespaces. Mid-campaign the worker's link goes down, Ray
declares the node dead, the link comes back and the node is restarted: nothing
runs while the only CPU is cut off, every trial is recorded exactly once, none
as a failed grasp or an error, and only a trial in flight on the cut node may
have run twice. (Not covered: a station behind the cut node.) Needs root and iproute2; skips
with the reason otherwise. Everything it made (namespaces, processes) is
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
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.orchestrator.partition_driver import TRIALS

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


def _ray_start(ns: str, env: dict[str, str], *args: str) -> list[str]:
    return ["ip", "netns", "exec", ns, sys.executable, "-m", "ray.scripts.scripts", "start",
            "--disable-usage-stats", *args]  # fmt: skip


def test_a_partitioned_worker_reruns_its_trials_in_flight_exactly_once(
    hosts: Hosts, tmp_path: Path
) -> None:
    env = {**os.environ, **HEALTH, "PYTHONPATH": str(ROOT), "RAY_ADDRESS": ""}
    temp = f"/tmp/gc20p{os.getpid()}"
    head = _ray_start(hosts.head, env, "--head", "--node-ip-address", HEAD_IP, "--port", str(PORT),
                      "--num-cpus", "0", "--include-dashboard", "false", "--temp-dir", temp)  # fmt: skip
    worker = _ray_start(hosts.worker, env, "--address", f"{HEAD_IP}:{PORT}", "--node-ip-address",
                        WORKER_IP, "--num-cpus", "1", "--temp-dir", temp)  # fmt: skip
    try:
        for cmd in (head, worker):
            r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=180, check=False)
            assert r.returncode == 0, r.stdout + r.stderr
        driver = subprocess.run(
            ["ip", "netns", "exec", hosts.head, sys.executable, "-m", "tests.orchestrator.partition_driver",
             str(tmp_path / "home"), f"{HEAD_IP}:{PORT}", hosts.worker, hosts.worker_link, json.dumps(worker)],
            env=env, capture_output=True, text=True, timeout=400, check=False, cwd=ROOT,
        )  # fmt: skip
        assert driver.returncode == 0, driver.stdout[-3000:] + driver.stderr[-3000:]
        got = json.loads(driver.stdout.strip().splitlines()[-1])
    finally:
        hosts.kill_all()
        shutil.rmtree(temp, ignore_errors=True)
    print(json.dumps({k: v for k, v in got.items() if k != "executions"}))
    # Nothing ran while the only CPU was cut off, and nothing errored.
    assert got["done_while_cut"] == got["done_at_cut"] and got["errored_while_cut"] == 0
    assert got["counts"] == {"campaign": "cut", "total": TRIALS, "pending": 0, "running": 0,
                             "done": TRIALS, "errored": 0, "cancelled": 0}  # fmt: skip
    # recorded once each: a result is recorded by the one task that returned it
    assert got["summary"]["state"] == "done" and got["summary"]["recorded"] == TRIALS
    # Every trial ran once, but those in flight on the cut node: at most twice (Ray re-ran
    # it on the restarted node, or the healed link carried the cut node's own result back
    # first; either way its result was recorded once, above).
    assert got["in_flight_at_cut"], "the cut came between trials: nothing was in flight"
    assert set(got["executions"]) == {f"cut-{i:05d}" for i in range(TRIALS)}
    assert {k for k, n in got["executions"].items() if n > 1} <= set(got["in_flight_at_cut"])
    assert max(got["executions"].values()) <= 2
    assert len(got["nodes"]) == 2  # trials ran on the cut node, then on its restart
