"""When may the scheduler send a trial to a hardware station?

The answer comes from the station side (``workers.stations.station_ready``), so the
scheduler never talks to a driver itself. A station trial is held while no live Ray node offers the station's resource,
or while ``workers.stations.station_ready(name)`` says the station is not ready
(operator absent, station unhealthy). A station whose node Ray declared dead (a
cut link, a crashed machine) is *unreachable*, and the reason says so and names
the node; its trials stay pending until a node offers the station again. A station that lost a trial is unhealthy
until ``station_ready`` says ok again. Checks are throttled: they may talk to
the station.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from orchestrator.store.sqlite import Store

log = logging.getLogger(__name__)

CHECK_EVERY_S = 2.0


def station_resource(station: str) -> str:
    """The Ray custom resource a station's node offers (one unit: one trial at a time)."""
    return f"station:{station}"


def _load_station_ready() -> Callable[[str], tuple[bool, str]] | None:
    import importlib

    try:
        module = importlib.import_module("workers.stations")
    except ImportError:
        return None
    fn: Callable[[str], tuple[bool, str]] | None = getattr(module, "station_ready", None)
    return fn


class StationGate:
    """Throttled readiness of the stations one campaign run uses."""

    def __init__(self, ray: Any) -> None:
        self.ray = ray
        self._checked: dict[str, tuple[float, bool, str]] = {}
        self._unhealthy: dict[str, str] = {}
        self._homes: dict[str, tuple[str, str]] = {}  # station -> (node id, address) offering it
        self._note: str | None = None
        self._station_ready = _load_station_ready()

    def ready(self, station: str) -> tuple[bool, str]:
        """(True, "") when a trial may be dispatched now; else (False, why)."""
        now = time.monotonic()
        cached = self._checked.get(station)
        if cached and now - cached[0] < CHECK_EVERY_S:
            return cached[1], cached[2]
        ok, reason = self._check(station)
        if ok:
            self._unhealthy.pop(station, None)
        elif station in self._unhealthy:
            reason = f"{reason} (lost a trial: {self._unhealthy[station]})"
        self._checked[station] = (now, ok, reason)
        return ok, reason

    def _check(self, station: str) -> tuple[bool, str]:
        try:
            offered = self.ray.cluster_resources().get(station_resource(station), 0)
        except Exception as e:  # GCS unreachable for a moment: hold, say why
            return False, f"cannot query the cluster: {e}"
        if offered:
            self._remember_node(station)
        else:
            lost = self._dead_node_of(station)
            if lost is not None:
                return False, (
                    f"unreachable: its node {lost} was declared dead (link or machine down); "
                    "its trials wait for the node to rejoin"
                )
            return False, (
                f"no worker node offers it; run `graspcamp worker start --head HOST:PORT "
                f"--station {station}` on the station's machine"
            )
        if self._station_ready is None:
            return True, ""
        try:
            return self._station_ready(station)
        except Exception as e:  # a broken driver check holds the station rather than crashing the run
            log.warning("station_ready(%s) failed", station, exc_info=True)
            return False, f"readiness check failed: {type(e).__name__}: {e}"

    def _remember_node(self, station: str) -> None:
        """Note which node offers ``station`` (a dead node's entry in Ray lists no resources)."""
        resource = station_resource(station)
        try:
            nodes = self.ray.nodes()
        except Exception:  # GCS unreachable for a moment: look again at the next check
            return
        for n in nodes:
            if n.get("Alive") and resource in (n.get("Resources") or {}):
                self._homes[station] = (n["NodeID"], str(n.get("NodeManagerAddress") or n["NodeID"][:12]))

    def _dead_node_of(self, station: str) -> str | None:
        """The address of the node that offered ``station`` if Ray declared it dead, else None."""
        home = self._homes.get(station)
        if home is None:
            return None
        try:
            nodes = self.ray.nodes()
        except Exception:  # GCS unreachable for a moment: no claim either way
            return None
        if any(n["NodeID"] == home[0] and n.get("Alive") for n in nodes):
            return None
        return home[1]

    def nodes_died(self) -> None:
        """A node just died: look at every station afresh at the next ``ready``."""
        self._checked.clear()

    def lost(self, station: str, reason: str) -> None:
        """A trial was interrupted: the station is unhealthy until ``station_ready`` says ok."""
        self._unhealthy[station] = reason
        self._checked.pop(station, None)

    def publish(
        self, store: Store, campaign: str, waiting: Sequence[tuple[str, str]], others: Sequence[str] = ()
    ) -> None:
        """Show why station trials wait, ``(station, reason)`` each, in the campaign's
        note and its ``waiting`` list, after them ``others`` (e.g. training jobs that wait
        for resources) in the note; written only on change."""
        parts = [f"station {station}: {reason}" for station, reason in waiting] + list(others)
        note = "; ".join(parts) or None
        if note != self._note:
            self._note = note
            store.set_note(
                campaign, note, waiting=[{"station": s, "reason": r} for s, r in waiting]
            )
