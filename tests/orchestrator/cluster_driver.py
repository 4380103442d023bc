"""Driver of test_cluster (run as a subprocess: one process joins one Ray cluster).

Starts a two-node Ray cluster on loopback (``ray.cluster_utils.Cluster``), runs a
campaign across both nodes, kills the worker node mid-campaign, lets the run
finish and prints one JSON line: the summary and the nodes seen before the kill.

Usage: python -m tests.orchestrator.cluster_driver HOME TRIALS
"""

from __future__ import annotations

import json
import sys
import threading
import time
from pathlib import Path
from typing import Any


def nodes_seen(store: Any, campaign: str) -> set[str]:
    rows = store._conn().execute(
        "SELECT DISTINCT node FROM trials WHERE campaign = ? AND state = 'done'", (campaign,)
    )
    return {r[0].rpartition("@")[2] for r in rows if r[0]}


def main(home: Path, trials: int) -> dict[str, Any]:
    import ray
    from ray.cluster_utils import Cluster

    from orchestrator.run.scheduler import RunSummary, run_campaign
    from orchestrator.store.sqlite import Store
    from tests.orchestrator.ray_plugins import register, runtime_env
    from workers.contract import TrialSpec

    register()
    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1, "include_dashboard": False})
    worker = cluster.add_node(num_cpus=1)
    cluster.wait_for_nodes()
    ray.init(address=cluster.address, runtime_env=runtime_env(), log_to_driver=False)
    out: dict[str, Any] = {"worker_node": worker.node_id[:12]}
    try:
        with Store(home / "graspcamp.sqlite") as store:
            specs = [
                TrialSpec(
                    key=f"two-{i:05d}", campaign="two", spec_hash="h", block="main", policy="sleepy",
                    policy_type="test-sleep-v1", object="navel_orange", index=i, seed=i, backend="null",
                    policy_params={"sleep_s": 0.03},
                )
                for i in range(trials)
            ]
            store.create_campaign("two", spec_hash="h", spec_yaml="", trials=specs)
            result: dict[str, RunSummary] = {}
            thread = threading.Thread(target=lambda: result.update(s=run_campaign(store, "two")))
            thread.start()
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                seen = nodes_seen(store, "two")
                if len(seen) >= 2 and store.counts("two")["done"] >= trials // 5:
                    break
                time.sleep(0.05)
            out["before_removal"] = sorted(nodes_seen(store, "two"))
            out["done_before_removal"] = store.counts("two")["done"]
            cluster.remove_node(worker, allow_graceful=False)  # a machine dies mid-campaign
            thread.join(timeout=120)
            out["summary"] = result["s"].to_dict() if "s" in result else None
            out["after"] = sorted(nodes_seen(store, "two"))
    finally:
        ray.shutdown()
        cluster.shutdown()
    return out


if __name__ == "__main__":
    print(json.dumps(main(Path(sys.argv[1]), int(sys.argv[2]))), flush=True)
