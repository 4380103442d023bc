"""The SQLite store: durability settings, exactly-once recording, retries, imports."""

from __future__ import annotations

import sqlite3
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest

from orchestrator.store.sqlite import (
    EXPORT_COLUMNS,
    CampaignBusyError,
    CampaignExistsError,
    DuplicateImportError,
    ImportRowError,
    RecordedResult,
    Store,
    UnknownCampaignError,
    UnknownTrialError,
)
from workers.contract import Outcome, TrainingJob, TrialResult, TrialSpec


def make_specs(campaign: str, n: int, *, policy: str = "noop", backend: str = "null") -> list[TrialSpec]:
    return [
        TrialSpec(
            key=f"{campaign}-{i:05d}", campaign=campaign, spec_hash="h", block="main", policy=policy,
            policy_type="noop-v1", object="navel_orange", index=i, seed=1000 + i, backend=backend,
            condition={"approach": "D1"} if i % 2 else {},
        )
        for i in range(n)
    ]


def done(key: str, *, success: bool = True, prehensile: float = 4.0, **extras: object) -> RecordedResult:
    outcome = Outcome(success, prehensile, 3.0, peak_force_n=1.5, extras=dict(extras))
    return RecordedResult(TrialResult(key, "done", outcome, node="n1", started_at=1.0, wall_s=0.5))


def errored(key: str) -> RecordedResult:
    return RecordedResult(TrialResult(key, "errored", error="RuntimeError: boom", traceback="Traceback...boom"))


@pytest.fixture
def store(tmp_path: Path) -> Iterator[Store]:
    with Store(tmp_path / "s.sqlite") as s:
        s.create_campaign("c1", spec_hash="h1", spec_yaml="name: c1\n", trials=make_specs("c1", 6), retries=1)
        yield s


def test_durability_settings(store: Store) -> None:
    with store.transaction() as conn:
        assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        assert conn.execute("PRAGMA synchronous").fetchone()[0] == 2  # FULL


def test_create_and_read_back(store: Store) -> None:
    record = store.campaign("c1")
    assert (record.spec_hash, record.state, record.total, record.retries) == ("h1", "queued", 6, 1)
    assert store.counts("c1") == {
        "campaign": "c1", "total": 6, "pending": 6, "running": 0, "done": 0, "errored": 0, "cancelled": 0,
    }  # fmt: skip
    rows = store.trial_rows("c1")
    assert [r["key"] for r in rows] == [f"c1-{i:05d}" for i in range(6)]
    assert set(rows[0]) == set(EXPORT_COLUMNS)
    assert rows[1]["condition"] == "approach=D1" and rows[0]["condition"] == "-"
    assert [s.key for s in store.unfinished_specs("c1")] == [r["key"] for r in rows]
    assert store.unfinished_specs("c1")[1].condition == {"approach": "D1"}
    with pytest.raises(CampaignExistsError):
        store.create_campaign("c1", spec_hash="h1", spec_yaml="", trials=[])


def test_unknown_names_suggest(store: Store) -> None:
    with pytest.raises(UnknownCampaignError, match="did you mean 'c1'"):
        store.campaign("c11")
    with pytest.raises(UnknownTrialError, match="matches several"):
        store.trial("c1-0000")
    assert store.trial("c1-00003")["key"] == "c1-00003"
    with pytest.raises(UnknownTrialError):
        store.trial("nope-nope")


def test_recording_is_exactly_once(store: Store) -> None:
    assert store.record_results([done("c1-00000", success=True, grasped_weight_g=12.5)], retries=1) == 1
    # a second, different result for the same key changes nothing
    assert store.record_results([done("c1-00000", success=False, prehensile=0.0)], retries=1) == 0
    assert store.record_results([errored("c1-00000")], retries=1) == 0
    t = store.trial("c1-00000")
    assert (t["state"], t["success"], t["prehensile_score"], t["attempts"]) == ("done", True, 4.0, 1)
    assert t["grasped_weight_g"] == 12.5 and t["extras"] == {"grasped_weight_g": 12.5}
    assert store.counts("c1")["done"] == 1


def test_errors_are_retried_then_errored(store: Store) -> None:
    store.record_results([errored("c1-00001")], retries=1)
    t = store.trial("c1-00001")
    assert (t["state"], t["attempts"], t["error"]) == ("pending", 1, "RuntimeError: boom")
    store.record_results([errored("c1-00001")], retries=1)
    t = store.trial("c1-00001")
    assert (t["state"], t["attempts"], t["traceback"]) == ("errored", 2, "Traceback...boom")
    assert t["success"] is None  # an error is never a failed grasp
    # a result that still arrives for an errored trial ran for real: it is recorded
    store.record_results([done("c1-00001")], retries=1)
    assert store.trial("c1-00001")["state"] == "done"


def test_interrupted_requeues_without_an_attempt(store: Store) -> None:
    store.mark_running(["c1-00002"])
    assert store.trial("c1-00002")["state"] == "running"
    lost = TrialResult("c1-00002", "interrupted", error="station lost")
    store.record_results([RecordedResult(lost)], retries=0)
    t = store.trial("c1-00002")
    assert (t["state"], t["attempts"], t["error"]) == ("pending", 0, "station lost")


def test_transaction_rolls_back_everything(store: Store) -> None:
    with pytest.raises(RuntimeError), store.transaction():
        store.record_results([done("c1-00003")], retries=0)
        store.mark_running(["c1-00004"])
        raise RuntimeError("crash inside the group commit")
    assert store.counts("c1")["done"] == 0 and store.counts("c1")["running"] == 0


def test_cancel_and_reopen(store: Store) -> None:
    store.record_results([done("c1-00000")], retries=0)
    store.mark_running(["c1-00001"])
    assert store.cancel_campaign("c1") == 5
    assert store.campaign("c1").state == "cancelled"
    assert store.reopen("c1") == 5
    c = store.counts("c1")
    assert (c["pending"], c["done"], c["cancelled"]) == (5, 1, 0)


def test_runner_lease(store: Store) -> None:
    store.claim_runner("c1", "hostA:1")
    with pytest.raises(CampaignBusyError, match="hostA:1"):
        store.claim_runner("c1", "hostB:2")
    store.release_runner("c1", "hostA:1")
    store.claim_runner("c1", "hostB:2")


def test_jobs_are_shared_between_campaigns(store: Store) -> None:
    job = TrainingJob("fit-abc", "fit", "navel_orange", "svr-v1", {"x": 1}, ("demo-1",), 3)
    store.create_campaign("c2", spec_hash="h", spec_yaml="", trials=make_specs("c2", 1), jobs=[job])
    store.create_campaign("c3", spec_hash="h", spec_yaml="", trials=make_specs("c3", 1), jobs=[job])
    store.set_job_state("fit-abc", "done")
    assert [j["state"] for j in store.jobs("c2")] == [j["state"] for j in store.jobs("c3")] == ["done"]


def test_concurrent_writers_from_threads(store: Store) -> None:
    errors: list[BaseException] = []

    def write(i: int) -> None:
        try:
            store.record_results([done(f"c1-{i:05d}")], retries=0)
            store.add_event("c1", "test", f"thread {i}")
        except BaseException as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=write, args=(i,)) for i in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert store.counts("c1")["done"] == 6
    assert len(store.events("c1")) == 6


def test_second_process_sees_commits(store: Store) -> None:
    store.record_results([done("c1-00000")], retries=0)
    raw = sqlite3.connect(store.path)
    assert raw.execute("SELECT state FROM trials WHERE key = 'c1-00000'").fetchone() == ("done",)
    raw.close()


IMPORT_ROWS = [
    {"key": "c1-00000", "policy": "noop", "object": "navel_orange", "success": "true",
     "prehensile_score": "4", "quality_score": "3.5", "extras": '{"note": "by hand"}'},
    {"key": "lab-1", "policy": "teleop", "object": "plum_tomato", "success": "0", "seed": "5",
     "state": "done", "prehensile_score": ""},
]  # fmt: skip


def test_import_fills_and_appends(store: Store) -> None:
    assert store.import_trials("c1", IMPORT_ROWS, "digest-1") == 2
    a = store.trial("c1-00000")
    assert (a["state"], a["success"], a["quality_score"], a["extras"]) == ("done", True, 3.5, {"note": "by hand"})
    b = store.trial("lab-1")
    assert (b["campaign"], b["success"], b["seed"], b["prehensile_score"]) == ("c1", False, 5, None)
    assert store.campaign("c1").total == 7
    with pytest.raises(DuplicateImportError):
        store.import_trials("c1", IMPORT_ROWS, "digest-1")


def test_import_is_all_or_nothing(store: Store) -> None:
    bad = [*IMPORT_ROWS, {"key": "lab-2", "policy": "p", "object": "o", "success": "maybe"}]
    with pytest.raises(ImportRowError, match="row 3, column 'success'"):
        store.import_trials("c1", bad, "digest-2")
    assert store.counts("c1")["done"] == 0 and store.campaign("c1").total == 6
    with pytest.raises(ImportRowError, match="belongs to campaign 'c1'"):
        store.import_trials("other", IMPORT_ROWS, "digest-3")
    assert store.find_campaign("other") is None  # the failed import created nothing
    store.import_trials("c1", IMPORT_ROWS[:1], "digest-4")
    with pytest.raises(ImportRowError, match="already done"):
        store.import_trials("c1", IMPORT_ROWS[:1], "digest-5")


def test_import_creates_an_imported_campaign(tmp_path: Path) -> None:
    with Store(tmp_path / "x.sqlite") as s:
        s.import_trials("from-csv", IMPORT_ROWS, "d")
        assert s.campaign("from-csv").state == "imported"
        assert [r["key"] for r in s.trial_rows("from-csv")] == ["c1-00000", "lab-1"]


def test_trials_streamed_from_a_generator_keep_their_own_mappings() -> None:
    """A trial's mappings are encoded once per object; a dead trial's mapping id, reused
    by the next trial's, must not read back the dead one's JSON (the row memo keeps it alive)."""
    import json
    from typing import Any

    from orchestrator.store.rows import spec_json

    def trials() -> Iterator[TrialSpec]:
        for i in range(300):  # fresh dicts each time: CPython reuses the freed ones' ids
            yield TrialSpec(key=f"k{i}", campaign="c", spec_hash="h", block="b", policy="p", policy_type="noop-v1",
                            object="o", index=i, seed=i, policy_params={"i": i}, object_overrides={})

    memo: dict[int, tuple[Any, str]] = {}
    for i, t in enumerate(trials()):
        row = json.loads(spec_json(t, memo))
        assert row["policy_params"] == {"i": i} and row["object_overrides"] == {}
