"""Map what the monitor saw onto seed 000's Table II scales.

Prehensile move (continuous 0-4):

- 0: the hand never lifted the object off the table ("fails to clutch").
- slipped or dropped after lift-off: ``1 + 2 * min(1, progress / 0.9)``, where
  ``progress`` is the held path length over the nominal carry path (lift +
  transport + place). Right after lift-off gives 1, mid-way 2, close to the
  landing 3 (Table II's anchors).
- set down on the table while still held (or let go within 1.5 cm of it) after
  at least 75% of the carry: 4, a complete prehensile move.
- still held when the trial ends: 4 if the whole carry was done, else the slip
  formula (the move stopped part-way).

Quality (continuous 0-4): ``4 exp(-(damage - visible) / bruise_tolerance)`` from
the accumulated bruising dose (see :mod:`workers.sim.monitor`), and 4 while the
dose is below ``visible = VISIBLE_DOSE x bruise_tolerance``; 4 for objects that
do not bruise. The paper's marks are visual (Table II: 4 is "no visible
modification"): a dose too small to leave a mark the eye finds, such as the
few milliseconds of a finger tapping the skin as it closes, is no damage. Here
3 ~ a dose of 0.34 tolerances (small marks), 2 ~ 0.74, 1 ~ 1.44, below 1 heavy
bruising.

Success: ``prehensile >= min_prehensile`` (default 4) and ``quality >=
min_quality`` (default 0), the trial spec's ``success`` criteria.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from workers.contract import Outcome
from workers.sim.catalog import ObjectSpec
from workers.sim.monitor import MonitorRecord

DEFAULT_SUCCESS: Mapping[str, float] = {"min_prehensile": 4.0, "min_quality": 0.0}
# The least bruising dose (in bruise tolerances) that leaves a visible mark: 5% of the
# dose that costs a factor e of quality, i.e. what the continuous model would score 3.8,
# a mark of a millimetre or two; a fingertip's impact as the hand closes (a few ms over
# the threshold, ~0.002 tolerances) stays below it, a held squeeze over it does not.
VISIBLE_DOSE = 0.05


def prehensile_score(rec: MonitorRecord) -> float:
    if rec.lifted_at is None:
        return 0.0
    if rec.landed_at is not None and rec.slipped_at is None:
        return 4.0
    if rec.slipped_at is None and rec.held_at_end and rec.progress_at_end >= 1.0:
        return 4.0
    return 1.0 + 2.0 * min(1.0, rec.progress_at_end / 0.9)


def quality_score(rec: MonitorRecord, obj: ObjectSpec) -> float:
    if not obj.bruises:
        return 4.0
    visible = VISIBLE_DOSE * obj.bruise_tolerance
    return 4.0 * math.exp(-max(0.0, rec.damage - visible) / obj.bruise_tolerance)


def score_trial(
    rec: MonitorRecord,
    obj: ObjectSpec,
    success: Mapping[str, float] | None = None,
    place_xy: tuple[float, float] | None = None,
) -> Outcome:
    """The trial's :class:`~workers.contract.Outcome`.

    Args:
        place_xy: the nominal place position, for the ``place_error_m`` extra.
    """
    crit = {**DEFAULT_SUCCESS, **(success or {})}
    pre = round(prehensile_score(rec), 4)
    qual = round(quality_score(rec, obj), 4)
    extras: dict[str, Any] = {
        "damage": round(rec.damage, 6),
        "peak_pressure_pa": round(rec.peak_pressure_pa, 1),
        "progress": round(rec.progress_at_end, 4),
        "lifted_at_s": None if rec.lifted_at is None else round(rec.lifted_at, 4),
        "landed_at_s": None if rec.landed_at is None else round(rec.landed_at, 4),
        "grasped_weight_g": round(rec.grasped_mass_kg * 1000.0, 2),
        "object_mass_g": round(obj.mass_kg * 1000.0, 2),
    }
    if place_xy is not None and rec.landed_xy is not None:
        err = math.dist(place_xy, rec.landed_xy)
        extras["place_error_m"] = round(err, 4)
    slip_time = None if rec.slipped_at is None else round(rec.slipped_at, 4)
    return Outcome(
        success=pre >= crit["min_prehensile"] and qual >= crit["min_quality"],
        prehensile_score=pre,
        quality_score=qual,
        peak_force_n=round(rec.peak_force_n, 4),
        lift_height_m=round(max(0.0, rec.lift_height_m), 5),
        duration_s=round(rec.time_s, 4),
        slip_time_s=slip_time,
        extras=extras,
    )
