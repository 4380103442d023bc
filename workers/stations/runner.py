"""``run_station_trial``: the ``station`` backend of ``workers.trial.run_trial``.

It runs in a Ray task on the station's node (the task asks for the node's
``station:<name>`` resource, so a station never runs two trials). One trial:

1. read the driver config from the station agent; connect and take the lease;
2. ``reset``: the robot goes home and says where the produce must go;
3. the operator console shows that (blinded) and the operator confirms the reset;
4. ``run``: the policy closes the loop on the streamed observations; every step
   goes to the MCAP log, as for sim;
5. the operator scores the grasp on Table II's two scales (and may add a note);
6. the lease is released; the outcome carries the operator's scores.

A lost lease, connection or operator raises ``StationLostError`` (the trial
is interrupted and re-queued, never counted); the agent is told, so the station
stays unhealthy until it answers again.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Literal

from workers.contract import Outcome
from workers.errors import StationLostError, WorkerError
from workers.stations.protocol import (
    OperatorDetachedError,
    OperatorStopError,
    Placement,
    StationBusyError,
    StationConfigError,
    StationRun,
    StationStep,
)

if TYPE_CHECKING:
    from workers.contract import TrialSpec
    from workers.mcap_log import Primitive, TrialLog
    from workers.stations.desk import OperatorLink


class OperatorScoreError(WorkerError):
    """The operator's answer is not a pair of 0-4 scores (a console bug)."""


def run_station_trial(spec: TrialSpec, policy: Any) -> tuple[Outcome, bytes | None]:
    """Run ``spec`` on its station with ``policy``; see the module docstring."""
    from workers.mcap_log import DEFAULT_RATE_HZ, TrialLog, trial_metadata
    from workers.stations import build_driver, report_station_lost, station_config
    from workers.stations.desk import OperatorLink, trial_view

    name = spec.station
    if not name:
        raise StationConfigError(
            f"trial {spec.key}: backend {spec.backend!r} is not 'station:<name>'"
        )
    config = station_config(name)
    driver = build_driver(name, config["driver"], config["options"])
    logging = spec.logging
    log = TrialLog(
        {**trial_metadata(spec), "station": name, "driver": config["driver"]},
        rate_hz=float(logging.get("rate_hz", DEFAULT_RATE_HZ)),
        enabled=bool(logging.get("enabled", True)),
    )
    desk = OperatorLink(name)  # no operator: interrupted before the robot moves
    try:
        with driver:
            placement = driver.reset(spec)
            desk.ask({"kind": "reset", **trial_view(spec, placement, name)}, alive=driver.check_alive)
            with log:
                log.scene(scene_primitives(spec, placement))
                log.event(0.0, "reset_confirmed", placement=placement.instructions)
                desk.run_started(spec.key)
                try:
                    run = driver.run(spec, policy, lambda step: _run_step(log, desk, spec.key, step))
                except StationLostError as e:  # the console announces it at once
                    desk.run_ended(spec.key, withdrawn=str(e))
                    raise
                desk.run_ended(spec.key)
                log.event(run.duration_s, "run_end", steps=run.steps)
                # The run is over and its data complete: a station lost while the
                # operator scores does not void the trial, so no liveness check here.
                answer = desk.ask({
                    "kind": "score", "key": spec.key, "campaign": spec.campaign,
                    "object": spec.object, "duration_s": run.duration_s,
                })  # fmt: skip
                outcome = scored_outcome(spec, run, answer, station=name)
                log.outcome(outcome.to_dict())
    except StationLostError as e:
        if not isinstance(e, OperatorDetachedError | StationBusyError | OperatorStopError):
            report_station_lost(name, str(e))
        raise
    return outcome, log.data


def scored_outcome(
    spec: TrialSpec, run: StationRun, answer: Mapping[str, Any], *, station: str
) -> Outcome:
    """The trial's outcome: the operator's two scores plus what the robot measured."""
    try:
        prehensile = float(answer["prehensile"])
        quality = float(answer["quality"])
    except (KeyError, TypeError, ValueError) as e:
        raise OperatorScoreError(f"operator answer {dict(answer)!r} lacks the two scores") from e
    for label, value in (("prehensile", prehensile), ("quality", quality)):
        if not (math.isfinite(value) and 0.0 <= value <= 4.0):
            raise OperatorScoreError(f"operator {label} score {value!r} is not in 0-4")
    success = meets_success(spec.success, prehensile, quality)
    extras: dict[str, Any] = {
        **run.extras,
        "scored_by": "operator",
        "station": station,
        "station_steps": run.steps,
    }
    if answer.get("operator"):
        extras["operator"] = str(answer["operator"])
    if answer.get("note"):
        extras["operator_note"] = str(answer["note"])
    if run.station_scores is not None:
        extras["station_scores"] = dict(run.station_scores)
    return Outcome(
        success=success,
        prehensile_score=prehensile,
        quality_score=quality,
        peak_force_n=run.peak_force_n,
        lift_height_m=run.lift_height_m,
        duration_s=run.duration_s,
        slip_time_s=run.slip_time_s,
        extras=extras,
    )


def meets_success(criteria: Mapping[str, Any], prehensile: float, quality: float) -> bool:
    """The spec's success criteria (defaults as ``run_null_trial``: a complete move)."""
    return prehensile >= float(criteria.get("min_prehensile", 4.0)) and quality >= float(
        criteria.get("min_quality", 0.0)
    )


def _run_step(log: TrialLog, desk: OperatorLink, key: str, step: StationStep) -> None:
    """One control step: log it, then honour the operator's emergency stop (raising makes
    the driver stop the robot and release the lease)."""
    _log_step(log, step)
    desk.check_estop(key)


def _log_step(log: TrialLog, step: StationStep) -> None:
    obs = step.observation
    g_pos = obs["g_pos"]
    pose = step.object_pose or _compose(g_pos, obs.get("obj_rel"))
    log.step(
        step.t, g_pos=g_pos, obj_pose=pose, f_prs=obs.get("f_prs", ()), f_mot=obs.get("f_mot", ()),
        command=step.command or (), contact_force=step.contact_force_n,
    )  # fmt: skip


def _compose(g_pos: Sequence[float], rel: Sequence[float] | None) -> list[float]:
    """World pose of the object from the wrist pose and the object's wrist-relative pose."""
    if rel is None or len(rel) != 7:
        return list(g_pos)  # not tracked: log it at the wrist rather than invent a pose
    px, py, pz, w1, x1, y1, z1 = g_pos
    rx, ry, rz, w2, x2, y2, z2 = rel
    # Rotate the relative position by the wrist quaternion (v' = q v q*).
    tx, ty, tz = 2 * (y1 * rz - z1 * ry), 2 * (z1 * rx - x1 * rz), 2 * (x1 * ry - y1 * rx)
    wx = rx + w1 * tx + (y1 * tz - z1 * ty)
    wy = ry + w1 * ty + (z1 * tx - x1 * tz)
    wz = rz + w1 * tz + (x1 * ty - y1 * tx)
    return [
        px + wx, py + wy, pz + wz,
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    ]  # fmt: skip


def scene_primitives(spec: TrialSpec, placement: Placement) -> list[Primitive]:
    """The table under the placement and the produce, for Foxglove's 3D panel."""
    from workers.mcap_log import Primitive
    from workers.sim.catalog import get_object

    obj = get_object(spec.object, spec.object_overrides or None)
    size = tuple(2.0 * s for s in obj.size_m)
    shape: Literal["box", "sphere", "cylinder"]
    if obj.shape == "sphere":
        shape, extent = "sphere", (size[0], size[0], size[0])
    elif obj.shape == "ellipsoid":
        shape, extent = "sphere", (size[0], size[1], size[2])
    elif obj.shape == "box":
        shape, extent = "box", (size[0], size[1], size[2])
    else:  # cylinder, capsule: radius, half-length
        cap = size[0] if obj.shape == "capsule" else 0.0
        shape, extent = "cylinder", (size[0], size[0], size[1] + cap)
    x, y, _ = placement.position_m
    r, g, b, a = obj.rgba
    return [
        Primitive("table", "box", (0.8, 0.8, 0.02), position=(x, y, placement.table_z_m - 0.01),
                  color=(0.55, 0.45, 0.35, 1.0)),
        Primitive("object", shape, extent, frame="object", color=(r, g, b, a)),
    ]  # fmt: skip
