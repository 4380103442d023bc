"""The scheduler on the session's real Ray: batching, errors, MCAP, stops, cancel, stations."""

from __future__ import annotations

import itertools
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import pytest

from orchestrator.run.scheduler import RunSummary, StopSignal, run_campaign
from orchestrator.store.sqlite import Store
from tests.conftest import TEST_STATION
from workers.contract import TrainingJob, TrialSpec
from workers.mcap_log import read_summary

pytestmark = pytest.mark.usefixtures("ray_local")


def specs(
    campaign: str,
    n: int,
    *,
    policy: str = "noop",
    policy_type: str = "noop-v1",
    backend: str = "null",
    params: dict[str, Any] | None = None,
    training_key: str | None = None,
    start: int = 0,
) -> list[TrialSpec]:
    return [
        TrialSpec(
            key=f"{campaign}-{policy}-{i:06d}", campaign=campaign, spec_hash="h", block="main",
            policy=policy, policy_type=policy_type, object="navel_orange", index=i, seed=7 * i + 1,
            backend=backend, policy_params=dict(params or {}), training_key=training_key,
            success={"min_prehensile": 3.0},
        )
        for i in range(start, start + n)
    ]


@pytest.fixture
def store(graspcamp_home: Path) -> Iterator[Store]:
    with Store() as s:
        yield s


def create(store: Store, name: str, trials: Sequence[TrialSpec], *, retries: int = 0,
           jobs: Sequence[TrainingJob] = ()) -> None:  # fmt: skip
    store.create_campaign(name, spec_hash="h", spec_yaml="", trials=trials, jobs=jobs, retries=retries)


def assert_settled(store: Store, name: str) -> dict[str, Any]:
    """Every trial is pending, done, errored or cancelled (never running after a run)."""
    counts = store.counts(name)
    assert counts["running"] == 0
    assert sum(counts[s] for s in ("pending", "done", "errored", "cancelled")) == counts["total"]
    return counts


def test_null_campaign_runs_every_trial_once(store: Store) -> None:
    create(store, "many", specs("many", 3000))
    snapshots: list[dict[str, Any]] = []
    summary = run_campaign(store, "many", on_progress=snapshots.append)
    assert summary.state == "done" and summary.recorded == 3000
    assert assert_settled(store, "many")["done"] == 3000
    rows = store.trial_rows("many")
    assert len({r["key"] for r in rows}) == 3000 and {r["attempts"] for r in rows} == {1}
    # outcomes come from the null backend's seed-derived scores, not from the scheduler
    assert {r["prehensile_score"] for r in rows} == {0.0, 1.0, 2.0, 3.0, 4.0}
    last = snapshots[-1]
    assert (last["done"], last["total"], last["state"]) == (3000, 3000, "done")
    [noop] = last["policies"]
    assert noop["successes"] == sum(bool(r["success"]) for r in rows)
    assert store.campaign("many").state == "done"


def test_policy_that_raises_is_errored_and_the_campaign_goes_on(store: Store) -> None:
    good = specs("mixed", 30)
    bad = specs("mixed", 4, policy="broken", policy_type="test-raise-v1", params={"why": "test"})
    create(store, "mixed", good + bad, retries=1)
    summary = run_campaign(store, "mixed")
    assert summary.state == "done"
    counts = assert_settled(store, "mixed")
    assert (counts["done"], counts["errored"]) == (30, 4)
    for s in bad:
        t = store.trial(s.key)
        assert (t["state"], t["attempts"], t["success"]) == ("errored", 2, None)
        assert "RuntimeError: test-raise-v1 refuses to build (test)" in t["error"]
        assert "Traceback (most recent call last)" in t["traceback"]


def test_every_done_trial_has_a_durable_readable_mcap(store: Store) -> None:
    create(store, "logged", specs("logged", 12, backend="test-logged", params={"sleep_s": 0.01}))
    run_campaign(store, "logged")
    for row in store.trial_rows("logged"):
        t = store.trial(row["key"])
        summary = read_summary(t["mcap_path"])
        assert summary["metadata"]["key"] == row["key"]
        assert summary["outcome"]["prehensile_score"] == row["prehensile_score"]
        assert summary["channels"]["/hand/state"] > 0
    trials_dir = store.path.parent / "logged" / "trials"
    assert sorted(p.name for p in trials_dir.iterdir()) == sorted(f"{s.key}.mcap" for s in specs("logged", 12))


def _stop_when_started(stop: StopSignal, *, immediate: bool) -> Any:
    def on_progress(p: dict[str, Any]) -> None:
        if p["done"] >= 4:
            stop.set_immediate() if immediate else stop.set()

    return on_progress


@pytest.mark.parametrize("immediate", [False, True], ids=["graceful", "immediate"])
def test_stop_leaves_a_resumable_campaign(store: Store, immediate: bool) -> None:
    name = f"stop-{immediate}"
    create(store, name, specs(name, 120, policy_type="test-sleep-v1", params={"sleep_s": 0.02}))
    stop = StopSignal()
    first = run_campaign(store, name, on_progress=_stop_when_started(stop, immediate=immediate), stop=stop)
    assert first.state == "stopped"
    counts = assert_settled(store, name)
    assert 0 < counts["done"] < 120 and counts["pending"] == 120 - counts["done"]
    second = run_campaign(store, name)
    assert second.state == "done" and second.recorded == counts["pending"]
    rows = store.trial_rows(name)
    assert all(r["state"] == "done" and r["attempts"] == 1 for r in rows)


def test_cancel_from_another_thread_stops_the_run(store: Store) -> None:
    create(store, "cancelme", specs("cancelme", 200, policy_type="test-sleep-v1", params={"sleep_s": 0.02}))

    def cancel_soon(p: dict[str, Any]) -> None:
        if p["done"] >= 4 and p["state"] != "cancelled":
            with Store(store.path) as other:  # as `graspcamp cancel` would, from its own connection
                other.cancel_campaign("cancelme")

    summary = run_campaign(store, "cancelme", on_progress=cancel_soon)
    assert summary.state == "cancelled"
    counts = assert_settled(store, "cancelme")
    assert counts["cancelled"] > 0 and counts["pending"] == 0
    assert store.campaign("cancelme").state == "cancelled"


@pytest.fixture
def stations_ready(monkeypatch: pytest.MonkeyPatch) -> None:
    """The test station has no operator: its readiness check says ready."""
    monkeypatch.setattr("orchestrator.run.stations_gate._load_station_ready", lambda: lambda name: (True, ""))


@pytest.mark.usefixtures("stations_ready")
def test_two_campaigns_sharing_a_station_never_overlap(store: Store, tmp_path: Path) -> None:
    backend = f"station:{TEST_STATION}"
    lose = str(tmp_path / "lost-once")
    for name in ("arm-a", "arm-b"):
        trials = specs(name, 5, backend=backend, params={"test_station_s": 0.05})
        if name == "arm-a":  # its first trial loses the station once: re-queued, not counted
            trials[0] = specs(name, 1, backend=backend, params={"test_station_s": 0.05, "test_lose_once": lose})[0]
        create(store, name, trials)
    summaries: dict[str, RunSummary] = {}

    def run(name: str) -> None:
        with Store(store.path) as own:
            summaries[name] = run_campaign(own, name)

    threads = [threading.Thread(target=run, args=(n,)) for n in ("arm-a", "arm-b")]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=120)
    assert {s.state for s in summaries.values()} == {"done"}
    intervals = []
    for name in ("arm-a", "arm-b"):
        assert assert_settled(store, name)["done"] == 5
        for row in store.trial_rows(name):
            t = store.trial(row["key"])
            assert t["attempts"] == 1
            intervals.append((t["started_at"], t["started_at"] + t["wall_s"], name))
    intervals.sort()
    assert {n for *_, n in intervals} == {"arm-a", "arm-b"}
    for (_, end, _), (start, _, _) in itertools.pairwise(intervals):
        assert start >= end, "two station trials overlapped"
    assert Path(lose).exists()
    assert store.trial(specs("arm-a", 1)[0].key)["error"] is None  # the lost try left no error on the done trial


def test_station_without_a_node_is_held_with_a_reason(store: Store) -> None:
    create(store, "held", specs("held", 2, backend="station:nowhere", params={"test_station_s": 0.0}))
    stop = StopSignal()
    notes: list[str | None] = []

    def watch(p: dict[str, Any]) -> None:
        notes.append(p["note"])
        if p["note"]:
            stop.set()

    summary = run_campaign(store, "held", on_progress=watch, stop=stop)
    assert summary.state == "stopped"
    assert any(n and "no worker node offers it" in n and "--station nowhere" in n for n in notes)
    assert assert_settled(store, "held")["pending"] == 2


def test_failed_training_job_errors_only_the_trials_that_need_it(store: Store) -> None:
    job = TrainingJob("job-bogus-1", "bogus", "navel_orange", "noop-v1", {}, (), 1)
    needs = specs("train", 3, policy="fitted", training_key=job.key)
    free = specs("train", 5)
    create(store, "train", needs + free, jobs=[job])
    summary = run_campaign(store, "train")
    assert summary.state == "done"
    counts = assert_settled(store, "train")
    assert (counts["done"], counts["errored"]) == (5, 3)
    for s in needs:
        assert "training job job-bogus-1 (bogus) failed" in store.trial(s.key)["error"]
    [job_row] = store.jobs("train")
    assert job_row["state"] == "errored" and "unknown kind" in job_row["error"]


def test_done_campaign_finishes_without_work(store: Store) -> None:
    create(store, "twice", specs("twice", 10))
    run_campaign(store, "twice")
    again = run_campaign(store, "twice")
    assert again.state == "done" and again.recorded == 0
    assert store.counts("twice")["done"] == 10


def test_a_store_kept_elsewhere_keeps_all_its_state_beside_it(tmp_path: Path, graspcamp_home: Path) -> None:
    """MCAP logs, artifacts, TensorBoard runs and the report of a run on a store opened at
    a non-default path all land under that store's directory, none under $GRASPCAMP_HOME."""
    from orchestrator.reporting import write_campaign_reports
    from orchestrator.run.prepare import prepare_campaign

    spec = tmp_path / "beside.yaml"
    spec.write_text(
        "name: beside\nseed: 3\nbackend: test-logged\nobjects: [navel_orange]\n"
        "policies:\n  toy: {type: test-rl-v1, train: {objects: [navel_orange],"
        " params: {total_timesteps: 20, checkpoint_every: 10}}}\n  calm: {type: noop-v1}\n"
        "blocks: [{name: main, policies: [toy, calm], trials: 2}]\n"
    )
    root = tmp_path / "lab" / "state"
    with Store(root / "lab.sqlite") as store:
        assert store.layout.root == root and store.layout.store == store.path
        prepare_campaign(store, spec_path=spec)
        assert run_campaign(store, "beside").state == "done"
        write_campaign_reports(store, "beside", store.layout.campaign_dir("beside"))
        paths = [store.resolve(r["mcap_path"]) for r in map(store.trial, (r["key"] for r in store.trial_rows("beside")))]
    assert not graspcamp_home.exists()
    written = {p.relative_to(root).parts[:2] for p in root.rglob("*") if p.is_file()}
    assert {("beside", "trials"), ("beside", "tensorboard"), ("beside", "report.md")} <= written
    assert any(part[0] == "artifacts" for part in written)
    assert all(p.is_file() and p.is_relative_to(root) for p in paths) and len(paths) == 4
    outside = [p for p in tmp_path.rglob("*") if p.is_file() and not p.is_relative_to(root) and p != spec]
    assert outside == []
