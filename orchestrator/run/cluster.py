"""Ray plumbing: connect to (or start) Ray, the remote functions, worker pools and nodes.

A station machine offers the custom resource ``station:<name>`` with one unit,
which is what makes Ray run at most one trial at a time on it; it also carries
the node label ``graspcamp.io/station=<name>`` so ``worker list`` can show it.
"""

from __future__ import annotations

import json
import logging
import re
import subprocess
import sys
from collections.abc import Sequence
from typing import Any

from orchestrator.errors import GraspcampError, RuntimeFailure
from orchestrator.run.stations_gate import station_resource

STATION_LABEL = "graspcamp.io/station"
# Every node (head and workers) carries the versions a campaign must not mix.
VERSION_LABELS = {"graspcamp": "graspcamp.io/graspcamp-version", "mujoco": "graspcamp.io/mujoco-version"}
_STATION_NAME = re.compile(r"^[A-Za-z0-9]([A-Za-z0-9_.-]{0,61}[A-Za-z0-9])?$")
_HEAD = re.compile(r"^[A-Za-z0-9_.\-\[\]:]+:\d{1,5}$")


def worker_start_command(
    head: str,
    *,
    cpus: int | None = None,
    station: str | None = None,
    block: bool = False,
    node_ip: str | None = None,
) -> list[str]:
    """The ``ray start`` command line that joins ``head`` (``HOST:PORT``) as a worker node.

    Raises:
        GraspcampError: a malformed head address, station name or node address.
    """
    if not _HEAD.fullmatch(head):
        raise GraspcampError(
            f"--head {head!r} is not HOST:PORT", hint="e.g. --head 10.0.0.5:6379 (the head's GCS port)"
        )
    if cpus is not None and cpus < 0:
        raise GraspcampError(f"--cpus {cpus} is negative", hint="give 0 or more CPUs")
    cmd = [sys.executable, "-m", "ray.scripts.scripts", "start", "--address", head]
    if cpus is not None:
        cmd += ["--num-cpus", str(cpus)]
    if station is not None:
        if not _STATION_NAME.fullmatch(station):
            raise GraspcampError(
                f"--station {station!r} is not a valid station name",
                hint="use letters, digits, '-', '_' or '.', starting and ending with a letter or digit",
            )
        cmd += ["--resources", json.dumps({station_resource(station): 1})]
    cmd += ["--labels", node_labels(station)]
    if node_ip is not None:
        cmd += ["--node-ip-address", check_node_ip(node_ip)]
    if block:
        cmd.append("--block")
    return cmd


def check_node_ip(address: str) -> str:
    """``--node-ip-address``: the address this node advertises to the others (an IP)."""
    import ipaddress

    try:
        return str(ipaddress.ip_address(address))
    except ValueError as e:
        raise GraspcampError(
            f"--node-ip {address!r} is not an IP address",
            hint="the address the other machines reach this one at, e.g. 10.0.0.7 or 127.0.0.1",
        ) from e


def node_labels(station: str | None = None) -> str:
    """The ``--labels`` of ``ray start`` for a node of ours: versions, and its station if any."""
    from workers.provenance import join_versions

    labels = {VERSION_LABELS[k]: _label_value(v) for k, v in join_versions().items()}
    if station is not None:
        labels[STATION_LABEL] = station
    return ",".join(f"{k}={v}" for k, v in labels.items())


def _label_value(version: str) -> str:
    # Ray label values allow letters, digits, '-', '_' and '.': 2.13.0+cpu -> 2.13.0_cpu.
    return re.sub(r"[^A-Za-z0-9_.-]", "_", version)


def check_head_versions(head: str, *, timeout_s: float = 30.0) -> None:
    """Refuse to join a head whose graspcamp or MuJoCo version differs from ours.

    Reads the head node's labels from its GCS (no Ray node is needed here yet). A head
    started without our labels (plain ``ray start --head``) cannot be checked: allowed.

    Raises:
        GraspcampError: the head is unreachable, or runs other versions (both are named).
    """
    import time

    from ray._raylet import GcsClient  # type: ignore[attr-defined]  # public API needs a local node

    from workers.provenance import join_versions

    deadline = time.monotonic() + timeout_s
    while True:  # a head whose GCS just came up registers its node a moment later
        try:
            infos = GcsClient(address=head).get_all_node_info(timeout=timeout_s)
        except Exception as e:
            raise RuntimeFailure(
                f"cannot reach the Ray head at {head}: {e}",
                hint="check the address; `graspcamp serve --ray-head-port` prints it",
            ) from e
        heads = [i for i in infos.values() if i.is_head_node and i.state == 0]  # 0: ALIVE
        if heads:
            break
        if time.monotonic() > deadline:
            raise RuntimeFailure(f"the Ray cluster at {head} has no live head node")
        time.sleep(0.5)
    labels = dict(heads[0].labels)
    ours = join_versions()
    for name, label in VERSION_LABELS.items():
        theirs = labels.get(label)
        if theirs is not None and theirs != _label_value(ours[name]):
            raise RuntimeFailure(
                f"this node has {name} {ours[name]} but the head at {head} has {name} {theirs}: "
                "a campaign must never mix engines, so this node does not join",
                hint="install the same release here from the same requirements.lock as the head",
            )


def start_worker(
    head: str,
    *,
    cpus: int | None = None,
    station: str | None = None,
    driver: str | None = None,
    driver_options: Sequence[str] = (),
    block: bool = False,
    node_ip: str | None = None,
) -> int:
    """Join ``head`` as a worker node; with ``driver``, start the station's agent on it.

    The driver id and options, and the head's versions, are checked before anything
    starts. With ``block``, the node runs as our child (``ray start --block``) and
    Ctrl-C (or SIGTERM) stops that node alone: never ``ray stop``, which would take
    down every Ray process of the machine, a head on it included. Returns the exit
    code of ``ray start`` (its output passes through).
    """
    if driver is not None and station is None:
        raise GraspcampError("--driver needs --station", hint="name the station the robot is")
    options: dict[str, str] = {}
    if driver is not None and station is not None:
        from workers.stations import build_driver, parse_driver_options

        options = parse_driver_options(list(driver_options))
        build_driver(station, driver, options)  # a typo fails here, before the node joins
    cmd = worker_start_command(head, cpus=cpus, station=station, block=block, node_ip=node_ip)
    check_head_versions(head)
    if not block:
        code = subprocess.call(cmd)
        if code == 0 and driver is not None and station is not None:
            _start_agent_on_station_node(head, station, driver, options)
        return code
    node = subprocess.Popen(cmd)
    try:
        if driver is not None and station is not None:
            _wait_for_station_node(head, station, node)
            _start_agent_on_station_node(head, station, driver, options)
        return node.wait()
    except KeyboardInterrupt:
        return _stop_own_node(node)
    except BaseException:
        _stop_own_node(node)
        raise


def _stop_own_node(node: subprocess.Popen[bytes]) -> int:
    """Stop the node we started (``ray start --block`` takes its processes with it)."""
    import signal

    if node.poll() is None:
        node.send_signal(signal.SIGTERM)
        try:
            node.wait(30)
        except subprocess.TimeoutExpired:
            node.kill()
            node.wait()
    return 130


def _wait_for_station_node(head: str, station: str, node: subprocess.Popen[bytes]) -> None:
    import time

    from workers.stations.agent import station_node_id

    connect_ray(head)
    deadline = time.monotonic() + 120
    while station_node_id(station) is None:
        if node.poll() is not None:
            raise RuntimeFailure(f"ray start exited with code {node.returncode}", hint="see its output above")
        if time.monotonic() > deadline:
            raise RuntimeFailure(f"the node of station {station!r} did not register with the head")
        time.sleep(0.5)


def _start_agent_on_station_node(head: str, station: str, driver: str, options: dict[str, str]) -> None:
    """Place the agent (which holds the driver) on the node that declared the station.

    On a machine that also runs the head, the driver process may attach to the head's
    node; the station's own node is the one whose resources name the station.
    """
    from workers.stations.agent import start_agent, station_node_id

    connect_ray(head)
    node_id = station_node_id(station)
    if node_id is None:
        raise RuntimeFailure(f"no live node offers station {station!r}")
    start_agent(station, driver, options, node_id=node_id)


def nodes() -> list[dict[str, Any]]:
    """Every node Ray knows (Ray must be connected): id, address, alive, CPUs, stations.

    Each dict: ``node``, ``address``, ``alive``, ``head``, ``cpus``, ``cpus_free``,
    ``stations`` (names), ``labels``.
    """
    import ray

    try:  # a private API, but the public state API needs the dashboard (and waits for it)
        from ray._private.state import available_resources_per_node

        free: dict[str, dict[str, float]] = dict(available_resources_per_node())
    except Exception:
        free = {}
    out = []
    for n in ray.nodes():
        resources = n.get("Resources", {}) or {}
        labels = n.get("Labels", {}) or {}
        stations = sorted(
            k.partition(":")[2] for k in resources if k.startswith(station_resource(""))
        )
        node_id = n.get("NodeID", "")
        out.append({
            "node": node_id,
            "address": f"{n.get('NodeManagerAddress', '')}:{n.get('NodeManagerPort', '')}",
            "alive": bool(n.get("Alive")),
            "head": "node:__internal_head__" in resources,
            "cpus": float(resources.get("CPU", 0.0)),
            "cpus_free": free.get(node_id, {}).get("CPU"),
            "stations": stations,
            "labels": {k: v for k, v in labels.items() if not k.startswith("ray.io/")},
        })  # fmt: skip
    return out


def connect_ray(address: str | None = None, *, num_cpus: int | None = None) -> None:
    """Join the cluster at ``address`` ("auto", "HOST:PORT"), or start a local Ray.

    Does nothing when Ray is already initialised in this process (the service,
    tests).
    """
    try:
        import ray
    except ImportError as e:  # pragma: no cover - ray is a dependency
        raise RuntimeFailure("ray is not installed", hint="pip install 'ray[default]'") from e
    if ray.is_initialized():
        return
    kwargs: dict[str, Any] = {
        "include_dashboard": False,
        "log_to_driver": False,
        "logging_level": logging.WARNING,
    }
    try:
        if address:
            ray.init(address=address, **kwargs)
        else:
            # "local": a Ray of our own, even when a `ray start` cluster runs on this machine
            # (plain ray.init() would silently join it).
            ray.init(address="local", num_cpus=num_cpus, **kwargs)
            from orchestrator.run.ray_reaper import watch

            watch()  # its agents would outlive a kill -9 (or a SIGTERM) of this process
    except ConnectionError as e:
        raise RuntimeFailure(
            f"cannot reach the Ray cluster at {address}: {e}",
            hint="check the head's address (ray status on the head shows it)",
        ) from e
    except Exception as e:  # Ray raises a bare Exception when its node is slow to start
        if address or "timed out" not in str(e).lower():
            raise
        raise RuntimeFailure(
            f"the local Ray did not start: {e}",
            hint="the machine may be overloaded: retry when it is quieter; nothing was lost "
            "(`graspcamp resume NAME` continues a campaign that had started)",
        ) from e


def remote_functions() -> tuple[Any, Any]:
    """The Ray remote functions of ``orchestrator.run.tasks`` (trial batches, training jobs).

    ``orchestrator.run.tasks`` is shipped by value, so nodes need only ``workers``.
    """
    import ray
    import ray.cloudpickle

    from orchestrator.run import tasks

    global _REMOTES
    if _REMOTES is None:
        ray.cloudpickle.register_pickle_by_value(tasks)
        _REMOTES = (ray.remote(tasks.run_batch), ray.remote(tasks.train))
    return _REMOTES


_REMOTES: tuple[Any, Any] | None = None


def rl_remote() -> Any:
    """The Ray remote function running one ``rl`` training job (``tasks.train_rl``)."""
    import ray

    remote_functions()  # registers tasks by value
    global _RL_REMOTE
    if _RL_REMOTE is None:
        from orchestrator.run import tasks

        _RL_REMOTE = ray.remote(tasks.train_rl)
    return _RL_REMOTE


_RL_REMOTE: Any = None
