"""RL training throughput inside a job, against stepping the same env and raw ``mj_step``.

On ``graspcamp/ProduceGrasp-v0`` (navel orange, 2 ms physics, 50 Hz control, the
training env of ``workers.training.grasp_env``), all in this process, CPU time:

- ``raw mj_step``: the env's model stepped ``n_substeps`` per env step, nothing else;
- ``random actions``: ``env.step(action_space.sample())`` with resets (SB3's
  "random-action stepping" baseline of the issue);
- ``PPO in a job``: ``workers.training.sb3.learn`` with ``ppo-grasp-v1``'s settings
  (MultiInputPolicy, 32x32, n_steps 512, batch 64, 4 epochs here; and with 8 envs
  in a DummyVecEnv, n_steps 64, so inference is batched 8 observations at a time), durable
  checkpoints every quarter of the run into an ``ArtifactStore`` in a temporary
  directory (``orchestrator.run.training_session.DurableSession``);
- ``SAC in a job``: the same with SAC (one gradient step per env step), and
  ``SAC updates only``: the same model's ``train()`` on its filled replay buffer,
  which is what an update costs without any env stepping, against
  ``bare torch SAC update``: the same networks (sizes read off the model, parameter
  counts checked equal), batch 256 and Adam, one SAC update written in plain torch
  on random tensors (:mod:`bench.sac_torch_baseline`), measured in the same run.

Checkpoint overhead = time spent serialising (``sb3_state.checkpoint_bytes``) and
writing checkpoints durably, as a share of the job's training time (goal <= 5%).
The machine is shared (8 engineers on 2 cores): read the ratios of one run.

Run alone: ``python -m bench.rl_training [--quick]``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path
from typing import Any

OBJECT = "navel_orange"


def _job(total: int, every: int, **hyper: Any) -> Any:
    from workers.training.rl import RLJob

    return RLJob(key="bench-rl", policy_type="ppo-grasp-v1", objects=(OBJECT,),
                 hyper={"total_timesteps": total, "checkpoint_every": every, **hyper}, seed=0)  # fmt: skip


def _random_steps(env: Any, steps: int) -> float:
    env.reset(seed=0)
    env.action_space.seed(0)
    t0 = time.process_time()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    return time.process_time() - t0


def _raw_steps(env: Any, steps: int) -> float:
    import mujoco

    base = env.unwrapped
    model, data = base.model, base.data
    mujoco.mj_resetData(model, data)
    t0 = time.process_time()
    for _ in range(steps):
        mujoco.mj_step(model, data, nstep=base.n_substeps)
    return time.process_time() - t0


class _Timed:
    """Wraps the checkpoint path of one job: serialising and durable writing, timed."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self.count = 0
        self.bytes = 0

    def install(self) -> None:
        import workers.training.sb3 as sb3

        original = sb3.checkpoint_bytes

        def timed(*args: Any, **kwargs: Any) -> bytes:
            t0 = time.process_time()
            blob: bytes = original(*args, **kwargs)
            self.seconds += time.process_time() - t0
            return blob

        sb3.checkpoint_bytes = timed


def _train(algo: str, total: int, every: int, tmp: Path, kwargs: dict[str, Any], n_envs: int = 1) -> dict[str, Any]:
    from stable_baselines3 import PPO, SAC

    from orchestrator.run.training_session import DurableSession
    from orchestrator.store.artifacts import ArtifactStore
    from workers.training.grasp_env import make_grasp_env
    from workers.training.sb3 import learn

    timer = _Timed()
    timer.install()
    store = ArtifactStore(tmp / f"{algo}-{n_envs}")
    job = _job(total, every, n_envs=n_envs)
    session = DurableSession(job, store)
    write = session.checkpoint

    def checkpoint(step: int, blob: bytes) -> None:
        t0 = time.process_time()
        write(step, blob)
        timer.seconds += time.process_time() - t0
        timer.count += 1
        timer.bytes = len(blob)

    session.checkpoint = checkpoint  # type: ignore[method-assign]
    cls = PPO if algo == "PPO" else SAC
    t0 = time.process_time()
    learn(session, cls, lambda rank: make_grasp_env(job, rank), policy="MultiInputPolicy",
          algo_kwargs={"policy_kwargs": {"net_arch": [32, 32]}, **kwargs})  # fmt: skip
    seconds = time.process_time() - t0
    return {"seconds": seconds, "steps_per_s": total / seconds, "checkpoint_s": timer.seconds,
            "checkpoints": timer.count, "checkpoint_bytes": timer.bytes}  # fmt: skip


def _sac_updates(updates: int) -> dict[str, float]:
    """Updates/s of SAC's train() on a filled buffer (no env stepping), and of a bare torch
    SAC update of the same networks on random tensors (:mod:`bench.sac_torch_baseline`)."""
    from stable_baselines3 import SAC

    from bench.sac_torch_baseline import BareSAC, sb3_parameter_count
    from workers.training.grasp_env import make_grasp_env

    job = _job(1, 1)
    model = SAC("MultiInputPolicy", make_grasp_env(job, 0), policy_kwargs={"net_arch": [32, 32]},
                learning_starts=0, batch_size=256, device="cpu", seed=0, verbose=0)  # fmt: skip
    model.learn(300, progress_bar=False)  # fills the buffer
    bare = BareSAC(model)
    if bare.parameter_count() != sb3_parameter_count(model):
        raise AssertionError(f"bare SAC {bare.parameter_count()} != SB3 {sb3_parameter_count(model)} parameters")
    model.train(gradient_steps=20, batch_size=256)  # the same warm-up as the bare loop
    t0 = time.process_time()
    model.train(gradient_steps=updates, batch_size=256)
    sb3 = updates / (time.process_time() - t0)
    return {"sb3": sb3, "bare": bare.updates_per_s(updates), "actor_params": bare.parameter_count()[0],
            "critic_params": bare.parameter_count()[1]}  # fmt: skip


def run(quick: bool) -> dict[str, Any]:
    import torch

    from bench.reporting import machine
    from workers.training.grasp_env import make_grasp_env

    torch.set_num_threads(1)
    steps = 2048 if quick else 8192
    sac_steps = 300 if quick else 1500
    env = make_grasp_env(_job(1, 1), 0)
    raw = _raw_steps(env, steps)
    rand = _random_steps(env, steps)
    with tempfile.TemporaryDirectory(prefix="graspcamp-bench-rl-") as d:
        ppo = _train("PPO", steps, steps // 4, Path(d),
                     {"n_steps": 512, "batch_size": 64, "n_epochs": 4})  # fmt: skip
        ppo8 = _train("PPO", steps, steps // 4, Path(d),
                      {"n_steps": 64, "batch_size": 64, "n_epochs": 4}, n_envs=8)  # fmt: skip
        sac = _train("SAC", sac_steps, sac_steps // 3, Path(d), {"learning_starts": 100, "batch_size": 256})
        updates = _sac_updates(200 if quick else 1000)
    rows = [
        {"case": "raw mj_step", "env_steps_per_s": steps / raw},
        {"case": "random actions (env.step)", "env_steps_per_s": steps / rand},
        {"case": "PPO in a job", "env_steps_per_s": ppo["steps_per_s"],
         "checkpoint_share": ppo["checkpoint_s"] / ppo["seconds"]},
        {"case": "PPO in a job, 8 envs", "env_steps_per_s": ppo8["steps_per_s"],
         "checkpoint_share": ppo8["checkpoint_s"] / ppo8["seconds"]},
        {"case": "SAC in a job", "env_steps_per_s": sac["steps_per_s"],
         "checkpoint_share": sac["checkpoint_s"] / sac["seconds"], "updates_per_s": sac["steps_per_s"]},
        {"case": "SAC updates only (train())", "updates_per_s": updates["sb3"]},
        {"case": "bare torch SAC update (same nets)", "updates_per_s": updates["bare"]},
    ]  # fmt: skip
    return {
        "title": f"RL training throughput on ProduceGrasp-v0 ({steps} PPO steps, {sac_steps} SAC steps)",
        "rows": rows,
        "ratios": [{"metric": "env_steps_per_s", "baseline": "random actions (env.step)"},
                   {"metric": "updates_per_s", "baseline": "bare torch SAC update (same nets)"}],
        "figures": {
            "ppo_vs_random": ppo["steps_per_s"] / (steps / rand),
            "ppo_8_envs_vs_random": ppo8["steps_per_s"] / (steps / rand),
            "ppo_checkpoint_share": ppo["checkpoint_s"] / ppo["seconds"],
            "ppo_checkpoint_bytes": ppo["checkpoint_bytes"],
            "sac_checkpoint_share": sac["checkpoint_s"] / sac["seconds"],
            "sac_checkpoint_bytes": sac["checkpoint_bytes"],
            "random_vs_raw": (steps / rand) / (steps / raw),
            "sac_train_vs_bare_torch": updates["sb3"] / updates["bare"],
            "sac_job_vs_bare_torch": sac["steps_per_s"] / updates["bare"],
            "sac_actor_critic_params": [updates["actor_params"], updates["critic_params"]],
        },
        "goals": {"ppo_vs_random": ">= 0.5", "ppo_checkpoint_share": "<= 0.05"},
        "bound_by": "PPO: the policy's forward pass per env step and the SGD epochs; SAC: one "
        "gradient step per env step",
        "notes": ["CPU time of this process (torch 1 thread); 1 env", f"machine: {machine()}"],
    }


if __name__ == "__main__":
    from bench.reporting import OUT_DIR, write_json

    result = run("--quick" in sys.argv)
    write_json(OUT_DIR / "rl_training.json", result)
    for row in result["rows"]:
        print(row)
    print(result["figures"])
    sac = {r["case"]: r["updates_per_s"] for r in result["rows"] if "updates_per_s" in r}
    print(f"SAC gradient updates/s: SB3 train() {sac['SAC updates only (train())']:.0f}, "
          f"bare torch {sac['bare torch SAC update (same nets)']:.0f}, "
          f"ratio {result['figures']['sac_train_vs_bare_torch']:.2f}")  # fmt: skip
