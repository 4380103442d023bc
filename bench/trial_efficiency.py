"""Issue 9 item 2: where a full sim trial's time goes, against raw ``mj_step``.

One trial = policy + physics + MCAP logging, run by the sim backend
(``workers.sim.runner.run_sim_trial``) exactly as a worker runs it. Its time is
split by timing the components in place:

- physics: every ``mujoco.mj_step`` call of the trial (the module attribute is
  wrapped for the run, so the env's own calls are timed);
- policy: ``policy.reset`` and ``policy.act`` (the built policy is wrapped);
- logging: every ``TrialLog`` method, the encoding at close included;
- env and scoring: the rest of the backend call (observations, actions, checks);
- orchestration: a campaign of the same trials through ``run_campaign`` on one
  Ray worker: its elapsed time per trial minus the trial's own wall time as the
  worker measured it (``TrialResult.wall_s``), both from that one run.

The baseline is raw ``mj_step`` of the trial's own model for the same number of
steps, from a reset (one ``nstep`` call: nothing but MuJoCo).
Goals: physics >= 70% of trial time, logging <= 10%.
"""

from __future__ import annotations

import dataclasses
import os
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from bench.reporting import ratio

# CPU time of this thread: a wall clock would also count the time other processes of a
# shared machine held the core, and charge it to whichever component was running.
_CLOCK = time.thread_time
POLICY_TYPE = "teleop-v1"  # a real sim policy that needs no training artifact
OBJECT = "beef_tomato"
CAMPAIGN_ROW = "through graspcamp, 1 Ray worker"

CAMPAIGN = """\
name: bench_trial_efficiency
seed: 9
backend: sim
objects: [{object}]
policies:
  scripted:
    type: {policy}
blocks:
  - name: main
    policies: [scripted]
    objects: [{object}]
    trials: {trials}
sim:
  duration_s: 6.0
"""


class _TimedPolicy:
    """Forwards to the real policy, adding its time to ``clock["policy"]``."""

    def __init__(self, inner: Any, clock: dict[str, float]) -> None:
        self.inner, self.clock = inner, clock
    def reset(self, context: Any) -> None:
        t0 = _CLOCK()
        self.inner.reset(context)
        self.clock["policy"] += _CLOCK() - t0

    def act(self, observation: Mapping[str, Any]) -> Any:
        t0 = _CLOCK()
        action = self.inner.act(observation)
        self.clock["policy"] += _CLOCK() - t0
        return action

    def __getattr__(self, name: str) -> Any:  # record, metadata... of the real policy
        return getattr(self.inner, name)


def _timed(fn: Callable[..., Any], clock: dict[str, float], key: str) -> Callable[..., Any]:
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        t0 = _CLOCK()
        try:
            return fn(*args, **kwargs)
        finally:
            clock[key] += _CLOCK() - t0
    return wrapper


@contextmanager
def _instrumented(clock: dict[str, float]) -> Iterator[None]:
    """Time mujoco.mj_step and every TrialLog method for the duration of the block."""
    import mujoco

    from workers.mcap_log import TrialLog

    originals: list[tuple[Any, str, Any]] = [(mujoco, "mj_step", mujoco.mj_step)]
    originals += [(TrialLog, name, getattr(TrialLog, name)) for name in
                  ("__enter__", "__exit__", "scene", "step", "event", "outcome")]
    try:
        for owner, name, fn in originals:
            setattr(owner, name, _timed(fn, clock, "physics" if owner is mujoco else "logging"))
        yield
    finally:
        for owner, name, fn in originals:
            setattr(owner, name, fn)


def _specs(trials: int) -> list[Any]:
    from orchestrator.campaign.expand import expand
    from orchestrator.campaign.spec import load_text

    text = CAMPAIGN.format(object=OBJECT, policy=POLICY_TYPE, trials=trials)
    return list(expand(load_text(text, "bench/trial_efficiency.py")).trials)


def _in_process(specs: list[Any]) -> dict[str, float]:
    """Component seconds summed over ``specs``, and the raw mj_step baseline."""
    import mujoco

    from workers.policies import build_policy
    from workers.sim.runner import env_for
    from workers.trial import BACKENDS

    try:
        backend = BACKENDS.load("sim")
    except ImportError as e:
        raise RuntimeError(f"the sim backend is not importable yet: {e}") from e
    mj_step = mujoco.mj_step
    totals: dict[str, float] = defaultdict(float)
    for i, spec in enumerate(specs):
        clock: dict[str, float] = defaultdict(float)
        t0 = _CLOCK()
        policy = _TimedPolicy(build_policy(spec, None), clock)
        with _instrumented(clock):
            backend(spec, policy)
        cpu = _CLOCK() - t0
        env = env_for(spec)  # the cached env the trial ran in
        steps = round(env.data.time / env.model.opt.timestep)
        data = mujoco.MjData(env.model)
        b0 = _CLOCK()
        mj_step(env.model, data, nstep=steps)
        raw = _CLOCK() - b0
        if i == 0:
            continue  # warm-up: imports, scene compilation
        totals["trials"] += 1
        totals["cpu"] += cpu
        totals["raw"] += raw
        totals["steps"] += steps
        for key, value in clock.items():
            totals[key] += value
    return dict(totals)


def _through_graspcamp(trials: int) -> dict[str, float]:
    """Per-trial wall of the same trials as a campaign on one Ray worker."""
    import ray

    from orchestrator.run.prepare import prepare_campaign
    from orchestrator.run.scheduler import connect_ray, run_campaign
    from orchestrator.store.sqlite import Store

    text = CAMPAIGN.format(object=OBJECT, policy=POLICY_TYPE, trials=trials)
    with tempfile.TemporaryDirectory(prefix="graspcamp-bench-") as home:
        os.environ["GRASPCAMP_HOME"] = home
        connect_ray(num_cpus=1)
        try:
            with Store(Path(home) / "graspcamp.sqlite") as store:
                prepared = prepare_campaign(store, text=text, source="bench")
                summary = run_campaign(store, prepared.name)
                with store.transaction() as conn:
                    span = conn.execute(
                        "SELECT MIN(started_at), MAX(finished_at), SUM(wall_s) FROM trials "
                        "WHERE campaign = ? AND state = 'done'", (prepared.name,)).fetchone()
        finally:
            ray.shutdown()
    if summary.counts["done"] != trials:
        raise RuntimeError(f"campaign finished {summary.counts} of {trials} trials")
    return {"elapsed_s": summary.elapsed_s, "trials": trials,
            "first_to_last_s": (span[1] - span[0]) if span[0] else 0.0,
            "worker_trial_s": span[2] or 0.0}


def run(quick: bool) -> dict[str, Any]:
    n = 4 if quick else 12  # the first is a warm-up
    specs = [dataclasses.replace(s) for s in _specs(n)]
    t = _in_process(specs)
    k = t["trials"]
    per = {key: t.get(key, 0.0) / k * 1e3 for key in ("cpu", "physics", "policy", "logging",
                                                      "raw")}
    env_ms = per["cpu"] - per["physics"] - per["policy"] - per["logging"]
    rows: list[dict[str, Any]] = [
        {"case": "raw mj_step, same model and steps", "ms_per_trial": per["raw"]},
        {"case": "full trial (in process)", "ms_per_trial": per["cpu"]},
        {"case": "  physics (mj_step in the trial)", "ms_per_trial": per["physics"]},
        {"case": "  policy (reset + act)", "ms_per_trial": per["policy"]},
        {"case": "  MCAP logging", "ms_per_trial": per["logging"]},
        {"case": "  env, scoring, policy build", "ms_per_trial": env_ms},
    ]
    notes = [f"{POLICY_TYPE} on {OBJECT}, 6-s trials, {k:.0f} trials after one warm-up, "
             f"{t['steps'] / k:.0f} physics steps each; shares are of the full trial",
             "in-process rows are CPU time of the trial's thread; the campaign rows are wall "
             "time (Ray's processes and the store)"]
    figures: dict[str, Any] = {
        "trial_cpu_ms": per["cpu"], "raw_physics_ms": per["raw"],
        "physics_share": ratio(per["physics"], per["cpu"]),
        "raw_physics_share": ratio(per["raw"], per["cpu"]),
        "policy_share": ratio(per["policy"], per["cpu"]),
        "logging_share": ratio(per["logging"], per["cpu"]),
        "env_share": ratio(env_ms, per["cpu"]),
        "orchestration_share": None,
    }
    try:
        camp = _through_graspcamp(6 if quick else 24)
    except Exception as e:  # the in-process split above still stands on its own
        notes.append(f"ORCHESTRATION NOT MEASURED: the campaign failed: {e}"[:600])
    else:
        # Wall against wall, both from the same campaign run: the elapsed time per trial
        # against the trial's own wall time as its worker measured it (run_trial).
        through = camp["elapsed_s"] / camp["trials"] * 1e3
        in_worker = camp["worker_trial_s"] / camp["trials"] * 1e3
        overhead = max(through - in_worker, 0.0)
        rows.append({"case": CAMPAIGN_ROW, "wall_ms_per_trial": through})
        rows.append({"case": "  the trial in its worker (run_trial)", "wall_ms_per_trial": in_worker})
        rows.append({"case": "  orchestration (Ray, batching, recording)",
                     "wall_ms_per_trial": overhead})
        figures["campaign_ms_per_trial"] = through
        figures["orchestration_share"] = ratio(overhead, through)
        notes.append(f"campaign: {camp['trials']} trials in {camp['elapsed_s']:.2f} s including "
                     "worker start-up (scene compile, imports), so small campaigns overstate it")
    return {
        "title": "Where a sim trial's time goes",
        "rows": rows,
        "ratios": [{"metric": "ms_per_trial", "baseline": "full trial (in process)",
                    "label": "share of trial (CPU)"},
                   {"metric": "wall_ms_per_trial", "baseline": CAMPAIGN_ROW,
                    "label": "share of campaign trial (wall)"}],
        "figures": figures,
        "goals": {"physics_share": ">= 0.70", "logging_share": "<= 0.10"},
        "bound_by": "MuJoCo stepping (contacts, solver iterations) and the Python env loop",
        "notes": notes,
    }
