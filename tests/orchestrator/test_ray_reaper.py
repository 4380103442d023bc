"""The Ray processes a ``graspcamp serve`` started are all gone after it stops: SIGTERM or kill -9.

Before ``orchestrator.run.ray_reaper``, ``ray::DashboardAgent`` and
``ray::RuntimeEnvAgent`` outlived both (3 of 3 in the probe of issue 20).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import httpx
import pytest

from orchestrator.run.ray_reaper import _is_ray, descendants, start_time
from tests.orchestrator.service_server import free_port, wait_for

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc"),
]


def _alive(targets: list[tuple[int, int | None]]) -> list[int]:
    return [pid for pid, started in targets if start_time(pid) == started]


def _healthy(port: int) -> bool:
    try:
        return httpx.get(f"http://127.0.0.1:{port}/health", timeout=2).status_code == 200
    except httpx.HTTPError:
        return False


@pytest.mark.parametrize("how", [signal.SIGTERM, signal.SIGKILL])
def test_no_ray_process_outlives_a_stopped_serve(tmp_path: Path, how: signal.Signals) -> None:
    env = {**os.environ, "GRASPCAMP_HOME": str(tmp_path / "home"), "RAY_ADDRESS": ""}
    port = free_port()
    log = tmp_path / "serve.log"
    with open(log, "wb") as out:
        proc = subprocess.Popen(
            [sys.executable, "-m", "orchestrator.cli", "serve", "--port", str(port), "--max-running", "1"],
            env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True,
        )  # fmt: skip
    try:
        wait_for(lambda: _healthy(port) or proc.poll() is not None, 120, "the server to answer /health")
        assert proc.poll() is None, log.read_text()
        # Ray's agents start after ray.init returns; wait until they are there.
        names = lambda: {Path(f"/proc/{p}/cmdline").read_bytes().split(b"\0")[0] for p in descendants(proc.pid)}  # noqa: E731
        wait_for(lambda: {b"ray::DashboardAgent", b"ray::RuntimeEnvAgent"} <= names(), 60, "Ray's agents")
        targets = [(p, start_time(p)) for p in descendants(proc.pid) if _is_ray(p)]
        assert len(targets) >= 4  # gcs_server, raylet, the two agents (and more)
        proc.send_signal(how)
        proc.wait(60)
        wait_for(lambda: not _alive(targets), 60, f"every Ray process gone, still: {_alive(targets)}")
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(30)
