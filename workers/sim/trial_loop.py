"""One simulated trial as a stepper: the loop ``run_sim_trial`` runs and ``run_sim_batch`` interleaves.

:class:`SimTrial` resets its env with the trial's seed, opens its MCAP log and then
advances one control step per :meth:`SimTrial.advance` (the caller asks the policy
for the action, so a batch can ask many policies at once); :meth:`SimTrial.finish`
scores it. One trial run alone and the same trial run inside a batch execute the
very same calls on their own ``MjData`` in the same order, which is why their
outcomes and MCAP bytes are identical (``tests/workers/sim/test_batch.py``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from workers.errors import WorkerError
from workers.sim.early_stop import EarlyStop, full_length_time
from workers.sim.scoring import score_trial

if TYPE_CHECKING:
    from workers.contract import Outcome, TrialSpec
    from workers.mcap_log import Primitive, TrialLog
    from workers.sim.env import ProduceGraspEnv


class SimTrial:
    """A trial in progress on ``env`` (reset here); ``done`` once it ended or was decided.

    Args:
        early_stop: stop once the outcome is decided (:mod:`workers.sim.early_stop`).
    """

    def __init__(self, spec: TrialSpec, policy: Any, env: ProduceGraspEnv, randomization: dict[str, Any],
                 *, early_stop: bool) -> None:
        from workers.mcap_log import DEFAULT_RATE_HZ, TrialLog, trial_metadata
        from workers.sim.context import produce_context

        self.spec, self.policy, self.env = spec, policy, env
        self.observation, _ = env.reset(seed=spec.seed, options={"randomization": randomization})
        plan = env.plan
        policy.reset(produce_context(env, spec))
        self._hold = env.hold_action()
        self._n_act = self._hold.shape[0]
        self._phases = plan.phases
        # The nominal phase events: the start time of the next one, inf after the last.
        self._starts = [p.start_s for p in plan.phases] + [np.inf]
        self._next_phase = 0
        self._events = _MonitorEvents()
        self._stopper = EarlyStop(env, policy) if early_stop else None
        self.decided: str | None = None
        self.terminated = False
        self.done = False
        self._steps_left = env.max_steps
        logging = spec.logging
        self.log: TrialLog = TrialLog(
            trial_metadata(spec), rate_hz=float(logging.get("rate_hz", DEFAULT_RATE_HZ)),
            enabled=bool(logging.get("enabled", True)),
        )
        self.log.__enter__()
        self.log.scene(scene_primitives(env))
        self._log_phase_events()

    def _log_phase_events(self) -> None:
        t = self.env.data.time
        starts = self._starts
        while starts[self._next_phase] <= t + 1e-9:
            self.log.event(t, self._phases[self._next_phase].name, nominal=True)
            self._next_phase += 1

    def advance(self, action: Any) -> None:
        """One control step with the policy's ``action`` for ``self.observation``."""
        env = self.env
        if action is None:
            action = self._hold
        else:
            action = np.asarray(action, dtype=np.float64)
            if action.shape != (self._n_act,):
                raise WorkerError(
                    f"policy {self.spec.policy_type!r} returned an action of shape {action.shape}",
                    hint=f"the sim expects ({self._n_act},): 6 wrist velocities + {self._n_act - 6} motor targets",
                )
        obs, _, terminated, truncated, _ = env.step(action)
        self.observation = obs
        data = env.data
        self.log.step(  # numpy arrays are what TrialLog.step concatenates
            data.time, g_pos=obs["g_pos"], obj_pose=env.object_pose(), f_prs=obs["f_prs"],
            f_mot=obs["f_mot"], command=action, contact_force=env.grip_force_n,
        )
        if self._events.pending:
            self._events.emit(env, self.log)
        self._steps_left -= 1
        if terminated or truncated or self._steps_left <= 0:
            self.terminated = bool(terminated)
            self.done = True
            return
        if self._stopper is not None:
            self.decided = self._stopper.check()
            if self.decided is not None:
                self.done = True
                self.log.event(data.time, "early_stop", reason=self.decided,
                               full_duration_s=round(env.max_steps * env.dt, 6))
                # The monitor's clock is the only record field a decided trial still moves.
                env.monitor.record.time_s = full_length_time(env)
                return
        self._log_phase_events()

    def finish(self) -> tuple[Outcome, bytes | None]:
        """Score the trial and close its log."""
        env = self.env
        place = env.plan.place_pos
        outcome = score_trial(env.monitor.record, env.object, self.spec.success, (float(place[0]), float(place[1])))
        outcome.extras["off_table"] = self.terminated
        self.log.outcome(outcome.to_dict())
        self.log.__exit__(None, None, None)
        return outcome, self.log.data

    def abort(self, error: BaseException) -> None:
        """Close the log after ``error`` (the trial has no outcome)."""
        self.done = True
        self.log.__exit__(type(error), error, error.__traceback__)


class _MonitorEvents:
    """Turns the monitor's first lift-off / slip / landing into log events, once each."""

    def __init__(self) -> None:
        # (event, MonitorRecord field) not logged yet, in the order they are checked.
        self.pending: list[tuple[str, str]] = [
            ("lift_off", "lifted_at"), ("slip", "slipped_at"), ("landed", "landed_at"),
        ]

    def emit(self, env: ProduceGraspEnv, log: Any) -> None:
        rec = env.monitor.record
        for item in tuple(self.pending):
            t = getattr(rec, item[1])
            if t is not None:
                self.pending.remove(item)
                log.event(t, item[0], height_m=round(float(env.object_pos[2]) - env.object_rest_z, 4))


def scene_primitives(env: ProduceGraspEnv) -> list[Primitive]:
    """The static scene for the MCAP log: table, object (in its frame), palm (wrist frame)."""
    from workers.mcap_log import Primitive
    from workers.sim.scene import TABLE_HALF_XY

    cfg = env.scene.config
    hx, hy = TABLE_HALF_XY
    obj = env.object
    ex = obj.half_extents_m
    shapes: dict[str, Literal["box", "sphere", "cylinder"]] = {
        "sphere": "sphere", "ellipsoid": "sphere", "box": "box",
    }
    shape = shapes.get(obj.shape, "cylinder")
    prims = [
        Primitive("table", "box", (2 * hx, 2 * hy, 0.02), position=(0.0, 0.0, cfg.table_z - 0.01),
                  color=(0.55, 0.42, 0.3, 1.0)),
        Primitive("object", shape, (2 * ex[0], 2 * ex[1], 2 * ex[2]), frame="object",
                  color=tuple(obj.rgba)),  # type: ignore[arg-type]
    ]
    hand = env.hand
    palm = getattr(hand, "palm_half", (0.05, 0.04, 0.02))
    prims.append(Primitive("hand", "box", (2 * palm[0], 2 * palm[1], 2 * palm[2]), frame="wrist",
                           position=(0.0, 0.0, -palm[2]), color=(0.25, 0.25, 0.28, 1.0)))
    return prims
