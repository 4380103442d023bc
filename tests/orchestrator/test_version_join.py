"""A worker node whose graspcamp or MuJoCo differs from the head's is refused at join."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from orchestrator.cluster import check_head_versions, node_labels
from orchestrator.errors import GraspcampError
from tests.orchestrator.service_server import free_port

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def head(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """A real Ray head with our version labels (stopped by signal: never `ray stop`)."""
    port = free_port()
    tmp = tmp_path_factory.mktemp("ray")
    cmd = [sys.executable, "-m", "ray.scripts.scripts", "start", "--head", f"--port={port}", "--block",
           "--num-cpus=0", "--include-dashboard=false", "--disable-usage-stats",
           f"--temp-dir={tmp}", "--labels", node_labels()]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)  # fmt: skip
    address = f"127.0.0.1:{port}"
    deadline = time.monotonic() + 90
    while True:
        try:
            check_head_versions(address, timeout_s=5)
            break
        except GraspcampError:
            if time.monotonic() > deadline or proc.poll() is not None:
                os.killpg(proc.pid, signal.SIGKILL)
                pytest.fail("the Ray head did not come up")
            time.sleep(1)
    yield address
    os.killpg(proc.pid, signal.SIGTERM)
    try:
        proc.wait(30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)


def test_same_versions_join(head: str) -> None:
    check_head_versions(head)  # no error


@pytest.mark.parametrize("package", ["mujoco", "graspcamp"])
def test_other_version_is_refused_naming_both(head: str, package: str, monkeypatch: pytest.MonkeyPatch) -> None:
    from workers.provenance import join_versions

    ours = join_versions()[package]
    monkeypatch.setenv("GRASPCAMP_FAKE_VERSIONS", json.dumps({package: "9.9.9"}))
    with pytest.raises(GraspcampError) as e:
        check_head_versions(head)
    assert f"{package} 9.9.9" in str(e.value) and f"{package} {ours}" in str(e.value)


def test_worker_start_refuses_before_joining(head: str) -> None:
    env = {**os.environ, "GRASPCAMP_FAKE_VERSIONS": json.dumps({"mujoco": "4.1.0"}),
           "PYTHONPATH": str(ROOT)}  # fmt: skip
    proc = subprocess.run(
        [sys.executable, "-m", "orchestrator.cli", "worker", "start", "--head", head],
        capture_output=True, text=True, env=env, timeout=120, cwd=ROOT,
    )
    assert proc.returncode != 0
    assert "mujoco 4.1.0" in proc.stderr and "does not join" in proc.stderr
    assert "Traceback" not in proc.stderr
