"""Seed 000's SVR policies (Sec. IV, V-B ii-vi): ``svr``, ``svr_w``, ``svr_wh``, ``svr_wht``, ``misimi2018``.

They share one model (``svr_model``: standardised state -> action, RBF epsilon-SVR)
and differ in the demonstrations they learn from, the feature weights, and the
time lags, exactly the axes the paper varies:

=============  ============  ==========================================  ========
variant        demos         input weights                               lags
=============  ============  ==========================================  ========
svr            haptic        none (all 1)                                t
svr_w          haptic        Misimi-style sensor relevance (below)       t
svr_wh         haptic        taxels by the heat map H^k (eq. 7)          t
svr_wht        haptic        as svr_wh                                   t, t-2, t-5 (eq. 6)
misimi2018     non-haptic    as svr_w                                    t
=============  ============  ==========================================  ========

Each variant is one model per grasping stage (grasp, lift, transport, place,
release; Sec. IV-B subdivides the data so), selected by the move's elapsed time:
the state alone cannot tell "holding, still closing" from "holding, lift now".
Every stage lasts its nominal time, except that the lift and the placement run on
(by at most ``STAGE_OVERRUN``) until the wrist is at the height where the
demonstrations ended them: a closed loop that lifted a little higher than the
operator would otherwise open the hand above the table. All stage models share
one input standardisation and kernel width, computed over the whole move
(``InputScaling``), so the kernel does not vanish a few millimetres off the data. The
approach is the plan's (Sec. V-A: the robot starts above the produce and the policy
generates the grasp, lift and placement).

"Weighted as in Misimi et al." is read as: privilege the robot-hand sensors that
carry the demonstrated action, without any human direct-grasping data. Each
sensor input (27 taxels, 4 motor positions) is weighted by its relevance in the
demonstrations, the largest absolute correlation with any output, normalised to
mean 1 over the sensor inputs; the wrist inputs keep weight 1. Each training row
also gets the sample weight rating / 4 of its demonstration, so better-rated
demonstrations count more (Misimi et al. learn from inconsistent demonstrations).
``svr_wh`` keeps those motor weights and sample weights but redistributes the
taxel weights by H^k (same mean, so the taxels' total share is unchanged).

Nothing here is a literal chosen to produce a result: weights come from the
demonstrations and the heat map; the hyper-parameters are fixed scale-free
defaults (``SVRFit``) that a campaign may override under ``train``.
"""

from __future__ import annotations

import hashlib
import math
from collections import OrderedDict, deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from workers.demonstrations.demoset import DemonstrationSet
from workers.errors import WorkerError
from workers.policies.context import PolicyContext
from workers.policies.svr_model import (
    GROUP_SLICES,
    STATE_DIM,
    InputScaling,
    StagedSVR,
    SVRFit,
    fit_rbf,
    state_vector,
    training_matrix,
)


@dataclass(frozen=True, slots=True)
class Variant:
    name: str
    source: str  # haptic | non_haptic
    weighting: str  # none | relevance | heatmap
    lags: tuple[int, ...]


VARIANTS = {
    v.name: v
    for v in (
        Variant("svr", "haptic", "none", (0,)),
        Variant("svr_w", "haptic", "relevance", (0,)),
        Variant("svr_wh", "haptic", "heatmap", (0,)),
        Variant("svr_wht", "haptic", "heatmap", (0, 2, 5)),
        Variant("misimi2018", "non_haptic", "relevance", (0,)),
    )
}

# The paper's robot starts "in a starting position above the food item" and the learned
# policy generates the grasp, lift and placement (Sec. V-A: "here we only focus on the
# interaction phase"). The approach is the plan's; the SVR learns and runs the rest.
PLANNED_PHASES = ("approach",)

_SENSORS = np.r_[GROUP_SLICES["f_prs"], GROUP_SLICES["f_mot"]]
_TAXELS = np.arange(STATE_DIM)[GROUP_SLICES["f_prs"]]


def relevance_weights(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Per state feature: 1 for the wrist, sensor relevance normalised to mean 1."""
    base = x[:, :STATE_DIM]
    xs = base - base.mean(axis=0)
    ys = y - y.mean(axis=0)
    x_norm = np.sqrt((xs**2).sum(axis=0))
    y_norm = np.sqrt((ys**2).sum(axis=0))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = (xs.T @ ys) / np.outer(x_norm, y_norm)
    rel = np.nan_to_num(np.abs(corr), nan=0.0).max(axis=1)
    w = np.ones(STATE_DIM)
    sensor_rel = rel[_SENSORS]
    mean = sensor_rel.mean()
    w[_SENSORS] = sensor_rel / mean if mean > 0 else 1.0
    return w


def variant_weights(
    variant: Variant, x: np.ndarray, y: np.ndarray, heatmap: np.ndarray | None
) -> np.ndarray:
    """The input weights of ``variant`` (one block per lag)."""
    if variant.weighting == "none":
        w = np.ones(STATE_DIM)
    else:
        w = relevance_weights(x, y)
        if variant.weighting == "heatmap":
            if heatmap is None:
                raise WorkerError(f"{variant.name}: a heat map is required")
            h = np.asarray(heatmap, dtype=float)
            w[_TAXELS] = h / h.mean() * w[_TAXELS].mean()
    return np.tile(w, len(variant.lags))


class SVRFactory:
    """Registered target of one variant: ``factory(params, artifact)`` and ``fit``."""

    metadata: Mapping[str, Any]

    def __init__(self, variant: str) -> None:
        self.variant = VARIANTS[variant]
        self.metadata = {"training": "per_object", "demonstrations": self.variant.source}

    def _check_params(self, params: Mapping[str, Any]) -> None:
        known = {"heatmap"} if self.variant.weighting == "heatmap" else set()
        unknown = sorted(set(params) - known)
        if unknown:
            raise WorkerError(
                f"policy {self.variant.name}: unknown parameter(s) {unknown}",
                hint=("known: " + ", ".join(sorted(known))) if known else "it takes no parameters",
            )

    def __call__(self, params: Mapping[str, Any], artifact: bytes | None) -> SVRPolicy:
        self._check_params(params)
        if artifact is None:
            raise WorkerError(
                f"policy {self.variant.name} needs its fitted artifact",
                hint="the trial's training_key must name a 'fit' artifact (run `graspcamp train SPEC`)",
            )
        model = load_model(artifact)
        if model.meta.get("variant") != self.variant.name:
            raise WorkerError(
                f"artifact holds a {model.meta.get('variant')!r} fit, not {self.variant.name!r}",
                hint="the trial's training_key points at another policy's fit",
            )
        return SVRPolicy(model, params)

    def fit(
        self,
        demo_sets: Sequence[DemonstrationSet],
        *,
        object_id: str | None,
        policy_params: Mapping[str, Any],
        train: Mapping[str, Any],
        seed: int,
    ) -> bytes:
        """Fit this variant on the accepted demonstrations; returns the artifact bytes."""
        from workers.policies.heatmaps import heatmap_for

        v = self.variant
        self._check_params(policy_params)
        fit = SVRFit.from_params(train)
        demos = []
        for ds in demo_sets:
            if ds.meta.get("source") != v.source:
                raise WorkerError(
                    f"{v.name} learns from {v.source} demonstrations, got a {ds.meta.get('source')!r} set",
                    hint=f"its fit must depend on a demonstrations job with source: {v.source}",
                )
            demos.extend(ds.accepted())
        if not demos:
            rated = [d.rating for ds in demo_sets for d in ds]
            raise WorkerError(
                f"{v.name} on {object_id}: no demonstration rated >= "
                f"{demo_sets[0].meta.get('min_rating', 3.0) if demo_sets else 3.0} "
                f"({len(rated)} demonstrations, best {max(rated, default=float('nan')):.2f})",
                hint="collect more demonstrations (count) or lower min_rating",
            )
        dts = {float(ds.meta["dt"]) for ds in demo_sets}
        if len(dts) != 1:
            raise WorkerError(f"{v.name}: demonstrations recorded at different control rates {sorted(dts)}")
        rng = np.random.default_rng(seed)
        phases = demo_sets[0].phases
        skip = [phases.index(p) for p in PLANNED_PHASES if p in phases]
        x, y, demo_idx, stage = training_matrix(demos, v.lags, fit.max_samples, rng, skip)
        heatmap = None
        if v.weighting == "heatmap":
            if object_id is None:
                raise WorkerError(f"{v.name} is fitted per object (its heat map is the object's)")
            spec = _catalog_spec(object_id, demo_sets[0].meta.get("object_overrides"))
            heatmap = heatmap_for(object_id, spec, policy_params.get("heatmap"))
        weights = variant_weights(v, x, y, heatmap)
        sample_weight = None
        if v.weighting != "none":
            ratings = {(d.index): d.rating for d in demos}
            sample_weight = np.array([ratings[i] / 4.0 for i in demo_idx])
        dt = dts.pop()
        # One standardisation and kernel width for every stage, from the whole move.
        scaling = InputScaling.over(x, weights, fit.gamma_scale)
        models = {}
        for code in np.unique(stage):
            rows = stage == code
            models[phases[int(code)]] = fit_rbf(
                x[rows], y[rows], weights, fit, {"lags": list(v.lags), "dt": dt, "stage": phases[int(code)]},
                None if sample_weight is None else sample_weight[rows], scaling,
            )
        meta = {
            "variant": v.name, "object": object_id, "lags": list(v.lags), "dt": dt,
            "stages": phases, "planned_phases": list(PLANNED_PHASES),
            "n_demos": len(demos), "n_demos_total": sum(len(ds) for ds in demo_sets),
            "n_train": len(x),
            "fit": {"C": fit.C, "epsilon": fit.epsilon, "max_samples": fit.max_samples,
                    "gamma_scale": fit.gamma_scale},
            "heatmap": None if heatmap is None else [float(h) for h in heatmap],
            "stage_ends": stage_end_heights(demos, phases),
        }
        return StagedSVR(models, meta).to_bytes()


# Stages whose end the demonstrator marked by where the hand was, not by a clock: the
# lift ends once the produce is up, the placement once it is down. A stage ends at its
# nominal time only if the wrist is within STAGE_END_TOL_M of the mean height where the
# demonstrations ended it, else it runs on, by at most STAGE_OVERRUN of its nominal length.
# Not within a band of their spread: the end heights spread by where the produce sat in
# the operator's hand (a soft lettuce sags 1-3 cm), not by how far above the table she let
# go (she let go once it was down), so a 3-spread band (2 cm for lettuce) opened the hand
# with the produce still 2-3 cm up, and it dropped.
HEIGHT_STAGES = ("lift", "place")
STAGE_END_TOL_M = 0.005
STAGE_OVERRUN = 0.6


def stage_end_heights(demos: Sequence[Any], phases: Sequence[str]) -> dict[str, dict[str, float]]:
    """Per height-defined stage: mean and spread of the wrist height (above the produce's
    start) where the demonstrations left it, and the height they entered it at."""
    out: dict[str, dict[str, float]] = {}
    for name in HEIGHT_STAGES:
        if name not in phases:
            continue
        code = phases.index(name)
        ends, starts = [], []
        for d in demos:
            idx = np.flatnonzero(d.steps["phase"] == code)
            if idx.size:
                z = d.steps["g_pos"][:, 2] - d.obj0[2]
                starts.append(float(z[idx[0]]))
                ends.append(float(z[idx[-1]]))
        if ends:
            out[name] = {"end_z": float(np.mean(ends)), "end_z_sd": float(np.std(ends)),
                         "start_z": float(np.mean(starts))}
    return out


def _catalog_spec(object_id: str, overrides: Mapping[str, Any] | None) -> Any:
    from workers.sim.catalog import get_object

    return get_object(object_id, overrides)


_CACHE: OrderedDict[str, StagedSVR] = OrderedDict()
_CACHE_SIZE = 16


def load_model(artifact: bytes) -> StagedSVR:
    """The model of ``artifact``, deserialised once per worker process (keyed by sha256)."""
    key = hashlib.sha256(artifact).hexdigest()
    model = _CACHE.get(key)
    if model is None:
        model = StagedSVR.from_bytes(artifact)
        _CACHE[key] = model
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    else:
        _CACHE.move_to_end(key)
    return model


class SVRPolicy:
    """Runs a fitted SVR: state (with lags) -> commanded wrist pose and motor targets."""
    follows_plan = True  # its wrist stays near the plan (workers.sim.early_stop relies on it)

    def __init__(self, model: StagedSVR, params: Mapping[str, Any]) -> None:
        self.model = model
        self.params = params
        self._history: deque[np.ndarray] = deque(maxlen=1)
        self._lags: tuple[int, ...] = model.lags
        self._env: Any = None
        self._obj0 = np.zeros(7)
        self._plan: Any = None
        self._t = 0.0
        self._dt = model.dt
        self._plan_until = 0.0
        self._stage = ""
        self._stage_model = next(iter(model.models.values()))
        self._stage_ends: Mapping[str, Mapping[str, float]] = model.meta.get("stage_ends") or {}
        self._stage_index = 0
        self._stage_started = 0.0

    def reset(self, context: PolicyContext) -> None:
        from workers.policies.teleop import object_start

        self._to_action = context.controller()
        self._plan = context.nominal_plan()
        self._t = 0.0
        planned = tuple(self.model.meta.get("planned_phases", ()))
        # planned phases lead the move: the SVR takes over once the last of them ends
        self._plan_until = max((self._plan.phase(p).end_s for p in planned), default=0.0)
        self._obj0 = object_start(context)
        dt = float(context.dt)
        self._dt = dt
        # Lags are in control steps of the demonstrations; keep them in seconds if dt differs.
        self._lags = tuple(round(lag * self.model.dt / dt) for lag in self.model.lags)
        self._history = deque(maxlen=max(self._lags) + 1)
        self._stage = ""
        self._stages = [p for p in self._plan.phases if p.start_s >= self._plan_until - 1e-9]
        self._stage_index = 0
        self._stage_started = self._plan_until

    def act(self, observation: Mapping[str, Any]) -> Any:
        g_pos = np.asarray(observation["g_pos"], dtype=float)
        s = state_vector(
            g_pos, np.asarray(observation["f_prs"], dtype=float),
            np.asarray(observation["f_mot"], dtype=float), self._obj0,
        )
        self._history.append(s)
        t = self._t
        self._t += self._dt
        if t < self._plan_until:
            return self._to_action(self._plan.wrist_target(t + self._dt), self._plan.motor_target(t))
        n = len(self._history)
        x = np.concatenate([self._history[max(n - 1 - lag, 0)] for lag in self._lags])
        stage = self._current_stage(t, float(s[2]))
        if stage != self._stage:
            self._stage, self._stage_model = stage, self.model.model_for(stage)
        y = self._stage_model.predict(x)
        q = y[3:7]
        norm = math.sqrt(float(q @ q))
        q = q / norm if norm > 1e-6 else g_pos[3:7]
        target = np.concatenate([g_pos[:3] + y[:3], q])
        return self._to_action(target, np.asarray(observation["f_mot"], dtype=float) + y[7:11])


    def _current_stage(self, t: float, height: float) -> str:
        """The grasping stage at ``t``: each runs its nominal length, and a height-defined
        one (lift, place) runs on until the wrist is where the demonstrations ended it."""
        stages = self._stages
        while self._stage_index < len(stages) - 1:
            phase = stages[self._stage_index]
            elapsed = t - self._stage_started
            if elapsed < phase.duration_s:
                break
            end = self._stage_ends.get(phase.name)
            if end is not None and elapsed < phase.duration_s * (1.0 + STAGE_OVERRUN):
                tol = STAGE_END_TOL_M
                rising = end["end_z"] > end["start_z"]
                short = end["end_z"] - height if rising else height - end["end_z"]
                if short > tol:
                    break  # not there yet: keep lifting / lowering
            self._stage_index += 1
            self._stage_started = t
        return stages[self._stage_index].name if stages else self._plan.phase_at(t).name


svr = SVRFactory("svr")
svr_w = SVRFactory("svr_w")
svr_wh = SVRFactory("svr_wh")
svr_wht = SVRFactory("svr_wht")
misimi2018 = SVRFactory("misimi2018")
