"""When a sim trial's outcome can no longer change: stop it early, score it as if it ran on.

After the monitor (``workers.sim.monitor``) has recorded a landing or a slip, the
prehensile score is frozen: ``landed_at``, ``slipped_at``, the held path and
``held_at_end`` are never updated again. What can still change is what a contact
adds: the bruising dose, the peak force and pressure, the lift height, the object
leaving the table. All of those need the object to move or the hand to touch it
(or a table contact hard enough to bruise). So a trial is *decided* when

- the prehensile score is frozen (landed or slipped), or the object was never
  lifted (lifting needs a hand contact);
- the hand does not touch the object and the object is settled on the table: not
  bouncing, at most rolling slowly (a sphere let go keeps rolling: the distance it
  can roll in the time left is added to every clearance below, and it must not
  reach the table's edge);
- its table contact neither bruises nor comes near the peak pressure so far;
- the hand cannot come back to it before the trial ends: for a policy that declares
  ``follows_plan = True`` (its wrist stays near the nominal plan: the teleoperator,
  the SVRs after the plan's approach, the impedance controllers), the hand's geoms
  as they are now (bounding spheres), carried along every wrist position the
  policy's plan has left (from the policy's ``clock`` where it keeps one, else from
  ``PLAN_LAG_S`` before now), stay farther than ``PLAN_MARGIN_M`` from the object's
  bounding sphere; for any other policy, the hand is farther than the wrist can
  travel at full speed in the time left.

The reasons: ``dropped`` (slipped, settled), ``placed`` (set down and let go),
``not_lifted`` (never lifted and out of the hand's way). A decided object, settled
with no contact but the table's stays so under deterministic physics, so the
scores equal a full-length run's; ``tests/workers/sim/test_early_stop.py`` checks it
for every policy family on the same seeds. What this cannot see: a policy that
declares ``follows_plan`` and then leaves the plan by more than the margin.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from workers.sim.monitor import ON_TABLE_FORCE_N
from workers.sim.plan import PrehensilePlan
from workers.sim.scene import TABLE_HALF_XY

if TYPE_CHECKING:
    from workers.sim.env import ProduceGraspEnv

CHECK_EVERY = 5  # control steps between checks (0.1 s at 50 Hz): the check is not free
ROLL_SPEED_M_S = 0.05  # settled on the table: rolling or sliding at most this fast ...
SETTLED_VZ_M_S = 0.002  # ... and not bouncing
PLAN_LAG_S = 1.5  # a policy without a plan clock may run this far behind the trial's time
MAX_LAG_M = 0.015  # the env's bound on the mount running ahead of the hand
PLAN_MARGIN_M = 0.05  # tremor, aim, replanning and the SVRs' deviation from the plan
TABLE_FORCE_MARGIN = 0.5  # the table contact's force at most this share of the bruising force
PEAK_PRESSURE_MARGIN = 0.95  # ... and its pressure at most this share of the peak so far


class EarlyStop:
    """Per-trial test of "decided" (see the module docstring); ``check`` once per control step."""

    def __init__(self, env: ProduceGraspEnv, policy: Any) -> None:
        self.env = env
        self.policy = policy
        self.follows_plan = bool(getattr(policy, "follows_plan", False))
        sc, m, d = env.scene, env.model, env.data
        self._data = d
        self._obj_radius = float(m.geom_rbound[sc.object_geom])
        root = int(m.body_rootid[sc.hand_body])
        hand_geoms = np.flatnonzero(m.body_rootid[m.geom_bodyid] == root)
        self._hand_geoms = hand_geoms
        self._geom_radius = m.geom_rbound[hand_geoms].copy()
        self._path = np.zeros((1, 3))
        self._path_plan: PrehensilePlan | None = None
        self._countdown = CHECK_EVERY
        self.reason: str | None = None

    def check(self) -> str | None:
        """The reason the trial is decided after this control step, or None."""
        self._countdown -= 1
        if self._countdown > 0:
            return None
        self._countdown = CHECK_EVERY
        env = self.env
        rec = env.monitor.record
        if rec.slipped_at is not None:
            reason = "dropped"
        elif rec.landed_at is not None:
            reason = "placed"
        elif rec.lifted_at is None:
            reason = "not_lifted"
        else:
            return None  # held, or in between: the monitor still follows it
        if float(env._hand_normals.max()) > 0.0:
            return None
        v = env._obj_vel
        speed = math.sqrt(float(v @ v))
        if speed > ROLL_SPEED_M_S or abs(float(v[2])) > SETTLED_VZ_M_S:
            return None
        # A round produce rolls on after it is let go, without rolling friction never
        # faster: within the time left it moves at most this far.
        drift = speed * (env.max_steps - env.steps) * env.dt
        x, y, _ = env.object_pos.tolist()
        if max(abs(x), abs(y)) + drift + self._obj_radius >= min(TABLE_HALF_XY):
            return None  # it might roll off the table
        table = env._table_normals
        f_table = float(table.max())
        if float(table.sum()) <= ON_TABLE_FORCE_N:
            return None
        mon = env.monitor
        if mon.inv_f_table and f_table * mon.inv_f_table > TABLE_FORCE_MARGIN:
            return None
        if mon.c_table * math.cbrt(f_table) > PEAK_PRESSURE_MARGIN * rec.peak_pressure_pa:
            return None
        if not self._hand_stays_clear(PLAN_MARGIN_M + drift):
            return None
        self.reason = reason
        return reason

    def _hand_stays_clear(self, margin: float) -> bool:
        env = self.env
        obj = env.object_pos
        geoms = self._data.geom_xpos[self._hand_geoms]
        gap = geoms - obj
        now = float((np.sqrt((gap * gap).sum(axis=1)) - self._geom_radius).min()) - self._obj_radius
        if not self.follows_plan:
            left_s = (env.max_steps - env.steps) * env.dt
            return now > math.sqrt(3.0) * env.max_lin_speed * left_s + MAX_LAG_M + margin
        if now <= margin:
            return False
        # The hand as it is now, carried along what is left of the plan's wrist path.
        path = self._remaining_path()
        rel = geoms - env._hand_pos - obj  # (n, 3): each geom from the wrist, minus the object
        future = path[:, None, :] + rel[None, :, :]
        dist = np.sqrt((future * future).sum(axis=2)) - self._geom_radius
        return bool(dist.min() - self._obj_radius > margin)

    def _remaining_path(self) -> np.ndarray:
        """The wrist positions the policy's plan has left, one per control period."""
        env, policy = self.env, self.policy
        plan = getattr(policy, "plan", None)
        if not isinstance(plan, PrehensilePlan):
            plan = env.plan  # the SVRs keep theirs private; it is the env's
        if plan is not self._path_plan:
            dt = env.dt
            n = math.ceil(plan.duration_s / dt) + 1
            self._path = np.array([plan.wrist_target(k * dt)[:3] for k in range(n)])
            self._path_plan = plan
        # Where the policy is along its plan: its own clock (the teleoperator's and the
        # impedance controllers' run behind the trial's after a pause), else the trial's.
        clock = getattr(policy, "clock", None)
        t = float(clock) if isinstance(clock, float | int) else env.data.time - PLAN_LAG_S
        first = min(max(0, math.floor(t / env.dt) - 1), len(self._path) - 1)
        return self._path[first:]


def full_length_time(env: ProduceGraspEnv) -> float:
    """``data.time`` after the steps a full-length run would still take (MuJoCo adds the
    timestep once per ``mj_step``; the same float additions give the same value)."""
    t = float(env.data.time)
    h = float(env.model.opt.timestep)
    for _ in range((env.max_steps - env.steps) * env.n_substeps):
        t += h
    return t
