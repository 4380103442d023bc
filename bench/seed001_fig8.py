"""Seed 001's Fig. 8 at a chosen budget: Q-value convergence of Q-learning / SARSA per gamma and Q0.

Not part of ``python -m bench`` (minutes to hours); run it alone::

    nice -n 10 python -m bench.seed001_fig8 --epochs 30 --demos 1 --out bench/out/seed001_fig8.json

For each algorithm x gamma x initial table it trains the real trainer
(``RLMPFactory.train_rl``) through a ``LocalSession`` on the four objects and
records the per-epoch ``mean_q`` and ``max_dq`` (the figures the campaign's rl
jobs log), then reports when each curve settled: the first epoch after which
``mean_q`` stays within ``--band`` of its final value. The demonstrations are
the same for every run (same training seed), so the curves differ only by the
algorithm, gamma and the initial table.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

OBJECTS = ("rubber_doll", "elastic_ball", "plastic_cup", "paper_cup")


def settle_epoch(values: list[float], band: float) -> int:
    """The first epoch (1-based) from which every later value is within ``band`` of the last."""
    final = values[-1]
    for i in range(len(values)):
        if all(abs(v - final) <= band for v in values[i:]):
            return i + 1
    return len(values)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    from workers.policies.rlmp import read_meta, rlmp_qlearning, rlmp_sarsa
    from workers.training.rl import LocalSession, RLJob

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--epochs", type=int, default=30)
    ap.add_argument("--demos", type=int, default=1, help="demonstrations per operator and object")
    ap.add_argument("--gammas", type=float, nargs="+", default=[0.1, 0.3, 0.5])
    ap.add_argument("--inits", nargs="+", default=["Q1", "Q2"])
    ap.add_argument("--band", type=float, default=0.1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    runs: list[dict[str, Any]] = []
    for name, factory in (("qlearning", rlmp_qlearning), ("sarsa", rlmp_sarsa)):
        for q0 in args.inits:
            for gamma in args.gammas:
                job = RLJob(key=f"{name}-{q0}-{gamma}", policy_type=f"rlmp-{name}-v1", objects=OBJECTS,
                            policy_params={"gamma": gamma, "epsilon": 0.4, "alpha": 0.2, "q_init": q0},
                            hyper={"operators": 8, "demos_per_operator": args.demos, "total_timesteps": args.epochs},
                            randomization={"mass_variation": 0.1, "size_variation": 0.05}, seed=args.seed,
                            sim={"duration_s": 7.0, "plan": {"timing": {"approach": 1.8}}})  # as the campaigns
                t0 = time.perf_counter()
                session = LocalSession(job)
                meta = read_meta(factory.train_rl(session))
                mean_q = [m["mean_q"] for _, m in session.curve]
                run = {"algorithm": name, "q_init": q0, "gamma": gamma, "wall_s": round(time.perf_counter() - t0, 1),
                       "mean_q": [round(v, 4) for v in mean_q],
                       "max_dq": [round(m["max_dq"], 4) for _, m in session.curve],
                       "success_rate": [m["success_rate"] for _, m in session.curve],
                       "settled_at_epoch": settle_epoch(mean_q, args.band),
                       "final_tables": meta["tables"]}
                runs.append(run)
                print(f"{name:9s} {q0} gamma={gamma}: mean_q {mean_q[0]:.3f} -> {mean_q[-1]:.3f}, settled at epoch "
                      f"{run['settled_at_epoch']}/{args.epochs}, last-5 success "
                      f"{sum(run['success_rate'][-5:]) / 5:.2f} ({run['wall_s']} s)", flush=True)
    out = {"epochs": args.epochs, "demos_per_operator": args.demos, "band": args.band, "runs": runs}
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(out, indent=1))
    return out


if __name__ == "__main__":
    main()
