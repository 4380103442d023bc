"""The ``sim`` backend's entry for soft-hand trials: one handover (or bump) -> an Outcome and its MCAP log.

Condition ``contact`` names the zone (``D1``-``D13``, ``I1``-``I8``, ``P1``-``P8``)
or a bump (``B1``-``B5``: a tap on the back of a fingertip); condition
``trajectory`` (``vertical``, ``side``, ``front``) with ``speed_cm_s`` makes it a
table grasp (:mod:`workers.sim.soft_hand.table`). Scoring of a handover
(seed 000's prehensile scale, read for a handover): 0 the object was not in the
hand when the person let go; 1-3 it slipped out during the 15 s hold (1 at once,
3 at the end); 3.5 the hit knocked it out; 4 held through the hold and the hit.
A bump succeeds when no grasp is triggered (prehensile 4, else 0).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Mapping
from typing import Any

import numpy as np

from workers.contract import Outcome, TrialSpec
from workers.errors import WorkerError
from workers.policies.context import PolicyContext
from workers.sim.catalog import get_object
from workers.sim.soft_hand.episode import EPISODE_DEFAULTS, EpisodeRecord, run_bump, run_handover
from workers.sim.soft_hand.scene import SoftHandScene
from workers.sim.soft_hand.zones import BUMPS, zone

_SCENES: OrderedDict[str, SoftHandScene] = OrderedDict()
SIM_KEYS = {"duration_s", "timestep_s", "control_hz"}


def scene_for(object_id: str, overrides: Mapping[str, Any], timestep: float) -> SoftHandScene:
    key = f"{object_id}|{sorted(overrides.items())}|{timestep}"
    found = _SCENES.get(key)
    if found is None:
        found = SoftHandScene(get_object(object_id, overrides or None), timestep=timestep)
        _SCENES[key] = found
        while len(_SCENES) > 8:
            _SCENES.popitem(last=False)
    return found


def episode_settings(spec: TrialSpec) -> dict[str, float]:
    """Episode settings: the defaults, then the condition's keys that name one."""
    out = dict(EPISODE_DEFAULTS)
    out.update({k: float(v) for k, v in spec.condition.items() if k in EPISODE_DEFAULTS})
    return out


def score(rec: EpisodeRecord, hold_s: float, bump: bool, success: Mapping[str, float]) -> Outcome:
    if bump:
        pre = 0.0 if rec.triggered else 4.0
    elif not rec.held_after_release:
        pre = 0.0
    elif not rec.held_after_hold:
        pre = 1.0 + 2.0 * min(1.0, rec.hold_time_s / hold_s)
    elif not rec.held_after_hit:
        pre = 3.5
    else:
        pre = 4.0
    if bump:
        failure = "false_positive" if rec.triggered else None
    elif not rec.triggered:
        failure = "not_triggered"
    else:
        failure = (None if pre >= 4.0 else "not_in_hand" if pre == 0.0
                   else "slipped_in_hold" if pre < 3.5 else "lost_on_hit")
    extras: dict[str, Any] = {
        "contact": rec.zone, "triggered": rec.triggered, "rejected": rec.rejected,
        "primitive": rec.decision.get("primitive"), "correlation": rec.decision.get("correlation"),
        "contact_peak_g": rec.decision.get("peak_g"), "hold_time_s": round(rec.hold_time_s, 3),
        "hit_finger": rec.hit_finger or None, "hit_peak_g": round(rec.hit_peak_g, 3),
        "hit_over_0_5g": rec.hit_peak_g > 0.5,
        "failure": failure, "steps": rec.steps,
        "detection_latency_s": (None if rec.decided_at_s is None or rec.contact_at_s is None
                                else round(rec.decided_at_s - rec.contact_at_s, 4)),
    }
    return Outcome(
        success=pre >= success.get("min_prehensile", 4.0), prehensile_score=pre, quality_score=4.0,
        peak_force_n=round(rec.peak_force_n, 3), duration_s=round(rec.sim_time_s, 3), extras=extras,
    )


def run_handover_trial(spec: TrialSpec, policy: Any) -> tuple[Outcome, bytes | None]:
    """Run one soft-hand trial of ``spec`` with ``policy``; returns the outcome and its MCAP log."""
    from workers.mcap_log import TrialLog, trial_metadata

    contact = spec.condition.get("contact")
    trajectory = spec.condition.get("trajectory")
    if contact is None and trajectory is None:
        raise WorkerError(f"trial {spec.key}: a soft-hand trial needs a 'contact' (handover) or "
                          "'trajectory' (table grasp) condition",
                          hint="add conditions: {cartesian: {contact: [D1, ..., P8]}}")
    timestep = float(spec.sim.get("timestep_s", 0.002))
    scene = scene_for(spec.object, spec.object_overrides, timestep)
    rng = np.random.default_rng(spec.seed)
    settings = episode_settings(spec)
    policy.reset(PolicyContext.for_trial(spec, 1.0 / settings["imu_rate_hz"]))  # one IMU sample a step
    bump = False
    if trajectory is not None:
        from workers.sim.soft_hand.table import run_table

        speed = float(spec.condition.get("speed_cm_s", 15.0)) / 100.0
        rec = run_table(scene, str(trajectory), speed, policy, rng, settings)
        z_name = str(trajectory)
    else:
        z = zone(str(contact))
        bump = z.name in BUMPS
        rec = (run_bump if bump else run_handover)(scene, z, policy, rng, settings)
        z_name = z.name
    outcome = score(rec, settings["hold_s"], bump, spec.success)
    logging = spec.logging
    with TrialLog(trial_metadata(spec), enabled=bool(logging.get("enabled", True))) as log:
        if rec.contact_at_s is not None:
            log.event(rec.contact_at_s, "contact", zone=z_name)
        if rec.decided_at_s is not None:
            log.event(rec.decided_at_s, "primitive", **{k: v for k, v in rec.decision.items()
                                                       if isinstance(v, (str, float, int))})
        log.outcome(outcome.to_dict(), t=rec.sim_time_s)
    return outcome, log.data
