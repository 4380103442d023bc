"""Issue 9 item 4: the same sim campaign on one Ray node, then on two (loopback).

Both clusters are ``ray.cluster_utils.Cluster`` on this machine, every node with
the same CPUs (1 each on a 2-core machine), so the CPU ratio is 2 and
``efficiency = speed-up / 2``. Each configuration runs in a fresh process with a
fresh ``$GRASPCAMP_HOME``; the time is ``run_campaign``'s elapsed (Ray start-up
excluded, worker start-up included). On a machine shared with other work the
second node competes for the same cores: read the efficiency as a lower bound.

Run one configuration by hand: ``python -m bench.scaling --nodes 2 --trials 40``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from bench.campaign import counts, require_all_done
from bench.reporting import cpu_count, ratio

ROOT = Path(__file__).resolve().parent.parent
CAMPAIGN = """\
name: bench_scaling
seed: 4
backend: sim
objects: [beef_tomato, navel_orange]
policies:
  scripted:
    type: teleop-v1
blocks:
  - name: main
    policies: [scripted]
    trials: {per_object}
sim:
  duration_s: 6.0
"""


def run_configuration(nodes: int, cpus_per_node: int, trials: int) -> dict[str, Any]:
    """Start a ``nodes``-node cluster, run the campaign on it, return its timings."""
    import ray
    from ray.cluster_utils import Cluster

    from orchestrator.run.prepare import prepare_campaign
    from orchestrator.run.scheduler import run_campaign
    from orchestrator.store.sqlite import Store

    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": cpus_per_node})
    try:
        for _ in range(nodes - 1):
            cluster.add_node(num_cpus=cpus_per_node)
        cluster.wait_for_nodes()
        ray.init(address=cluster.address, log_to_driver=False)
        with tempfile.TemporaryDirectory(prefix="graspcamp-bench-") as home:
            os.environ["GRASPCAMP_HOME"] = home
            text = CAMPAIGN.format(per_object=max(1, trials // 2))
            with Store(Path(home) / "graspcamp.sqlite") as store:
                prepared = prepare_campaign(store, text=text, source="bench/scaling.py")
                t0 = time.perf_counter()
                summary = run_campaign(store, prepared.name, ray_address=cluster.address)
                wall = time.perf_counter() - t0
                with store.transaction() as conn:
                    used = [r[0] for r in conn.execute(
                        "SELECT DISTINCT node FROM trials WHERE campaign = ?", (prepared.name,))]
            states = counts(Path(home) / "graspcamp.sqlite", prepared.name)
            require_all_done(states, f"{nodes}-node campaign")
    finally:
        ray.shutdown()
        cluster.shutdown()
    return {"nodes": nodes, "cpus": nodes * cpus_per_node, "trials": summary.counts["total"],
            "done": summary.counts["done"], "errored": summary.counts["errored"],
            "elapsed_s": summary.elapsed_s, "wall_s": wall, "worker_processes": len(used)}


def _in_subprocess(nodes: int, cpus_per_node: int, trials: int) -> dict[str, Any]:
    cmd = [sys.executable, "-m", "bench.scaling", "--nodes", str(nodes), "--cpus-per-node",
           str(cpus_per_node), "--trials", str(trials)]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=False)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"{nodes}-node run failed (exit {proc.returncode}): "
                           f"{(proc.stdout + proc.stderr)[-2000:]}")
    result: dict[str, Any] = json.loads(lines[-1])
    return result


def run(quick: bool) -> dict[str, Any]:
    trials = 24 if quick else 120
    per_node = max(1, cpu_count() // 2)
    one = _in_subprocess(1, per_node, trials)
    two = _in_subprocess(2, per_node, trials)
    rows = []
    for r in (one, two):
        rows.append({"case": f"{r['nodes']} node{'s' * (r['nodes'] > 1)} x {per_node} CPU",
                     "cpus": r["cpus"], "trials": r["done"], "errored": r["errored"],
                     "elapsed_s": r["elapsed_s"],
                     "trials_per_s": ratio(r["done"], r["elapsed_s"]),
                     "worker_processes": r["worker_processes"]})
    speedup = ratio(rows[1]["trials_per_s"], rows[0]["trials_per_s"])
    cpu_ratio = two["cpus"] / one["cpus"]
    efficiency = speedup / cpu_ratio if speedup is not None else None
    return {
        "title": "one Ray node vs two on loopback, the same sim campaign",
        "rows": rows,
        "ratios": [{"metric": "trials_per_s", "baseline": rows[0]["case"], "label": "speed-up"}],
        "figures": {"speedup": speedup, "cpu_ratio": cpu_ratio, "efficiency": efficiency},
        "goals": {"efficiency": "close to 1 (speed-up = CPU ratio)"},
        "bound_by": "the cores of one machine: both nodes share its 2 cores with the driver "
                    "and with other users",
        "notes": [f"{trials} teleop-v1 trials of 6 s on 2 produce; elapsed is run_campaign's, "
                  "worker start-up included"],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.scaling")
    parser.add_argument("--nodes", type=int, default=1)
    parser.add_argument("--cpus-per-node", type=int, default=1)
    parser.add_argument("--trials", type=int, default=24)
    args = parser.parse_args(argv)
    print(json.dumps(run_configuration(args.nodes, args.cpus_per_node, args.trials)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
