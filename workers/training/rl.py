"""The contract of reinforcement-learning training jobs.

A policy type registered with ``training="rl"`` has a factory with a
``train_rl(session) -> bytes`` method: it trains from scratch (or from
``session.resume``), reports progress through the session and returns the final
policy artifact, which ``factory(params, artifact)`` loads for trials.

The session is the trainer's only view of the outside world. The runner decides
where checkpoints, the best model and curve points go (the artifact store and the SQLite store
when the scheduler runs the job on Ray; memory in :class:`LocalSession`), so a
trainer never knows whether it runs on a laptop or a lab's cluster.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable


@dataclass(frozen=True, slots=True)
class RLJob:
    """Everything an RL trainer needs to know about its job.

    Attributes:
        key: the job's content key (also the artifact key of its result).
        policy_type: the registered policy id being trained.
        objects: the training objects (catalog ids), in spec order.
        policy_params: the policy entry's ``params`` (network shape, observation set...).
        hyper: the algorithm's hyper-parameters (the spec's ``train.params``:
            ``total_timesteps``, ``n_envs``, ``checkpoint_every``, ``stop``, and the
            algorithm's own keys such as ``batch_size``).
        randomization: training-time randomization (density ranges, sensor noise...).
        sim: simulation settings (``duration_s``, ``timestep``...).
        seed: the training seed; the same job and seed give the same artifact.
        cpus: CPU threads the job may use (torch's intra-op threads).
        object_overrides: catalog field overrides per training object (the campaign's).
        gpus: GPUs the runner reserved for the job (0: train on the CPU).
    """

    key: str
    policy_type: str
    objects: tuple[str, ...]
    policy_params: Mapping[str, Any] = field(default_factory=dict)
    hyper: Mapping[str, Any] = field(default_factory=dict)
    randomization: Mapping[str, Any] = field(default_factory=dict)
    sim: Mapping[str, Any] = field(default_factory=dict)
    seed: int = 0
    cpus: int = 1
    object_overrides: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    gpus: float = 0.0


@dataclass(frozen=True, slots=True)
class Checkpoint:
    """A resumable training state: ``blob`` is opaque to everyone but its trainer."""

    step: int
    blob: bytes


@dataclass(frozen=True, slots=True)
class BestModel:
    """The model of the best periodic evaluation so far: a policy artifact, as ``train_rl`` returns."""

    step: int
    score: float
    blob: bytes


@runtime_checkable
class TrainingSession(Protocol):
    """What a trainer is given: its job, where it left off, and three callbacks."""

    @property
    def job(self) -> RLJob: ...

    @property
    def resume(self) -> Checkpoint | None:
        """The last checkpoint of an earlier, interrupted attempt (None: start fresh)."""
        ...

    def checkpoint(self, step: int, blob: bytes) -> None:
        """Persist a resumable state durably before returning (called every ``checkpoint_every``)."""
        ...

    def log(self, step: int, metrics: Mapping[str, float]) -> None:
        """Append one learning-curve point (``mean_return``, ``success_rate``, ``loss``...)."""
        ...

    def keep_best(self, step: int, score: float, blob: bytes) -> None:
        """Persist the model of a periodic evaluation that beat every earlier one, durably,
        replacing the earlier best (called before the checkpoint of the same step)."""
        ...

    def best(self) -> BestModel | None:
        """The best model kept so far, by this attempt or an earlier (killed) one."""
        ...

    def stop_requested(self) -> bool:
        """True once the runner wants the trainer to checkpoint and return early."""
        ...


class TrainingDiverged(ValueError):
    """A curve point holds a NaN or an infinity: the job is errored with this reason."""


def check_finite(job: RLJob, step: int, metrics: Mapping[str, float]) -> None:
    """Raise :class:`TrainingDiverged` naming the first non-finite metric of a curve point."""
    for name, value in metrics.items():
        if not math.isfinite(float(value)):
            raise TrainingDiverged(
                f"training job {job.key} ({job.policy_type}) diverged: {name} is {float(value)} "
                f"at step {step}"
            )


class SessionBase:
    """The ``job`` and ``resume`` every session holds; runners add where things go."""

    def __init__(self, job: RLJob, resume: Checkpoint | None) -> None:
        self._job = job
        self._resume = resume

    @property
    def job(self) -> RLJob:
        return self._job

    @property
    def resume(self) -> Checkpoint | None:
        return self._resume


class LocalSession(SessionBase):
    """An in-process session: checkpoints and curve kept in memory (tests, notebooks)."""

    def __init__(self, job: RLJob, resume: Checkpoint | None = None, best: BestModel | None = None) -> None:
        super().__init__(job, resume)
        self.checkpoints: list[Checkpoint] = []
        self.curve: list[tuple[int, dict[str, float]]] = []
        self.best_model = best
        self.stop_after_checkpoints: int | None = None
        """Tests: ask the trainer to stop once this many checkpoints were written."""

    def checkpoint(self, step: int, blob: bytes) -> None:
        self.checkpoints.append(Checkpoint(step, blob))

    def log(self, step: int, metrics: Mapping[str, float]) -> None:
        self.curve.append((step, {k: float(v) for k, v in metrics.items()}))

    def keep_best(self, step: int, score: float, blob: bytes) -> None:
        self.best_model = BestModel(step, float(score), blob)

    def best(self) -> BestModel | None:
        return self.best_model

    def stop_requested(self) -> bool:
        n = self.stop_after_checkpoints
        return n is not None and len(self.checkpoints) >= n

    @property
    def last_checkpoint(self) -> Checkpoint | None:
        return self.checkpoints[-1] if self.checkpoints else None


__all__ = ["BestModel", "Checkpoint", "LocalSession", "RLJob", "SessionBase", "TrainingDiverged", "TrainingSession", "check_finite"]
