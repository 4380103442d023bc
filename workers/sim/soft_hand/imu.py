"""The glove's IMUs and the paper's contact processing (Sec. III-B, IV-A).

:class:`ImuSampler` turns MuJoCo's accelerometer and gyro readings (every physics
step) into the IMU stream the robot sees: low-pass filtered (the MPU-9250's
digital filter), sampled at 60 Hz (the paper's RS485 rate), with white noise. Everything below works on that stream only, never on the simulator:

0. the sensor: MuJoCo's readings through the chip's low-pass filter, sampled at 60 Hz;
1. common-mode rejection: each fingertip's acceleration expressed in the frame
   of the reference IMU on the back of the hand, minus the reference reading
   (gravity and the arm's own motion cancel);
2. contact: the first sample whose largest fingertip magnitude exceeds 0.5 g and
   is followed by a lower one (the rebound);
3. the window: W = 30 samples from 10 before the contact, reshaped per IMU and
   per component into one vector of 3 n W = 450 values, divided by its largest
   absolute value;
4. matching: the normalised cross-correlation (best over a few samples of lag)
   of that vector with each stored profile.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

G = 9.81
N_TIPS = 5
WINDOW = 30
PRE_CONTACT = 10


@dataclass(slots=True)
class ImuSample:
    """One 60 Hz sample of the six IMUs (fingertips first, the hand's last).

    Attributes:
        t: time (s).
        acc: (6, 3) accelerations in each IMU's own frame (g), gravity included.
        gyro: (6, 3) angular rates in each IMU's own frame (deg/s).
        rot: (5, 3, 3) orientation of each fingertip IMU in the reference IMU's frame
            (the calibration the paper gets from a complementary filter).
    """

    t: float
    acc: np.ndarray
    gyro: np.ndarray
    rot: np.ndarray

    def as_observation(self) -> dict[str, Any]:
        return {"t": self.t, "acc": self.acc, "gyro": self.gyro, "rot": self.rot}


class ImuSampler:
    """Low-pass filters per-step sensor readings; emits an :class:`ImuSample` every period.

    The filter is first order at ``lpf_hz`` (the MPU-9250's digital low-pass, e.g.
    its 44.8 Hz setting); the output is sampled at ``rate_hz`` (60 Hz on the paper's bus).
    """

    def __init__(self, scene: Any, rate_hz: float, noise_g: float, rng: np.random.Generator,
                 lpf_hz: float = 45.0) -> None:
        self.scene = scene
        self.period = 1.0 / rate_hz
        self.noise_g = noise_g
        self.rng = rng
        dt = float(scene.model.opt.timestep)
        self._alpha = 1.0 - float(np.exp(-2.0 * np.pi * lpf_hz * dt))
        self._state: np.ndarray | None = None
        self._next = self.period

    def step(self, data: Any) -> ImuSample | None:
        """Call after every physics step; returns a sample when one period is complete."""
        raw = data.sensordata[self.scene.sensor_slice]
        if self._state is None:
            self._state = raw.copy()
        else:
            self._state += self._alpha * (raw - self._state)
        if data.time + 1e-9 < self._next:
            return None
        self._next += self.period
        mean = self._state
        acc = mean[:18].reshape(6, 3) / G + self.rng.normal(0.0, self.noise_g, (6, 3))
        gyro = np.degrees(mean[18:].reshape(6, 3)) + self.rng.normal(0.0, 0.1, (6, 3))
        mats = data.site_xmat[self.scene.imu_sites].reshape(6, 3, 3)
        rot = np.einsum("ji,njk->nik", mats[5], mats[:5])  # R_ref^T R_tip
        return ImuSample(float(data.time), acc, gyro, rot)


def common_mode_rejected(sample: ImuSample) -> np.ndarray:
    """(5, 3) fingertip accelerations in the reference IMU's frame, minus its own (g)."""
    tips = np.einsum("nij,nj->ni", sample.rot, sample.acc[:N_TIPS])
    return tips - sample.acc[N_TIPS]


def flexion_rates(sample: ImuSample) -> np.ndarray:
    """(5,) each fingertip's rotation rate about its flexion axis relative to the hand (deg/s).

    Positive is flexing (a push on the back of the finger); the paper's bump test
    reads the same quantity off the z axis of its IMUs.
    """
    hand_in_tip = np.einsum("nji,j->ni", sample.rot, sample.gyro[N_TIPS])
    return sample.gyro[:N_TIPS, 1] - hand_in_tip[:, 1]


def window_vector(filtered: np.ndarray) -> np.ndarray:
    """(W, 5, 3) filtered window -> the 3 n W vector ordered per IMU, per component, max-normalised."""
    vec = np.transpose(filtered, (1, 2, 0)).reshape(-1)
    peak = float(np.max(np.abs(vec)))
    return vec / peak if peak > 0 else vec


def correlation(a: np.ndarray, b: np.ndarray, max_lag: int = 3) -> float:
    """Normalised cross-correlation of two window vectors, best over +-max_lag samples."""
    sa = a.reshape(N_TIPS * 3, WINDOW)
    sb = b.reshape(N_TIPS * 3, WINDOW)
    best = -1.0
    for lag in range(-max_lag, max_lag + 1):
        if lag >= 0:
            x, y = sa[:, lag:], sb[:, : WINDOW - lag]
        else:
            x, y = sa[:, :lag], sb[:, -lag:]
        den = float(np.linalg.norm(x) * np.linalg.norm(y))
        if den > 0:
            best = max(best, float(np.sum(x * y)) / den)
    return best


@dataclass(slots=True)
class Contact:
    """A detected contact: its sample index, the window vector, and the bump evidence.

    ``flexion_rate_dps`` is the mean flexion rate of the four fingers (not the thumb),
    its largest value around the spike: positive (flexing) when they were pushed from above.
    """

    index: int
    t: float
    vector: np.ndarray
    peak_g: float
    peak_imu: int
    flexion_rate_dps: float
    finger_flexion_dps: np.ndarray = field(default_factory=lambda: np.zeros(N_TIPS))


@dataclass(slots=True)
class ContactDetector:
    """Watches the stream (steps 1-3); :meth:`push` returns a :class:`Contact` once its window is full.

    Attributes:
        threshold_g: the spike threshold (0.5 g).
        window: W samples; ``pre`` of them before the contact sample.
    """

    threshold_g: float = 0.5
    window: int = WINDOW
    pre: int = PRE_CONTACT
    filtered: list[np.ndarray] = field(default_factory=list)
    flex: list[np.ndarray] = field(default_factory=list)
    times: list[float] = field(default_factory=list)
    contact_at: int | None = None

    def push(self, sample: ImuSample) -> Contact | None:
        self.filtered.append(common_mode_rejected(sample))
        self.flex.append(flexion_rates(sample))
        self.times.append(sample.t)
        k = len(self.filtered) - 1
        if self.contact_at is None and k >= 1:
            prev = float(np.max(np.linalg.norm(self.filtered[k - 1], axis=1)))
            now = float(np.max(np.linalg.norm(self.filtered[k], axis=1)))
            # A spike over the threshold followed by a lower rebound; the stream must
            # hold the pre-contact samples of the window.
            if prev > self.threshold_g and now < prev and k - 1 >= self.pre:
                self.contact_at = k - 1
        if self.contact_at is None:
            return None
        c = self.contact_at
        if k < c - self.pre + self.window - 1:
            return None
        win = np.array(self.filtered[c - self.pre : c - self.pre + self.window])
        mags = np.linalg.norm(self.filtered[c], axis=1)
        imu = int(np.argmax(mags))
        # The bump evidence (the paper's gyro rule: a positive flexion reading above a
        # threshold): around the spike (a sample on each side: the chip's filter delays the
        # gyro), the largest mean flexion rate of the four fingers. A tool pressed on the
        # back of the fingers flexes them together; an object pushed from below or the side
        # extends or blocks the finger it touches while its neighbours swing either way
        # with the jolt. Reading one finger mistook those swings for taps: the fastest
        # finger read +140..+334 deg/s in 5 of 50 handovers (wide bottle and mug tops
        # across several fingertips, a ball at D7), so they were rejected as bumps.
        # Measured on the simulated hand (50 handovers of 5 objects at 10 zones, 16
        # detected wrench and bottle taps): the mean reads at most 38 deg/s in a handover
        # and 47-132 in a tap. The thumb is left out: on its longer, heavier chain it
        # swings with every jolt of the wrist, whichever way the touch came. On held-out
        # contacts (6 other objects at 10 other zones, taps with 4 other tools) a 42 deg/s
        # threshold rejected 16 of 20 taps and 5 of 55 handovers (mostly thumb zones,
        # whose touch flexes the four fingers with the jolt). The paper's reading of the
        # IMU that saw the spike does worse here: that is often the thumb, swinging.
        around = np.array(self.flex[max(0, c - 1) : c + 2])
        flexion = float(np.max(around[:, 1:].mean(axis=1)))
        # Each finger's own reading, the sample of largest magnitude around the spike.
        per_finger = around[np.argmax(np.abs(around), axis=0), np.arange(N_TIPS)]
        self.reset()
        return Contact(c, self.times[c], window_vector(win), float(mags[imu]), imu, flexion, per_finger)

    def reset(self) -> None:
        """Forget the pending contact (the stream goes on)."""
        self.contact_at = None


def best_match(vector: np.ndarray, profiles: Mapping[str, Sequence[float] | np.ndarray]) -> tuple[str, float]:
    """Step 4: the stored profile most correlated with ``vector`` and its correlation."""
    scores = {name: correlation(vector, np.asarray(p, dtype=float)) for name, p in profiles.items()}
    name = max(scores, key=lambda n: scores[n])
    return name, scores[name]
