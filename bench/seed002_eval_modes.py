"""Where a wide Gaussian policy holds the five-finger hand: sampled actions vs their mean.

The hand env clips actions to [-1, 1]. With the paper's initial deviation of 3.0,
almost every sampled action is clipped, so the hand a TRPO policy trains with is
driven by the clipped Gaussian, and acting with the Gaussian's mean in evaluation
is a different policy. This bench holds a constant Gaussian on the x slide (every
other actuator at mean 0) for 300 control steps and reports the grasp centre's
average position and spread over the last 200, for three ways of acting: the mean,
samples (as in training) and the clipped Gaussian's mean (``act: expected``).
Not part of ``python -m bench`` (a few seconds); run it alone::

    python -m bench.seed002_eval_modes --out bench/out/seed002_eval_modes.json
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("bench/out/seed002_eval_modes.json"))
    args = ap.parse_args()
    t0 = time.process_time()
    rows = [{"mu_x": mu_x, "sd": sd, "mode": mode, **hold(mu_x, sd, mode)}
            for sd in (3.0, 2.5) for mu_x in (0.0, 0.5, 1.0) for mode in ("mean", "sample", "expected")]
    for r in rows:
        print(json.dumps(r))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"cpu_s": round(time.process_time() - t0, 2), "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
