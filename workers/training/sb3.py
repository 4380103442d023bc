"""Run a stable-baselines3 (or sb3-contrib) algorithm as an RL training job.

:func:`learn` builds the vectorised env, creates the model or restores it from the
session's last checkpoint (weights, optimiser, step counter, RNG state and, for
off-policy algorithms, the replay buffer), trains in slices of
``checkpoint_every`` timesteps, checkpoints after each slice, logs a curve point per
slice and stops early at ``stop`` criteria or when the session asks. Because every
slice ends at a checkpoint and the checkpoint carries the RNG state, a job killed
and resumed from its last checkpoint continues the same run.

Checkpoints and the returned artifact are in the pickle-free formats of
:mod:`workers.training.sb3_state` (tensors loaded with ``weights_only``, arrays
without pickle, settings as JSON): loading one executes no code, and a crafted
pickle is refused. :func:`load_policy` reads the artifact back for inference
without an env. Each curve point carries ``mean_return``, ``success_rate``,
``ep_len`` (over the last ``stop.window`` episodes, default 20), ``episodes``
and the last value SB3 logged of each ``train/*`` key (``value_loss``,
``policy_gradient_loss``, ``entropy_loss``, ``actor_loss``...). With ``eval_every``
(steps), the first slice end past each multiple also runs ``eval_episodes``
(default 5) deterministic episodes on held-out scenes (as RL Zoo's
``--eval-freq``): ``eval_return`` and ``eval_success_rate`` join the point.

The best and the last are both kept: an evaluation whose ``eval_return`` beats every
earlier one (RL Zoo's ``best_model``) hands its model to ``session.keep_best``
before the checkpoint of that step is written, and the best score so far is part
of every checkpoint, so a resumed run keeps comparing against it. ``evaluate``
(``last``, the default, or ``best``) says which model the job returns, i.e. which
one its evaluation trials use; ``best`` without any evaluation returns the last.
"""

from __future__ import annotations

import random
from collections import deque
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from workers.errors import WorkerError
from workers.training.rl import TrainingSession
from workers.training.sb3_state import (
    LoadedPolicy,
    checkpoint_bytes,
    load_model,
    model_bytes,
    restore_checkpoint,
)

EnvFactory = Callable[[int], Any]
"""``make_env(rank) -> gymnasium.Env``: the env of vector slot ``rank`` (seeded by the caller)."""

_TRAINER_KEYS = {
    "total_timesteps", "n_envs", "checkpoint_every", "stop", "eval_episodes", "eval_every", "evaluate", "success",
}  # fmt: skip
EVALUATE_CHOICES = ("last", "best")
"""``train.params.evaluate``: the model the job returns for its evaluation trials."""


def algorithm_kwargs(hyper: Mapping[str, Any]) -> dict[str, Any]:
    """The hyper-parameters that belong to the algorithm (not to the training loop)."""
    return {k: v for k, v in hyper.items() if k not in _TRAINER_KEYS}


def learn(
    session: TrainingSession,
    algo_cls: Any,
    make_env: EnvFactory,
    *,
    policy: str = "MlpPolicy",
    algo_kwargs: Mapping[str, Any] | None = None,
) -> bytes:
    """Train ``algo_cls`` under ``session`` and return the final model (:mod:`sb3_state` format)."""
    import torch
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

    job = session.job
    hyper = dict(job.hyper)
    total = int(hyper.get("total_timesteps", 10_000))
    n_envs = int(hyper.get("n_envs", 1))
    every = int(hyper.get("checkpoint_every", max(total // 10, 1)))
    stop = dict(hyper.get("stop") or {})
    eval_every = int(hyper.get("eval_every", 0))
    returned = str(hyper.get("evaluate", "last"))
    if returned not in EVALUATE_CHOICES:
        raise WorkerError(f"train.params.evaluate is {returned!r}", hint="one of: " + ", ".join(EVALUATE_CHOICES))
    torch.set_num_threads(max(int(job.cpus), 1))
    device = "cuda" if job.gpus > 0 and torch.cuda.is_available() else "cpu"
    name = policy if isinstance(policy, str) else f"{policy.__module__}:{policy.__qualname__}"

    venv = VecMonitor(DummyVecEnv([_slot(make_env, r) for r in range(n_envs)]))
    window = int(stop.get("window", 20))
    returns: deque[float] = deque(maxlen=window)
    successes: deque[float] = deque(maxlen=window)
    lengths: deque[float] = deque(maxlen=window)
    kwargs: dict[str, Any] = {"seed": job.seed, "device": device, "verbose": 0, **(algo_kwargs or {})}
    if session.resume is None:
        _seed_everything(job.seed)
    model: Any = algo_cls(policy, venv, **kwargs)  # resumed: rebuilt the same way, then restored
    best: dict[str, float] | None = None  # {"step", "score"} of the best evaluation so far
    if session.resume is not None:
        extra = restore_checkpoint(model, session.resume.blob)
        returns.extend(extra["returns"])
        successes.extend(extra["successes"])
        lengths.extend(extra.get("lengths", ()))
        best = extra.get("best")
    losses = _LossTap.attach(model)

    callback = _EpisodeTap(returns, successes, lengths)
    while model.num_timesteps < total and not session.stop_requested():
        slice_ = min(every, total - model.num_timesteps)
        # Each slice starts from freshly seeded episodes, in a straight run as in a
        # resumed one: that is what makes a resume continue the same run exactly.
        venv.seed(job.seed + int(model.num_timesteps))
        model._last_obs = None
        model.learn(slice_, reset_num_timesteps=False, callback=callback, progress_bar=False)
        step = int(model.num_timesteps)
        point = {"episodes": float(callback.episodes), **losses.latest(model)}
        if returns:
            point["mean_return"] = float(np.mean(returns))
            point["ep_len"] = float(np.mean(lengths)) if lengths else 0.0
        if successes:
            point["success_rate"] = float(np.mean(successes))
        if eval_every and step // eval_every > (step - slice_) // eval_every:
            scores = evaluate(model, make_env, int(hyper.get("eval_episodes", 5)))
            point.update(scores)
            if best is None or scores["eval_return"] > best["score"]:
                # Kept before the checkpoint that records it: a checkpoint never names a
                # best that is not stored (a kill in between replays this slice).
                session.keep_best(step, scores["eval_return"], model_bytes(model, name))
                best = {"step": step, "score": scores["eval_return"]}
        session.log(step, point)
        extra = {"returns": list(returns), "successes": list(successes), "lengths": list(lengths), "best": best}
        session.checkpoint(step, checkpoint_bytes(model, name, extra))
        if _stop_reached(stop, point):
            break
    venv.close()
    if returned == "best":
        kept = session.best()
        if kept is not None:
            return kept.blob
    return model_bytes(model, name)


EVAL_SEED = 1_000_003
"""Evaluation episodes reset with seeds EVAL_SEED + i: scenes training never starts from."""


def evaluate(model: Any, make_env: EnvFactory, episodes: int) -> dict[str, float]:
    """``eval_return`` and ``eval_success_rate`` of deterministic episodes on held-out scenes.

    Runs on its own env (slot 0's object) and draws from no global RNG, so an evaluation
    changes nothing of the training run: a resumed run stays exact.
    """
    env = make_env(0)
    returns, successes = [], []
    try:
        for i in range(episodes):
            obs, _ = env.reset(seed=EVAL_SEED + i)
            total, done, info = 0.0, False, {}
            while not done:
                action, _ = model.predict(obs, deterministic=True)
                obs, reward, terminated, truncated, info = env.step(action)
                total += float(reward)
                done = bool(terminated or truncated)
            returns.append(total)
            if "is_success" in info:
                successes.append(float(info["is_success"]))
    finally:
        env.close()
    out = {"eval_return": float(np.mean(returns)) if returns else 0.0}
    if successes:
        out["eval_success_rate"] = float(np.mean(successes))
    return out


def load_policy(algo_cls: Any, artifact: bytes) -> LoadedPolicy:
    """The trained policy of :func:`learn`'s artifact, for ``predict`` (no env, no pickle).

    Raises:
        UnsafeCheckpointError: ``artifact`` is not graspcamp's pickle-free model format.
    """
    loaded = load_model(artifact)
    trained = str(loaded.meta.get("algorithm", ""))
    if not trained.endswith(":" + algo_cls.__qualname__):
        raise WorkerError(f"the artifact holds a {trained} model, not a {algo_cls.__name__}")
    return loaded


class _EpisodeTap:
    """An SB3 callback (built lazily: SB3 is imported only when training) reading VecMonitor's episodes."""

    def __new__(cls, returns: deque[float], successes: deque[float], lengths: deque[float]) -> Any:
        from stable_baselines3.common.callbacks import BaseCallback

        class Tap(BaseCallback):
            def __init__(self) -> None:
                super().__init__()
                self.episodes = 0

            def _on_step(self) -> bool:
                for info in self.locals.get("infos", ()):
                    ep = info.get("episode")
                    if ep is None:
                        continue
                    self.episodes += 1
                    returns.append(float(ep["r"]))
                    lengths.append(float(ep["l"]))
                    if "is_success" in info:
                        successes.append(float(info["is_success"]))
                return True

        return Tap()


class _LossTap:
    """Keeps the last value SB3 logged of each ``train/*`` key (losses, entropy, KL...)."""

    def __init__(self) -> None:
        self.values: dict[str, float] = {}

    @classmethod
    def attach(cls, model: Any) -> _LossTap:
        from stable_baselines3.common.logger import KVWriter, Logger

        tap = cls()

        class Writer(KVWriter):
            def write(self, key_values: dict[str, Any], key_excluded: Any, step: int = 0) -> None:
                tap.take(key_values)

        model.set_logger(Logger(folder=None, output_formats=[Writer()]))
        return tap

    def take(self, values: Mapping[str, Any]) -> None:
        for key, value in values.items():
            if key.startswith("train/") and isinstance(value, int | float | np.floating):
                self.values[key.removeprefix("train/")] = float(value)

    def latest(self, model: Any) -> dict[str, float]:
        self.take(model.logger.name_to_value)  # recorded since the last dump
        return dict(self.values)


def _stop_reached(stop: Mapping[str, Any], point: Mapping[str, float]) -> bool:
    checks = [(k, float(v)) for k, v in stop.items() if k in ("mean_return", "success_rate")]
    return bool(checks) and all(point.get(k, -np.inf) >= v for k, v in checks)


def _slot(make_env: EnvFactory, rank: int) -> Callable[[], Any]:
    return lambda: make_env(rank)


def _seed_everything(seed: int) -> None:
    import torch

    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)


__all__ = ["EVALUATE_CHOICES", "EVAL_SEED", "EnvFactory", "algorithm_kwargs", "evaluate", "learn", "load_policy"]
