"""Seed 002's policies: TRPO (and PPO beside it) on the five-finger hand, from scratch.

``trpo-hand-v1`` follows the paper (Sec. 3): a Gaussian MLP policy with two hidden
layers of 32 units (``params.hidden``), initial standard deviation 3.0 (``init_std``,
in units of each actuator's half range), observations normalised with means and
deviations measured on random episodes (``train.params.norm_episodes``, the
paper's 1000), and ``train.params.batch_size`` environment steps per TRPO update
(the paper's 40k-120k). ``ppo-hand-v1`` is the same network trained with PPO.

The normalisation wraps the training envs (:class:`NormalizeObservation`); the
artifact is a zip of the model :func:`workers.training.sb3.learn` returns and the
statistics (``obs_norm.npz``), so trials normalise what they see the same way.

How a trained policy acts in trials (``params.act``): the environment clips every
action to [-1, 1], and with the paper's initial deviation of 3.0 (about 2.5 after a
million steps) almost every sampled action is clipped. What the hand learned from is
therefore the clipped Gaussian, whose average is far from the Gaussian's mean: with
a mean of 0.5 on the x slide, sampled actions hold the palm near x = 3 cm on average,
the mean itself sends it to 10.5 cm, further than the 7 cm reward epsilon
(``bench/seed002_eval_modes.py`` measures it). ``act`` is ``sample`` (default, the paper's
"a Gaussian distribution from which we sample actions"; drawn from a generator seeded
by the trial's seed, so a trial is reproducible), ``expected`` (the clipped Gaussian's
mean, ``E[clip(a, -1, 1)]``: deterministic and where the sampled actions hold the
hand on average) or ``mean`` (the Gaussian's mean, SB3's ``deterministic=True``).

Training keys (``train.params``, beside the trainer's ``total_timesteps``,
``n_envs``, ``checkpoint_every``, ``stop``): ``batch_size``, ``norm_episodes``,
``minibatch_size`` (the critic's SGD minibatch; SB3's ``batch_size``), and any
keyword of the algorithm (``gamma``, ``gae_lambda``, ``target_kl``, ``learning_rate``,
``cg_damping``: TRPO's default here is 1e-3, not sb3-contrib's 0.1...).
"""

from __future__ import annotations

import io
import math
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from workers.errors import WorkerError
from workers.training.rl import TrainingSession

if TYPE_CHECKING:
    from workers.policies.context import PolicyContext

_OWN_KEYS = {"batch_size", "norm_episodes", "minibatch_size"}
TRPO_CG_DAMPING = 1e-3
"""The TRPO Fisher damping unless ``train.params.cg_damping`` says otherwise (see ``train_rl``)."""
_ALGOS = {"trpo": ("sb3_contrib", "TRPO"), "ppo": ("stable_baselines3", "PPO")}


def _algo_class(algo: str) -> type:
    import importlib

    module, name = _ALGOS[algo]
    cls: type = getattr(importlib.import_module(module), name)
    return cls


def observation_stats(env: Any, episodes: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Mean and deviation of the observations over ``episodes`` uniformly random episodes."""
    rng = np.random.default_rng(seed)
    total = np.zeros(env.observation_space.shape, dtype=np.float64)
    total_sq = np.zeros_like(total)
    n = 0
    for e in range(max(1, int(episodes))):
        obs, _ = env.reset(seed=seed + e)
        done = False
        while not done:
            total += obs
            total_sq += np.square(obs, dtype=np.float64)
            n += 1
            obs, _, terminated, truncated, _ = env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
            done = terminated or truncated
    mean = total / n
    std = np.sqrt(np.maximum(total_sq / n - mean**2, 0.0))
    # A reading that never varied under random actions (a touch sensor never hit) keeps
    # unit scale: dividing by ~0 would blow it up the first time it fires.
    std = np.where(std < 1e-3, 1.0, std)
    return mean.astype(np.float32), std.astype(np.float32)


class NormalizeObservation:
    """A gymnasium wrapper computing ``clip((obs - mean) / std, -10, 10)`` (float32)."""

    def __new__(cls, env: Any, mean: np.ndarray, std: np.ndarray) -> Any:
        import gymnasium as gym

        class _Normalize(gym.ObservationWrapper):
            def observation(self, observation: Any) -> Any:
                return normalize(observation, mean, std)

        return _Normalize(env)


def normalize(obs: Any, mean: np.ndarray, std: np.ndarray) -> np.ndarray:
    return np.clip((np.asarray(obs, dtype=np.float32) - mean) / std, -10.0, 10.0).astype(np.float32)


ARTIFACT_MODEL, ARTIFACT_NORM = "model.zip", "obs_norm.npz"


def pack_artifact(model: bytes, mean: np.ndarray, std: np.ndarray) -> bytes:
    """The policy artifact: the trained model's zip and the normalisation statistics."""
    norm = io.BytesIO()
    np.savez(norm, mean=mean.astype(np.float32), std=std.astype(np.float32))
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr(ARTIFACT_MODEL, model)
        z.writestr(ARTIFACT_NORM, norm.getvalue())
    return buf.getvalue()


def unpack_artifact(artifact: bytes) -> tuple[bytes, np.ndarray, np.ndarray]:
    """(model zip, mean, std) of :func:`pack_artifact`'s bytes."""
    try:
        with zipfile.ZipFile(io.BytesIO(artifact)) as z:
            model, norm = z.read(ARTIFACT_MODEL), z.read(ARTIFACT_NORM)
    except (zipfile.BadZipFile, KeyError) as e:
        raise WorkerError("not a hand-policy artifact (model.zip + obs_norm.npz)",
                          hint="train it with trpo-hand-v1 or ppo-hand-v1") from e
    stats = np.load(io.BytesIO(norm), allow_pickle=False)
    return model, stats["mean"], stats["std"]


ACT_MODES = ("sample", "expected", "mean")
"""``params.act``: how a trained hand policy turns its Gaussian into an action (module docstring)."""
DEFAULT_ACT = "sample"


def clipped_gaussian_mean(mu: np.ndarray, sd: np.ndarray, lo: float = -1.0, hi: float = 1.0) -> np.ndarray:
    """``E[clip(x, lo, hi)]`` for ``x ~ N(mu, sd**2)``, elementwise."""
    from math import erf, exp, pi, sqrt

    def cdf(z: float) -> float:
        return 0.5 * (1.0 + erf(z / sqrt(2.0)))

    def pdf(z: float) -> float:
        return exp(-0.5 * z * z) / sqrt(2.0 * pi)

    out = np.empty_like(np.asarray(mu, dtype=np.float64))
    for i, (m, s) in enumerate(zip(np.ravel(mu), np.ravel(sd), strict=True)):
        a, b = (lo - m) / s, (hi - m) / s
        out.flat[i] = lo * cdf(a) + hi * (1.0 - cdf(b)) + m * (cdf(b) - cdf(a)) + s * (pdf(a) - pdf(b))
    return out


class HandRLPolicy:
    """A trained hand policy acting in trials, as ``act`` says (``sample``, ``expected`` or ``mean``)."""

    def __init__(self, model: Any, mean: np.ndarray, std: np.ndarray, act: str = DEFAULT_ACT) -> None:
        if act not in ACT_MODES:
            raise WorkerError(f"params.act is {act!r}", hint="one of: " + ", ".join(ACT_MODES))
        self.model = model
        self.obs_mean = mean
        self.obs_std = std
        self.act_mode = act
        self.seed(0)

    def seed(self, seed: int) -> None:
        """Restart the generator of sampled actions (``reset`` does, with the trial's seed)."""
        self._rng = np.random.default_rng(int(seed))

    def reset(self, context: PolicyContext) -> None:
        space = context.observation_space
        size = None if space is None or space.shape is None else int(space.shape[0])
        expected = int(self.model.observation_space.shape[0])
        if size is not None and int(size) != expected:
            raise WorkerError(
                f"the trained model sees {expected} observations, the trial's env gives {size}",
                hint="the policy's params.touch must match the one it was trained with",
            )
        self.seed(context.seed)

    def gaussian(self, observation: Any) -> tuple[np.ndarray, np.ndarray]:
        """The policy's Gaussian (mean, deviation) for a raw observation."""
        import torch

        policy = self.model.policy
        with torch.no_grad():
            tensor, _ = policy.obs_to_tensor(normalize(observation, self.obs_mean, self.obs_std))
            dist = policy.get_distribution(tensor).distribution
            return dist.mean.numpy()[0].astype(np.float64), dist.stddev.numpy()[0].astype(np.float64)

    def act(self, observation: Any) -> np.ndarray:
        if self.act_mode == "mean":
            action, _ = self.model.predict(normalize(observation, self.obs_mean, self.obs_std), deterministic=True)
            return np.asarray(action, dtype=np.float64)
        mu, sd = self.gaussian(observation)
        if self.act_mode == "expected":
            return clipped_gaussian_mean(mu, sd)
        # The env clips, as it did in training.
        return mu + sd * self._rng.standard_normal(mu.shape)


@dataclass(frozen=True, slots=True)
class HandRLFactory:
    """The registered factory: ``factory(params, artifact)`` for trials, ``train_rl`` for jobs."""

    id: str
    algo: str

    def __call__(self, params: Mapping[str, Any], artifact: bytes | None) -> HandRLPolicy:
        from workers.training.sb3 import load_policy

        if artifact is None:
            raise WorkerError(f"policy type {self.id!r} needs its trained model",
                              hint="give the policy entry a 'train:' section; the campaign trains it first")
        model, mean, std = unpack_artifact(artifact)
        return HandRLPolicy(load_policy(_algo_class(self.algo), model), mean, std,
                            act=str(params.get("act", DEFAULT_ACT)))

    def train_rl(self, session: TrainingSession) -> bytes:
        """Train from scratch (or from ``session.resume``) and return the artifact."""
        from workers.sim.five_finger.env import HandGraspEnv
        from workers.sim.five_finger.runner import env_kwargs
        from workers.training.sb3 import algorithm_kwargs, learn

        job = session.job
        params, hyper = dict(job.policy_params), dict(job.hyper)
        kwargs = env_kwargs(job.sim, params)
        randomization = dict(job.randomization)

        def raw_env() -> HandGraspEnv:
            return HandGraspEnv(job.objects, randomization=randomization, **kwargs)

        n_envs = int(hyper.get("n_envs", 1))
        batch = int(hyper.get("batch_size", 80_000))
        if batch < n_envs * 2:
            raise WorkerError(f"train.params.batch_size={batch} is smaller than 2 steps per env",
                              hint="batch_size is the environment steps per update (the paper: 40000-120000)")
        hyper.setdefault("checkpoint_every", batch)  # one curve point per update
        job_hyper = {k: v for k, v in hyper.items() if k not in _OWN_KEYS}
        session_view = _HyperOverride(session, job_hyper)
        algo_kwargs = algorithm_kwargs(job_hyper)
        algo_kwargs["n_steps"] = batch // n_envs
        algo_kwargs["batch_size"] = int(hyper.get("minibatch_size", min(batch, 4096)))
        if self.algo == "trpo":
            # sb3-contrib damps the Fisher by 0.1, which here dominates it: updates moved the
            # policy by a KL of ~0.002 against the target's 0.01. Schulman's TRPO code damps by
            # 1e-3, which gives ~0.005-0.007 (BENCHMARKS.md, "Seed 002", session 3).
            algo_kwargs.setdefault("cg_damping", TRPO_CG_DAMPING)
        hidden = [int(h) for h in params.get("hidden", (32, 32))]
        policy_kwargs: dict[str, Any] = {
            "net_arch": {"pi": hidden, "vf": hidden},
            "log_std_init": math.log(float(params.get("init_std", 3.0))),
        }
        # Recomputed on a resume too: the same seed gives the same statistics exactly.
        probe = raw_env()
        n_obs = int(np.prod(probe.observation_space.shape or (0,)))
        mean, std = np.zeros(n_obs, np.float32), np.ones(n_obs, np.float32)
        if int(hyper.get("norm_episodes", 1000)) > 0:
            mean, std = observation_stats(probe, int(hyper.get("norm_episodes", 1000)), job.seed)
        probe.close()

        def make_env(rank: int) -> Any:
            return NormalizeObservation(raw_env(), mean, std)

        algo_kwargs["policy_kwargs"] = policy_kwargs
        model = learn(session_view, _algo_class(self.algo), make_env, algo_kwargs=algo_kwargs)
        return pack_artifact(model, mean, std)


class _HyperOverride:
    """The session with ``job.hyper`` replaced (our defaults filled in, our own keys removed)."""

    def __init__(self, session: TrainingSession, hyper: Mapping[str, Any]) -> None:
        import dataclasses

        self._session = session
        self.job = dataclasses.replace(session.job, hyper=dict(hyper))

    def __getattr__(self, name: str) -> Any:
        return getattr(self._session, name)


trpo_hand = HandRLFactory("trpo-hand-v1", "trpo")
ppo_hand = HandRLFactory("ppo-hand-v1", "ppo")
