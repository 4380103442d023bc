"""The worker's entry points: ``run_trial`` / ``run_trials`` and ``run_training_job``.

A :class:`~workers.contract.TrialSpec` goes in and a :class:`~workers.contract.TrialResult`
comes out (the data itself lives in :mod:`workers.contract`). Backends (``sim``,
``null``, ``station``) are registered like policies; ``run_trial`` never raises for
a trial's own failure: it returns an errored or interrupted result with the traceback.
"""

from __future__ import annotations

import os
import socket
import time
import traceback as tb
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from workers.contract import Backend, Outcome, TrainingJob, TrialResult, TrialSpec
from workers.errors import StationLostError
from workers.registry import Registry

# A backend runs one trial with a built policy and returns the outcome and MCAP bytes.
BackendFn = Callable[[TrialSpec, Any], tuple[Outcome, bytes | None]]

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
    return Backend.parse(backend).kind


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
    from workers.training.jobs import run_job

    result: bytes = run_job(job, inputs, session)
    return result


_NODE: str | None = None


def _node_name() -> str:
    global _NODE
    if _NODE is None:
        _NODE = f"{socket.gethostname()}:{os.getpid()}"
    return _NODE
