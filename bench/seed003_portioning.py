"""Seed 003 on this machine: cost of the portioning scene, a reduced SAC run, its report.

    python -m bench.seed003_portioning --grasps 300 --eval 10 --out bench/out/seed003

1. Cost: random-action grasps in the env (wall seconds per grasp, simulated seconds,
   MuJoCo steps/s), and the projected cost of the full campaign from them.
2. Training: ``sac-portion-v1`` with and without augmentation, ``--grasps`` env steps
   each, in two processes, through ``workers.training.sb3.learn`` (LocalSession).
3. Evaluation: the trials of ``campaigns/seed003_spaghetti.yaml`` (trial counts cut to
   ``--eval`` per cell) through ``workers.trial.run_trial``: the same code path and the
   same seeded scenes as a campaign run; the random policy on the same scenes.
4. Report: the paper's table beside ours, a histogram, the paired |error| tests
   (``results.portioning``), written as JSON and Markdown under ``--out``.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
FULL = ROOT / "campaigns" / "seed003_spaghetti.yaml"
REFERENCE = ROOT / "campaigns" / "reference" / "seed003_spaghetti.yaml"


def measure_cost(grasps: int, seed: int = 0) -> dict[str, float]:
    """Random-action grasps: wall and simulated seconds per grasp, steps/s, pile cost."""
    import numpy as np

    from workers.sim.portioning.env import PortioningEnv
    from workers.sim.portioning.scene import TIMESTEP_S

    env = PortioningEnv("spaghetti")
    t0, c0 = time.perf_counter(), time.process_time()
    env.reset(seed=seed)
    pile_s, pile_cpu = time.perf_counter() - t0, time.process_time() - c0
    rng = np.random.default_rng(seed)
    sim0 = env.scene.sim_time_s
    t0, c0 = time.perf_counter(), time.process_time()
    weights = []
    for _ in range(grasps):
        _, _, term, trunc, info = env.step(rng.uniform(-1, 1, 4))
        weights.append(info["grasped_g"])
        if term or trunc:
            env.reset()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    sim = env.scene.sim_time_s - sim0
    # CPU seconds do not depend on how many others share the cores; wall seconds do.
    return {
        "grasps": grasps, "wall_s_per_grasp": wall / grasps, "cpu_s_per_grasp": cpu / grasps,
        "sim_s_per_grasp": sim / grasps, "mujoco_steps_per_cpu_s": sim / TIMESTEP_S / cpu,
        "mujoco_steps_per_s": sim / TIMESTEP_S / wall, "pile_wall_s": pile_s, "pile_cpu_s": pile_cpu,
        "random_mean_g": float(np.mean(weights)), "random_sd_g": float(np.std(weights, ddof=1)),
    }


def lumping_check(grasps: int, seed: int = 0) -> dict[str, Any]:
    """The same random grasps in the default tray and in one of twice as many, half as heavy bundles.

    Each grasp starts from a fresh pile of the same seed in both trays, so the two
    columns differ only by the lumping; their means and SDs say what it changes.
    """
    import numpy as np

    from workers.sim.portioning.env import SCENE_DEFAULTS, PortioningEnv

    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, (grasps, 4))
    out: dict[str, Any] = {}
    base = int(SCENE_DEFAULTS["bundles"])
    for bundles in (base, 2 * base):
        env = PortioningEnv("spaghetti", bundles=bundles)
        weights, t0 = [], time.perf_counter()
        for i, a in enumerate(actions):
            env.reset(seed=seed + i, options={"new_pile": True})
            weights.append(env.step(a)[4]["grasped_g"])
        out[str(bundles)] = {"mean_g": float(np.mean(weights)), "sd_g": float(np.std(weights, ddof=1)),
                             "weights": weights, "wall_s_per_grasp": (time.perf_counter() - t0) / grasps}
    return out


def train(name: str, augmentation: bool, grasps: int, update_every: int, seed: int) -> dict[str, Any]:
    """Train one SAC model with a LocalSession; returns its artifact and curve."""
    from workers.policies.sac_portion import sac_portion
    from workers.training.rl import LocalSession, RLJob

    job = RLJob(
        key=f"bench-{name}", policy_type="sac-portion-v1", objects=("spaghetti",),
        policy_params=_params(augmentation),
        hyper={"episodes": 10**9, "total_timesteps": grasps, "update_every": update_every,
               "learning_starts": min(100, grasps // 3), "checkpoint_every": max(grasps // 6, update_every)},
        seed=seed, cpus=1,
    )
    session = LocalSession(job)
    t0, c0 = time.perf_counter(), time.process_time()
    artifact = sac_portion.train_rl(session)
    return {"name": name, "artifact": artifact, "curve": session.curve, "wall_s": time.perf_counter() - t0,
            "cpu_s": time.process_time() - c0}


def _params(augmentation: bool) -> dict[str, Any]:
    return {"augmentation": augmentation, "target_weight_g": 50.0, "sigma_g": 5.0, "tolerance_g": 5.0}


def evaluation_specs(trials: int) -> list[Any]:
    """The full campaign's trials with every block's count cut to ``trials`` (same scenes)."""
    import yaml

    from orchestrator.campaign.expand import expand
    from orchestrator.campaign.spec import load_text

    doc = yaml.safe_load(FULL.read_text())
    for block in doc["blocks"]:
        block["trials"] = trials if block["name"] == "evaluation" else max(trials // 2, 1)
    return list(expand(load_text(yaml.safe_dump(doc), str(FULL))).trials)


def run_batch(specs: list[Any], artifacts: dict[str, bytes]) -> list[dict[str, Any]]:
    from workers.trial import run_trial

    rows = []
    for spec in specs:
        res = run_trial(spec, artifacts.get(spec.policy))
        extras = res.outcome.extras if res.outcome else {}
        rows.append({
            "policy": spec.policy, "object": spec.object, "block": spec.block, "seed": spec.seed,
            "condition": dict(spec.condition), "status": res.status, "error": res.error,
            "grasped_weight_g": extras.get("grasped_weight_g"), "success": bool(res.outcome and res.outcome.success),
            "wall_s": res.wall_s,
        })
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grasps", type=int, default=300, help="training env steps (grasps) per model")
    ap.add_argument("--update-every", type=int, default=20)
    ap.add_argument("--eval", type=int, default=10, help="evaluation trials per trial set")
    ap.add_argument("--cost-grasps", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="bench/out/seed003")
    ap.add_argument("--lumping", type=int, default=0, help="also compare N random grasps at 2x the bundles")
    ap.add_argument("--trained", help="a folder with sac_augmented.zip and sac_baseline.zip: skip training")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    cost = measure_cost(args.cost_grasps, args.seed)
    print("cost", json.dumps(cost), flush=True)
    if args.lumping:
        lumping = lumping_check(args.lumping, args.seed)
        (out / "lumping.json").write_text(json.dumps(lumping, indent=1))
        print("lumping", json.dumps({k: {kk: vv for kk, vv in v.items() if kk != "weights"}
                                     for k, v in lumping.items()}), flush=True)
    if args.trained:
        saved = json.loads((Path(args.trained) / "trained.json").read_text())
        trained = [{**t, "artifact": (Path(args.trained) / f"{t['name']}.zip").read_bytes()} for t in saved]
    else:
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            futures = [pool.submit(train, n, aug, args.grasps, args.update_every, args.seed)
                       for n, aug in (("sac_augmented", True), ("sac_baseline", False))]
            trained = [f.result() for f in futures]
        (out / "trained.json").write_text(json.dumps(
            [{k: v for k, v in t.items() if k != "artifact"} for t in trained]))
    artifacts = {t["name"]: t["artifact"] for t in trained}
    for t in trained:
        (out / f"{t['name']}.zip").write_bytes(t["artifact"])
        print("trained", t["name"], f"{t['wall_s']:.0f} s", t["curve"][-1] if t["curve"] else None, flush=True)

    specs = evaluation_specs(args.eval)
    chunks = [specs[i :: args.workers] for i in range(args.workers)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = [r for part in pool.map(run_batch, chunks, [artifacts] * len(chunks)) for r in part]
    eval_wall = time.perf_counter() - t0
    report(rows, cost, trained, eval_wall, args, out)


def report(rows: list[dict[str, Any]], cost: dict[str, float], trained: list[dict[str, Any]], eval_wall: float,
           args: argparse.Namespace, out: Path) -> None:
    from results.portioning import (
        beside_reference,
        markdown_report,
        paired_error_test,
        weight_histogram,
        weight_table,
    )
    from results.reference_file import load_reference

    done = [r for r in rows if r["status"] == "done"]
    reference = load_reference(REFERENCE)
    evaluation = [r for r in done if r["block"] == "evaluation"]
    general = [r for r in done if r["block"] == "generalization"]
    table = weight_table(evaluation, 50.0, 5.0) + weight_table(general, 50.0, 5.0, by_trial_set=False)
    edges = [0, 10, 20, 30, 40, 45, 50, 55, 60, 70, 80, 100, 200]
    hist = weight_histogram(evaluation, edges)
    tests = [paired_error_test(evaluation, "sac_augmented", "sac_baseline", 50.0),
             paired_error_test(evaluation, "sac_augmented", "random", 50.0),
             paired_error_test(evaluation, "sac_baseline", "random", 50.0)]
    md = markdown_report(table, hist, edges, tests, beside_reference(table, reference))
    # Projected cost of the full campaign from the measured per-grasp figures.
    full_eval_trials = 3 * 2 * 100 + 2 * 3 * 50
    per_trial = eval_wall * args.workers / max(len(rows), 1)
    train_per_grasp = sum(t["wall_s"] for t in trained) / (2 * args.grasps)
    train_cpu_per_grasp = sum(t.get("cpu_s", float("nan")) for t in trained) / (2 * args.grasps)
    mean_episode = _mean_episode_length(trained)
    projection = {
        "train_wall_s_per_grasp_incl_sac": train_per_grasp,
        "mean_episode_grasps_at_end": mean_episode,
        "train_cpu_s_per_grasp_incl_sac": train_cpu_per_grasp,
        "full_training_wall_hours_here": 2 * 5000 * mean_episode * train_per_grasp / 3600,
        "full_training_cpu_hours": 2 * 5000 * mean_episode * train_cpu_per_grasp / 3600,
        "full_evaluation_cpu_hours_at_cost_figure": full_eval_trials * (cost["cpu_s_per_grasp"] + cost["pile_cpu_s"])
                                                                        / 3600,
        "eval_wall_s_per_trial": per_trial,
        "full_evaluation_core_hours": full_eval_trials * per_trial / 3600,
    }
    errors = [r for r in rows if r["status"] != "done"]
    text = (f"# Seed 003 portioning, reduced run\n\nTraining: {args.grasps} grasps per model "
            f"(update every {args.update_every}); evaluation: {args.eval} trials per trial set.\n\n"
            f"Cost (random actions): {json.dumps(cost)}\n\nProjection: {json.dumps(projection)}\n\n"
            f"Errored trials: {len(errors)}\n\n" + md
            + "\nLearning curves (step, metrics):\n\n"
            + "\n".join(f"- {t['name']}: {t['curve']}" for t in trained) + "\n")
    (out / "report.md").write_text(text)
    (out / "report.json").write_text(json.dumps(
        {"cost": cost, "projection": projection, "rows": rows, "curves": {t["name"]: t["curve"] for t in trained},
         "table": [r.__dict__ if hasattr(r, "__dict__") else _row(r) for r in table]}, default=str, indent=1))
    print(text)


def _row(r: Any) -> dict[str, Any]:
    return {f: getattr(r, f) for f in r.__slots__}


def _mean_episode_length(trained: list[dict[str, Any]]) -> float:
    lengths = []
    for t in trained:
        if len(t["curve"]) >= 2:
            (s0, p0), (s1, p1) = t["curve"][-2], t["curve"][-1]
            de = p1.get("episodes", 0) - p0.get("episodes", 0)
            if de > 0:
                lengths.append((s1 - s0) / de)
    return sum(lengths) / len(lengths) if lengths else 5.0


if __name__ == "__main__":
    main()
