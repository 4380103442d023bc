"""Versioned store migrations, reads without the write lock, and --retry-errored."""

from __future__ import annotations

import shutil
import sqlite3
import threading
from pathlib import Path

import pytest

from orchestrator.run.scheduler import run_campaign
from orchestrator.service.auth import authenticate, list_tokens
from orchestrator.service.queue import managed_campaigns
from orchestrator.store.migrations import SCHEMA_VERSION, stored_version
from orchestrator.store.sqlite import Store, StoreError
from tests.orchestrator.test_scheduler import create, specs

FIXTURE = Path(__file__).parent / "fixtures" / "store_v1.sqlite"  # made by the first release


def test_a_first_release_store_opens_migrated_with_everything_kept(tmp_path: Path) -> None:
    path = tmp_path / "store.sqlite"
    shutil.copy(FIXTURE, path)
    with sqlite3.connect(path) as raw:
        assert stored_version(raw) == 1 and raw.execute("PRAGMA user_version").fetchone()[0] == 0
    with Store(path) as store:
        counts = store.counts("release")
        assert {k: counts[k] for k in ("total", "pending", "done", "errored")} == {
            "total": 6, "pending": 2, "done": 3, "errored": 1,
        }
        assert [t["name"] for t in list_tokens(store)] == ["alice"]
        assert managed_campaigns(store) == {"release"}
        assert store.trial("rel-003")["error"] == "RuntimeError: unstable"
    with sqlite3.connect(path) as raw:
        assert raw.execute("PRAGMA user_version").fetchone()[0] == SCHEMA_VERSION
    with Store(path) as store:  # opening again migrates nothing and loses nothing
        assert store.counts("release")["total"] == 6


def test_a_store_from_a_newer_release_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "store.sqlite"
    Store(path).close()
    with sqlite3.connect(path) as raw:
        raw.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
    with pytest.raises(StoreError, match=f"schema {SCHEMA_VERSION + 1}.*newer release"):
        Store(path)


def test_reads_do_not_wait_for_a_writer(tmp_path: Path) -> None:
    path = tmp_path / "store.sqlite"
    with Store(path) as writer, Store(path, timeout_s=0.2) as reader:
        from orchestrator.service.auth import create_token

        token = create_token(writer, "bob")
        held, release = threading.Event(), threading.Event()

        def hold_the_write_lock() -> None:
            with writer.transaction():
                held.set()
                release.wait(10)

        t = threading.Thread(target=hold_the_write_lock)
        t.start()
        held.wait(10)
        try:  # with the lock held elsewhere, a write would time out after 0.2 s; reads go on
            assert authenticate(reader, token) is not None
            assert [r["name"] for r in list_tokens(reader)] == ["bob"]
            assert managed_campaigns(reader) == set()
        finally:
            release.set()
            t.join()


@pytest.mark.usefixtures("ray_local")
def test_retry_errored_reruns_each_errored_trial_once_keeping_its_history(
    graspcamp_home: Path, tmp_path: Path
) -> None:
    fixed = tmp_path / "fixed"
    with Store() as store:
        bad = specs("fixme", 3, policy="broken", policy_type="test-raise-v1",
                    params={"why": "bug 7", "fixed_by": str(fixed)})  # fmt: skip
        create(store, "fixme", specs("fixme", 5) + bad, retries=0)
        run_campaign(store, "fixme")
        assert store.counts("fixme")["errored"] == 3
        done_before = {r["key"]: r for r in store.trial_rows("fixme") if r["state"] == "done"}

        fixed.touch()  # the fix
        assert store.retry_errored("fixme") == 3
        assert store.retry_errored("fixme") == 0  # nothing errored any more: idempotent
        summary = run_campaign(store, "fixme")
        assert summary.state == "done" and summary.recorded == 3
        rows = {r["key"]: r for r in store.trial_rows("fixme")}
        assert all(r["state"] == "done" for r in rows.values())
        for key, before in done_before.items():  # the trials that were done did not run again
            assert rows[key] == before
        for s in bad:
            assert store.trial(s.key)["attempts"] == 1
            (history,) = store.trial_errors(s.key)
            assert "bug 7" in history["error"] and history["attempts"] == 1
