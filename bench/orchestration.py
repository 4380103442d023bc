"""Orchestration overhead: 20k no-op trials through graspcamp vs bare Ray vs a plain loop.

Every case runs the same work per trial, ``workers.trial.run_trial`` of a
``noop-v1`` policy on the ``null`` backend, on one local Ray instance started
for this run:

- ``graspcamp``: the campaign YAML -> ``prepare_campaign`` (validate, expand,
  store) -> ``scheduler.run_campaign``: batched Ray tasks, every result durably
  recorded in SQLite (WAL, ``synchronous=FULL``, group commit). Timed without
  and with the expansion + insert.
- ``bare ray tasks``: one ``ray.remote(run_trial)`` task per trial, all
  submitted, then ``ray.get`` (nothing recorded).
- ``bare ray, 100 per task``: ``run_trials`` over batches of 100 (nothing recorded).
- ``python loop``: ``run_trial`` for every spec in this process (nothing recorded).

Floor: 1,000 trials/s on 2 cores; goal: 10,000 trials/s durably recorded.
"""

from __future__ import annotations

import logging
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bench.reporting import cpu_count

if TYPE_CHECKING:
    from workers.contract import TrialSpec

SPEC = """\
name: bench-orchestration
seed: 1
backend: "null"
objects: [navel_orange, plum_tomato]
policies:
  noop: {{type: noop-v1}}
blocks:
  - name: main
    policies: [noop]
    trials: {per_object}
"""


def _graspcamp(home: Path, trials: int) -> dict[str, Any]:
    from orchestrator.run.prepare import prepare_campaign
    from orchestrator.run.scheduler import run_campaign
    from orchestrator.store.sqlite import Store

    spec = home / "bench.yaml"
    spec.write_text(SPEC.format(per_object=trials // 2))
    with Store(home / "graspcamp.sqlite") as store:
        t0 = time.perf_counter()
        prepared = prepare_campaign(store, spec)
        t1 = time.perf_counter()
        summary = run_campaign(store, prepared.name)
        t2 = time.perf_counter()
        counts = store.counts(prepared.name)
    if counts["done"] != trials or summary.recorded != trials:
        raise RuntimeError(f"graspcamp recorded {counts['done']} of {trials} trials: {counts}")
    return {"prepare_s": t1 - t0, "run_s": t2 - t1, "name": prepared.name}


def run(quick: bool) -> dict[str, Any]:
    import ray

    from workers.trial import run_trial, run_trials

    trials = 2_000 if quick else 20_000
    cpus = cpu_count()
    ray.init(address="local", num_cpus=cpus, include_dashboard=False, log_to_driver=False,
             logging_level=logging.WARNING)  # fmt: skip
    try:
        with tempfile.TemporaryDirectory(prefix="graspcamp-bench-orch-") as tmp:
            home = Path(tmp)
            # warm-up: worker processes started and modules imported, as for every case below
            warm = home / "warm"
            warm.mkdir()
            _graspcamp(warm, 200)
            g = _graspcamp(home, trials)
            specs = _specs_of(home / "graspcamp.sqlite", g["name"])
        one = ray.remote(run_trial)
        ray.get([one.remote(s) for s in specs[:200]])  # warm-up
        t0 = time.perf_counter()
        ray.get([one.remote(s) for s in specs])
        bare_s = time.perf_counter() - t0

        batch = ray.remote(run_trials)
        t0 = time.perf_counter()
        ray.get([batch.remote(specs[i : i + 100]) for i in range(0, len(specs), 100)])
        batched_s = time.perf_counter() - t0
    finally:
        ray.shutdown()

    t0 = time.perf_counter()
    for s in specs:
        run_trial(s)
    loop_s = time.perf_counter() - t0

    def row(case: str, wall: float, recorded: bool) -> dict[str, Any]:
        return {"case": case, "trials": trials, "wall_s": round(wall, 3),
                "trials_per_s": round(trials / wall, 1), "durably_recorded": recorded}  # fmt: skip

    rows = [
        row("graspcamp (run)", g["run_s"], True),
        row("graspcamp (expand + store + run)", g["prepare_s"] + g["run_s"], True),
        row("bare ray tasks", bare_s, False),
        row("bare ray, 100 per task", batched_s, False),
        row("python loop", loop_s, False),
    ]
    rate = rows[0]["trials_per_s"]
    return {
        "title": f"Orchestration overhead, {trials:,} no-op trials (noop-v1, null backend), {cpus} CPUs",
        "rows": rows,
        "ratios": [
            {"metric": "trials_per_s", "baseline": "bare ray tasks"},
            {"metric": "trials_per_s", "baseline": "python loop"},
        ],
        "figures": {
            "graspcamp_trials_per_s": rate,
            "graspcamp_end_to_end_trials_per_s": rows[1]["trials_per_s"],
            "bare_ray_trials_per_s": rows[2]["trials_per_s"],
            "bare_ray_batched_trials_per_s": rows[3]["trials_per_s"],
            "python_loop_trials_per_s": rows[4]["trials_per_s"],
            "graspcamp_vs_bare_ray": round(rate / rows[2]["trials_per_s"], 2),
            "graspcamp_vs_loop": round(rate / rows[4]["trials_per_s"], 3),
        },
        "goals": {"graspcamp_trials_per_s": ">= 10000 durably recorded (floor 1000 on 2 cores)"},
        "floor_met": rate >= 1000,
        "goal_met": rate >= 10000,
        "bound_by": "the driver: SQLite UPDATEs of the group commit and result unpickling, "
        "sharing 2 cores with the Ray workers",
        "notes": [
            "graspcamp rows include durable recording (SQLite WAL, synchronous=FULL, group commit "
            "every 0.1 s); the other rows record nothing",
            "every case ran in this one process on the same Ray instance; the machine is shared, "
            "so compare ratios, not absolute numbers, across runs",
        ],
    }


def _specs_of(db: Path, campaign: str) -> list[TrialSpec]:
    """The very TrialSpecs graspcamp ran, decoded once (outside every timed section)."""
    import json
    import sqlite3

    from workers.contract import TrialSpec

    with sqlite3.connect(db) as conn:
        rows = conn.execute("SELECT spec_json FROM trials WHERE campaign = ? ORDER BY ord", (campaign,))
        return [TrialSpec.from_dict(json.loads(r[0])) for r in rows]


if __name__ == "__main__":
    from bench.__main__ import main

    raise SystemExit(main(["--only", "orchestration"]))
