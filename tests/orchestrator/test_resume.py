"""Crash and resume through the real CLI: kill -9 mid-campaign, changed specs, --as."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from orchestrator.cli.main import main
from orchestrator.store.sqlite import Store
from tests.conftest import ROOT
from tests.orchestrator.ray_plugins import job_config_env
from workers.mcap_log import read_summary

pytestmark = pytest.mark.usefixtures("ray_local")

SPEC = """\
name: {name}
seed: 11
backend: {backend}
objects: [navel_orange, plum_tomato]
policies:
  calm: {{type: noop-v1, params: {{sleep_s: {sleep}}}}}
  other: {{type: noop-v1}}
blocks:
  - name: main
    policies: [calm, other]
    trials: {trials}
"""


def write_spec(path: Path, *, name: str, trials: int, backend: str = '"null"', sleep: float = 0.0) -> Path:
    path.write_text(SPEC.format(name=name, trials=trials, backend=backend, sleep=sleep))
    return path


def cli(*args: str) -> int:
    with pytest.raises(SystemExit) as e:
        main(list(args))
    return int(e.value.code or 0)


def counts(db: Path, campaign: str) -> dict[str, int]:
    """Trial counts by state, read as another process would (0 while the store is being made)."""
    if not db.exists():
        return {}
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as conn:
            rows = conn.execute(
                "SELECT state, COUNT(*) FROM trials WHERE campaign = ? GROUP BY state", (campaign,)
            ).fetchall()
    except sqlite3.OperationalError:  # schema not created yet
        return {}
    return dict(rows)


def spawn_run(spec: Path, home: Path, **popen: Any) -> subprocess.Popen[Any]:
    """``graspcamp run SPEC`` in its own process (with the test plugins), on the session's Ray."""
    import ray

    code = (
        "from tests.orchestrator.ray_plugins import register; register(); "
        "from orchestrator.cli.main import main; import sys; main(sys.argv[1:])"
    )
    env = {**os.environ, **job_config_env(), "GRASPCAMP_HOME": str(home)}
    address = ray.get_runtime_context().gcs_address
    return subprocess.Popen(
        [sys.executable, "-c", code, "run", str(spec), "-q", "--no-report", "--ray-address", address],
        cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, **popen,
    )  # fmt: skip


def test_kill_9_mid_campaign_then_resume(graspcamp_home: Path, tmp_path: Path) -> None:
    spec = write_spec(tmp_path / "crash.yaml", name="crash", trials=60, backend="test-logged", sleep=0.03)
    proc = spawn_run(spec, graspcamp_home, start_new_session=True)
    db = graspcamp_home / "graspcamp.sqlite"
    deadline = time.monotonic() + 90
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if counts(db, "crash").get("done", 0) >= 20:
                break
            time.sleep(0.05)
        assert proc.poll() is None, f"the run ended before it could be killed: {proc.stderr.read()!r}"  # type: ignore[union-attr]
        os.killpg(proc.pid, signal.SIGKILL)  # the whole process group of `graspcamp run`
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    after_crash = counts(db, "crash")
    assert set(after_crash) <= {"pending", "running", "done"}
    assert 20 <= after_crash["done"] < 240

    with Store() as store:  # what the crash left: every done trial already has its durable log
        for row in store.trial_rows("crash", states=["done"]):
            assert read_summary(store.trial(row["key"])["mcap_path"])["metadata"]["key"] == row["key"]

    assert cli("resume", "crash", "-q", "--no-report") == 0
    with Store() as store:
        c = store.counts("crash")
        assert c["done"] == c["total"] == 240
        rows = store.trial_rows("crash")
        keys = [r["key"] for r in rows]
        assert len(set(keys)) == len(keys) == 240
        for row in rows:
            t = store.trial(row["key"])
            summary = read_summary(t["mcap_path"])
            assert summary["metadata"]["key"] == row["key"]
            assert summary["outcome"]["success"] == row["success"]
    trials_dir = graspcamp_home / "crash" / "trials"
    assert sorted(p.name for p in trials_dir.iterdir()) == sorted(f"{k}.mcap" for k in keys)


def test_run_again_continues_changed_spec_is_refused_unless_renamed(
    graspcamp_home: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = write_spec(tmp_path / "a.yaml", name="again", trials=5)
    assert cli("run", str(spec), "-q", "--no-report") == 0
    assert cli("run", str(spec), "-q", "--no-report") == 0
    err = capsys.readouterr().err
    assert "exists with the same spec: continuing (20/20 done)" in err

    changed = write_spec(tmp_path / "b.yaml", name="again", trials=7)
    assert cli("run", str(changed), "-q", "--no-report") == 2
    err = capsys.readouterr().err
    assert "blocks[0].trials: 5 -> 7" in err
    assert "already exists with a different spec" in err and "--as NEW_NAME" in err
    assert "Traceback" not in err

    assert cli("run", str(changed), "--as", "again-7", "-q", "--no-report") == 0
    with Store() as store:
        assert store.counts("again")["total"] == 20
        assert store.counts("again-7")["done"] == 28
        old = {r["key"] for r in store.trial_rows("again")}
        new = {r["key"] for r in store.trial_rows("again-7")}
        assert not old & new


def test_status_json_has_exactly_the_documented_keys(
    graspcamp_home: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import json

    assert cli("run", str(write_spec(tmp_path / "s.yaml", name="stat", trials=3)), "-q", "--no-report") == 0
    capsys.readouterr()
    assert cli("status", "stat", "--format", "json") == 0
    data = json.loads(capsys.readouterr().out)
    # `state` and `note` as in the server's summary (the same command with --server).
    assert data == {"campaign": "stat", "state": "done", "total": 12, "pending": 0, "running": 0,
                    "done": 12, "errored": 0, "cancelled": 0, "note": None, "waiting": [],
                    "training": []}  # fmt: skip
    assert cli("status", "--format", "json") == 0
    assert [d["campaign"] for d in json.loads(capsys.readouterr().out)] == ["stat"]
    assert cli("status", "stta") == 2
    assert "did you mean 'stat'" in capsys.readouterr().err
