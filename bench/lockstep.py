"""Issue 21: a batch of 64 sim trials in one worker, against raw ``mj_step`` of the same steps.

Cases, all CPU time of this one thread (``thread_time``), the same 64 trials
(``teleop-v1`` with and without feedback on ``beef_tomato`` and ``lettuce``, 8 s, MCAP
at 50 Hz, ``early_stop`` on, as a campaign worker runs them):

- lock-step batch: ``workers.sim.batch.run_sim_batch`` of the 64;
- one at a time: ``run_sim_trial`` of each, in turn (what a worker did before);
- raw ``mj_step`` (baseline): every trial's own randomized model and initial state,
  replaying the controls and mount poses the trial commanded, step for step (the
  same substeps with the sensors skipped on all but the last of each control
  step): the physics of the very same steps, contacts included, and nothing else.

Physics share: the batch again with ``mujoco.mj_step`` wrapped and timed.
Goals (issue 21): batch throughput >= 0.8x the raw baseline; physics >= 0.85 of it.
"""

from __future__ import annotations

import copy
import time
from typing import Any

_CLOCK = time.thread_time
OBJECTS = ("beef_tomato", "lettuce")
RAND = {"pose_jitter_m": 0.005, "yaw_jitter_deg": 10.0, "size_variation": 0.05, "mass_variation": 0.05}


def _specs(n: int) -> list[Any]:
    from workers.contract import TrialSpec

    return [
        TrialSpec(key=f"lockstep-{i}", campaign="bench", spec_hash="h", block="b", policy="teleop",
                  policy_type="teleop-v1", object=OBJECTS[i % 2], index=i, seed=7100 + i,
                  policy_params={"haptic": i % 4 < 2}, randomization=RAND, sim={"duration_s": 8.0})
        for i in range(n)
    ]


def _policies(specs: list[Any]) -> list[Any]:
    from workers.policies import build_policy

    return [build_policy(s, None) for s in specs]


def _record(specs: list[Any]) -> tuple[list[Any], int, list[str]]:
    """Each trial's (model copy, initial state, commanded ctrl/mocap per control step)."""
    import mujoco
    import numpy as np

    from workers.sim import trial_loop
    from workers.sim.batch import run_sim_batch

    tapes: list[Any] = []
    reasons: list[str] = []
    original_init, original_advance = trial_loop.SimTrial.__init__, trial_loop.SimTrial.advance

    def init(self: Any, *args: Any, **kwargs: Any) -> None:
        original_init(self, *args, **kwargs)
        m, d = self.env.model, self.env.data
        size = mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_INTEGRATION)
        state = np.empty(size)
        mujoco.mj_getState(m, d, state, mujoco.mjtState.mjSTATE_INTEGRATION)
        self._tape = (copy.copy(m), state, [], self.env.n_substeps)
        tapes.append(self._tape)

    def advance(self: Any, action: Any) -> None:
        original_advance(self, action)
        d = self.env.data
        self._tape[2].append((d.ctrl.copy(), d.mocap_pos.copy(), d.mocap_quat.copy()))
        if self.done:
            reasons.append(self.decided or "ran to the end")

    trial_loop.SimTrial.__init__, trial_loop.SimTrial.advance = init, advance  # type: ignore[method-assign]
    try:
        run_sim_batch(specs, _policies(specs))
    finally:
        trial_loop.SimTrial.__init__, trial_loop.SimTrial.advance = original_init, original_advance  # type: ignore[method-assign]
    steps = sum(len(t[2]) * t[3] for t in tapes)
    return tapes, steps, reasons


def _raw(tapes: list[Any]) -> float:
    import mujoco

    sensor = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
    total = 0.0
    for model, state, controls, n_sub in tapes:
        data = mujoco.MjData(model)
        mujoco.mj_setState(model, data, state, mujoco.mjtState.mjSTATE_INTEGRATION)
        mujoco.mj_forward(model, data)
        opt = model.opt
        t0 = _CLOCK()
        for ctrl, mpos, mquat in controls:
            data.ctrl[:] = ctrl
            data.mocap_pos[:] = mpos
            data.mocap_quat[:] = mquat
            flags = opt.disableflags
            opt.disableflags = flags | sensor
            mujoco.mj_step(model, data, n_sub - 1)
            opt.disableflags = flags & ~sensor
            mujoco.mj_step(model, data)
        total += _CLOCK() - t0
    return total


def _batch(specs: list[Any], timed_physics: bool = False) -> tuple[float, float]:
    import mujoco

    from workers.sim.batch import run_sim_batch

    policies = _policies(specs)
    physics = [0.0]
    original = mujoco.mj_step
    if timed_physics:
        def timed(*args: Any) -> None:
            t0 = _CLOCK()
            original(*args)
            physics[0] += _CLOCK() - t0
        mujoco.mj_step = timed
    try:
        t0 = _CLOCK()
        run_sim_batch(specs, policies)
        wall = _CLOCK() - t0
    finally:
        mujoco.mj_step = original
    return wall, physics[0]


def _one_at_a_time(specs: list[Any]) -> float:
    from workers.sim.runner import run_sim_trial

    policies = _policies(specs)
    t0 = _CLOCK()
    for s, p in zip(specs, policies, strict=True):
        run_sim_trial(s, p)
    return _CLOCK() - t0


def run(quick: bool) -> dict[str, Any]:
    n = 16 if quick else 64
    specs = _specs(n)
    tapes, steps, reasons = _record(specs)  # also warms the env pool and the scene cache
    _one_at_a_time(specs[:2])  # and the one-at-a-time env cache
    best: dict[str, float] = {}
    for _ in range(1 if quick else 2):  # interleaved; the minimum of each
        for name, fn in (("batch", lambda: _batch(specs)[0]), ("alone", lambda: _one_at_a_time(specs)),
                         ("raw", lambda: _raw(tapes))):
            best[name] = min(best.get(name, float("inf")), fn())
    timed_total, physics = _batch(specs, timed_physics=True)
    share = physics / timed_total
    rows = [
        {"case": f"lock-step batch of {n}", "cpu_s": best["batch"], "steps_per_s": steps / best["batch"],
         "ms_per_trial": 1000 * best["batch"] / n},
        {"case": "one at a time", "cpu_s": best["alone"], "steps_per_s": steps / best["alone"],
         "ms_per_trial": 1000 * best["alone"] / n},
        {"case": "raw mj_step, same steps and contacts", "cpu_s": best["raw"], "steps_per_s": steps / best["raw"],
         "ms_per_trial": 1000 * best["raw"] / n},
    ]
    stopped = sum(r != "ran to the end" for r in reasons)
    return {
        "title": f"{n} sim trials in one worker: lock-step batch vs raw mj_step of the same steps",
        "rows": rows,
        "ratios": [{"metric": "steps_per_s", "baseline": "raw mj_step, same steps and contacts"}],
        "figures": {
            "batch_vs_raw": best["raw"] / best["batch"], "batch_vs_one_at_a_time": best["alone"] / best["batch"],
            "physics_share_in_batch": share, "physics_steps": steps, "trials": n,
            "stopped_early": stopped, "stop_reasons": {r: reasons.count(r) for r in sorted(set(reasons))},
        },
        "goals": {"batch_vs_raw": ">= 0.8", "physics_share_in_batch": ">= 0.85"},
        "bound_by": "the Python of each control step (env, monitor, teleoperator, MCAP row), per trial",
        "notes": ["CPU time of one thread; the minimum of interleaved repetitions",
                  "physics share: mj_step timed inside the batch (the timer adds its own cost)"],
    }
