"""The execution commands end to end: export, trial show/path, list, watch, cancel, worker list, Ctrl-C."""

from __future__ import annotations

import csv
import json
import signal
import sqlite3
import time
from pathlib import Path

import pytest

from orchestrator.store.sqlite import EXPORT_COLUMNS, Store
from tests.conftest import TEST_STATION
from tests.orchestrator.test_resume import cli, counts, spawn_run, write_spec

pytestmark = pytest.mark.usefixtures("ray_local")


@pytest.fixture
def logged_campaign(graspcamp_home: Path, tmp_path: Path) -> str:
    spec = write_spec(tmp_path / "l.yaml", name="logged", trials=2, backend="test-logged")
    assert cli("run", str(spec), "-q", "--no-report") == 0
    return "logged"


def test_export_csv_and_parquet(logged_campaign: str, tmp_path: Path) -> None:
    import pyarrow.parquet as pq

    assert cli("results", "export", logged_campaign, "--format", "csv", "-o", str(tmp_path / "t.csv")) == 0
    with open(tmp_path / "t.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 8 and tuple(rows[0]) == EXPORT_COLUMNS
    with Store() as store:
        stored = store.trial_rows(logged_campaign)
    assert [r["key"] for r in rows] == [r["key"] for r in stored]
    assert [r["success"] for r in rows] == [("true" if r["success"] else "false") for r in stored]
    # the CSV goes back in through the store's import unchanged
    with Store(tmp_path / "other.sqlite") as other:
        assert other.import_trials("copy", rows, "csv-digest") == 8
        assert [r["success"] for r in other.trial_rows("copy")] == [r["success"] for r in stored]

    assert cli("results", "export", logged_campaign, "--format", "parquet", "-o", str(tmp_path / "t.parquet")) == 0
    table = pq.read_table(tmp_path / "t.parquet")
    assert table.column_names == list(EXPORT_COLUMNS)
    assert table.column("prehensile_score").to_pylist() == [r["prehensile_score"] for r in stored]
    assert cli("results", "export", logged_campaign, "--format", "xlsx", "-o", str(tmp_path / "t.x")) == 2
    assert not (tmp_path / "t.x").exists()


def test_trial_show_and_path(logged_campaign: str, capsys: pytest.CaptureFixture[str]) -> None:
    with Store() as store:
        key = store.trial_rows(logged_campaign)[0]["key"]
    capsys.readouterr()
    assert cli("trial", "path", key[:10]) == 0
    path = Path(capsys.readouterr().out.strip())
    assert path.is_file() and path.name == f"{key}.mcap"
    assert cli("trial", "show", key, "--format", "json") == 0
    info = json.loads(capsys.readouterr().out)
    assert info["record"]["key"] == key and info["record"]["state"] == "done"
    assert info["log"]["metadata"]["key"] == key and info["log"]["channels"]["/hand/state"] > 0
    assert cli("trial", "show", key) == 0
    out = capsys.readouterr().out
    assert "/hand/state" in out and "prehensile_score" in out


def test_list_watch_cancel_resume(
    logged_campaign: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    capsys.readouterr()
    assert cli("list", "--format", "json") == 0
    [row] = json.loads(capsys.readouterr().out)
    assert (row["campaign"], row["state"], row["done"], row["total"]) == ("logged", "done", 8, 8)
    assert cli("watch", "logged") == 0  # a finished campaign: one frame, then it returns
    assert "8/8" in capsys.readouterr().err

    # a campaign that never ran: cancel it, then resume undoes the cancel
    spec = write_spec(tmp_path / "c.yaml", name="cancel-me", trials=3)
    with Store() as store:
        from orchestrator.run.prepare import prepare_campaign

        prepare_campaign(store, spec)
    assert cli("cancel", "cancel-me") == 0
    assert "12 unfinished trials cancelled" in capsys.readouterr().err
    assert cli("status", "cancel-me", "--format", "json") == 0
    assert json.loads(capsys.readouterr().out)["cancelled"] == 12
    assert cli("resume", "cancel-me", "-q", "--no-report") == 0
    with Store() as store:
        assert store.counts("cancel-me")["done"] == 12


def test_worker_list_shows_the_station(capsys: pytest.CaptureFixture[str]) -> None:
    import ray

    assert cli("worker", "list", "--ray-address", ray.get_runtime_context().gcs_address, "--format", "json") == 0
    nodes = json.loads(capsys.readouterr().out)
    assert any(n["alive"] and TEST_STATION in n["stations"] and n["cpus"] >= 1 for n in nodes)


def test_worker_start_refuses_bad_input(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli("worker", "start", "--head", "nohost") == 2
    assert "is not HOST:PORT" in capsys.readouterr().err
    assert cli("worker", "start", "--head", "127.0.0.1:6379", "--station", "bad name!") == 2
    assert "not a valid station name" in capsys.readouterr().err
    assert cli("worker", "start", "--head", "127.0.0.1:6379", "--driver", "tcp-v1") == 2
    assert "--driver needs --station" in capsys.readouterr().err


def test_ctrl_c_once_finishes_in_flight_and_exits_resumable(graspcamp_home: Path, tmp_path: Path) -> None:
    spec = write_spec(tmp_path / "i.yaml", name="interrupted", trials=100, backend="test-logged", sleep=0.02)
    proc = spawn_run(spec, graspcamp_home, text=True)
    db = graspcamp_home / "graspcamp.sqlite"
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and counts(db, "interrupted").get("done", 0) < 10:
            assert proc.poll() is None, proc.stderr.read() if proc.stderr else ""
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "finishing the trials in flight" in err and "graspcamp resume interrupted" in err
    with sqlite3.connect(db) as conn:
        state = conn.execute("SELECT state FROM campaigns WHERE name = 'interrupted'").fetchone()[0]
    after = counts(db, "interrupted")
    assert state == "stopped" and "running" not in after and 0 < after["done"] < 400
    assert cli("resume", "interrupted", "-q", "--no-report") == 0
    with Store() as store:
        c = store.counts("interrupted")
        assert c["done"] == c["total"] == 400
        assert {r["attempts"] for r in store.trial_rows("interrupted")} == {1}


def test_run_of_a_bad_spec_writes_nothing(
    graspcamp_home: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: broken\nseed: 1\nblocks: [\n")
    assert cli("run", str(bad)) == 2
    assert f"{bad}:" in capsys.readouterr().err
    assert not graspcamp_home.exists()  # no store, no campaign directory


def test_a_local_ray_that_times_out_starting_is_one_clear_line(
    graspcamp_home: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ray's own start-up timeout (a bare Exception, seen on an overloaded machine) cannot be
    provoked on demand, so ray.init raises it here; the rest is the real CLI."""
    import ray

    def slow_start(*args: object, **kwargs: object) -> None:
        raise Exception("The current node timed out during startup. This could happen because ...")

    monkeypatch.setattr(ray, "is_initialized", lambda: False)
    monkeypatch.setattr(ray, "init", slow_start)
    spec = write_spec(tmp_path / "t.yaml", name="slowray", trials=1)
    assert cli("run", str(spec), "-q", "--no-report") == 1  # a runtime failure, not bad input
    err = capsys.readouterr().err
    assert "the local Ray did not start" in err and "Traceback" not in err
