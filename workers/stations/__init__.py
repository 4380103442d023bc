"""Hardware stations: drivers, the station agent, the operator desk, the emulator.

What the rest of graspcamp calls (importing this package imports neither Ray
nor MuJoCo):

- ``STATIONS``: the driver registry (entry-point group ``graspcamp.stations``);
  ``build_driver(name, driver_id, options)``.
- ``station_resources(name)``: the Ray custom resources a station node
  advertises (``graspcamp worker start --station`` passes them to ``ray start``).
- ``check_station_driver(name, driver_id, options)``: validates before joining;
  ``start_station_agent(name, driver_id, options, ray_address=...)``: after the
  node joined, starts the detached agent that holds the driver config and probes
  the robot.
- ``station_ready(name) -> (bool, reason)``: the scheduler's gate (an agent
  is running, the station answers, an operator console is attached).
- ``parse_driver_options(["port=7000", ...])``: ``--driver-opt`` values.

A station trial (backend ``station:<name>``) runs in
``workers.stations.runner.run_station_trial`` on the station's node.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from workers.contract import station_backend
from workers.stations.drivers import STATIONS, build_driver
from workers.stations.protocol import StationConfigError

READY_TIMEOUT_S = 2.0


def station_resources(name: str) -> dict[str, float]:
    """Custom resources of a station node: trials ask for ``station:<name>: 1``."""
    return {station_backend(name): 1.0}


def parse_driver_options(pairs: Sequence[str]) -> dict[str, str]:
    """``["port=7000", "host=10.0.0.5"]`` -> a dict; a pair without ``=`` is an error."""
    out: dict[str, str] = {}
    for pair in pairs:
        key, eq, value = pair.partition("=")
        if not eq or not key.strip():
            raise StationConfigError(f"driver option {pair!r} is not key=value", hint="e.g. port=7000")
        out[key.strip()] = value.strip()
    return out


def check_station_driver(name: str, driver_id: str, options: Mapping[str, Any]) -> None:
    """Fail now (did-you-mean, bad option) rather than after the node joined."""
    build_driver(name, driver_id, options)


def start_station_agent(
    name: str,
    driver_id: str,
    options: Mapping[str, Any],
    *,
    ray_address: str | None = None,
    probe_interval_s: float = 0.5,
) -> None:
    """Start (or replace) station ``name``'s agent on this machine's Ray node.

    Call it on the station machine once its node runs (after ``ray start``).
    If this process has no Ray connection, it connects to ``ray_address``
    (default ``auto``: the local node) and disconnects afterwards; the agent
    is detached, so it outlives the caller.

    Raises:
        UnknownIdError, StationConfigError: a bad driver id or option (checked first).
        StationConfigError: Ray cannot be reached.
    """
    import ray

    from workers.stations.agent import start_agent
    from workers.stations.desk import join_ray

    check_station_driver(name, driver_id, options)
    connected_here = join_ray(ray_address)
    try:
        start_agent(name, driver_id, options, probe_interval_s=probe_interval_s)
    finally:
        if connected_here:
            ray.shutdown()


def station_config(name: str) -> dict[str, Any]:
    """The driver id and options the agent of ``name`` holds (needs Ray).

    Raises:
        StationLostError: no agent runs for ``name``.
    """
    import ray

    from workers.errors import StationLostError
    from workers.stations.agent import agent_actor_name
    from workers.stations.desk import NAMESPACE

    try:
        agent = ray.get_actor(agent_actor_name(name), namespace=NAMESPACE)
        config: Any = ray.get(agent.config.remote(), timeout=READY_TIMEOUT_S * 5)
    except ValueError as e:
        raise StationLostError(
            f"no station agent for {name!r}",
            hint=f"run `graspcamp worker start --station {name} --driver ID` on its machine",
        ) from e
    return dict(config)


def report_station_lost(name: str, reason: str) -> None:
    """Tell the agent of ``name`` that a trial lost it (best effort)."""
    import ray

    from workers.stations.agent import agent_actor_name
    from workers.stations.desk import NAMESPACE

    try:
        agent = ray.get_actor(agent_actor_name(name), namespace=NAMESPACE)
        ray.get(agent.report_lost.remote(reason), timeout=READY_TIMEOUT_S)
    except Exception:  # the agent may be gone too; the scheduler holds the station anyway
        return


def station_ready(name: str) -> tuple[bool, str]:
    """Whether trials of station ``name`` may be dispatched now, and why not.

    Ready means: the station's agent runs, its last probe (after any reported
    loss) succeeded, and an operator console is attached. Needs a connected Ray
    driver (the scheduler's); costs up to three small actor calls, so callers
    throttle it.
    """
    import ray
    from ray.exceptions import GetTimeoutError, RayActorError

    from workers.stations.agent import agent_actor_name
    from workers.stations.desk import NAMESPACE, desk_actor_name

    if not ray.is_initialized():
        return False, "Ray is not initialised in this process"
    try:
        agent = ray.get_actor(agent_actor_name(name), namespace=NAMESPACE)
    except ValueError:
        return False, (
            f"no worker serves station {name!r}: run `graspcamp worker start --station {name}"
            " --driver ID` on its machine"
        )
    try:
        health: Any = ray.get(agent.health.remote(), timeout=READY_TIMEOUT_S)
    except (GetTimeoutError, RayActorError) as e:
        # The agent runs on the station's node: a node that does not answer is cut off
        # (a link down) or overloaded; Ray declares it dead after its health checks fail.
        return False, f"unreachable: the agent on station {name!r}'s node does not answer ({type(e).__name__})"
    if not health[0]:
        return False, health[1]
    try:
        desk = ray.get_actor(desk_actor_name(name), namespace=NAMESPACE)
        desk_state: Any = ray.get(desk.ping.remote(), timeout=READY_TIMEOUT_S)
    except ValueError:
        return False, f"no operator attached to station {name!r}: run `graspcamp station attach {name}`"
    except (GetTimeoutError, RayActorError):
        return False, f"the operator console of station {name!r} does not answer"
    if desk_state.get("closed"):
        return False, f"the operator of station {name!r} is detaching"
    return True, "ready"


def stations_overview() -> list[dict[str, Any]]:
    """Every station with a running agent (needs Ray): driver, options, node, readiness, operator,
    and what the operator is asked now (``asking``, see ``OperatorDesk.ping``)."""
    import ray

    from workers.stations.desk import NAMESPACE, desk_actor_name

    names = sorted(
        a["name"].partition(":")[2]
        for a in ray.util.list_named_actors(all_namespaces=True)
        if a.get("namespace") == NAMESPACE and a["name"].startswith("station:")
    )
    rows = []
    for name in names:
        row: dict[str, Any] = {"station": name}
        try:
            row |= station_config(name)
        except Exception as e:  # an agent that just died: still list it, with why
            row["error"] = str(e)
        row["ready"], row["reason"] = station_ready(name)
        try:
            desk = ray.get_actor(desk_actor_name(name), namespace=NAMESPACE)
            info: Any = ray.get(desk.ping.remote(), timeout=READY_TIMEOUT_S)
            row["operator"] = info.get("operator") or "(attached)"
            row["asking"] = info.get("asking")  # the trial waiting for the operator
        except Exception:  # no console attached, or it is leaving
            row["operator"], row["asking"] = None, None
        rows.append(row)
    return rows


__all__ = [
    "READY_TIMEOUT_S", "STATIONS", "build_driver", "check_station_driver", "parse_driver_options",
    "report_station_lost", "start_station_agent", "station_config", "station_ready", "station_resources",
    "stations_overview",
]
