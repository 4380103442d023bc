"""The nominal prehensile move: approach, grasp, lift, transport, place, release.

A :class:`PrehensilePlan` is a pure function of the object's pose and size, the
hand's geometry and the phase timing (seed 000 splits its demonstrations into
the same stages). Scripted policies (the teleoperator stand-in, the impedance
controllers) query it every control step::

    plan = make_plan(object_pos, half_extents, start_pose=g_pos0)
    plan.phase_at(t).name         # "grasp"
    plan.wrist_target(t)          # (7,) xyz + quaternion wxyz
    plan.motor_target(t)          # (4,) nominal finger motor targets
    context.targets_to_action(plan.wrist_target(t + dt), plan.motor_target(t))  # a policy's PolicyContext

Wrist targets move between waypoints with a minimum-jerk profile, so the
commanded velocity is zero at every phase boundary. Pure Python + numpy.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from workers.errors import WorkerError, did_you_mean
from workers.sim.hands import Hand, ReflexHand
from workers.sim.settings import DEFAULT_DURATION_S

PHASES = ("approach", "grasp", "lift", "transport", "place", "release")
# Relative phase durations, scaled to fill the trial (a 6-s trial: 1.0, 1.0, 0.8, 1.2, 0.8, 1.2 s).
DEFAULT_TIMING: Mapping[str, float] = {
    "approach": 1.0, "grasp": 1.0, "lift": 0.8, "transport": 1.2, "place": 0.8, "release": 1.2,
}


@dataclass(frozen=True, slots=True)
class Phase:
    name: str
    start_s: float
    end_s: float

    @property
    def duration_s(self) -> float:
        return self.end_s - self.start_s

    def fraction(self, t: float) -> float:
        """How far through the phase ``t`` is, clipped to [0, 1]."""
        if self.end_s <= self.start_s:
            return 1.0
        return min(1.0, max(0.0, (t - self.start_s) / (self.end_s - self.start_s)))


@dataclass(frozen=True, slots=True)
class PlanOptions:
    """Tunable parts of the nominal move (``spec.sim["plan"]`` in a campaign).

    Attributes:
        lift_height_m: how high the object is lifted.
        place_offset_m: where it is set down, relative to where it was (x, y).
        clearance_m: palm clearance above the object's top at the grasp.
        approach_height_m: pre-grasp height above the grasp pose.
        closure: nominal finger closure during the hold, 0 (open) .. 1 (full
            motor range); beyond contact the excess sets the squeeze.
        preshape: preshape motor angle (rad); None picks one from the shape.
        yaw_rad: wrist yaw at the grasp; None aligns the finger opposition with
            the object's narrow horizontal axis.
        timing: phase name -> relative duration.
        retreat_m: how far the wrist rises after the fingers open.
    """

    lift_height_m: float = 0.12
    place_offset_m: tuple[float, float] = (0.0, 0.15)
    clearance_m: float = 0.01
    approach_height_m: float = 0.06
    closure: float = 0.7
    preshape: float | None = None
    yaw_rad: float | None = None
    timing: Mapping[str, float] = field(default_factory=lambda: dict(DEFAULT_TIMING))
    retreat_m: float = 0.08

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None) -> PlanOptions:
        """Validated options from a campaign's plain mapping (unknown keys raise)."""
        if not data:
            return cls()
        allowed = [f for f in cls.__dataclass_fields__]
        values: dict[str, Any] = {}
        for k, v in data.items():
            if k not in allowed:
                hint = did_you_mean(str(k), allowed)
                raise WorkerError(f"sim.plan: unknown option {k!r}", hint=hint)
            values[k] = tuple(v) if k == "place_offset_m" else v
        if "timing" in values:
            bad = [p for p in values["timing"] if p not in PHASES]
            if bad:
                raise WorkerError(f"sim.plan.timing: unknown phase {bad[0]!r}", hint="phases: " + ", ".join(PHASES))
            values["timing"] = {**DEFAULT_TIMING, **values["timing"]}
        return cls(**values)


@dataclass(frozen=True, slots=True)
class PrehensilePlan:
    """The nominal wrist and finger trajectory of one trial.

    Attributes:
        phases: the six phases in order, covering ``[0, duration_s]``.
        waypoints: wrist pose (7,) at the end of each phase, plus ``start``.
        quat: wrist orientation during the move (wxyz).
        closure_target: the finger motor targets (4,) of the hold.
        open_target: the finger motor targets (4,) of the open hand.
        carry_path_m: length of the nominal carry (lift + transport + place).
        object_top_z: height of the object's top at rest (world, m).
        palm_floor_z: the lowest the palm may go without the fingertips hitting
            the table (world, m).
        palm_offset_m: wrist-to-palm distance of the hand the plan was made for.
    """

    phases: tuple[Phase, ...]
    waypoints: Mapping[str, np.ndarray]
    quat: np.ndarray
    closure_target: np.ndarray
    open_target: np.ndarray
    carry_path_m: float
    object_pos: np.ndarray
    place_pos: np.ndarray
    motor_ranges: tuple[tuple[float, float], ...]
    object_top_z: float = 0.0
    palm_floor_z: float = 0.0
    palm_offset_m: float = 0.0
    _starts: tuple[float, ...] = ()

    @property
    def duration_s(self) -> float:
        return self.phases[-1].end_s

    def replanned(self, object_rel_pos: ArrayLike) -> PrehensilePlan:
        """This plan with the place and release poses corrected for the actual hold.

        A scripted policy calls it once the object is lifted, with the object's
        position in the wrist frame (``obs["obj_rel"][:3]``): the wrist then
        sets the object itself, not the nominal grasp point, onto the place
        position (2 mm above its resting height).
        """
        rel = np.asarray(object_rel_pos, dtype=float)
        world_off = _rotate(self.quat, rel)  # wrist -> object, in the world frame
        place = self.place_pos + np.array([0.0, 0.0, 0.002]) - world_off
        shift = place - self.waypoints["place"][:3]
        waypoints = dict(self.waypoints)
        # Transport to above the corrected place pose, at the same height.
        transport = self.waypoints["transport"][:3] + np.array([shift[0], shift[1], 0.0])
        waypoints["transport"] = np.concatenate([transport, self.quat])
        waypoints["place"] = np.concatenate([place, self.quat])
        waypoints["release"] = np.concatenate([self.waypoints["release"][:3] + shift, self.quat])
        return replace(self, waypoints=waypoints)

    def phase(self, name: str) -> Phase:
        for p in self.phases:
            if p.name == name:
                return p
        raise WorkerError(f"no plan phase {name!r}", hint="phases: " + ", ".join(PHASES))

    def phase_at(self, t: float) -> Phase:
        """The phase containing time ``t`` (the last one after the end)."""
        i = bisect.bisect_right(self._starts, t) - 1
        return self.phases[min(max(i, 0), len(self.phases) - 1)]

    def wrist_target(self, t: float) -> np.ndarray:
        """Target wrist pose at ``t``: (7,) position + unit quaternion (new array)."""
        ph = self.phase_at(t)
        names = ("start", *PHASES)
        i = PHASES.index(ph.name)
        a = self.waypoints[names[i]]
        b = self.waypoints[names[i + 1]]
        s = _min_jerk(ph.fraction(t))
        out = np.empty(7)
        if ph.name == "approach":
            # Approach in two legs: to the pre-grasp pose above the object, then down.
            pre = self.waypoints["pregrasp"]
            if s < 0.6:
                out[:3] = a[:3] + (pre[:3] - a[:3]) * _min_jerk(s / 0.6)
            else:
                out[:3] = pre[:3] + (b[:3] - pre[:3]) * _min_jerk((s - 0.6) / 0.4)
            out[3:] = _slerp(a[3:], b[3:], min(1.0, s / 0.6))
        else:  # Python floats: the same + - * as numpy's, without 4 ufunc calls
            (ax, ay, az), (bx, by, bz) = a[:3].tolist(), b[:3].tolist()
            out[:3] = (ax + (bx - ax) * s, ay + (by - ay) * s, az + (bz - az) * s)
            out[3:] = b[3:]
        return out

    def motor_target(self, t: float, closure: float | np.ndarray | None = None) -> np.ndarray:
        """Nominal finger motor targets at ``t`` (4,): open, closing, held, opening.

        Args:
            closure: overrides the hold targets (a scalar fraction of the motor
                range for the three fingers, or a full (4,) target vector).
        """
        hold = self.closure_target
        if closure is not None:
            c = np.asarray(closure, dtype=float)
            if c.shape == ():
                hold = hold.copy()
                for i, (lo, hi) in enumerate(self.motor_ranges[:-1]):
                    hold[i] = lo + float(c) * (hi - lo)
            else:
                hold = c
        ph = self.phase_at(t)
        if ph.name == "approach":
            return self.open_target.copy()
        if ph.name == "grasp":
            s = min(1.0, ph.fraction(t) / 0.7)  # close during the first 70%, then settle
            return self.open_target + (hold - self.open_target) * _min_jerk(s)
        if ph.name == "release":
            s = min(1.0, ph.fraction(t) / 0.4)
            return hold + (self.open_target - hold) * _min_jerk(s)
        return np.array(hold, dtype=float)


def make_plan(
    object_pos: ArrayLike,
    half_extents: Sequence[float],
    *,
    start_pose: ArrayLike,
    table_z: float,
    hand: Hand | None = None,
    duration_s: float = DEFAULT_DURATION_S,
    options: PlanOptions | None = None,
    object_yaw_rad: float = 0.0,
) -> PrehensilePlan:
    """The nominal top grasp of an object resting on the table.

    Args:
        object_pos: object centre (world, m).
        half_extents: the object's world-frame half-extents at rest (x, y, z).
        start_pose: the wrist's pose at t = 0 (7,).
        table_z: table top height.
        hand: the hand's geometry (the ReFlex-like hand by default).
        duration_s: the trial length the phases are scaled to.
        options: see :class:`PlanOptions`.
        object_yaw_rad: object's yaw on the table (rotates ``half_extents``).
    """
    hand_: Hand = hand if hand is not None else ReflexHand()
    hand = hand_
    opt = options or PlanOptions()
    pos = np.asarray(object_pos, dtype=float)
    hx, hy, hz = (float(v) for v in half_extents)
    # The long axis follows the object's yaw.
    long_yaw = object_yaw_rad if hx > hy else object_yaw_rad + math.pi / 2
    # Finger opposition (the hand's x axis) across the object's narrow axis.
    yaw = opt.yaw_rad if opt.yaw_rad is not None else _wrap(long_yaw + math.pi / 2)
    if abs(hx - hy) < 0.1 * max(hx, hy):  # round in plan view: any yaw; keep the start's
        yaw = opt.yaw_rad if opt.yaw_rad is not None else 0.0
    quat = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])

    top = pos[2] + hz
    half_width = min(hx, hy) if abs(hx - hy) >= 0.1 * max(hx, hy) else hx
    palm_floor_z = table_z + hand.reach_m + 0.005
    palm_z = max(
        pos[2] + hand.grasp_palm_height(half_width, hz),
        top + opt.clearance_m,
        palm_floor_z,
    )
    wrist_z = palm_z + hand.palm_offset_m
    off = np.zeros(3)
    # A hand that grasps from the side (seed 001's five-fingered hand) places its wrist
    # relative to the object itself, in its own frame (x, y turned by the yaw; z up).
    side_grasp = getattr(hand, "grasp_wrist_offset_m", None)
    if side_grasp is not None:
        ox, oy, oz = side_grasp((hx, hy, hz))
        off[:2] = (math.cos(yaw) * ox - math.sin(yaw) * oy, math.sin(yaw) * ox + math.cos(yaw) * oy)
        wrist_z = pos[2] + oz
    grasp = np.array([pos[0], pos[1], wrist_z]) + off
    lift = grasp + np.array([0.0, 0.0, opt.lift_height_m])
    place_xy = pos[:2] + np.asarray(opt.place_offset_m, dtype=float)
    transport = np.array([place_xy[0], place_xy[1], lift[2]]) + off
    place = np.array([place_xy[0], place_xy[1], wrist_z + 0.003]) + off  # set down without pushing
    retreat = place + np.array([0.0, 0.0, opt.retreat_m])
    pregrasp = grasp + np.array([0.0, 0.0, opt.approach_height_m])
    if side_grasp is not None:
        # From above the object's top and a standoff out, down and in on a slant: the arm
        # lags its target, and a palm coming straight down right beside the object knocks it.
        sx, sy, _ = getattr(hand, "approach_standoff_m", (0.0, 0.0, 0.0))
        pregrasp[:2] += (math.cos(yaw) * sx - math.sin(yaw) * sy, math.sin(yaw) * sx + math.cos(yaw) * sy)
        pregrasp[2] = max(pregrasp[2], top + hand.palm_offset_m + hand.reach_m + 0.02)
    start = np.asarray(start_pose, dtype=float)

    def pose(p: np.ndarray) -> np.ndarray:
        return np.concatenate([p, quat])

    waypoints = {
        "start": start.copy(), "pregrasp": pose(pregrasp), "approach": pose(grasp),
        "grasp": pose(grasp), "lift": pose(lift), "transport": pose(transport),
        "place": pose(place), "release": pose(retreat),
    }
    weights = [float(opt.timing.get(p, DEFAULT_TIMING[p])) for p in PHASES]
    if any(w < 0 for w in weights) or sum(weights) <= 0:
        raise WorkerError("sim.plan.timing: phase durations must be >= 0 and not all zero")
    scale = duration_s / sum(weights)
    phases = []
    t = 0.0
    for name, w in zip(PHASES, weights, strict=True):
        phases.append(Phase(name, t, t + w * scale))
        t += w * scale
    ranges = hand.motor_ranges
    n_fingers = hand.n_motors - 1
    open_target = np.array([lo for lo, _ in ranges], dtype=float)
    hand_preshape = getattr(hand, "default_preshape", None)
    preshape = (opt.preshape if opt.preshape is not None else hand_preshape if hand_preshape is not None
                else _default_preshape(hx, hy, ranges[-1][1]))
    open_target[-1] = preshape
    closure = open_target.copy()
    if getattr(hand, "preshape_with_grasp", False):
        # A thumb that opposes across the grasp (seed 001's five-fingered hand) would be in
        # the way of the approach: it swings in while the fingers close, and back on release.
        open_target[-1] = ranges[-1][0]
    closure[:n_fingers] = [lo + opt.closure * (hi - lo) for lo, hi in ranges[:n_fingers]]
    carry = opt.lift_height_m + float(np.linalg.norm(place_xy - pos[:2])) + opt.lift_height_m
    plan = PrehensilePlan(
        phases=tuple(phases), waypoints=waypoints, quat=quat, closure_target=closure,
        open_target=open_target, carry_path_m=carry, object_pos=pos.copy(),
        place_pos=np.array([place_xy[0], place_xy[1], pos[2]]), motor_ranges=tuple(ranges),
        object_top_z=float(top), palm_floor_z=palm_floor_z, palm_offset_m=hand.palm_offset_m,
        _starts=tuple(p.start_s for p in phases),
    )
    return plan


def _default_preshape(hx: float, hy: float, max_preshape: float) -> float:
    """Tripod for round objects, parallel fingers for elongated ones."""
    elongation = max(hx, hy) / max(min(hx, hy), 1e-6)
    return 0.0 if elongation > 1.6 else min(0.55, max_preshape)


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vector v by unit quaternion q (w, x, y, z)."""
    w, x, y, z = (float(c) for c in q)
    u = np.array([x, y, z])
    t = 2.0 * np.cross(u, v)
    return np.asarray(v + w * t + np.cross(u, t))


def _min_jerk(s: float) -> float:
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _slerp(q0: np.ndarray, q1: np.ndarray, s: float) -> np.ndarray:
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    dot = float(q0 @ q1)
    if dot < 0:
        q1, dot = -q1, -dot
    if dot > 0.9995:
        q = q0 + (q1 - q0) * s
    else:
        th = math.acos(dot)
        q = (math.sin((1 - s) * th) * q0 + math.sin(s * th) * q1) / math.sin(th)
    return np.asarray(q / np.linalg.norm(q))
