"""Where a wide Gaussian policy holds the five-finger hand: sampled actions vs their mean.

The hand env clips actions to [-1, 1]. With the paper's initial deviation of 3.0,
almost every sampled action is clipped, so the hand a TRPO policy trains with is
driven by the clipped Gaussian, and acting with the Gaussian's mean in evaluation
is a different policy. This bench holds a constant Gaussian on the x slide (every
other actuator at mean 0) for 300 control steps and reports the grasp centre's
average position and spread over the last 200, for three ways of acting: the mean,
samples (as in training) and the clipped Gaussian's mean (``act: expected``).
It then adds Gaussian noise to the scripted grasp of
``tests/workers/sim/five_finger/test_env.py`` (extended to 500 steps), on all 16
actions or on one group, to measure how much precision lifting the sphere needs.
Not part of ``python -m bench`` (about a minute); run it alone::

    python -m bench.seed002_eval_modes --out bench/out/seed002_eval_modes.json
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np


def hold(mu_x: float, sd: float, mode: str, seed: int = 0) -> dict[str, list[float]]:
    from workers.policies.hand_rl import clipped_gaussian_mean
    from workers.sim.five_finger.env import HandGraspEnv

    env = HandGraspEnv(episode_steps=500)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    mu = np.zeros(16)
    mu[0] = mu_x
    sds = np.full(16, sd)
    points = []
    for t in range(300):
        if mode == "mean":
            a = mu
        elif mode == "sample":
            a = mu + sds * rng.standard_normal(16)
        else:
            a = clipped_gaussian_mean(mu, sds)
        env.step(a)
        if t >= 100:
            points.append(env.data.site_xpos[env.scene.grasp_site].copy())
    xs = np.array(points)
    return {"mean_m": xs.mean(0).round(4).tolist(), "std_m": xs.std(0).round(4).tolist()}


_FLEX = {f"{f}_flex": 3.0 for f in ("index", "middle", "ring", "pinky")}
_THUMB = {"thumb_abd": 1.0, "thumb_mcp": 1.0, "thumb_pip": 1.0, "thumb_dip": 1.0}
SCRIPTED_GRASP = [(25, {"thumb_abd": 0.3}), (75, {"thumb_abd": 0.3, "arm_x": 0.07, "arm_z": -0.15}),
                  (50, {**_THUMB, "arm_x": 0.07, "arm_z": -0.15, **_FLEX}),
                  (350, {**_THUMB, "arm_x": 0.07, "arm_z": 0.05, **_FLEX})]
"""(control steps, actuator targets) phases: reach, close, lift (500 steps)."""
GROUPS = {"all": range(16), "arm": range(3), "wrist": range(3, 6), "fingers": range(6, 16)}


def scripted_under_noise(sd: float, group: str, seeds: int = 3) -> dict[str, float | int | str]:
    """Return and lifts of :data:`SCRIPTED_GRASP` with N(0, sd) added to the group's actions."""
    from workers.sim.five_finger.env import HandGraspEnv
    from workers.sim.five_finger.hand import ACTUATORS

    env = HandGraspEnv(episode_steps=500, randomization={"pose_jitter_m": 0.0})
    rng = np.random.default_rng(0)
    mask = np.zeros(16)
    mask[list(GROUPS[group])] = 1.0
    returns, lifted = [], 0
    for seed in range(seeds):
        env.reset(seed=seed)
        total, info = 0.0, dict[str, Any]()
        for steps, targets in SCRIPTED_GRASP:
            ctrl = np.clip(np.zeros(16), env.scene.ctrl_low, env.scene.ctrl_high)
            for name, value in targets.items():
                ctrl[ACTUATORS.index(f"A_{name}")] = value
            action = (ctrl - 0.5 * (env.scene.ctrl_high + env.scene.ctrl_low)) / (
                0.5 * (env.scene.ctrl_high - env.scene.ctrl_low))
            for _ in range(steps):
                _, r, _, _, info = env.step(action + sd * mask * rng.standard_normal(16))
                total += r
        returns.append(total)
        lifted += bool(info.get("is_success"))
    return {"sd": sd, "group": group, "episodes": seeds, "lifted": lifted, "mean_return": round(float(np.mean(returns)), 2)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("bench/out/seed002_eval_modes.json"))
    args = ap.parse_args()
    t0 = time.process_time()
    rows = [{"mu_x": mu_x, "sd": sd, "mode": mode, **hold(mu_x, sd, mode)}
            for sd in (3.0, 2.5) for mu_x in (0.0, 0.5, 1.0) for mode in ("mean", "sample", "expected")]
    noise = [scripted_under_noise(0.0, "all", seeds=1)]
    noise += [scripted_under_noise(0.3, g) for g in GROUPS]
    for r in rows + noise:
        print(json.dumps(r))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"cpu_s": round(time.process_time() - t0, 2), "hold": rows,
                                    "scripted_grasp_under_noise": noise}, indent=1))


if __name__ == "__main__":
    main()
