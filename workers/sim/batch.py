"""Lock-step batches of sim trials: many scenes stepped in one Python loop.

``run_sim_batch(specs, policies)`` gives every trial its own env (its own
``MjModel`` copy, randomized per trial, and ``MjData``), from a per-process pool
keyed like :func:`workers.sim.runner.env_for`'s cache, resets them all, and then,
once per control step, asks the policies for their actions and advances every
trial still running by one :class:`~workers.sim.trial_loop.SimTrial` step.

Batched policies: a policy class may offer ``act_batch(policies, observations) ->
actions`` (a static or class method); the trials of one such class are asked in one
call per control step. A class without it is asked one trial at a time, exactly as
``run_sim_trial`` asks it. Because every trial runs the same calls on its own
``MjData`` in the same order as alone, outcomes, seeds and MCAP bytes are those of
one-at-a-time execution (``tests/workers/sim/test_batch.py`` compares the bytes).

Threads: MuJoCo's ``mj_step`` releases the GIL, so threads stepping separate
``MjData`` do run in parallel; but a worker already owns one CPU of the
scheduler's (one Ray worker per core), so more threads only contend with the
other workers, and the Python around each step (env, monitor, policy, log) keeps
the GIL anyway. ``mujoco.rollout`` fits open-loop stretches; every control step
here is closed-loop (the policy reads the observation), and a control step's
physics is already one ``mj_step(m, d, n)`` call. Neither is used; the figures
are in BENCHMARKS.md.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from workers.errors import WorkerError
from workers.sim.runner import policy_hand, policy_scene, sim_settings, trial_randomization
from workers.sim.settings import RUNNER_SETTINGS

if TYPE_CHECKING:
    from workers.contract import TrialSpec
    from workers.sim.env import ProduceGraspEnv

# Envs per settings key kept by a worker process: one per trial of a batch.
POOL_LIMIT = 256
_POOL: dict[str, list[ProduceGraspEnv]] = {}

def _env_key(spec: TrialSpec, settings: dict[str, Any]) -> str:
    env_settings = {k: v for k, v in settings.items() if k not in RUNNER_SETTINGS}
    return json.dumps(
        {"object": spec.object, "overrides": dict(spec.object_overrides), "settings": env_settings,
         "hand": getattr(policy_hand(spec), "name", None)},
        sort_keys=True, default=str,
    )


def _pooled_envs(keys: Sequence[tuple[str, TrialSpec, dict[str, Any]]]) -> list[ProduceGraspEnv]:
    """One distinct env per trial (the n-th trial of a key gets that key's n-th env)."""
    from workers.sim.env import ProduceGraspEnv

    used: dict[str, int] = {}
    out = []
    for key, spec, settings in keys:
        pool = _POOL.setdefault(key, [])
        i = used.get(key, 0)
        used[key] = i + 1
        if i >= len(pool):
            env_settings = {k: v for k, v in settings.items() if k not in RUNNER_SETTINGS}
            pool.append(ProduceGraspEnv(spec.object, dict(spec.object_overrides) or None, hand=policy_hand(spec),
                                        **env_settings))
        out.append(pool[i])
    while sum(len(p) for p in _POOL.values()) > POOL_LIMIT and len(_POOL) > 1:
        oldest = next(iter(_POOL))
        for env in _POOL.pop(oldest):
            env.close()
    return out


def run_sim_batch(
    specs: Sequence[TrialSpec], policies: Sequence[Any], *, early_stop: bool | None = None
) -> list[Any]:
    """Run ``specs`` (with their built ``policies``) in lock-step, in the produce scene
    (a policy type registered with another ``scene`` is refused: run it with ``run_sim_trial``).

    Returns:
        per trial, ``(outcome, mcap)`` or the exception that ended it (a trial's
        failure never ends its batch-mates).
    """
    from workers.sim.trial_loop import SimTrial

    others = sorted({s.policy_type for s in specs if policy_scene(s) is not None})
    if others:
        raise WorkerError(f"lock-step batches run the produce scene; {others} have their own scene",
                          hint="run those trials one at a time (workers.sim.runner.run_sim_trial)")
    results: list[Any] = [None] * len(specs)
    settings = [sim_settings(s) for s in specs]
    envs = _pooled_envs([(_env_key(s, st), s, st) for s, st in zip(specs, settings, strict=True)])
    running: list[tuple[int, SimTrial]] = []
    for i, (spec, policy, env, st) in enumerate(zip(specs, policies, envs, settings, strict=True)):
        stop = bool(st["early_stop"]) if early_stop is None else early_stop
        try:
            running.append((i, SimTrial(spec, policy, env, trial_randomization(spec), early_stop=stop)))
        except Exception as e:
            results[i] = e
    while running:
        batched, alone = _policy_groups(running)
        finished = False
        while not finished:  # the same groups until a trial ends
            for group in batched:
                finished |= _step_batched(group, results)
            for i, trial in alone:
                try:
                    trial.advance(trial.policy.act(trial.observation))
                except Exception as e:
                    _fail(i, trial, e, results)
                if trial.done:
                    finished = True
                    if results[i] is None:
                        _finish(i, trial, results)
        running = [(i, t) for i, t in running if not t.done]
    return results


def _policy_groups(running: list[tuple[int, Any]]) -> tuple[list[list[tuple[int, Any]]], list[tuple[int, Any]]]:
    """The trials whose policy class batches, one group per class; and the others."""
    groups: dict[type, list[tuple[int, Any]]] = {}
    alone: list[tuple[int, Any]] = []
    for item in running:
        cls = type(item[1].policy)
        if hasattr(cls, "act_batch"):
            groups.setdefault(cls, []).append(item)
        else:
            alone.append(item)
    return list(groups.values()), alone


def _step_batched(group: list[tuple[int, Any]], results: list[Any]) -> bool:
    """One control step of a batching class's trials; True when one of them ended."""
    live = [(i, t) for i, t in group if not t.done]
    if not live:
        return False
    cls = type(live[0][1].policy)
    try:
        actions = cls.act_batch([t.policy for _, t in live], [t.observation for _, t in live])
    except Exception as e:  # the batched call failed: every trial of it fails with it
        for i, trial in live:
            _fail(i, trial, e, results)
        return True
    ended = False
    for (i, trial), action in zip(live, actions, strict=True):
        try:
            trial.advance(action)
        except Exception as e:
            _fail(i, trial, e, results)
        if trial.done:
            ended = True
            if results[i] is None:
                _finish(i, trial, results)
    return ended


def _finish(i: int, trial: Any, results: list[Any]) -> None:
    try:
        results[i] = trial.finish()
    except Exception as e:
        results[i] = e


def _fail(i: int, trial: Any, error: Exception, results: list[Any]) -> None:
    trial.abort(error)
    results[i] = error
