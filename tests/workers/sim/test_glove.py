"""The simulated data glove: the paper's Kalman filter, orientation, fusion and retargeting."""

from __future__ import annotations

import numpy as np
import pytest

from workers.sim.glove import (
    RETARGET_GAIN,
    GloveKalman,
    GloveSession,
    OperatorProfile,
    mapping_errors,
    so3_exp,
    so3_exp_batch,
)


def test_the_filter_has_the_papers_matrices() -> None:
    kf = GloveKalman(dt=0.01)
    eye = np.eye(3)
    assert np.array_equal(kf.F[:3, :3], eye) and np.allclose(kf.F[:3, 3:], 0.01 * eye)
    assert np.array_equal(kf.F[3:, :3], np.zeros((3, 3))) and np.array_equal(kf.F[3:, 3:], eye)
    assert np.array_equal(kf.H, np.eye(6))


def _filter_errors(coupled: bool) -> tuple[float, float, float, float]:
    rng = np.random.default_rng(0)
    kf = GloveKalman(dt=0.01, n=1, coupled=coupled)
    rate, accel = np.array([[0.2, -0.1, 0.05]]), np.array([[0.0, 0.0, 9.81]])
    errs = []
    for k in range(400):
        g = rate + rng.normal(0, 0.05, (1, 3))
        a = accel + rng.normal(0, 0.15, (1, 3))
        fg, fa = kf.update(g, a)
        if k >= 100:
            errs.append([np.abs(g - rate).mean(), np.abs(fg - rate).mean(), np.abs(a - accel).mean(),
                         np.abs(fa - accel).mean()])
    raw_g, filt_g, raw_a, filt_a = np.mean(errs, axis=0)
    return float(raw_g), float(filt_g), float(raw_a), float(filt_a)


def test_the_filter_denoises_the_accelerometer_and_the_papers_f_biases_the_rate() -> None:
    raw_g, filt_g, raw_a, filt_a = _filter_errors(coupled=True)
    assert filt_a < 0.7 * raw_a
    # F = [[I, dt I], [0, I]] with a = specific force predicts the rate to grow by dt * g:
    # the filtered rate is worse than the raw one (a property of the paper's model).
    assert filt_g > raw_g
    raw_g, filt_g, raw_a, filt_a = _filter_errors(coupled=False)
    assert filt_g < 0.7 * raw_g and filt_a < 0.7 * raw_a


def test_batched_rotations_match_rodrigues() -> None:
    w = np.array([[0.0, 0.0, 0.0], [0.3, -0.2, 0.1], [0.0, 1.5, 0.0]])
    for wi, r in zip(w, so3_exp_batch(w), strict=True):
        assert np.allclose(r, so3_exp(wi))
        assert np.allclose(r @ r.T, np.eye(3))


def test_operators_differ_and_are_reproducible() -> None:
    a, b = OperatorProfile.sample(0, seed=1), OperatorProfile.sample(1, seed=1)
    assert a == OperatorProfile.sample(0, seed=1)
    assert a.flex_gain != b.flex_gain and a.firmness != b.firmness


def _session(op: int, kalman: str = "paper") -> GloveSession:
    g = GloveSession(OperatorProfile.sample(op, seed=0), seed=0, rate_hz=50.0, kalman=kalman)
    for k in range(150):
        g.set_target(1.0 if k > 20 else 0.05)
        g.advance()
    return g


def test_the_pipeline_tracks_a_closing_hand_and_fusion_beats_each_sensor() -> None:
    fused, imu, flex = [], [], []
    for op in range(8):
        g = _session(op)
        err = mapping_errors(np.array(g.truth), {k: np.array(v) for k, v in g.estimates.items()})
        fused.append(np.mean(err["theta_fused"]["mean_deg"]))
        imu.append(np.mean(err["theta_imu"]["mean_deg"]))
        flex.append(np.mean(err["theta_flex"]["mean_deg"]))
        assert np.allclose(g.last["q_robot"], np.array(RETARGET_GAIN) * g.last["theta_fused"])
    # A closed fist is ~57 deg: every method tracks it within a few degrees ...
    assert max(fused) < 6.0
    # ... and the variance-weighted fusion beats either sensor alone on average (Table 1).
    assert np.mean(fused) < np.mean(imu) and np.mean(fused) < np.mean(flex)


def test_every_filter_mode_tracks_the_bend_and_bad_modes_are_refused() -> None:
    # The IMU angle error is dominated by the integrated gyro bias, which no filter of
    # these signals removes: every mode stays within a few degrees of the truth.
    for mode in ("none", "decoupled", "paper"):
        g = _session(2, mode)
        assert np.degrees(np.mean(np.abs(np.array(g.estimates["theta_imu"]) - np.array(g.truth)))) < 8.0
    with pytest.raises(ValueError, match="kalman must be one of"):
        GloveSession(OperatorProfile.sample(0), seed=0, kalman="kalman")
