"""The station driver registry: ``STATIONS`` (entry-point group ``graspcamp.stations``) and ``build_driver``.

Apart from the package's other entry points so the station agent, which builds
its driver, need not import the package that starts it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from workers.registry import Registry
from workers.stations.protocol import StationDriver

STATIONS = Registry("station driver", "graspcamp.stations")
STATIONS.register(
    "tcp-v1",
    "workers.stations.tcp:TcpStationDriver",
    description="a controller speaking the graspcamp station protocol over TCP (the emulator does)",
)

def build_driver(name: str, driver_id: str, options: Mapping[str, Any]) -> StationDriver:
    """Instantiate driver ``driver_id`` for station ``name`` (does not connect).

    Raises:
        UnknownIdError: with a "did you mean" over the registered drivers.
        StationConfigError: bad options.
    """
    factory = STATIONS.load(driver_id)
    driver: StationDriver = factory(name, options)
    return driver
