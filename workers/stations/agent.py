"""The station agent: a detached Ray actor ``station:<name>`` on the station's node.

``graspcamp worker start --station NAME --driver ID`` starts it (through
``workers.stations.start_station_agent``) after the node joined the cluster. It
holds the station's driver configuration, which the trials running on that node
read, and probes the controller every ``probe_interval_s`` without taking the
lease. A trial that lost the station reports it here; the station then stays
unhealthy until a probe started after the loss succeeds, which is what
``station_ready`` (and so the scheduler) waits for.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Mapping
from typing import Any

from workers.contract import station_backend
from workers.stations.desk import NAMESPACE

DEFAULT_PROBE_INTERVAL_S = 0.5


def agent_actor_name(station: str) -> str:
    """The agent's actor name: the station's backend string (``station:<name>``)."""
    return station_backend(station)


class StationAgent:
    """Driver configuration and health of one station (run as a threaded Ray actor).

    Args:
        name: station name.
        driver: registered driver id (``tcp-v1``).
        options: the driver's options.
        probe_interval_s: seconds between health probes.
    """

    def __init__(
        self,
        name: str,
        driver: str,
        options: Mapping[str, Any],
        probe_interval_s: float = DEFAULT_PROBE_INTERVAL_S,
    ) -> None:
        from workers.stations.drivers import build_driver

        self.name = name
        self.driver_id = driver
        self.options = dict(options)
        self.probe_interval_s = probe_interval_s
        self._driver = build_driver(name, driver, options)  # validates id and options now
        self._lock = threading.Lock()
        self._last_ok: float | None = None
        self._last_reason = "not probed yet"
        self._lost_at = 0.0
        self._lost_reason = ""
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._probe_loop, daemon=True)
        self._thread.start()

    def config(self) -> dict[str, Any]:
        import ray

        return {
            "name": self.name, "driver": self.driver_id, "options": dict(self.options),
            "node_id": ray.get_runtime_context().get_node_id(),
        }  # fmt: skip

    def health(self) -> tuple[bool, str]:
        """(healthy, reason): healthy once a probe after the last loss succeeded."""
        with self._lock:
            if self._last_ok is None:  # the latest probe failed (or none ran yet)
                return False, f"station {self.name!r} unreachable: {self._last_reason}"
            if self._last_ok <= self._lost_at:
                return False, f"station {self.name!r} lost a trial; waiting for it to answer again"
            return True, "ok"

    def state(self) -> dict[str, Any]:
        """Diagnostics: last successful probe, last loss, the probe thread's liveness."""
        with self._lock:
            return {
                "last_ok": self._last_ok, "last_reason": self._last_reason, "lost_at": self._lost_at,
                "lost_reason": self._lost_reason, "probing": self._thread.is_alive(), "now": time.time(),
            }  # fmt: skip

    def report_lost(self, reason: str) -> None:
        """A trial lost the station: unhealthy until the next successful probe."""
        with self._lock:
            self._lost_at = time.time()
            self._lost_reason = reason

    def stop(self) -> None:
        self._stop.set()

    def _probe_loop(self) -> None:
        while True:
            started = time.time()
            ok, reason = self._driver.probe()
            with self._lock:
                if ok:
                    # A probe counts only for losses reported before it started.
                    self._last_ok = started
                else:
                    self._last_reason = reason
                    self._last_ok = None
            if self._stop.wait(self.probe_interval_s):
                return


def station_node_id(name: str) -> str | None:
    """The live Ray node that declared station ``name`` (its ``station:<name>`` resource)."""
    import ray

    resource = station_backend(name)  # the custom resource workers.stations.station_resources declares
    for n in ray.nodes():
        if n.get("Alive") and resource in (n.get("Resources") or {}):
            node_id: str = n["NodeID"]
            return node_id
    return None


def start_agent(
    name: str,
    driver: str,
    options: Mapping[str, Any],
    *,
    probe_interval_s: float = DEFAULT_PROBE_INTERVAL_S,
    node_id: str | None = None,
) -> Any:
    """Start (or replace) the detached agent of ``name`` on ``node_id``.

    Default: the node that declared the station (the robot is cabled to that machine,
    which may also run the head: the caller's own node is not necessarily it), else
    the caller's node.
    """
    import ray
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    actor_name = agent_actor_name(name)
    with contextlib.suppress(ValueError):  # ValueError: no previous agent
        ray.kill(ray.get_actor(actor_name, namespace=NAMESPACE))
    node = node_id or station_node_id(name) or ray.get_runtime_context().get_node_id()
    actor_cls: Any = ray.remote(StationAgent)
    # The name can linger for a moment after ray.kill: retry briefly.
    deadline = time.monotonic() + 10.0
    while True:
        try:
            actor = actor_cls.options(
                name=actor_name, namespace=NAMESPACE, lifetime="detached", num_cpus=0,
                max_concurrency=8,
                scheduling_strategy=NodeAffinitySchedulingStrategy(node, soft=False),
            ).remote(name, driver, dict(options), probe_interval_s)  # fmt: skip
            break
        except ValueError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.1)
    ray.get(actor.config.remote())  # surfaces a bad driver id or option now
    return actor


def stop_agent(name: str) -> bool:
    """Remove the agent of ``name``; False if there was none."""
    import ray

    try:
        actor = ray.get_actor(agent_actor_name(name), namespace=NAMESPACE)
    except ValueError:
        return False
    ray.kill(actor)
    return True
