"""Driver of test_partition, run inside the head's network namespace (see that test).

Joins the two-host cluster at ADDRESS (the head, started by ``graspcamp serve``,
has no CPUs; the worker node in namespace WORKER_NS has the only CPU and the
station ``arm``, an emulator behind it), attaches an operator console, runs a
campaign of counted CPU trials and station trials, cuts the worker's link
mid-campaign (``ip link set LINK down``), waits past Ray's declaring the node
dead, reads ``graspcamp status --format json`` while cut, brings the link back,
restarts the worker node (a node Ray declared dead never rejoins: its raylet
exits), lets the campaign finish, and prints one JSON line with what happened.

Usage: python -m tests.orchestrator.partition_driver HOME ADDRESS WORKER_NS LINK WORKER_CMD_JSON KEEP_PID
(KEEP_PID: the emulator's pid, which the restart leaves alone: the robot is not Ray's.)
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

CPU_TRIALS, STATION_TRIALS = 10, 8  # station trials are paced by its gate: some remain at the cut
SLEEP_S, STATION_S = 1.0, 0.6
STATION = "arm"
TRIALS = CPU_TRIALS + STATION_TRIALS


def _ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, timeout=30)


def _ns_pids(ns: str) -> list[int]:
    out = subprocess.run(["ip", "netns", "pids", ns], capture_output=True, text=True, timeout=10).stdout
    return [int(p) for p in out.split()]


def _wait(predicate: Any, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise SystemExit(f"timed out after {timeout_s:.0f} s: {what}")
        time.sleep(0.2)


def _port_open(address: str) -> bool:
    host, _, port = address.rpartition(":")
    try:
        socket.create_connection((host, int(port)), timeout=1).close()
    except OSError:
        return False
    return True


def _status(home: Path) -> dict[str, Any]:
    """``graspcamp status cut --format json``, as a user on the head would run it."""
    env = {**os.environ, "GRASPCAMP_HOME": str(home)}
    env.pop("GRASPCAMP_SERVER", None)
    got = subprocess.run([sys.executable, "-m", "orchestrator.cli", "status", "cut", "--format", "json"],
                         capture_output=True, text=True, timeout=60, env=env, check=True)  # fmt: skip
    return dict(json.loads(got.stdout))


def _specs(counts: Path) -> list[Any]:
    from workers.contract import TrialSpec

    common = {"campaign": "cut", "spec_hash": "h", "block": "main", "policy": "p",
              "policy_type": "noop-v1", "object": "navel_orange"}  # fmt: skip
    cpu = [TrialSpec(key=f"cut-{i:05d}", index=i, seed=i, backend="test-counted", **common,
                     policy_params={"sleep_s": SLEEP_S, "count_dir": str(counts)})
           for i in range(CPU_TRIALS)]  # fmt: skip
    arm = [TrialSpec(key=f"arm-{i:05d}", index=CPU_TRIALS + i, seed=i, backend=f"station:{STATION}",
                     **common, policy_params={"test_station_s": STATION_S, "count_dir": str(counts)})
           for i in range(STATION_TRIALS)]  # fmt: skip
    return cpu + arm


def main(home: Path, address: str, worker_ns: str, link: str, worker_cmd: list[str], keep: int) -> dict[str, Any]:
    t0 = time.monotonic()
    marks: dict[str, float] = {}

    def mark(what: str) -> None:
        marks[what] = round(time.monotonic() - t0, 1)
        print(f"partition_driver: {what} at {marks[what]} s", file=sys.stderr, flush=True)

    _wait(lambda: _port_open(address), 120, "the head (graspcamp serve) to open its port")
    import ray

    from orchestrator.run.scheduler import RunSummary, run_campaign
    from orchestrator.store.sqlite import Store
    from tests.orchestrator.ray_plugins import register, runtime_env
    from tests.workers.stations.harness import ConsoleThread
    from workers.stations import station_ready

    mark("head_up")
    register()
    for attempt in range(3):  # a GCS starved of CPU on a loaded machine times out a join
        try:
            ray.init(address=address, runtime_env=runtime_env(), log_to_driver=False, namespace="graspcamp")
            break
        except ConnectionError:
            if attempt == 2:
                raise
            time.sleep(2.0)
    out: dict[str, Any] = {}
    cpu_node = lambda: [n["NodeID"] for n in ray.nodes() if n["Alive"] and n["Resources"].get("CPU")]  # noqa: E731
    _wait(lambda: bool(cpu_node()), 120, "the worker node to join")
    mark("worker_joined")
    console = ConsoleThread(STATION, [])  # the desk actor lives on the head's node, with its driver
    _wait(lambda: station_ready(STATION)[0], 60, f"station {STATION} ready: {station_ready(STATION)}")
    mark("station_ready")
    desk = ray._private.state.actors(console.console._actor._actor_id.hex())
    out["desk_on_head"] = desk["Address"]["NodeID"] not in cpu_node()
    counts = home / "executions"
    counts.mkdir(parents=True)
    with Store(home / "graspcamp.sqlite") as store:
        store.create_campaign("cut", spec_hash="h", spec_yaml="", trials=_specs(counts), retries=0)
        result: dict[str, RunSummary] = {}
        thread = threading.Thread(target=lambda: result.update(s=run_campaign(store, "cut")), daemon=True)
        thread.start()
        trial_states = lambda: dict(  # noqa: E731
            store._conn().execute("SELECT key, state FROM trials WHERE campaign = 'cut'").fetchall()
        )
        done = lambda prefix: sum(  # noqa: E731
            1 for k, s in trial_states().items() if k.startswith(prefix) and s == "done"
        )
        def executing() -> set[str]:  # started on the worker (counted), not done
            states = trial_states()
            return {p.name.split(".")[0] for p in counts.iterdir()} - {k for k, s in states.items() if s == "done"}

        # Cut while a CPU trial runs (it sleeps SLEEP_S; this looks every 0.2 s), once the
        # cut node has done some of each kind.
        _wait(lambda: done("cut-") >= 1 and done("arm-") >= 1 and any(k.startswith("cut-") for k in executing()),
              120, "some CPU and station trials done, a CPU trial running")  # fmt: skip
        [old] = cpu_node()
        mark("cut")
        _ip("netns", "exec", worker_ns, "ip", "link", "set", link, "down")
        cut_at = time.monotonic()
        out["done_at_cut"] = {"cpu": done("cut-"), "station": done("arm-")}
        alive = lambda: any(n["NodeID"] == old and n["Alive"] for n in ray.nodes())  # noqa: E731
        _wait(lambda: not alive(), 90, "Ray to declare the cut node dead")
        out["declared_dead_after_s"] = round(time.monotonic() - cut_at, 1)
        time.sleep(2.0)  # the scheduler polls twice a second; the station gate every 2 s
        states = trial_states()
        started = {p.name.split(".")[0] for p in counts.iterdir()}
        # No result crosses a cut link, so what was not done by now was in flight at the cut.
        out["in_flight_at_cut"] = sorted(k for k in started if states[k] != "done")
        tally = lambda prefix: {  # noqa: E731
            s: sum(1 for k, v in states.items() if k.startswith(prefix) and v == s) for s in set(states.values())
        }
        out["states_while_cut"] = {"cpu": tally("cut-"), "station": tally("arm-")}
        out["done_while_cut"] = {"cpu": done("cut-"), "station": done("arm-")}
        out["status_while_cut"] = _status(home)
        out["ready_while_cut"] = station_ready(STATION)
        out["console_while_cut"] = {"alive": console.thread.is_alive(), "error": repr(console.error)}
        out["cut_s"] = round(time.monotonic() - cut_at, 1)
        _ip("netns", "exec", worker_ns, "ip", "link", "set", link, "up")
        # The cut node learns it was declared dead and its raylet exits; a bounded wait, then
        # whatever is left of its Ray goes, as a supervisor restarting the node would do.
        ray_pids = lambda: [p for p in _ns_pids(worker_ns) if p != keep]  # noqa: E731
        _wait(lambda: not ray_pids() or time.monotonic() - cut_at > out["cut_s"] + 15, 30, "")
        out["old_node_exited_by_itself"] = not ray_pids()
        for pid in ray_pids():
            subprocess.run(["kill", "-9", str(pid)], check=False)
        _wait(lambda: not ray_pids(), 20, "the old node's processes gone")
        mark("restart")
        node = subprocess.Popen(worker_cmd, start_new_session=True, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)  # fmt: skip
        out["new_worker_pid"] = node.pid
        _wait(lambda: bool(cpu_node()), 120, "the restarted worker node to join")
        mark("rejoined")
        thread.join(timeout=120)
        mark("campaign_done")
        out["summary"] = result["s"].to_dict() if "s" in result else None
        out["counts"] = store.counts("cut")
        out["status_after"] = _status(home)
        out["events"] = [e["kind"] for e in store.events("cut")]
        rows = store._conn().execute(
            "SELECT key, seed, success, attempts, node FROM trials WHERE campaign = 'cut'"
        ).fetchall()
        out["nodes"] = sorted({r["node"].rpartition("@")[2] for r in rows if r["node"]})
        out["recorded"] = {r["key"]: {"seed": r["seed"], "success": r["success"], "attempts": r["attempts"]}
                           for r in rows}  # fmt: skip
    out["console_after"] = {"alive": console.thread.is_alive(), "error": repr(console.error)}
    console.stop()
    console.thread.join(timeout=10)
    executions: dict[str, int] = {}
    for p in counts.iterdir():
        key = p.name.split(".")[0]
        executions[key] = executions.get(key, 0) + 1
    out["executions"] = executions
    ray.shutdown()
    out["marks_s"] = marks
    return out


if __name__ == "__main__":
    home, address, ns, link, cmd, keep = sys.argv[1:7]
    print(json.dumps(main(Path(home), address, ns, link, json.loads(cmd), int(keep))), flush=True)
