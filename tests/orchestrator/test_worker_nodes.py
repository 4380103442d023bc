"""Worker nodes as a lab runs them: Ctrl-C stops only the node it started, and a
station's agent (and so its driver) runs on the station's own machine."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tests import lab_hosts
from tests.orchestrator.ray_head import live_nodes, ray_head, wait_for

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


def _graspcamp(*args: str, host: lab_hosts.LabHost | None = None) -> subprocess.Popen[str]:
    argv = [sys.executable, "-m", "orchestrator.cli", *args]
    return subprocess.Popen(
        host.command(*argv) if host else argv, cwd=ROOT, text=True, start_new_session=True,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, env={**os.environ, "PYTHONPATH": str(ROOT)},
    )  # fmt: skip


def _ctrl_c(proc: subprocess.Popen[str]) -> tuple[str, str]:
    os.killpg(proc.pid, signal.SIGINT)  # a terminal's Ctrl-C reaches the whole foreground group
    try:
        return proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)


def test_ctrl_c_of_a_worker_leaves_the_head_on_the_same_machine_running(tmp_path: Path) -> None:
    with ray_head() as head:
        worker = _graspcamp("worker", "start", "--head", head, "--node-ip", "127.0.0.1", "--cpus", "1",
                            "--block")  # fmt: skip
        try:
            wait_for(lambda: len(live_nodes(head)) == 2, what="the worker node to join")
        except AssertionError:
            os.killpg(worker.pid, signal.SIGKILL)
            raise
        _, err = _ctrl_c(worker)
        assert worker.returncode == 0, err
        assert "worker node stopped" in err and "Traceback" not in err
        # The worker's node is gone; the head still answers and serves new clients.
        wait_for(lambda: len(live_nodes(head)) == 1, timeout_s=60, what="the worker node to leave")
        (alive,) = live_nodes(head)
        assert alive.is_head_node


@pytest.mark.skipif(lab_hosts.available() is not None, reason=str(lab_hosts.available()))
def test_the_station_agent_runs_on_the_station_machine(tmp_path: Path) -> None:
    """Two real hosts: the head here, the station's machine in a network namespace with
    the robot (the emulator) reachable only from there, on its own loopback."""
    with lab_hosts.lab_host() as arm_host, ray_head(node_ip=arm_host.host_ip) as head:
        emulator = subprocess.Popen(
            arm_host.command(sys.executable, "-m", "workers.stations.emulator", "--name", "labarm",
                             "--host", "127.0.0.1", "--pace", "0"),
            cwd=ROOT, text=True, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
            env={**os.environ, "PYTHONPATH": str(ROOT)}, start_new_session=True,
        )  # fmt: skip
        worker = None
        try:
            assert emulator.stdout is not None
            port = json.loads(emulator.stdout.readline())["port"]
            worker = _graspcamp(
                "worker", "start", "--head", head, "--node-ip", arm_host.ip, "--cpus", "1",
                "--station", "labarm", "--driver", "tcp-v1", "--driver-opt", f"port={port}", "--block",
                host=arm_host,
            )
            wait_for(lambda: len(live_nodes(head)) == 2, what="the station's node to join")
            probe = (
                "import json, time, ray\n"
                "from workers.stations import stations_overview\n"
                f"ray.init(address={head!r}, log_to_driver=False)\n"
                "for _ in range(120):\n"
                "    rows = [r for r in stations_overview() if r['station'] == 'labarm']\n"
                "    if rows and 'node_id' in rows[0] and 'unreachable' not in rows[0]['reason']: break\n"
                "    time.sleep(0.5)\n"
                "nodes = {n['NodeID']: n['NodeManagerAddress'] for n in ray.nodes() if n['Alive']}\n"
                "print(json.dumps({'row': rows[0] if rows else None, 'nodes': nodes}))\n"
            )
            got = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                                 timeout=120, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)})  # fmt: skip
            assert got.returncode == 0, got.stderr[-2000:]
            data = json.loads(got.stdout.strip().splitlines()[-1])
            row = data["row"]
            assert row is not None, "no agent for station labarm"
            # The agent sits on the station machine's node, and so reaches its robot there.
            assert data["nodes"][row["node_id"]] == arm_host.ip
            assert "unreachable" not in row["reason"], row
        finally:
            if worker is not None:
                _ctrl_c(worker)
            os.killpg(emulator.pid, signal.SIGTERM)
            emulator.wait(30)


def _free_port_in(low: int, high: int) -> int:
    import random
    import socket

    for port in random.Random(os.getpid()).sample(range(low, high), 200):
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                continue
            return port
    raise AssertionError("no free port")


def test_the_readmes_head_serves_on_a_port_in_rays_worker_range(tmp_path: Path) -> None:
    """`graspcamp serve --ray-head-port P --node-ip 127.0.0.1` with P in 10002-19999, as
    the README's lab section runs it, and a worker that joins it."""
    from tests.orchestrator.service_server import free_port

    ray_port, http_port = _free_port_in(10002, 19999), free_port()
    env = {**os.environ, "PYTHONPATH": str(ROOT), "GRASPCAMP_HOME": str(tmp_path / "home")}
    serve = subprocess.Popen(
        [sys.executable, "-m", "orchestrator.cli", "serve", "--port", str(http_port),
         "--ray-head-port", str(ray_port), "--ray-head-cpus", "0", "--node-ip", "127.0.0.1"],
        cwd=ROOT, env=env, text=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        start_new_session=True,
    )  # fmt: skip
    head = f"127.0.0.1:{ray_port}"
    worker = None
    try:
        wait_for(lambda: serve.poll() is None and _answers(http_port), what="graspcamp serve")
        worker = _graspcamp("worker", "start", "--head", head, "--node-ip", "127.0.0.1", "--cpus", "1",
                            "--block")  # fmt: skip
        wait_for(lambda: len(live_nodes(head)) == 2, what="the worker node to join")
    finally:
        if worker is not None:
            _ctrl_c(worker)
        os.killpg(serve.pid, signal.SIGTERM)
        _, err = serve.communicate(timeout=60)
    assert "is trying to use a port number" not in err, err[-2000:]


def _answers(port: int) -> bool:
    import urllib.error
    import urllib.request

    try:
        urllib.request.urlopen(f"http://127.0.0.1:{port}/health", timeout=2)
    except urllib.error.HTTPError:
        return True  # it answered (401/404 is an answer)
    except OSError:
        return False
    return True
