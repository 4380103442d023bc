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

from orchestrator.errors import GraspcampError
from orchestrator.stations_gate import station_resource

STATION_LABEL = "graspcamp.io/station"
_STATION_NAME = re.compile(r"^[A-Za-z0-9]([A-Za-z0-9_.-]{0,61}[A-Za-z0-9])?$")
_HEAD = re.compile(r"^[A-Za-z0-9_.\-\[\]:]+:\d{1,5}$")


def worker_start_command(
    head: str, *, cpus: int | None = None, station: str | None = None, block: bool = False
) -> list[str]:
    """The ``ray start`` command line that joins ``head`` (``HOST:PORT``) as a worker node.

    Raises:
        GraspcampError: a malformed head address or station name.
    """
    if not _HEAD.match(head):
        raise GraspcampError(
            f"--head {head!r} is not HOST:PORT", hint="e.g. --head 10.0.0.5:6379 (the head's GCS port)"
        )
    if cpus is not None and cpus < 0:
        raise GraspcampError(f"--cpus {cpus} is negative", hint="give 0 or more CPUs")
    cmd = [sys.executable, "-m", "ray.scripts.scripts", "start", "--address", head]
    if cpus is not None:
        cmd += ["--num-cpus", str(cpus)]
    if station is not None:
        if not _STATION_NAME.match(station):
            raise GraspcampError(
                f"--station {station!r} is not a valid station name",
                hint="use letters, digits, '-', '_' or '.', starting and ending with a letter or digit",
            )
        cmd += ["--resources", json.dumps({station_resource(station): 1})]
        cmd += ["--labels", f"{STATION_LABEL}={station}"]
    if block:
        cmd.append("--block")
    return cmd


def start_worker(
    head: str,
    *,
    cpus: int | None = None,
    station: str | None = None,
    driver: str | None = None,
    driver_options: Sequence[str] = (),
    block: bool = False,
) -> int:
    """Join ``head`` as a worker node; with ``driver``, start the station's agent too.

    The driver id and options are checked before anything starts. Returns the
    exit code of ``ray start`` (its output passes through).
    """
    if driver is not None and station is None:
        raise GraspcampError("--driver needs --station", hint="name the station the robot is")
    options: dict[str, str] = {}
    if driver is not None and station is not None:
        from workers.stations import build_driver, parse_driver_options

        options = parse_driver_options(list(driver_options))
        build_driver(station, driver, options)  # a typo fails here, before the node joins
    # With an agent to start, `ray start` must return first; we block afterwards.
    code = subprocess.call(
        worker_start_command(head, cpus=cpus, station=station, block=block and driver is None)
    )
    if code or driver is None or station is None:
        return code
    from workers.stations import start_station_agent

    connect_ray(head)
    start_station_agent(station, driver, options)
    if block:
        _block_until_interrupted()
    return 0


def _block_until_interrupted() -> None:
    import time

    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        subprocess.call([sys.executable, "-m", "ray.scripts.scripts", "stop"])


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
        raise GraspcampError("ray is not installed", hint="pip install 'ray[default]'") from e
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
    except ConnectionError as e:
        raise GraspcampError(
            f"cannot reach the Ray cluster at {address}: {e}",
            hint="check the head's address (ray status on the head shows it)",
        ) from e


def remote_functions() -> tuple[Any, Any]:
    """The Ray remote functions of ``orchestrator.tasks`` (trial batches, training jobs).

    ``orchestrator.tasks`` is shipped by value, so nodes need only ``workers``.
    """
    import ray
    import ray.cloudpickle

    from orchestrator import tasks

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
        from orchestrator import tasks

        _RL_REMOTE = ray.remote(tasks.train_rl)
    return _RL_REMOTE


_RL_REMOTE: Any = None
