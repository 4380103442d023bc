"""Seed 004's table grasps (Sec. IV-C): the arm moves the hand onto an object fixed on a table.

The object rests on the table, held by Velcro (the weld to the holder, which
stays put); the arm moves the hand along one of three trajectories at a set
speed until the policy commands a grasp from its IMUs:

- ``vertical``: from above, the palmar side of the phalanges coming down on it;
- ``side``: horizontally from the side, the little finger's side first;
- ``front``: horizontally along the fingers, the fingertips and thumb first.

Where on the hand it touches varies per trial (a seeded offset, as the paper's
operator "arbitrarily changed the contact point"). After the primitive the hand
pulls the object off the Velcro (the weld is released once closed), lifts it
10 cm and must hold it for ``hold_s``; the hit follows as in a handover.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from workers.errors import WorkerError
from workers.sim.soft_hand.episode import Episode, EpisodeRecord
from workers.sim.soft_hand.scene import SoftHandScene
from workers.sim.soft_hand.zones import ZONES

TRAJECTORIES = ("vertical", "side", "front")
TABLE_HALF_Z = 0.02


def _start(ep: Episode, trajectory: str, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(object centre, unit direction of the hand's motion), both in the world."""
    scene, d = ep.scene, ep.data
    grasp = d.site_xpos[scene.grasp_site].copy()
    hx, hy, hz = scene.obj.resting_half_extents_m
    jitter = rng.uniform(-1.0, 1.0, 2)
    if trajectory == "vertical":
        # Under the fingers, somewhere from the palm's front to the middle phalanges.
        centre = grasp + np.array([0.03 + 0.03 * jitter[0], 0.02 * jitter[1], -(0.06 + hz)])
        return centre, np.array([0.0, 0.0, -1.0])
    if trajectory == "side":
        # Beside the little finger, at the fingers' height.
        centre = grasp + np.array([0.06 + 0.03 * jitter[0], -(0.09 + hy), 0.035 - hz + 0.01 * jitter[1]])
        return centre, np.array([0.0, -1.0, 0.0])
    if trajectory == "front":
        centre = grasp + np.array([0.19 + hx, 0.02 * jitter[0], 0.035 - hz + 0.01 * jitter[1]])
        return centre, np.array([1.0, 0.0, 0.0])
    raise WorkerError(f"unknown table trajectory {trajectory!r}", hint="one of " + ", ".join(TRAJECTORIES))


def run_table(scene: SoftHandScene, trajectory: str, speed_m_s: float, policy: Any,
              rng: np.random.Generator, settings: Mapping[str, float] | None = None) -> EpisodeRecord:
    """One table grasp; the record reads as a handover's (held after release = off the Velcro)."""
    import mujoco

    ep = Episode(scene, ZONES["P5"], rng, settings)
    ep.rec.zone = trajectory
    d = ep.data
    mujoco.mj_forward(scene.model, d)
    centre, direction = _start(ep, trajectory, rng)
    hz = scene.obj.resting_half_extents_m[2]
    qa = scene.object_qpos
    d.qpos[qa : qa + 3] = centre
    d.qpos[qa + 3 : qa + 7] = (1.0, 0.0, 0.0, 0.0)
    ep._set_holder(centre)
    d.mocap_pos[scene.table_mocap] = centre - np.array([0.0, 0.0, hz + TABLE_HALF_Z])
    mujoco.mj_forward(scene.model, d)
    ep.run_for(0.2)
    cfg = ep.cfg
    t0 = d.time
    while d.time - t0 < cfg["watch_s"] and not ep.rec.triggered:
        # The arm follows the trajectory; the policy watches every IMU sample.
        steps = max(1, round(1.0 / (cfg["imu_rate_hz"] * scene.model.opt.timestep)))
        for _ in range(steps):
            ep.wrist_target[:3] += direction * speed_m_s * scene.model.opt.timestep
            sample = ep.step()
            if sample is not None:
                decision = policy.act(sample.as_observation())
                if decision and decision.get("reject"):
                    ep.rec.rejected += 1
                elif decision:
                    ep.rec.triggered = True
                    ep.rec.decided_at_s = float(d.time)
                    ep.rec.decision = dict(decision)
                    break
    rec = ep.rec
    if rec.triggered:
        dec = rec.decision
        ep.execute(np.asarray(dec.get("translation", (0.0, 0.0, 0.0)), float), float(dec.get("roll", 0.0)))
        ep.run_for(0.3)
        rec.peak_force_n = ep.grip_force()
        d.eq_active[0] = 0  # pulled off the Velcro
        lift = ep.wrist_target.copy()
        t1 = d.time
        while d.time - t1 < 1.0:
            ep.wrist_target = lift + np.array([0.0, 0.0, 0.1 * (d.time - t1), 0.0])
            ep.step()
        rec.held_after_release = ep.object_held()
        if rec.held_after_release:
            rec.hold_time_s = ep.hold(cfg["hold_s"])
            rec.held_after_hold = rec.hold_time_s >= cfg["hold_s"] - 1e-6
        if rec.held_after_hold:
            ep.hit()
            ep.run_for(cfg["after_hit_s"])
            rec.held_after_hit = ep.object_held()
    rec.sim_time_s = float(d.time)
    return rec
