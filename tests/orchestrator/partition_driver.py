"""Driver of test_partition, run inside the head's network namespace (see that test).

Joins the two-host Ray cluster at ADDRESS (the head has no CPUs; the worker in
namespace WORKER_NS has the only one), runs a campaign of counted trials, cuts
the worker's link mid-campaign (``ip link set LINK down``), waits until Ray has
declared the node dead, brings the link back, restarts the worker node (a node
Ray declared dead never rejoins: its raylet exits), lets the campaign finish,
and prints one JSON line with what happened.

Usage: python -m tests.orchestrator.partition_driver HOME ADDRESS WORKER_NS LINK WORKER_CMD_JSON
"""

from __future__ import annotations

import json
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

TRIALS = 16
SLEEP_S = 0.8


def _in_ns(ns: str, *cmd: str) -> None:
    subprocess.run(["ip", "netns", "exec", ns, *cmd], check=True, timeout=30)


def _ns_pids(ns: str) -> list[int]:
    out = subprocess.run(["ip", "netns", "pids", ns], capture_output=True, text=True, timeout=10).stdout
    return [int(p) for p in out.split()]


def _wait(predicate: Any, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise SystemExit(f"timed out after {timeout_s:.0f} s: {what}")
        time.sleep(0.2)


def main(home: Path, address: str, worker_ns: str, link: str, worker_cmd: list[str]) -> dict[str, Any]:
    import ray

    from orchestrator.run.scheduler import RunSummary, run_campaign
    from orchestrator.store.sqlite import Store
    from tests.orchestrator.ray_plugins import register, runtime_env
    from workers.contract import TrialSpec

    register()
    ray.init(address=address, runtime_env=runtime_env(), log_to_driver=False)
    counts = home / "executions"
    counts.mkdir(parents=True)
    out: dict[str, Any] = {}
    with Store(home / "graspcamp.sqlite") as store:
        specs = [
            TrialSpec(
                key=f"cut-{i:05d}", campaign="cut", spec_hash="h", block="main", policy="p",
                policy_type="noop-v1", object="navel_orange", index=i, seed=i, backend="test-counted",
                policy_params={"sleep_s": SLEEP_S, "count_dir": str(counts)},
            )
            for i in range(TRIALS)
        ]  # fmt: skip
        store.create_campaign("cut", spec_hash="h", spec_yaml="", trials=specs, retries=0)
        result: dict[str, RunSummary] = {}
        thread = threading.Thread(target=lambda: result.update(s=run_campaign(store, "cut")), daemon=True)
        thread.start()
        _wait(lambda: store.counts("cut")["done"] >= TRIALS // 4, 120, "a quarter of the trials done")
        [old] = [n["NodeID"] for n in ray.nodes() if n["Alive"] and n["Resources"].get("CPU")]
        _in_ns(worker_ns, "ip", "link", "set", link, "down")
        cut_at = time.monotonic()
        out["done_at_cut"] = store.counts("cut")["done"]
        out["in_flight_at_cut"] = sorted(
            p.name.split(".")[0] for p in counts.iterdir()
            if store.trial(p.name.split(".")[0])["state"] != "done"
        )  # fmt: skip
        alive = lambda: any(n["NodeID"] == old and n["Alive"] for n in ray.nodes())  # noqa: E731
        _wait(lambda: not alive(), 90, "Ray to declare the cut node dead")
        out["declared_dead_after_s"] = round(time.monotonic() - cut_at, 1)
        out["done_while_cut"] = store.counts("cut")["done"]
        out["errored_while_cut"] = store.counts("cut")["errored"]
        _in_ns(worker_ns, "ip", "link", "set", link, "up")
        # The cut node learns it was declared dead and its raylet exits; a bounded wait, then
        # whatever is left of it goes (as a supervisor restarting the node would do).
        deadline = time.monotonic() + 20
        while _ns_pids(worker_ns) and time.monotonic() < deadline:
            time.sleep(0.5)
        out["old_node_exited_by_itself"] = not _ns_pids(worker_ns)
        for pid in _ns_pids(worker_ns):
            subprocess.run(["kill", "-9", str(pid)], check=False)
        _wait(lambda: not _ns_pids(worker_ns), 20, "the old node's processes gone")
        subprocess.run(worker_cmd, check=True, timeout=120, capture_output=True)
        thread.join(timeout=180)
        out["summary"] = result["s"].to_dict() if "s" in result else None
        out["counts"] = store.counts("cut")
        rows = store._conn().execute("SELECT DISTINCT node FROM trials WHERE campaign = 'cut'")
        out["nodes"] = sorted({r[0].rpartition("@")[2] for r in rows if r[0]})
    executions: dict[str, int] = {}
    for p in counts.iterdir():
        key = p.name.split(".")[0]
        executions[key] = executions.get(key, 0) + 1
    out["executions"] = executions
    ray.shutdown()
    return out


if __name__ == "__main__":
    home, address, ns, link, cmd = sys.argv[1:6]
    print(json.dumps(main(Path(home), address, ns, link, json.loads(cmd))), flush=True)
