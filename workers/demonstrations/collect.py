"""Collect demonstrations: the simulated teleoperator runs the real sim ``count`` times.

Each demonstration is one sim trial of ``teleop-v1`` (``haptic`` or not) through
``workers.sim.runner.run_sim_trial``, the same runner every evaluation trial
uses, so demonstrations and evaluations share one physics. The operator rates
each move on Table II's scales; the rating is the trial's scored
``prehensile_score`` / ``quality_score`` (what the operator saw happen). Only
demonstrations rated ``min_rating`` or better train a policy; the others stay
in the set, so a fit can report how many it learned from.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from workers.contract import TrialSpec
from workers.demonstrations.demoset import STEP_FIELDS, DemonstrationSet
from workers.errors import PhysicsError
from workers.policies.context import PolicyContext
from workers.policies.teleop import TeleopPolicy, object_start


def demo_seed(seed: int, index: int) -> int:
    """The trial seed of demonstration ``index`` of a job seeded ``seed``."""
    return int(np.random.SeedSequence([seed % 2**64, index]).generate_state(1)[0])


def collect_demonstrations(
    object_id: str,
    *,
    source: str,
    count: int,
    seed: int,
    min_rating: float = 3.0,
    object_overrides: Mapping[str, Any] | None = None,
    randomization: Mapping[str, Any] | None = None,
    sim: Mapping[str, Any] | None = None,
) -> DemonstrationSet:
    """Run ``count`` teleoperated prehensile moves of ``object_id``.

    Args:
        source: ``haptic`` (force feedback) or ``non_haptic``.
        seed: the job's seed; demonstration i runs with ``demo_seed(seed, i)``.
    """
    from workers.sim.plan import PHASES
    from workers.sim.runner import run_sim_trial

    records: list[dict[str, Any]] = []
    errored = 0
    margins: list[float] = []
    dt = None
    for i in range(count):
        spec = TrialSpec(
            key=f"demo-{object_id}-{source}-{seed}-{i}", campaign="", spec_hash="", block="demonstrations",
            policy="teleop", policy_type="teleop-v1", object=object_id, index=i,
            seed=demo_seed(seed, i), policy_params={"haptic": source == "haptic"},
            object_overrides=dict(object_overrides or {}), randomization=dict(randomization or {}),
            logging={"enabled": False}, sim=dict(sim or {}),
        )
        operator = _RecordingTeleop({"haptic": source == "haptic"})
        try:
            outcome, _ = run_sim_trial(spec, operator, early_stop=False)  # the steps are the data
        except PhysicsError:
            errored += 1  # an unstable episode is not a demonstration; recorded in meta
            continue
        rec = operator.record
        if not rec:
            continue
        dt = operator.dt
        margins.append(operator.margin)
        steps = {name: np.array([r[name] for r in rec], dtype=float) for name in STEP_FIELDS}
        steps["t"] = np.array([r["t"] for r in rec], dtype=float)
        steps["phase"] = np.array([r["phase"] for r in rec], dtype=np.int8)
        records.append({
            "steps": steps, "obj0": operator.obj0, "prehensile": float(outcome.prehensile_score),
            "quality": float(outcome.quality_score), "success": bool(outcome.success),
            "peak_force_n": float(outcome.peak_force_n),
        })
    meta = {
        "object": object_id, "source": source, "count": count, "seed": seed, "min_rating": min_rating,
        "dt": dt, "phases": list(PHASES), "object_overrides": dict(object_overrides or {}),
        "randomization": dict(randomization or {}), "sim": dict(sim or {}), "errored": errored,
        "operator_margins": margins,
    }
    ds = DemonstrationSet.from_records(meta, records)
    ds.meta["accepted"] = len(ds.accepted())
    return ds


class _RecordingTeleop(TeleopPolicy):
    """The operator, also keeping the object's start pose of its demonstration."""

    obj0: np.ndarray
    keep_record = True

    def reset(self, context: PolicyContext) -> None:
        super().reset(context)
        self.obj0 = object_start(context)
