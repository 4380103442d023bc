"""A simulated data glove and its pose pipeline (seed 001, Sec. 3.1 and 4.1).

The paper's glove has six IMUs (one on each fingertip, one on the back of the
palm) and five flex sensors. Its pipeline, reproduced here step by step:

1. a Kalman filter per IMU over angular rate and acceleration: state
   ``X = [w, a]`` (6), ``F = [[I3, dt I3], [0, I3]]``, ``H = I6``;
2. orientation by integrating the filtered rate, ``R_i <- R_i exp([w_i] dt)``,
   the palm IMU's ``R_0`` starting at the identity;
3. the finger's bend in the palm frame, ``R_c,i = R_0^T R_i`` (the angle about
   the finger's bending axis);
4. confidence-aware fusion with the flex reading, ``theta = w_imu theta_imu +
   w_flex theta_flex``, ``w_imu = s_flex^2 / (s_imu^2 + s_flex^2)`` with the
   paper's calibration variances 0.8 and 0.3;
5. retargeting ``q = K theta + b`` with ``K = diag(1.05, 0.97, 1.02, 1.1, 0.95)``.

What the paper measures with a real hand is simulated here: an operator's hand
(:class:`OperatorHand`) bends five single-axis fingers while the palm turns
slowly; :class:`DataGlove` turns those motions into IMU and flex readings with
per-operator sensor errors (gyro bias, flex gain and offset, noise, tremor);
:class:`GlovePipeline` estimates the pose from the readings alone. The three
mappings of the paper's Table 1 (IMU only, flex only, fused) are all computed,
so their errors against the true angles can be compared (:func:`mapping_errors`).
Pure numpy; one ``step`` per glove sample (100 Hz by default).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

FINGERS = ("thumb", "index", "middle", "ring", "pinky")
RETARGET_GAIN = (1.05, 0.97, 1.02, 1.1, 0.95)  # the paper's K
RETARGET_OFFSET = (0.0, 0.0, 0.0, 0.0, 0.0)  # b: the simulated hands share the zero pose
SIGMA2_IMU = 0.8  # the paper's static calibration variances (200 trials)
SIGMA2_FLEX = 0.3
GRAVITY = np.array([0.0, 0.0, -9.81])
BEND_AXIS = np.array([0.0, 1.0, 0.0])  # every finger bends about its local y
TIP_RADIUS_M = 0.04
KALMAN_MODES = ("paper", "decoupled", "none")  # fingertip IMU distance from the bending axis (the paper's r)


def _skew(w: np.ndarray) -> np.ndarray:
    x, y, z = w
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def so3_exp(w: np.ndarray) -> np.ndarray:
    """Rotation matrix of the rotation vector ``w`` (Rodrigues)."""
    th = float(np.linalg.norm(w))
    k = _skew(w)
    if th < 1e-12:
        return np.eye(3) + k
    return np.eye(3) + math.sin(th) / th * k + (1.0 - math.cos(th)) / th**2 * (k @ k)


def so3_exp_batch(w: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) of rotation vectors ``w`` (n, 3)."""
    th = np.linalg.norm(w, axis=1)
    k = np.zeros((len(w), 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -w[:, 2], w[:, 1], -w[:, 0]
    k[:, 1, 0], k[:, 2, 0], k[:, 2, 1] = w[:, 2], -w[:, 1], w[:, 0]
    small = th < 1e-9
    safe = np.where(small, 1.0, th)
    a = np.where(small, 1.0, np.sin(safe) / safe)[:, None, None]
    b = np.where(small, 0.5, (1.0 - np.cos(safe)) / safe**2)[:, None, None]
    return np.asarray(np.eye(3) + a * k + b * (k @ k))


def rot_y_batch(angles: np.ndarray) -> np.ndarray:
    c, s = np.cos(angles), np.sin(angles)
    out = np.zeros((len(angles), 3, 3))
    out[:, 0, 0], out[:, 0, 2], out[:, 1, 1], out[:, 2, 0], out[:, 2, 2] = c, s, 1.0, -s, c
    return out


def rot_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


@dataclass(frozen=True, slots=True)
class OperatorProfile:
    """One volunteer wearing the glove: how they move and how their glove reads.

    Attributes:
        index: operator number (0..7 for the paper's eight).
        firmness: multiplier on the grip a typical operator would use.
        speed: multiplier on the closing speed.
        tremor_rad: physiological tremor amplitude (8-12 Hz) on every finger.
        flex_gain: per finger, the flex sensor's true gain over the calibrated one.
        flex_offset_rad: per finger, the flex sensor's offset after calibration.
        flex_noise_rad: flex reading noise (std).
        gyro_bias: per IMU (palm first), rate bias (rad/s, 3 axes).
        gyro_noise: gyro noise std (rad/s); accel_noise: accelerometer noise (m/s^2).
        palm_wobble_rad: amplitude of the slow palm rotation while demonstrating.
    """

    index: int
    firmness: float
    speed: float
    tremor_rad: float
    flex_gain: tuple[float, ...]
    flex_offset_rad: tuple[float, ...]
    flex_noise_rad: float
    gyro_bias: tuple[tuple[float, float, float], ...]
    gyro_noise: float
    accel_noise: float
    palm_wobble_rad: float

    @classmethod
    def sample(cls, index: int, seed: int = 0) -> OperatorProfile:
        """Operator ``index`` of a cohort; the same (index, seed) is the same person."""
        rng = np.random.default_rng([seed, 1001, index])
        return cls(
            index=index,
            firmness=float(np.clip(rng.normal(1.0, 0.18), 0.6, 1.5)),
            speed=float(np.clip(rng.normal(1.0, 0.2), 0.6, 1.5)),
            tremor_rad=float(abs(rng.normal(0.004, 0.002))),
            flex_gain=tuple(float(g) for g in rng.normal(1.0, 0.06, 5)),
            flex_offset_rad=tuple(float(o) for o in rng.normal(0.0, 0.03, 5)),
            flex_noise_rad=float(abs(rng.normal(0.02, 0.005))),
            gyro_bias=tuple((float(x), float(y), float(z)) for x, y, z in rng.normal(0.0, 0.02, (6, 3))),
            gyro_noise=float(abs(rng.normal(0.05, 0.01))),
            accel_noise=float(abs(rng.normal(0.15, 0.03))),
            palm_wobble_rad=float(abs(rng.normal(0.15, 0.05))),
        )


class OperatorHand:
    """The operator's true hand: palm orientation and five bend angles over time.

    The operator closes towards ``target`` (rad per finger, set by whoever plays
    the operator) with a first-order response of time constant ``0.25 s /
    speed``, plus tremor; the palm wobbles slowly about all three axes.
    """

    def __init__(self, profile: OperatorProfile, rng: np.random.Generator) -> None:
        self.profile = profile
        self.rng = rng
        self.angles = np.zeros(5)
        self.rates = np.zeros(5)
        self.target = np.zeros(5)
        self._intended = np.zeros(5)
        self._tremor_phase = rng.uniform(0, 2 * math.pi, 5)
        self._tremor_hz = rng.uniform(8.0, 12.0, 5)
        self._wobble_hz = rng.uniform(0.2, 0.5, 3)
        self._wobble_phase = rng.uniform(0, 2 * math.pi, 3)
        self.t = 0.0

    def palm_rotation_vector(self, t: float) -> np.ndarray:
        """The palm's rotation (vector) from its start pose at time ``t``."""
        a = self.profile.palm_wobble_rad
        return np.asarray(a * np.sin(2 * math.pi * self._wobble_hz * t + self._wobble_phase)
                          - a * np.sin(self._wobble_phase))

    def advance(self, dt: float) -> None:
        tau = 0.25 / self.profile.speed
        self._intended += (self.target - self._intended) * (1.0 - math.exp(-dt / tau))
        self.t += dt
        # Tremor oscillates about the intended angle; it never accumulates.
        tremor = self.profile.tremor_rad * np.sin(2 * math.pi * self._tremor_hz * self.t + self._tremor_phase)
        new = np.clip(self._intended + tremor, 0.0, 2.0)
        self.rates = (new - self.angles) / dt
        self.angles = new


class DataGlove:
    """Sensor readings of the glove on an :class:`OperatorHand` (palm IMU first).

    Gyros read the body-frame angular rate plus bias and noise; accelerometers
    read the body-frame specific force (linear acceleration minus gravity) plus
    noise; flex sensors read ``gain * bend + offset + noise``.
    """

    def __init__(self, hand: OperatorHand, rng: np.random.Generator) -> None:
        self.hand = hand
        self.rng = rng
        p = hand.profile
        self._bias = np.array(p.gyro_bias)
        self._prev_palm = np.eye(3)
        self._prev_rates = np.zeros(5)

    def read(self, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(gyro (6, 3), accel (6, 3), flex (5,)) at the hand's current time."""
        h, p, rng = self.hand, self.hand.profile, self.rng
        r0 = so3_exp(h.palm_rotation_vector(h.t))
        w0_world = _vee_log(r0 @ self._prev_palm.T) / dt
        self._prev_palm = r0
        gyro = np.empty((6, 3))
        accel = np.empty((6, 3))
        gyro[0] = r0.T @ w0_world
        accel[0] = r0.T @ (-GRAVITY)
        ang_acc = (h.rates - self._prev_rates) / dt
        self._prev_rates = h.rates.copy()
        ri = r0 @ rot_y_batch(h.angles)  # (5, 3, 3)
        w_world = w0_world + (r0 @ BEND_AXIS)[None, :] * h.rates[:, None]
        rt = ri.transpose(0, 2, 1)
        gyro[1:] = np.einsum("nij,nj->ni", rt, w_world)
        # The tip moves on a circle about the bending axis: tangential + centripetal.
        lin_local = TIP_RADIUS_M * np.stack([ang_acc, np.zeros(5), -(h.rates**2)], axis=1)
        accel[1:] = lin_local + rt @ (-GRAVITY)
        gyro += self._bias + rng.normal(0.0, p.gyro_noise, gyro.shape)
        accel += rng.normal(0.0, p.accel_noise, accel.shape)
        flex = np.array(p.flex_gain) * h.angles + np.array(p.flex_offset_rad)
        flex += rng.normal(0.0, p.flex_noise_rad, 5)
        return gyro, accel, flex


def _vee_log(r: np.ndarray) -> np.ndarray:
    """Rotation vector of a rotation matrix (small and moderate angles)."""
    c = max(-1.0, min(1.0, (float(np.trace(r)) - 1.0) / 2.0))
    th = math.acos(c)
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    if th < 1e-9:
        return v / 2.0
    return v * (th / (2.0 * math.sin(th)))


class GloveKalman:
    """The paper's Kalman filter, run on all six IMUs at once.

    State per IMU ``X = [wx, wy, wz, ax, ay, az]``, transition ``F = [[I3, dt
    I3], [0, I3]]``, measurement ``H = I6``. ``q`` and ``r`` are the process and
    measurement noise variances (diagonal).

    Read literally, the paper's ``F`` predicts the rate to grow by ``dt a`` each
    sample, with ``a`` the accelerometer's specific force (gravity included), so
    the filtered rate carries a bias of the order of ``dt g / K``: that is measured
    and reported (the tests pin it), not hidden. ``coupled=False`` is the
    ablation with ``F = I6`` (a random-walk model of both signals).
    """

    def __init__(self, dt: float, q: float = 1e-3, r: float = 2.5e-3, n: int = 6, coupled: bool = True) -> None:
        eye = np.eye(3)
        self.F = np.block([[eye, (dt if coupled else 0.0) * eye], [np.zeros((3, 3)), eye]])
        self.H = np.eye(6)
        self.Q = q * np.eye(6)
        self.R = r * np.eye(6)
        self.x = np.zeros((n, 6))
        self.P = np.stack([np.eye(6)] * n)
        self._started = False

    def update(self, gyro: np.ndarray, accel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Filter one sample; returns the denoised (gyro, accel), shapes (n, 3)."""
        z = np.concatenate([gyro, accel], axis=1)
        if not self._started:
            self.x = z.copy()
            self._started = True
            return gyro.copy(), accel.copy()
        F, H = self.F, self.H
        x_pred = self.x @ F.T
        p_pred = F @ self.P @ F.T + self.Q
        s = H @ p_pred @ H.T + self.R
        k = p_pred @ H.T @ np.linalg.inv(s)
        innovation = z - x_pred @ H.T
        self.x = x_pred + np.einsum("nij,nj->ni", k, innovation)
        self.P = (np.eye(6) - k @ H) @ p_pred
        return self.x[:, :3].copy(), self.x[:, 3:].copy()


class GlovePipeline:
    """Readings -> bend angles (IMU, flex, fused) -> robot joint angles.

    Args:
        dt: glove sample interval (s).
        flex_calibration: the calibrated flex gain (readings / rad), 1 by default.
        kalman: ``"paper"`` (the paper's F), ``"decoupled"`` (F = I6) or ``"none"``
            (raw readings), for the ablations.
    """

    def __init__(self, dt: float, *, flex_calibration: float = 1.0, kalman: str = "paper") -> None:
        if kalman not in KALMAN_MODES:
            raise ValueError(f"kalman must be one of {KALMAN_MODES}, got {kalman!r}")
        self.dt = dt
        self.kf = GloveKalman(dt, coupled=kalman == "paper") if kalman != "none" else None
        self.rot = np.stack([np.eye(3)] * 6)  # R_0 (palm) and R_1..5, identity at the start
        self.flex_calibration = flex_calibration
        self.w_imu = SIGMA2_FLEX / (SIGMA2_IMU + SIGMA2_FLEX)
        self.w_flex = 1.0 - self.w_imu
        self.K = np.array(RETARGET_GAIN)
        self.b = np.array(RETARGET_OFFSET)

    def step(self, gyro: np.ndarray, accel: np.ndarray, flex: np.ndarray) -> dict[str, np.ndarray]:
        """One sample; returns ``theta_imu``, ``theta_flex``, ``theta_fused`` (5, rad) and ``q_robot``."""
        if self.kf is not None:
            gyro, accel = self.kf.update(gyro, accel)
        self.rot = self.rot @ so3_exp_batch(gyro * self.dt)
        rc = self.rot[0].T @ self.rot[1:]  # (5, 3, 3): each finger in the palm frame
        theta_imu = np.arctan2(rc[:, 0, 2], rc[:, 0, 0])  # the angle about the bending axis
        theta_flex = flex / self.flex_calibration
        fused = self.w_imu * theta_imu + self.w_flex * theta_flex
        return {
            "theta_imu": theta_imu, "theta_flex": theta_flex, "theta_fused": fused,
            "q_robot": self.retarget(fused),
        }

    def retarget(self, theta: np.ndarray) -> np.ndarray:
        return np.asarray(self.K * theta + self.b)


class GloveSession:
    """An operator wearing the glove, streamed one sample at a time.

    ``set_target`` says where the operator means to bend their fingers;
    ``advance`` moves the true hand one sample and runs the pipeline on the
    readings. ``truth`` and ``estimates`` accumulate for :func:`mapping_errors`.
    """

    def __init__(self, profile: OperatorProfile, seed: int, *, rate_hz: float = 100.0,
                 kalman: str = "paper") -> None:
        rng = np.random.default_rng([seed, 17, profile.index])
        self.dt = 1.0 / rate_hz
        self.hand = OperatorHand(profile, rng)
        self.glove = DataGlove(self.hand, rng)
        self.pipeline = GlovePipeline(self.dt, kalman=kalman)
        self.truth: list[np.ndarray] = []
        self.estimates: dict[str, list[np.ndarray]] = {"theta_imu": [], "theta_flex": [], "theta_fused": []}
        self.last: dict[str, np.ndarray] = {"q_robot": np.zeros(5)}

    def set_target(self, angles: np.ndarray | float) -> None:
        self.hand.target = np.broadcast_to(np.asarray(angles, dtype=float), (5,)).copy()

    def advance(self) -> dict[str, np.ndarray]:
        self.hand.advance(self.dt)
        out = self.pipeline.step(*self.glove.read(self.dt))
        self.truth.append(self.hand.angles.copy())
        for k in self.estimates:
            self.estimates[k].append(out[k])
        self.last = out
        return out


def mapping_errors(truth: np.ndarray, estimates: Mapping[str, np.ndarray]) -> dict[str, dict[str, list[float]]]:
    """Table 1's comparison: |q_robot(true) - q_robot(method)| in degrees, per finger.

    Args:
        truth: (T, 5) true bend angles (rad).
        estimates: method -> (T, 5) estimated bend angles (``theta_imu``, ...).

    Returns:
        method -> {"mean_deg": [5], "std_deg": [5]} (fingers in :data:`FINGERS` order).
    """
    k = np.array(RETARGET_GAIN)
    out: dict[str, dict[str, list[float]]] = {}
    for name, est in estimates.items():
        err = np.degrees(np.abs(k * (np.asarray(est) - np.asarray(truth))))
        out[name] = {"mean_deg": err.mean(axis=0).round(3).tolist(), "std_deg": err.std(axis=0).round(3).tolist()}
    return out


__all__ = [
    "FINGERS", "DataGlove", "GloveKalman", "GlovePipeline", "GloveSession", "OperatorHand",
    "OperatorProfile", "mapping_errors",
]
