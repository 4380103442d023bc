"""Simulation speed: raw ``mj_step`` vs the env vs one standard trial, on one model.

The same contact-rich 6-s trial (the nominal plan grasping, lifting, carrying and
placing a navel orange at closure 0.7, 2 ms steps, 50 Hz control) is driven four
ways, interleaved and repeated, keeping the least disturbed (minimum) time:

- ``raw mj_step``: the recorded controls and mount poses replayed with bare
  ``mj_step(nstep=10)`` calls, sensors evaluated every step;
- ``raw mj_step, sensors once per control step``: the same, with sensors
  skipped on the first 9 substeps as the env does (the fair baseline for the
  env's own overhead);
- ``env.step``: the recorded actions replayed through the gymnasium env (action
  mapping, physics checks, observation, bruising monitor, reward);
- ``run_sim_trial``: the whole backend (env reset, plan-following policy,
  scoring, MCAP log on and off).

The machine is shared (8 engineers on 2 cores while this was written): absolute
figures are noisy, the ratios measured in the same run are what to read.

Run alone: ``python -m bench.sim_speed [--quick]`` (writes bench/out/sim_speed.json).
"""

from __future__ import annotations

import sys
import time
from typing import Any

OBJECT = "navel_orange"
CLOSURE = 0.7


def _record(env: Any) -> tuple[list[Any], list[tuple[Any, Any, Any]]]:
    """Actions of the standard trial and the controls/mount poses they produced."""
    from workers.policies.plan_follower import PlanFollower
    from workers.sim.context import produce_context

    follower = PlanFollower(CLOSURE)
    obs, _ = env.reset(seed=0)
    follower.reset(produce_context(env))
    actions, drive = [], []
    d = env.data
    for _ in range(env.max_steps):
        a = follower.act(obs)
        obs, *_ = env.step(a)
        actions.append(a)
        drive.append((d.ctrl.copy(), d.mocap_pos.copy(), d.mocap_quat.copy()))
    return actions, drive


def run(quick: bool) -> dict[str, Any]:
    import mujoco

    from bench.reporting import machine, summarize
    from workers.contract import TrialSpec
    from workers.policies.plan_follower import PlanFollower
    from workers.sim.runner import env_for, run_sim_trial

    spec = TrialSpec(
        key="bench-sim-speed", campaign="bench", spec_hash="-", block="bench", policy="plan",
        policy_type="plan-follower", object=OBJECT, index=0, seed=0,
        sim={"duration_s": 6.0, "timestep_s": 0.002, "control_hz": 50.0},
    )
    spec_nolog = TrialSpec(**{**spec.to_dict(), "logging": {"enabled": False}})
    env = env_for(spec)
    actions, drive = _record(env)
    m, d = env.model, env.data
    n_sub = env.n_substeps
    steps = len(actions) * n_sub
    sensor_bit = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
    mocap = env.scene.mount_mocap

    def raw(skip_sensors: bool) -> float:
        env.reset(seed=0)  # same initial state as the recorded trial
        t0 = time.process_time()
        for ctrl, mp, mq in drive:
            d.ctrl[:] = ctrl
            d.mocap_pos[mocap] = mp[mocap]
            d.mocap_quat[mocap] = mq[mocap]
            if skip_sensors:
                m.opt.disableflags |= sensor_bit
                mujoco.mj_step(m, d, n_sub - 1)
                m.opt.disableflags &= ~sensor_bit
                mujoco.mj_step(m, d)
            else:
                mujoco.mj_step(m, d, n_sub)
        return time.process_time() - t0

    def through_env() -> float:
        env.reset(seed=0)
        t0 = time.process_time()
        for a in actions:
            env.step(a)
        return time.process_time() - t0

    def trial(logged: bool) -> tuple[float, float]:
        t0, c0 = time.perf_counter(), time.process_time()
        run_sim_trial(spec if logged else spec_nolog, PlanFollower(CLOSURE))
        return time.perf_counter() - t0, time.process_time() - c0

    reps = 3 if quick else 9
    samples: dict[str, list[float]] = {k: [] for k in ("raw", "raw_fair", "env", "trial", "trial_nolog", "trial_wall")}
    trial(True)  # warm caches (policy, MCAP writer imports)
    for _ in range(reps):
        samples["raw"].append(raw(False))
        samples["raw_fair"].append(raw(True))
        samples["env"].append(through_env())
        wall, cpu = trial(True)
        samples["trial"].append(cpu)
        samples["trial_wall"].append(wall)
        samples["trial_nolog"].append(trial(False)[1])
    best = {k: min(v) for k, v in samples.items()}
    rows = [
        {"case": "raw mj_step", "steps_per_s": steps / best["raw"], "cpu_ms_per_trial": 1e3 * best["raw"]},
        {"case": "raw mj_step, sensors once per control step", "steps_per_s": steps / best["raw_fair"],
         "cpu_ms_per_trial": 1e3 * best["raw_fair"]},
        {"case": "env.step (physics steps/s)", "steps_per_s": steps / best["env"],
         "cpu_ms_per_trial": 1e3 * best["env"]},
        {"case": "run_sim_trial, no MCAP", "steps_per_s": steps / best["trial_nolog"],
         "cpu_ms_per_trial": 1e3 * best["trial_nolog"]},
        {"case": "run_sim_trial, MCAP at 50 Hz", "steps_per_s": steps / best["trial"],
         "cpu_ms_per_trial": 1e3 * best["trial"]},
    ]
    figures = {
        "raw_steps_per_s": round(steps / best["raw"]),
        "env_steps_per_s": round(steps / best["env"]),
        "trial_cpu_ms": round(1e3 * best["trial"], 1),
        "trial_wall_ms": round(1e3 * best["trial_wall"], 1),
        "env_over_raw": round(best["env"] / best["raw"], 3),
        "env_over_raw_same_sensor_rate": round(best["env"] / best["raw_fair"], 3),
        "trial_over_raw": round(best["trial"] / best["raw"], 3),
    }
    return {
        "title": f"Simulation speed: one 6-s {OBJECT} trial ({steps} steps of 2 ms)",
        "rows": rows,
        "ratios": [{"metric": "cpu_ms_per_trial", "baseline": "raw mj_step"}],
        "figures": figures,
        "goals": {"env_over_raw": "<= 1.30", "trial_cpu_ms": "< 100"},
        "bound_by": "MuJoCo constraint solver (contacts of 3 fingers + table)",
        "samples": {k: summarize(v) for k, v in samples.items()},
        "machine": machine(),
        "notes": [
            "CPU time (process_time), minimum of interleaved repetitions",
            "shared machine: absolute numbers are noisy, read the ratios",
            "the env evaluates sensors once per control step; 'raw mj_step' does every step",
        ],
    }


def main(argv: list[str]) -> int:
    from bench.reporting import OUT_DIR, write_json

    result = run("--quick" in argv)
    for row in result["rows"]:
        print(f"{row['case']:45s} {row['steps_per_s']:10.0f} steps/s {row['cpu_ms_per_trial']:8.1f} ms/trial")
    for key, value in result["figures"].items():
        print(f"{key:32s} {value}")
    write_json(OUT_DIR / "sim_speed.json", result)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
