"""Per-trial randomization, drawn from the trial seed.

``Randomization.from_mapping(spec.randomization)`` validates a campaign's
mapping; ``sample(rng)`` draws one :class:`Draw` in a fixed order (every value
is drawn even when its range is a point), so the same seed always gives the
same draw whatever else changes.

The field names are the campaign spec's (``orchestrator.campaign.spec.Randomization``),
which reads its bounds and its one non-zero default from here: a campaign that
says nothing jitters the placement by ``DEFAULT_POSE_JITTER_M``. A worker's
``Randomization`` varies only what it is given (a field left out stays 0, so an
env built without one, or a hand-built trial, varies nothing it was not told to).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from workers.errors import WorkerError, did_you_mean
from workers.sim.catalog import ObjectSpec

DEFAULT_POSE_JITTER_M = 0.005
"""A campaign's placement jitter (m, each of x and y) when its ``randomization`` does not say."""
MAX_POSE_JITTER_M = 0.1
MAX_YAW_JITTER_DEG = 180.0
_MAXIMA = {"pose_jitter_m": MAX_POSE_JITTER_M, "yaw_jitter_deg": MAX_YAW_JITTER_DEG}


class RandomizationError(WorkerError):
    """A campaign's ``randomization`` mapping is malformed."""


@dataclass(frozen=True, slots=True)
class Randomization:
    """What varies from trial to trial (the campaign spec's ``randomization``).

    Attributes:
        pose_jitter_m: object x/y offset, uniform in [-j, j] each (j <= ``MAX_POSE_JITTER_M``).
        yaw_jitter_deg: object yaw about the vertical, uniform in [-j, j] (j <= 180).
        size_variation: relative half-width of a uniform scale of the size
            (mass follows at fixed density: biological size variation).
        mass_variation: relative half-width of a uniform scale of the mass.
        friction_variation: relative half-width of a uniform scale of friction.
        density_scale: [lo, hi] multiplier of the mass at fixed size (seed 002's
            "density 1 to 3"); a number means that exact factor.
        sensor_noise: [lo, hi] range of the standard deviation of Gaussian noise
            added to the observations (taxels in N, motor positions in rad),
            drawn per trial; a number means that exact deviation.
    """

    pose_jitter_m: float = 0.0
    yaw_jitter_deg: float = 0.0
    size_variation: float = 0.0
    mass_variation: float = 0.0
    friction_variation: float = 0.0
    density_scale: tuple[float, float] = (1.0, 1.0)
    sensor_noise: tuple[float, float] = (0.0, 0.0)

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None) -> Randomization:
        if not data:
            return cls()
        names = [f.name for f in fields(cls)]
        values: dict[str, Any] = {}
        for key, value in data.items():
            if key not in names:
                hint = did_you_mean(str(key), names)
                raise RandomizationError(f"randomization: unknown field {key!r}", hint=hint)
            if key in ("density_scale", "sensor_noise"):
                values[key] = _range(key, value, positive=key == "density_scale")
            else:
                values[key] = _nonneg(key, value)
                if values[key] > _MAXIMA.get(key, math.inf):
                    raise RandomizationError(f"randomization.{key}: at most {_MAXIMA[key]}, got {value!r}")
        for key in ("size_variation", "mass_variation", "friction_variation"):
            if values.get(key, 0.0) >= 1.0:
                raise RandomizationError(f"randomization.{key}: must be < 1 (a relative half-width)")
        return cls(**values)

    def merged(self, data: Mapping[str, Any] | None) -> Randomization:
        """This randomization with the fields in ``data`` replaced."""
        if not data:
            return self
        other = Randomization.from_mapping(data)
        return replace(self, **{k: getattr(other, k) for k in data})

    def sample(self, rng: np.random.Generator) -> Draw:
        u = rng.uniform(-1.0, 1.0, size=6)
        v = rng.uniform(0.0, 1.0, size=2)
        lo, hi = self.density_scale
        nlo, nhi = self.sensor_noise
        return Draw(
            dx=float(u[0]) * self.pose_jitter_m,
            dy=float(u[1]) * self.pose_jitter_m,
            yaw_rad=math.radians(float(u[2]) * self.yaw_jitter_deg),
            size_scale=1.0 + float(u[3]) * self.size_variation,
            mass_scale=(1.0 + float(u[4]) * self.mass_variation) * (lo + (hi - lo) * float(v[0])),
            friction_scale=1.0 + float(u[5]) * self.friction_variation,
            sensor_noise=nlo + (nhi - nlo) * float(v[1]),
        )


@dataclass(frozen=True, slots=True)
class Draw:
    """One trial's randomized values."""

    dx: float = 0.0
    dy: float = 0.0
    yaw_rad: float = 0.0
    size_scale: float = 1.0
    mass_scale: float = 1.0
    friction_scale: float = 1.0
    sensor_noise: float = 0.0

    def apply(self, obj: ObjectSpec) -> ObjectSpec:
        """The object as this draw makes it (size, mass and friction scaled)."""
        if self.size_scale == 1.0 and self.mass_scale == 1.0 and self.friction_scale == 1.0:
            return obj
        return replace(
            obj,
            size_m=tuple(s * self.size_scale for s in obj.size_m),
            mass_kg=obj.mass_kg * self.mass_scale * self.size_scale**3,
            friction=min(3.0, obj.friction * self.friction_scale),
        )


def _range(key: str, value: Any, *, positive: bool) -> tuple[float, float]:
    try:
        if isinstance(value, int | float) and not isinstance(value, bool):
            lo = hi = float(value)
        else:
            lo, hi = (float(v) for v in value)
    except (TypeError, ValueError) as e:
        raise RandomizationError(
            f"randomization.{key}: expected a number or [lo, hi], got {value!r}",
            hint="e.g. 0.05, or [1.0, 3.0]",
        ) from e
    if not (lo <= hi) or lo < 0 or (positive and lo <= 0):
        bound = "0 < lo <= hi" if positive else "0 <= lo <= hi"
        raise RandomizationError(f"randomization.{key}: need {bound}, got [{lo}, {hi}]")
    return (lo, hi)


def _nonneg(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or value < 0:
        raise RandomizationError(f"randomization.{key}: expected a number >= 0, got {value!r}")
    return float(value)
