"""SVR fitting on demonstrations and fast inference of the fitted RBF expansion.

Inputs (Sec. IV-A): the state at t (and, for the time-series variant, at t-2 and
t-5, eq. 6): wrist position relative to the object's initial position (3), wrist
quaternion (4), taxels (27), motor positions (4). The operator's joint angles are
part of the demonstrations but not of the inputs: an autonomous hand has no
exoskeleton to read them from. Outputs, the action ``a``: the commanded wrist
position as an offset from the current one (3), the commanded quaternion (4) and
the commanded motor positions as offsets from the current ones (4). Offsets, because a
position-controlled finger squeezes by how far its command leads its position: an
absolute target smoothed by the kernel would blur exactly that lead.

Inputs are standardised over the whole demonstrated move (``InputScaling``, shared by
the stage models), outputs per stage; each input column is then
multiplied by its weight (the variants differ only in those weights, the lags and
the data), so a weight scales that feature's share of the RBF kernel's distance.

Fitting uses scikit-learn's ``SVR`` on one precomputed kernel matrix shared by all 11
outputs (one such fit per grasping stage: :class:`StagedSVR`). Inference does not call sklearn: the model keeps the union of support
vectors, the dual coefficients of every output as one matrix, the intercepts and
gamma, and evaluates ``exp(-gamma |x - sv|^2) @ dual + b`` in one product (sklearn's
``predict`` costs ~100 us per output per call, which is more than a physics step).
"""

from __future__ import annotations

import io
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from workers.demonstrations.demoset import Demonstration
from workers.errors import WorkerError

FORMAT = "graspcamp.svr/1"
STATE_GROUPS = (("g_pos_rel", 3), ("g_quat", 4), ("f_prs", 27), ("f_mot", 4))
STATE_DIM = sum(n for _, n in STATE_GROUPS)
OUTPUT_NAMES = (
    "dx", "dy", "dz", "qw", "qx", "qy", "qz", "dm1", "dm2", "dm3", "dm4",
)
N_OUTPUTS = len(OUTPUT_NAMES)
GROUP_SLICES: dict[str, slice] = {}
_start = 0
for _name, _n in STATE_GROUPS:
    GROUP_SLICES[_name] = slice(_start, _start + _n)
    _start += _n


def state_vector(g_pos: np.ndarray, f_prs: np.ndarray, f_mot: np.ndarray, obj0: np.ndarray) -> np.ndarray:
    """The 38 state features of one or many steps (leading axes broadcast)."""
    rel = g_pos[..., :3] - obj0[..., :3]
    return np.concatenate([rel, g_pos[..., 3:7], f_prs, f_mot], axis=-1)


def lagged(states: np.ndarray, lags: Sequence[int]) -> np.ndarray:
    """Stack ``states[t - lag]`` for every lag (clamped at the demonstration's start)."""
    idx = np.arange(states.shape[0])
    return np.concatenate([states[np.maximum(idx - lag, 0)] for lag in lags], axis=1)


def demo_xy(demo: Demonstration, lags: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """Inputs and outputs of every step of one demonstration."""
    s = demo.steps
    x = lagged(state_vector(s["g_pos"], s["f_prs"], s["f_mot"], demo.obj0), lags)
    y = np.concatenate(
        [s["a_g_pos"][:, :3] - s["g_pos"][:, :3], s["a_g_pos"][:, 3:7], s["a_f_mot"] - s["f_mot"]], axis=1
    )
    return x, y


def phase_balanced_sample(phases: np.ndarray, n_max: int, rng: np.random.Generator) -> np.ndarray:
    """Indices of at most ``n_max`` rows, an equal share per phase.

    Short phases (the grasp closure lasts a fraction of the move) keep all their rows,
    and the budget they leave goes to the longer phases: uniform subsampling would
    all but drop the few steps where the fingers close.
    """
    if phases.shape[0] <= n_max:
        return np.arange(phases.shape[0])
    groups = [np.flatnonzero(phases == p) for p in np.unique(phases)]
    groups.sort(key=len)
    chosen: list[np.ndarray] = []
    budget = n_max
    for i, g in enumerate(groups):
        share = budget // (len(groups) - i)
        take = g if len(g) <= share else np.sort(rng.choice(g, size=share, replace=False))
        chosen.append(take)
        budget -= len(take)
    return np.sort(np.concatenate(chosen))


@dataclass(frozen=True, slots=True)
class SVRFit:
    """Hyper-parameters of one fit (defaults are scikit-learn's scale-free ones)."""

    C: float = 3.0
    epsilon: float = 0.05
    max_samples: int = 1200
    gamma_scale: float = 10.0
    """Kernel width: ``gamma = gamma_scale / (summed variance of the weighted inputs)``.
    At 1 (scikit-learn's ``"scale"``) a kernel over 38-114 standardised inputs is so wide
    that each stage model is nearly linear: in closed loop its grip regresses to the
    demonstrations' mean lead and under-squeezes the heavier produce (beef tomato: 5.8 N
    held vs the ~10 N demonstrated, dropped at lift-off). Held-out one-step error prefers
    the wide kernel (it averages the operator's tremor), rollouts do not: 10 was chosen on
    closed-loop trials of orange, aubergine and beef tomato, the same for every variant."""

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> SVRFit:
        known = {"C", "epsilon", "max_samples", "gamma_scale"}
        unknown = sorted(set(params) - known)
        if unknown:
            raise WorkerError(
                f"unknown SVR training parameter(s) {unknown}", hint="known: " + ", ".join(sorted(known))
            )
        fit = cls(**{k: type(getattr(cls(), k))(v) for k, v in params.items()})
        if fit.C <= 0 or fit.epsilon < 0 or fit.max_samples < 10 or fit.gamma_scale <= 0:
            raise WorkerError(
                f"SVR training parameters out of range: {fit}",
                hint="C > 0, epsilon >= 0, max_samples >= 10, gamma_scale > 0",
            )
        return fit


class RBFModel:
    """A fitted multi-output SVR as arrays; ``predict`` is one kernel row and one product."""

    def __init__(self, arrays: Mapping[str, np.ndarray], meta: Mapping[str, Any]) -> None:
        self.meta = dict(meta)
        self.lags: tuple[int, ...] = tuple(int(v) for v in meta["lags"])
        self.dt = float(meta["dt"])
        self.x_mean = np.asarray(arrays["x_mean"], dtype=float)
        # Dividing by scale and multiplying by weight fold into one factor.
        self.x_factor = np.asarray(arrays["weights"], dtype=float) / np.asarray(arrays["x_scale"], dtype=float)
        self.weights = np.asarray(arrays["weights"], dtype=float)
        self.sv = np.ascontiguousarray(arrays["sv"], dtype=float)
        self.sv_sq = np.einsum("ij,ij->i", self.sv, self.sv)
        self.dual = np.ascontiguousarray(arrays["dual"], dtype=float)
        self.intercept = np.asarray(arrays["intercept"], dtype=float)
        self.y_mean = np.asarray(arrays["y_mean"], dtype=float)
        self.y_scale = np.asarray(arrays["y_scale"], dtype=float)
        self.gamma = float(meta["gamma"])
        self._arrays = dict(arrays)

    @property
    def n_support(self) -> int:
        return int(self.sv.shape[0])

    def transform(self, x: np.ndarray) -> np.ndarray:
        """Raw inputs -> standardised, weighted features (rows or one vector)."""
        return (x - self.x_mean) * self.x_factor

    def predict_standardized(self, z: np.ndarray) -> np.ndarray:
        """Standardised outputs for rows ``z`` already in the model's feature space."""
        k = rbf_kernel(np.atleast_2d(z), self.sv, self.gamma)
        out: np.ndarray = k @ self.dual + self.intercept
        return out

    def predict(self, x: np.ndarray) -> np.ndarray:
        """Outputs for raw inputs ``x`` of shape (D,) or (n, D)."""
        z = self.transform(np.asarray(x, dtype=float))
        if z.ndim == 1:
            d2 = self.sv_sq - 2.0 * (self.sv @ z) + z @ z
            k = np.exp(-self.gamma * np.maximum(d2, 0.0))
            out: np.ndarray = (k @ self.dual + self.intercept) * self.y_scale + self.y_mean
            return out
        d2 = self.sv_sq[None, :] - 2.0 * (z @ self.sv.T) + np.einsum("ij,ij->i", z, z)[:, None]
        k = np.exp(-self.gamma * np.maximum(d2, 0.0))
        res: np.ndarray = (k @ self.dual + self.intercept) * self.y_scale + self.y_mean
        return res

    def to_bytes(self) -> bytes:
        return pack_npz(self._arrays, {**self.meta, "format": FORMAT})

    @classmethod
    def from_bytes(cls, data: bytes) -> RBFModel:
        arrays, meta = unpack_npz(data, FORMAT)
        return cls(arrays, meta)


def pack_npz(arrays: Mapping[str, np.ndarray], meta: Mapping[str, Any]) -> bytes:
    """Arrays plus JSON metadata as compressed npz bytes (loadable without pickle)."""
    buf = io.BytesIO()
    encoded = np.frombuffer(json.dumps(dict(meta)).encode(), dtype=np.uint8)
    np.savez_compressed(buf, allow_pickle=False, **{**arrays, "meta": encoded})
    return buf.getvalue()


def unpack_npz(data: bytes, expected_format: str) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The inverse of :func:`pack_npz`; refuses bytes of another artifact format."""
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            meta = json.loads(z["meta"].tobytes().decode())
            arrays = {k: z[k] for k in z.files if k != "meta"}
    except (ValueError, KeyError, OSError) as e:
        raise WorkerError(f"not an SVR policy artifact: {e}", hint="train the policy with `graspcamp train`") from e
    if meta.get("format") != expected_format:
        raise WorkerError(
            f"SVR artifact format {meta.get('format')!r}, expected {expected_format!r}",
            hint="delete the artifact so the policy is fitted again",
        )
    return arrays, meta


def training_matrix(
    demos: Sequence[Demonstration],
    lags: Sequence[int],
    n_max: int,
    rng: np.random.Generator,
    skip_phases: Sequence[int] = (),
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Subsampled inputs, outputs, demo index and phase of every row (rows of
    ``skip_phases`` dropped after the lags are taken)."""
    xs, ys, who, phases = [], [], [], []
    for d in demos:
        x, y = demo_xy(d, lags)
        phase = d.steps["phase"].astype(int)
        keep = ~np.isin(phase, list(skip_phases))
        xs.append(x[keep])
        ys.append(y[keep])
        who.append(np.full(int(keep.sum()), d.index))
        phases.append(phase[keep])
    x_all, y_all = np.concatenate(xs), np.concatenate(ys)
    demo_idx, phase = np.concatenate(who), np.concatenate(phases)
    keep = phase_balanced_sample(phase, n_max, rng)
    return x_all[keep], y_all[keep], demo_idx[keep], phase[keep]


def rbf_kernel(a: np.ndarray, b: np.ndarray, gamma: float) -> np.ndarray:
    """``exp(-gamma * |a_i - b_j|^2)`` for all rows of ``a`` and ``b``."""
    d2 = np.einsum("ij,ij->i", a, a)[:, None] + np.einsum("ij,ij->i", b, b)[None, :] - 2.0 * (a @ b.T)
    out: np.ndarray = np.exp(-gamma * np.maximum(d2, 0.0))
    return out


@dataclass(frozen=True, slots=True)
class InputScaling:
    """How inputs are standardised and how wide the kernel is: ``z = (x - mean) * weight / scale``.

    Computed once over the rows of the whole move (:meth:`over`) and shared by every
    stage model: standardising each stage on its own rows divides inputs that hardly
    move within a stage (the motors while carrying) by tiny spreads, so the few
    millimetres a closed-loop run differs from the demonstrations put it tens of
    spreads away from every support vector, the kernel vanishes and the stage model
    outputs its intercept (a constant wrist velocity: the produce is set down from
    too high, or lifted on). Over the whole move, a spread is the range the input
    really covers, and the kernel stays active along the carry.
    """

    mean: np.ndarray
    scale: np.ndarray
    weights: np.ndarray
    gamma: float

    @classmethod
    def over(cls, x: np.ndarray, weights: np.ndarray, gamma_scale: float = 1.0) -> InputScaling:
        """Scaling from rows ``x``; ``gamma`` is scikit-learn's ``"scale"`` rule on the
        weighted features, ``1 / (n_features * var)``: one over the summed column variances."""
        mean, scale = x.mean(axis=0), x.std(axis=0)
        # A column constant in the demonstrations carries no information: weight 0, not 1/0.
        constant = scale < 1e-9
        scale = np.where(constant, 1.0, scale)
        weights = np.where(constant, 0.0, weights)
        z = (x - mean) * (weights / scale)
        total_var = float(z.var(axis=0).sum())
        gamma = gamma_scale / total_var if total_var > 0 else gamma_scale
        return cls(mean, scale, weights, gamma)


def fit_rbf(
    x: np.ndarray,
    y: np.ndarray,
    weights: np.ndarray,
    fit: SVRFit,
    meta: Mapping[str, Any],
    sample_weight: np.ndarray | None = None,
    scaling: InputScaling | None = None,
) -> RBFModel:
    """Fit one epsilon-SVR per output on a shared precomputed RBF kernel.

    Args:
        scaling: the input standardisation and kernel width; by default
            ``InputScaling.over(x, weights)`` (these rows alone). A staged policy
            passes the one of the whole move (see :class:`InputScaling`).
    """
    try:
        from sklearn.svm import SVR
    except ImportError as e:  # pragma: no cover - sklearn is a dependency
        raise WorkerError("scikit-learn is needed to fit SVR policies", hint="pip install scikit-learn") from e

    sc = scaling if scaling is not None else InputScaling.over(x, weights, fit.gamma_scale)
    x_mean, x_scale, weights, gamma = sc.mean, sc.scale, sc.weights, sc.gamma
    y_mean, y_scale = y.mean(axis=0), y.std(axis=0)
    y_scale = np.where(y_scale < 1e-9, 1.0, y_scale)
    z = (x - x_mean) * (weights / x_scale)  # bit-identical to RBFModel.transform
    yz = (y - y_mean) / y_scale
    kernel = rbf_kernel(z, z, gamma)

    n = x.shape[0]
    dual_full = np.zeros((n, y.shape[1]))
    intercept = np.zeros(y.shape[1])
    for o in range(y.shape[1]):
        model = SVR(kernel="precomputed", C=fit.C, epsilon=fit.epsilon, cache_size=50)
        model.fit(kernel, yz[:, o], sample_weight=sample_weight)
        dual_full[model.support_, o] = model.dual_coef_[0]
        intercept[o] = float(model.intercept_[0])
    support = np.flatnonzero(np.any(dual_full != 0.0, axis=1))
    arrays = {
        "x_mean": x_mean, "x_scale": x_scale, "weights": weights,
        "sv": z[support], "dual": dual_full[support], "intercept": intercept,
        "y_mean": y_mean, "y_scale": y_scale,
    }
    return RBFModel(arrays, {**meta, "gamma": gamma, "n_train": n, "n_support": len(support)})


STAGED_FORMAT = "graspcamp.svr-staged/1"


class StagedSVR:
    """One :class:`RBFModel` per grasping stage (Sec. IV-B: "we organized and subdivided
    the data into predefined grasping stages: approach, grasp, lift, placement, and
    release").

    The stage is the move's, known from the elapsed time of the plan the robot runs;
    the state alone cannot tell "holding, about to lift" from "holding, closing", so
    one model over all stages would average the two. Inference evaluates only the
    current stage's support vectors.
    """

    def __init__(self, models: Mapping[str, RBFModel], meta: Mapping[str, Any]) -> None:
        if not models:
            raise WorkerError("an SVR policy needs at least one fitted stage")
        self.models = dict(models)
        self.meta = dict(meta)
        self.lags: tuple[int, ...] = tuple(int(v) for v in meta["lags"])
        self.dt = float(meta["dt"])
        self.stages: tuple[str, ...] = tuple(meta["stages"])  # every stage of the move, in order

    @property
    def n_support(self) -> int:
        return sum(m.n_support for m in self.models.values())

    def model_for(self, stage: str) -> RBFModel:
        """The stage's model; a stage without data uses the closest earlier one (else later)."""
        model = self.models.get(stage)
        if model is not None:
            return model
        order = list(self.stages)
        i = order.index(stage) if stage in order else len(order)
        for name in [*reversed(order[:i]), *order[i:]]:
            if name in self.models:
                return self.models[name]
        return next(iter(self.models.values()))

    def to_bytes(self) -> bytes:
        arrays: dict[str, Any] = {}
        stage_meta = {}
        for name, model in self.models.items():
            arrays.update({f"{name}/{k}": v for k, v in model._arrays.items()})
            stage_meta[name] = model.meta
        return pack_npz(arrays, {**self.meta, "format": STAGED_FORMAT, "stage_meta": stage_meta})

    @classmethod
    def from_bytes(cls, data: bytes) -> StagedSVR:
        arrays, meta = unpack_npz(data, STAGED_FORMAT)
        stage_meta = meta.pop("stage_meta")
        models = {}
        for name, m in stage_meta.items():
            prefix = f"{name}/"
            models[name] = RBFModel({k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)}, m)
        return cls(models, meta)
