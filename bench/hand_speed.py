"""Simulation and training speed of seed 002's five-finger hand.

One 10-s episode (500 control steps of 5 x 4 ms) of a scripted grasp-and-lift of
the sphere is driven four ways, interleaved and repeated, keeping the least
disturbed (minimum) CPU time:

- ``raw mj_step``: the recorded controls replayed with bare ``mj_step(nstep=5)``
  (and with sensors evaluated once per control step, as the env does);
- ``env.step``: the recorded actions through ``HandGraspEnv`` (action scaling,
  physics check, observation with touch, reward);
- ``run_hand_trial``: the whole sim backend (reset, policy, scoring, MCAP log);
- ``TRPO update``: ``trpo-hand-v1`` training through ``sb3.learn`` (rollout +
  update of the (32, 32) network), as CPU seconds per training timestep: the
  figure that prices a campaign (BENCHMARKS.md, "Seed 002").

CPU time, not wall time: 8 engineers share 2 cores while this was written.
Run alone: ``python -m bench.hand_speed [--quick]``.
"""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np


class _Replay:
    """A policy replaying recorded actions (the scripted grasp)."""

    def __init__(self, actions: list[np.ndarray]) -> None:
        self.actions = actions
        self.i = 0

    def reset(self, context: Any) -> None:
        self.i = 0

    def act(self, observation: Any) -> np.ndarray:
        a = self.actions[min(self.i, len(self.actions) - 1)]
        self.i += 1
        return a


def _scripted(env: Any) -> list[np.ndarray]:
    from workers.sim.five_finger.hand import ACTUATORS

    def action(**targets: float) -> np.ndarray:
        ctrl = np.clip(np.zeros(16), env.scene.ctrl_low, env.scene.ctrl_high)
        for k, v in targets.items():
            ctrl[ACTUATORS.index(f"A_{k}")] = v
        return np.asarray((ctrl - env._mid) / env._half)

    flex = {f"{f}_flex": 3.0 for f in ("index", "middle", "ring", "pinky")}
    thumb = {"thumb_abd": 1.0, "thumb_mcp": 1.0, "thumb_pip": 1.0, "thumb_dip": 1.0}
    plan = [(25, action(thumb_abd=0.3)), (75, action(thumb_abd=0.3, arm_x=0.07, arm_z=-0.15)),
            (50, action(arm_x=0.07, arm_z=-0.15, **thumb, **flex)), (350, action(arm_x=0.07, arm_z=0.05, **thumb, **flex))]
    return [a for n, a in plan for _ in range(n)]


def run(quick: bool) -> dict[str, Any]:
    import mujoco

    from bench.reporting import machine, summarize
    from workers.contract import TrialSpec
    from workers.policies import POLICIES
    from workers.sim.five_finger.env import HandGraspEnv
    from workers.sim.five_finger.runner import run_hand_trial
    from workers.training.rl import LocalSession, RLJob

    sim = {"duration_s": 10.0, "timestep_s": 0.004, "control_hz": 50.0}
    env = HandGraspEnv(touch=True, randomization={"pose_jitter_m": 0.0})
    actions = _scripted(env)
    env.reset(seed=0)
    ctrls = []
    for a in actions:
        env.step(a)
        ctrls.append(env.data.ctrl.copy())
    lifted = bool(env.lifted_and_held())
    m, d = env.model, env.data
    steps = len(actions) * env.frame_skip
    spec = TrialSpec(key="bench-hand", campaign="bench", spec_hash="-", block="bench", policy="script",
                     policy_type="scripted", object="sphere", index=0, seed=0, sim=sim,
                     policy_params={"touch": True}, randomization={"pose_jitter_m": 0.0},
                     success={"min_prehensile": 3.0})

    sensor_bit = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)

    def raw(fair: bool = False) -> float:
        env.reset(seed=0)
        t0 = time.process_time()
        for c in ctrls:
            d.ctrl[:] = c
            if fair:  # sensors once per control step, as the env reads them
                m.opt.disableflags |= sensor_bit
                mujoco.mj_step(m, d, env.frame_skip - 1)
                m.opt.disableflags &= ~sensor_bit
                mujoco.mj_step(m, d)
            else:
                mujoco.mj_step(m, d, env.frame_skip)
        return time.process_time() - t0

    def through_env() -> float:
        env.reset(seed=0)
        t0 = time.process_time()
        for a in actions:
            env.step(a)
        return time.process_time() - t0

    def trial() -> float:
        t0 = time.process_time()
        run_hand_trial(spec, _Replay(actions))
        return time.process_time() - t0

    reps = 2 if quick else 5
    samples: dict[str, list[float]] = {"raw": [], "raw_fair": [], "env": [], "trial": []}
    trial()
    for _ in range(reps):
        samples["raw"].append(raw())
        samples["raw_fair"].append(raw(fair=True))
        samples["env"].append(through_env())
        samples["trial"].append(trial())
    best = {k: min(v) for k, v in samples.items()}

    # Training: one warm-up update, then the CPU time of the next ones.
    batch = 1000 if quick else 4000
    updates = 1 if quick else 2
    job = RLJob(key="bench", policy_type="trpo-hand-v1", objects=("sphere",), policy_params={"touch": True},
                hyper={"batch_size": batch, "total_timesteps": batch, "norm_episodes": 1}, sim=sim, seed=0)
    factory = POLICIES.load("trpo-hand-v1")
    factory.train_rl(LocalSession(job))  # imports, torch warm-up
    job = RLJob(**{**{f: getattr(job, f) for f in job.__dataclass_fields__},
                   "hyper": {"batch_size": batch, "total_timesteps": batch * updates, "norm_episodes": 1}})
    c0 = time.process_time()
    factory.train_rl(LocalSession(job))
    train_cpu = time.process_time() - c0 - best["env"] / len(actions) * 500  # minus the one norm episode
    per_step = train_cpu / (batch * updates)
    control = len(actions)
    rows = [
        {"case": "raw mj_step", "control_steps_per_s": control / best["raw"], "cpu_ms_per_episode": 1e3 * best["raw"]},
        {"case": "raw mj_step, sensors once per control step", "control_steps_per_s": control / best["raw_fair"],
         "cpu_ms_per_episode": 1e3 * best["raw_fair"]},
        {"case": "env.step (touch on)", "control_steps_per_s": control / best["env"],
         "cpu_ms_per_episode": 1e3 * best["env"]},
        {"case": "run_hand_trial, MCAP at 50 Hz", "control_steps_per_s": control / best["trial"],
         "cpu_ms_per_episode": 1e3 * best["trial"]},
        {"case": f"TRPO training (batch {batch})", "control_steps_per_s": 1.0 / per_step,
         "cpu_ms_per_episode": 1e3 * per_step * 500},
    ]
    cost = campaign_cost("campaigns/seed002_drl_hand.yaml", per_step, control / best["env"], control / best["trial"])
    return {
        "campaign_cost": cost,
        "title": f"Five-finger hand: one 10-s sphere lift ({steps} physics steps of 4 ms, lifted={lifted})",
        "rows": rows,
        "ratios": [{"metric": "cpu_ms_per_episode", "baseline": "raw mj_step"}],
        "figures": {
            "raw_control_steps_per_s": round(control / best["raw"]),
            "env_steps_per_s": round(control / best["env"]),
            "env_over_raw": round(best["env"] / best["raw"], 3),
            "env_over_raw_same_sensor_rate": round(best["env"] / best["raw_fair"], 3),
            "trial_over_raw": round(best["trial"] / best["raw"], 3),
            "train_cpu_us_per_timestep": round(1e6 * per_step, 1),
            "train_timesteps_per_cpu_s": round(1.0 / per_step),
        },
        "goals": {"env_over_raw": "<= 1.30"},
        "bound_by": "MuJoCo (25-joint hand, tendon and contact constraints); TRPO: rollout + update",
        "samples": {k: summarize(v) for k, v in samples.items()},
        "machine": machine(),
    }


def campaign_cost(path: str, train_cpu_s_per_step: float, env_steps_per_s: float,
                  trial_steps_per_s: float) -> dict[str, Any]:
    """CPU hours and wall hours on N cores of a seed-002 campaign, from the measured rates.

    Every rl job is one single-threaded process (``n_envs`` 1), so on N cores the
    wall time is the larger of (total CPU / N) and the longest job.
    """
    from orchestrator.campaign.expand import expand
    from orchestrator.campaign.spec import load
    from workers.sim.five_finger.runner import env_kwargs

    exp = expand(load(path))
    jobs = [j for j in exp.jobs if j.kind == "rl"]
    ep_steps = env_kwargs(exp.trials[0].sim, {})["episode_steps"]
    per_job = []
    for j in jobs:
        hyper = dict(j.params.get("hyper") or {})
        train = float(hyper.get("total_timesteps", 0)) * train_cpu_s_per_step
        norm = float(hyper.get("norm_episodes", 1000)) * ep_steps / env_steps_per_s
        per_job.append(train + norm)
    trials_cpu = len(exp.trials) * ep_steps / trial_steps_per_s
    total = sum(per_job) + trials_cpu
    longest = max(per_job) if per_job else 0.0
    timesteps = sum(float(dict(j.params.get("hyper") or {}).get("total_timesteps", 0)) for j in jobs)
    return {
        "campaign": path, "rl_jobs": len(jobs), "training_timesteps": timesteps, "trials": len(exp.trials),
        "cpu_hours": round(total / 3600, 2), "cpu_minutes": round(total / 60, 1), "longest_job_hours": round(longest / 3600, 1),
        "wall_hours_on": {n: round(max(total / n, longest) / 3600, 1) for n in (2, 16, 64, 256)},
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run("--quick" in sys.argv), indent=1, default=str))
