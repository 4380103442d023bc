"""A worker node whose graspcamp or MuJoCo differs from the head's is refused at join."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from orchestrator.errors import GraspcampError
from orchestrator.run.cluster import check_head_versions
from tests.orchestrator.ray_head import ray_head

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def head(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    with ray_head() as address:
        yield address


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
