"""The SVR core on synthetic demonstrations: fast RBF expansion == sklearn, weights, artifacts."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from workers.demonstrations.demoset import DemonstrationSet
from workers.errors import WorkerError
from workers.policies.svr import (
    VARIANTS,
    load_model,
    misimi2018,
    relevance_weights,
    svr,
    svr_wht,
    variant_weights,
)
from workers.policies.svr_model import (
    STATE_DIM,
    RBFModel,
    SVRFit,
    fit_rbf,
    lagged,
    phase_balanced_sample,
    rbf_kernel,
    training_matrix,
)


def synthetic_set(n_demos: int = 6, steps: int = 80, seed: int = 0, source: str = "haptic") -> DemonstrationSet:
    """Demonstrations whose actions depend smoothly on the state (so there is something to learn)."""
    rng = np.random.default_rng(seed)
    records = []
    for i in range(n_demos):
        t = np.arange(steps) * 0.02
        obj0 = np.array([0.5 + rng.normal(0, 0.01), 0.0, 0.04, 1, 0, 0, 0])
        g = np.zeros((steps, 7))
        g[:, 0] = obj0[0] + 0.01 * np.sin(t)
        g[:, 2] = 0.25 - 0.15 * np.clip(t / 1.0, 0, 1)
        g[:, 3] = 1.0
        closing = np.clip((t - 1.0) / 0.4, 0, 1)[:, None]
        f_mot = np.repeat(closing, 4, axis=1) * 1.2
        f_prs = np.clip(f_mot.mean(axis=1, keepdims=True) - 0.8, 0, None) * np.linspace(0.5, 1.5, 27)
        a_g = g.copy()
        a_g[:, 2] -= 0.01 * (1 - closing[:, 0])
        records.append({
            "steps": {
                "g_pos": g, "f_prs": f_prs, "f_mot": f_mot, "f_ang": np.zeros((steps, 7)),
                "a_g_pos": a_g, "a_f_mot": np.clip(f_mot + 0.1, 0, 1.5), "t": t,
                "phase": (t > 1.0).astype(int) + (t > 1.4).astype(int),
            },
            "obj0": obj0, "prehensile": 3.0 + (i % 3) / 2, "quality": 4.0, "success": True,
            "peak_force_n": 3.0,
        })
    records[-1]["prehensile"] = 1.0  # a dropped demonstration: never trains
    meta = {"object": "navel_orange", "source": source, "dt": 0.02, "min_rating": 3.0,
            "phases": ["approach", "grasp", "lift"]}
    return DemonstrationSet.from_records(meta, records)


def test_demo_set_roundtrip_and_acceptance() -> None:
    ds = synthetic_set()
    back = DemonstrationSet.from_bytes(ds.to_bytes())
    assert len(back) == 6 and back.meta["object"] == "navel_orange"
    np.testing.assert_array_equal(back.steps["f_prs"], ds.steps["f_prs"])
    assert [d.index for d in back.accepted()] == [0, 1, 2, 3, 4]
    assert len(back.accepted(3.5)) == 3
    with pytest.raises(WorkerError, match="not a demonstration-set artifact"):
        DemonstrationSet.from_bytes(b"junk")


def test_fast_expansion_matches_sklearn_predict() -> None:
    from sklearn.svm import SVR

    ds = synthetic_set()
    rng = np.random.default_rng(1)
    x, y, _, _ = training_matrix(ds.accepted(), (0, 2, 5), 300, rng)
    w = variant_weights(VARIANTS["svr_wht"], x, y, np.linspace(0.2, 1, 27))
    fit = SVRFit(C=2.0, epsilon=0.05)
    model = fit_rbf(x, y, w, fit, {"lags": [0, 2, 5], "dt": 0.02})
    z = model.transform(x)
    yz = (y - model.y_mean) / model.y_scale
    probe = x[::7] + rng.normal(0, 0.01, size=x[::7].shape)
    zp = model.transform(probe)

    def rbf(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.exp(-model.gamma * ((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=2))

    for o in (0, 2, 7, 10):
        # the same libsvm problem through sklearn's own predict: the expansion is exact
        ref = SVR(kernel="precomputed", C=2.0, epsilon=0.05).fit(rbf_kernel(z, z, model.gamma), yz[:, o])
        expected = ref.predict(rbf(zp, z)) * model.y_scale[o] + model.y_mean[o]
        np.testing.assert_allclose(model.predict(probe)[:, o], expected, rtol=1e-6, atol=1e-9)
        # and sklearn's built-in RBF kernel solves it to libsvm's tolerance
        built_in = SVR(kernel="rbf", gamma=model.gamma, C=2.0, epsilon=0.05).fit(z, yz[:, o])
        np.testing.assert_allclose(
            built_in.predict(zp) * model.y_scale[o] + model.y_mean[o], expected,
            atol=2e-2 * model.y_scale[o],
        )
    # one vector and a batch agree, and the artifact round-trips exactly
    np.testing.assert_allclose(model.predict(probe[3]), model.predict(probe)[3], atol=1e-12)
    again = RBFModel.from_bytes(model.to_bytes())
    np.testing.assert_allclose(again.predict(probe), model.predict(probe), atol=1e-12)
    # the fit learned something: far better than predicting the mean
    resid = model.predict(x) - y
    assert np.mean(resid**2) < 0.2 * np.mean((y - y.mean(axis=0)) ** 2)


def test_weights_come_from_data_and_heatmap() -> None:
    ds = synthetic_set()
    x, y, _, _ = training_matrix(ds.accepted(), (0,), 400, np.random.default_rng(0))
    w = relevance_weights(x, y)
    assert w.shape == (STATE_DIM,) and np.all(w[:7] == 1.0)
    np.testing.assert_allclose(w[7:].mean(), 1.0)
    h = np.linspace(0.1, 1.0, 27)
    wh = variant_weights(VARIANTS["svr_wh"], x, y, h)
    np.testing.assert_allclose(wh[7:34] / wh[7:34].sum(), h / h.sum())
    np.testing.assert_allclose(wh[7:34].mean(), w[7:34].mean())
    assert variant_weights(VARIANTS["svr_wht"], x, y, h).shape == (3 * STATE_DIM,)
    assert np.all(variant_weights(VARIANTS["svr"], x, y, None) == 1.0)


def test_phase_balanced_sampling_keeps_short_phases() -> None:
    phases = np.array([0] * 1000 + [1] * 20 + [2] * 500)
    idx = phase_balanced_sample(phases, 300, np.random.default_rng(0))
    assert len(idx) == 300 and np.sum(phases[idx] == 1) == 20
    assert abs(np.sum(phases[idx] == 0) - np.sum(phases[idx] == 2)) <= 1
    assert np.array_equal(lagged(np.arange(6.0)[:, None], (0, 2))[:, 1], [0, 0, 0, 1, 2, 3])


def test_factory_fit_and_errors(monkeypatch: pytest.MonkeyPatch) -> None:
    ds = synthetic_set()
    art = svr_wht.fit([ds], object_id="navel_orange", policy_params={}, train={"max_samples": 200}, seed=0)
    model = load_model(art)
    assert model is load_model(art)  # cached per process by content
    assert model.meta["variant"] == "svr_wht" and model.lags == (0, 2, 5)
    assert model.meta["n_demos"] == 5 and len(model.meta["heatmap"]) == 27
    with pytest.raises(WorkerError, match="not 'svr'"):
        svr({}, art)
    with pytest.raises(WorkerError, match="needs its fitted artifact"):
        svr({}, None)
    with pytest.raises(WorkerError, match="learns from non_haptic"):
        misimi2018.fit([ds], object_id="navel_orange", policy_params={}, train={}, seed=0)
    with pytest.raises(WorkerError, match="unknown SVR training parameter"):
        svr.fit([ds], object_id="navel_orange", policy_params={}, train={"gamma": 1}, seed=0)
    with pytest.raises(WorkerError, match="no demonstration rated >= 3"):
        bad = synthetic_set()
        bad.per_demo["prehensile"][:] = 2.0
        svr.fit([bad], object_id="navel_orange", policy_params={}, train={}, seed=0)


def test_heatmap_parameter_and_unknown_parameters(tmp_path: Path) -> None:
    from workers.policies.svr import svr_wh

    ds = synthetic_set()
    h = np.linspace(0.2, 1.0, 27)
    path = tmp_path / "h.npy"
    np.save(path, h)
    art = svr_wh.fit([ds], object_id="navel_orange", policy_params={"heatmap": str(path)},
                     train={"max_samples": 200}, seed=0)
    np.testing.assert_allclose(load_model(art).meta["heatmap"], h)
    with pytest.raises(WorkerError, match=r"unknown parameter\(s\) \['heatmap'\]"):
        svr.fit([ds], object_id="navel_orange", policy_params={"heatmap": str(path)}, train={}, seed=0)
    with pytest.raises(WorkerError, match="unknown parameter"):
        svr_wh({"gain": 2}, art)
