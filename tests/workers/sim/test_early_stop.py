"""A decided trial stops early with exactly the outcome of its full-length run.

Every policy family of seed 000 (the teleoperator with and without feedback, the
SVRs, Misimi et al., the impedance controllers, noop) runs the same seeds twice,
once with ``early_stop`` and once without, in the real MuJoCo scene; the outcome
dicts must be equal, field for field, and the MCAP of a stopped trial says where
and why it stopped. Demonstrations and fits are tiny (the outcome, not the skill,
is compared).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

from orchestrator.run.local_training import run_jobs_in_process
from orchestrator.store.artifacts import ArtifactStore
from workers.contract import TrainingJob, TrialSpec
from workers.mcap_log import iter_messages
from workers.trial import run_trial

SIM = {"duration_s": 8.0}
RAND = {"pose_jitter_m": 0.005, "yaw_jitter_deg": 10.0, "size_variation": 0.05, "mass_variation": 0.05}
OBJECT = "navel_orange"
FITTED = {  # policy type -> the demonstrations it learns from
    "svr-v1": "haptic", "svr-wht-v1": "haptic", "misimi2018-v1": "non_haptic",
    "impedance-gentle-v1": "haptic", "impedance-strong-v1": "haptic",
}
UNTRAINED = {"teleop-v1": {"haptic": True}, "teleop-v1/non_haptic": {"haptic": False}, "noop-v1": {}}
SEEDS = range(5)


def _demo_job(source: str) -> TrainingJob:
    params = {"source": source, "count": 4, "min_rating": 0.0, "object_overrides": {},
              "randomization": RAND, "sim": SIM}
    return TrainingJob(f"demo-{source}", "demonstrations", OBJECT, None, params, (), 3)


@pytest.fixture(scope="module")
def fitted(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[ArtifactStore, dict[str, str]]]:
    store = ArtifactStore(tmp_path_factory.mktemp("artifacts"))
    demos = {s: _demo_job(s) for s in ("haptic", "non_haptic")}
    fits = {
        t: TrainingJob(f"fit-{t}", "fit", None if t.startswith("impedance") else OBJECT, t,
                       {"policy_params": {}, "train": {}}, (demos[src].key,), 5)
        for t, src in FITTED.items()
    }
    run_jobs_in_process([*demos.values(), *fits.values()], store, "test")
    yield store, {t: j.key for t, j in fits.items()}


def _spec(policy: str, seed: int, early_stop: bool, training_key: str | None) -> TrialSpec:
    policy_type, _, _ = policy.partition("/")
    return TrialSpec(
        key=f"{policy}-{seed}", campaign="t", spec_hash="h", block="b", policy=policy,
        policy_type=policy_type, object=OBJECT, index=seed, seed=9000 + seed,
        training_key=training_key, policy_params=UNTRAINED.get(policy, {}),
        sim={**SIM, "early_stop": early_stop}, randomization=RAND,
        success={"min_prehensile": 4.0, "min_quality": 0.0},
    )


def _stop_events(mcap: bytes) -> list[dict[str, Any]]:
    return [m.data for m in iter_messages(mcap, topics=["/events"]) if m.data["name"] == "early_stop"]


def test_early_stop_gives_the_full_length_outcome_for_every_policy_family(
    fitted: tuple[ArtifactStore, dict[str, str]],
) -> None:
    store, keys = fitted
    stopped: dict[str, int] = {}
    for policy in [*FITTED, *UNTRAINED]:
        key = keys.get(policy)
        artifact = store.get(key) if key else None
        stopped[policy] = 0
        for seed in SEEDS:
            full = run_trial(_spec(policy, seed, False, key), artifact)
            early = run_trial(_spec(policy, seed, True, key), artifact)
            assert full.status == early.status, (policy, seed, full.error, early.error)
            if full.status != "done":
                continue
            assert full.outcome is not None and early.outcome is not None
            assert early.outcome.to_dict() == full.outcome.to_dict(), (policy, seed)
            assert full.mcap is not None and early.mcap is not None
            assert _stop_events(full.mcap) == []
            events = _stop_events(early.mcap)
            if events:
                stopped[policy] += 1
                data = events[0]["data"]
                assert data["reason"] in ("dropped", "placed", "not_lifted")
                assert data["full_duration_s"] == pytest.approx(SIM["duration_s"])
                assert len(early.mcap) < len(full.mcap)
            else:
                assert early.mcap == full.mcap  # not decided: the very same run and log
    print("stopped early per policy:", stopped)
    # The comparison is not vacuous: trials of the learned families stopped early.
    assert sum(stopped.values()) >= 3, stopped


def test_an_svr_trial_that_stops_early_scores_as_its_full_run(
    fitted: tuple[ArtifactStore, dict[str, str]],
) -> None:
    """SVR-v1 fitted on four orange demonstrations and tried on the heavier beef tomato (a
    transfer trial) fails to lift it; a seed decided early as ``not_lifted`` has the
    full-length outcome (and every seed before it, decided or not, too). (The aubergine was
    the case until the operator's lift hold changed the demonstrations; its seeds 0-3 are
    now never lifted but not decided early either.)"""
    import dataclasses

    store, keys = fitted
    key = keys["svr-v1"]
    for seed in range(4):
        full, early = (
            run_trial(dataclasses.replace(_spec("svr-v1", seed, stop, key), object="beef_tomato"), store.get(key))
            for stop in (False, True)
        )
        assert full.outcome is not None and early.outcome is not None and early.mcap is not None
        assert early.outcome.to_dict() == full.outcome.to_dict(), seed
        if [e["data"]["reason"] for e in _stop_events(early.mcap)] == ["not_lifted"]:
            assert full.outcome.extras.get("lifted_at_s") is None
            break
    else:
        pytest.fail("no seed of the orange-trained SVR on the beef tomato was decided as not lifted")
