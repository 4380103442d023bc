"""The worker contract: ``TrialSpec`` in, ``TrialResult`` out, through ``run_trial``.

Everything here is plain data that pickles cheaply, because the scheduler ships
thousands of these through Ray. Backends (``sim``, ``null``, ``station``) are
registered like policies; ``run_trial`` never raises for a trial's own failure:
it returns an errored or interrupted result with the traceback.
"""

from __future__ import annotations

import os
import socket
import time
import traceback as tb
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

from workers.errors import StationLostError
from workers.registry import Registry

TrialStatus = Literal["done", "errored", "interrupted"]


@dataclass(frozen=True, slots=True)
class TrialSpec:
    """One trial, fully resolved: everything a worker needs and nothing it must look up.

    Attributes:
        key: content address (hash of campaign, block, policy, trained_on, object,
            condition, index, seed and the spec parts that affect it).
        policy: the campaign's name for the policy entry (``svr_wht``).
        policy_type: the registered policy id (``svr-wht-v1``).
        trained_on: the object the policy was trained on, None for untrained ones.
        condition: axis name -> value for this trial (``{"approach": "D1"}``).
        backend: ``sim``, ``null`` or ``station:<name>``.
        training_key: key of the fitted-policy artifact the policy loads, if any.
        success: ``{"min_prehensile": float, "min_quality": float}``.
        logging: ``{"enabled": bool, "rate_hz": float}`` for the MCAP log.
        sim: simulation settings (``duration_s``, ``timestep``, ...).
        operator: what the operator console of a station trial may show:
            ``{"blinded": bool}`` (default blinded: the policy label is hidden).
    """

    key: str
    campaign: str
    spec_hash: str
    block: str
    policy: str
    policy_type: str
    object: str
    index: int
    seed: int
    trained_on: str | None = None
    condition: Mapping[str, Any] = field(default_factory=dict)
    backend: str = "sim"
    training_key: str | None = None
    policy_params: Mapping[str, Any] = field(default_factory=dict)
    object_overrides: Mapping[str, Any] = field(default_factory=dict)
    randomization: Mapping[str, Any] = field(default_factory=dict)
    success: Mapping[str, float] = field(default_factory=dict)
    logging: Mapping[str, Any] = field(default_factory=dict)
    sim: Mapping[str, Any] = field(default_factory=dict)
    operator: Mapping[str, Any] = field(default_factory=dict)

    @property
    def condition_label(self) -> str:
        """``"approach=D1,noise=0"``, or ``"-"`` for no condition."""
        return condition_label(self.condition)

    @property
    def station(self) -> str | None:
        """The station name of a hardware trial, else None."""
        kind, _, name = self.backend.partition(":")
        return name if kind == "station" else None

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict (mappings copied)."""
        return {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in _fields(self).items()}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TrialSpec:
        return cls(**dict(data))


def condition_label(condition: Mapping[str, Any]) -> str:
    """The one text form of a condition (stored, exported, shown): ``a=1,b=x`` or ``-``."""
    if not condition:
        return "-"
    return ",".join(f"{k}={v}" for k, v in condition.items())


def _fields(obj: Any) -> dict[str, Any]:
    return {name: getattr(obj, name) for name in obj.__dataclass_fields__}


@dataclass(slots=True)
class Outcome:
    """What happened in one trial, on seed 000's Table II scales.

    Attributes:
        prehensile_score: 0 fails to clutch, 1 slips right after lift-off, 2 slips
            mid-way, 3 slips close to landing, 4 complete move (fractions allowed).
        quality_score: 4 no visible modification ... 0 heavy bruises and tears.
        extras: campaign-specific values (``grasped_weight_g``, ``primitive``, ...).
    """

    success: bool
    prehensile_score: float
    quality_score: float
    peak_force_n: float = 0.0
    lift_height_m: float = 0.0
    duration_s: float = 0.0
    slip_time_s: float | None = None
    extras: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Outcome:
        return cls(**dict(data))


@dataclass(slots=True)
class TrialResult:
    """The worker's answer for one trial.

    ``status`` is ``done`` (an outcome, successful grasp or not), ``errored`` (an
    exception or physics failure: never a failed grasp) or ``interrupted`` (the
    station was lost: re-queue without counting an attempt). ``mcap`` carries the
    finished MCAP file's bytes; the scheduler writes it durably.
    """

    key: str
    status: TrialStatus
    outcome: Outcome | None = None
    error: str | None = None
    traceback: str | None = None
    mcap: bytes | None = None
    node: str = ""
    started_at: float = 0.0
    wall_s: float = 0.0


@dataclass(frozen=True, slots=True)
class TrainingJob:
    """A node of the campaign graph that produces an artifact (demonstrations, a fit).

    Attributes:
        kind: ``demonstrations``, ``fit`` or ``rl`` (reinforcement learning).
        object: the object demonstrated on / trained on (None when pooled).
        policy_type: for ``fit``, the registered policy id.
        params: job parameters (demonstration count and source, policy params...).
        depends_on: keys of the artifacts this job consumes, in order.
    """

    key: str
    kind: str
    object: str | None
    policy_type: str | None
    params: Mapping[str, Any]
    depends_on: tuple[str, ...]
    seed: int

    def to_dict(self) -> dict[str, Any]:
        d = _fields(self)
        d["params"] = dict(self.params)
        d["depends_on"] = list(self.depends_on)
        return d


# A backend runs one trial with a built policy and returns the outcome and MCAP bytes.
BackendFn = Callable[[TrialSpec, Any], "tuple[Outcome, bytes | None]"]

BACKENDS = Registry("backend", "graspcamp.backends")
BACKENDS.register("sim", "workers.sim.runner:run_sim_trial")
BACKENDS.register("null", "workers.trial:run_null_trial")
BACKENDS.register("station", "workers.stations.runner:run_station_trial")


def run_null_trial(spec: TrialSpec, policy: Any) -> tuple[Outcome, bytes | None]:
    """No physics and no log: for orchestration tests and benchmarks.

    The outcome is drawn from the trial's seed, so it is deterministic and varied.
    """
    bits = (spec.seed * 0x9E3779B97F4A7C15) >> 16
    prehensile = float(bits % 5)
    quality = float((bits >> 3) % 5)
    crit = spec.success
    success = prehensile >= crit.get("min_prehensile", 4.0) and quality >= crit.get(
        "min_quality", 0.0
    )
    return Outcome(success, prehensile, quality), None


def backend_kind(backend: str) -> str:
    """``station:arm1`` -> ``station``; ``sim`` -> ``sim``."""
    return backend.partition(":")[0]


def run_trial(spec: TrialSpec, artifact: bytes | None = None) -> TrialResult:
    """Run one trial on its backend. Never raises for the trial's own failures.

    Args:
        spec: the trial.
        artifact: bytes of the fitted-policy artifact named by ``spec.training_key``.
    """
    from workers.policies import build_policy

    started = time.time()
    t0 = time.perf_counter()
    node = _node_name()
    try:
        backend: BackendFn = BACKENDS.load(backend_kind(spec.backend))
        policy = build_policy(spec, artifact)
        outcome, mcap = backend(spec, policy)
    except StationLostError as e:
        return TrialResult(
            spec.key, "interrupted", error=str(e), traceback=tb.format_exc(), node=node,
            started_at=started, wall_s=time.perf_counter() - t0,
        )
    except Exception as e:
        return TrialResult(
            spec.key, "errored", error=f"{type(e).__name__}: {e}", traceback=tb.format_exc(),
            node=node, started_at=started, wall_s=time.perf_counter() - t0,
        )
    return TrialResult(
        spec.key, "done", outcome, mcap=mcap, node=node, started_at=started,
        wall_s=time.perf_counter() - t0,
    )


# Sim trials a worker steps in lock-step at once (workers.sim.batch): one env each.
LOCKSTEP_WIDTH = 64


def run_trials(
    specs: Sequence[TrialSpec], artifacts: Mapping[str, bytes] | None = None
) -> list[TrialResult]:
    """Run a batch of trials (one Ray task runs many short trials); results in order.

    Sim trials whose policy offers a batched ``act`` run in lock-step, ``LOCKSTEP_WIDTH``
    at a time (``workers.sim.batch``: the same outcomes and MCAP bytes as one at a time);
    the others one by one.
    """
    artifacts = artifacts or {}
    out: dict[int, TrialResult] = {}
    sim = [i for i, s in enumerate(specs) if backend_kind(s.backend) == "sim"]
    if len(sim) < 2:
        sim = []
    for start in range(0, len(sim), LOCKSTEP_WIDTH):
        chunk = sim[start : start + LOCKSTEP_WIDTH]
        for i, result in zip(chunk, _run_sim_lockstep([specs[i] for i in chunk], artifacts), strict=True):
            out[i] = result
    for i, s in enumerate(specs):
        if i not in out:
            out[i] = run_trial(s, artifacts.get(s.training_key) if s.training_key else None)
    return [out[i] for i in range(len(specs))]


def _run_sim_lockstep(specs: Sequence[TrialSpec], artifacts: Mapping[str, bytes]) -> list[TrialResult]:
    """``run_trial`` of each spec; the trials whose policy class offers ``act_batch`` stepped
    together (``wall_s`` is then the batch's share per trial), the others one at a time.

    Lock-step without a batched ``act`` gains nothing (the same Python per trial and step)
    and costs ~6% of CPU in cache misses over 64 envs (BENCHMARKS.md), so it is not used.
    """
    from workers.policies import build_policy
    from workers.sim.batch import run_sim_batch
    from workers.sim.runner import policy_scene

    started = time.time()
    node = _node_name()
    results: list[TrialResult | None] = [None] * len(specs)
    built: list[tuple[int, Any]] = []
    for i, s in enumerate(specs):
        try:
            policy = build_policy(s, artifacts.get(s.training_key) if s.training_key else None)
        except Exception as e:
            results[i] = _errored(s, e, node, started, 0.0)
            continue
        if hasattr(type(policy), "act_batch") and policy_scene(s) is None:
            built.append((i, policy))
        else:
            results[i] = run_trial(s, artifacts.get(s.training_key) if s.training_key else None)
    if not built:
        return [r for r in results if r is not None]
    t0 = time.perf_counter()
    answers = run_sim_batch([specs[i] for i, _ in built], [p for _, p in built])
    share = (time.perf_counter() - t0) / len(built)
    for (i, _), answer in zip(built, answers, strict=True):
        s = specs[i]
        if isinstance(answer, BaseException):
            results[i] = _errored(s, answer, node, started, share)
        else:
            outcome, mcap = answer
            results[i] = TrialResult(s.key, "done", outcome, mcap=mcap, node=node, started_at=started,
                                     wall_s=share)
    return [r for r in results if r is not None]


def _errored(spec: TrialSpec, e: BaseException, node: str, started: float, wall_s: float) -> TrialResult:
    return TrialResult(
        spec.key, "errored", error=f"{type(e).__name__}: {e}",
        traceback="".join(tb.format_exception(type(e), e, e.__traceback__)), node=node,
        started_at=started, wall_s=wall_s,
    )


def run_training_job(job: TrainingJob, inputs: Mapping[str, bytes], session: Any = None) -> bytes:
    """Run one training job; ``inputs`` maps each ``depends_on`` key to its artifact.

    ``session``: an ``rl`` job's :class:`~workers.training.rl.TrainingSession`.
    """
    from workers.policies.training import run_job

    result: bytes = run_job(job, inputs, session)
    return result


_NODE: str | None = None


def _node_name() -> str:
    global _NODE
    if _NODE is None:
        _NODE = f"{socket.gethostname()}:{os.getpid()}"
    return _NODE
