"""Run a stable-baselines3 (or sb3-contrib) algorithm as an RL training job.

:func:`learn` builds the vectorised env, creates the model or restores it from the
session's last checkpoint (weights, optimiser, step counter, RNG state and, for
off-policy algorithms, the replay buffer), trains in slices of
``checkpoint_every`` timesteps, checkpoints after each slice, logs a curve point per
slice and stops early at ``stop`` criteria or when the session asks. Because every
slice ends at a checkpoint and the checkpoint carries the RNG state, a job killed
and resumed from its last checkpoint continues the same run.

The artifact it returns is the model's own zip (``BaseAlgorithm.save``), which
:func:`load_policy` reads back for inference without an env.
"""

from __future__ import annotations

import io
import pickle
import random
import tempfile
from collections import deque
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from workers.training.rl import TrainingSession

EnvFactory = Callable[[int], Any]
"""``make_env(rank) -> gymnasium.Env``: the env of vector slot ``rank`` (seeded by the caller)."""

_TRAINER_KEYS = {"total_timesteps", "n_envs", "checkpoint_every", "stop", "eval_episodes"}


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
    """Train ``algo_cls`` under ``session`` and return the final model's zip bytes."""
    import torch
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

    job = session.job
    hyper = dict(job.hyper)
    total = int(hyper.get("total_timesteps", 10_000))
    n_envs = int(hyper.get("n_envs", 1))
    every = int(hyper.get("checkpoint_every", max(total // 10, 1)))
    stop = dict(hyper.get("stop") or {})
    torch.set_num_threads(max(int(job.cpus), 1))

    venv = VecMonitor(DummyVecEnv([_slot(make_env, r) for r in range(n_envs)]))
    returns: deque[float] = deque(maxlen=int(stop.get("window", 20)))
    successes: deque[float] = deque(maxlen=returns.maxlen)
    if session.resume is not None:
        state = pickle.loads(session.resume.blob)
        model = algo_cls.load(io.BytesIO(state["model"]), env=venv, device="cpu")
        if state.get("replay") is not None:
            _load_replay(model, state["replay"])
        returns.extend(state["returns"])
        successes.extend(state["successes"])
        _set_rng(state["rng"])
    else:
        _set_rng(None, seed=job.seed)
        kwargs = {"seed": job.seed, "device": "cpu", "verbose": 0, **(algo_kwargs or {})}
        model = algo_cls(policy, venv, **kwargs)

    callback = _EpisodeTap(returns, successes)
    while model.num_timesteps < total and not session.stop_requested():
        slice_ = min(every, total - model.num_timesteps)
        # Each slice starts from freshly seeded episodes, in a straight run as in a
        # resumed one: that is what makes a resume continue the same run exactly.
        venv.seed(job.seed + int(model.num_timesteps))
        model._last_obs = None
        model.learn(slice_, reset_num_timesteps=False, callback=callback, progress_bar=False)
        step = int(model.num_timesteps)
        point = {"episodes": float(callback.episodes)}
        if returns:
            point["mean_return"] = float(np.mean(returns))
        if successes:
            point["success_rate"] = float(np.mean(successes))
        session.log(step, point)
        session.checkpoint(step, _checkpoint(model, returns, successes))
        if _stop_reached(stop, point):
            break
    venv.close()
    return _model_bytes(model)


def _slot(make_env: EnvFactory, rank: int) -> Callable[[], Any]:
    return lambda: make_env(rank)


def load_policy(algo_cls: Any, artifact: bytes) -> Any:
    """The trained model from :func:`learn`'s artifact, for ``model.predict`` (no env)."""
    return algo_cls.load(io.BytesIO(artifact), device="cpu")


class _EpisodeTap:
    """An SB3 callback (built lazily: SB3 is imported only when training) reading VecMonitor's episodes."""

    def __new__(cls, returns: deque[float], successes: deque[float]) -> Any:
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
                    if "is_success" in info:
                        successes.append(float(info["is_success"]))
                return True

        return Tap()


def _stop_reached(stop: Mapping[str, Any], point: Mapping[str, float]) -> bool:
    checks = [(k, float(v)) for k, v in stop.items() if k in ("mean_return", "success_rate")]
    return bool(checks) and all(point.get(k, -np.inf) >= v for k, v in checks)


def _model_bytes(model: Any) -> bytes:
    buf = io.BytesIO()
    model.save(buf)
    return buf.getvalue()


def _checkpoint(model: Any, returns: deque[float], successes: deque[float]) -> bytes:
    replay = None
    if getattr(model, "replay_buffer", None) is not None:
        with tempfile.TemporaryDirectory() as d:
            path = Path(d) / "replay.pkl"
            model.save_replay_buffer(path)
            replay = path.read_bytes()
    state = {
        "model": _model_bytes(model),
        "replay": replay,
        "returns": list(returns),
        "successes": list(successes),
        "rng": _get_rng(),
    }
    return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)


def _load_replay(model: Any, blob: bytes) -> None:
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "replay.pkl"
        path.write_bytes(blob)
        model.load_replay_buffer(path)


def _get_rng() -> dict[str, Any]:
    import torch

    return {"py": random.getstate(), "np": np.random.get_state(), "torch": torch.get_rng_state()}


def _set_rng(state: Mapping[str, Any] | None, *, seed: int = 0) -> None:
    import torch

    if state is None:
        random.seed(seed)
        np.random.seed(seed % 2**32)
        torch.manual_seed(seed)
        return
    random.setstate(state["py"])
    np.random.set_state(state["np"])
    torch.set_rng_state(state["torch"])


__all__ = ["EnvFactory", "algorithm_kwargs", "learn", "load_policy"]
