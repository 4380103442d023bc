"""Reinforcement-learning jobs as campaign work: expansion, Ray tasks, durable checkpoints, resume."""

from __future__ import annotations

import json
import os
import signal
import threading
import time
from pathlib import Path
from typing import Any

import pytest

from orchestrator.campaign.expand import expand
from orchestrator.campaign.spec import load_text
from orchestrator.run.prepare import prepare_campaign
from orchestrator.run.scheduler import StopSignal, run_campaign
from orchestrator.store.artifacts import ArtifactStore
from orchestrator.store.job_curves import curve, training_progress
from orchestrator.store.sqlite import Store
from workers.mcap_log import read_summary

pytestmark = pytest.mark.usefixtures("ray_local")

TOY = """\
name: {name}
seed: 5
backend: "null"
objects: [navel_orange, plum_tomato]
policies:
  toy:
    type: test-rl-v1
    train:
      objects: [plum_tomato, navel_orange]
      params: {params}
      seed: {seed}
      resources: {resources}
  calm: {{type: noop-v1}}
blocks:
  - name: main
    policies: [toy, calm]
    trials: 3
retries: {retries}
"""


def toy_spec(tmp_path: Path, name: str, *, params: dict[str, Any], seed: int = 0,
             resources: str = "{cpus: 1}", retries: int = 0) -> Path:  # fmt: skip
    path = tmp_path / f"{name}.yaml"
    path.write_text(
        TOY.format(name=name, params=json.dumps(params), seed=seed, resources=resources, retries=retries)
    )
    return path


def artifacts(home: Path) -> ArtifactStore:
    return ArtifactStore(home / "artifacts")


def test_an_rl_policy_gets_one_pooled_job_keyed_by_what_it_learns(tmp_path: Path) -> None:
    path = toy_spec(tmp_path, "keys", params={"total_timesteps": 100, "checkpoint_every": 50})
    text = path.read_text()
    expansion = expand(load_text(text))
    [job] = expansion.jobs
    assert (job.kind, job.policy_type, job.object, job.seed) == ("rl", "test-rl-v1", None, 0)
    assert job.params["objects"] == ["plum_tomato", "navel_orange"]  # spec order
    assert job.params["hyper"] == {"total_timesteps": 100, "checkpoint_every": 50}
    assert job.params["resources"] == {"cpus": 1, "gpus": 0.0}
    toy = [t for t in expansion.trials if t.policy == "toy"]
    assert len(toy) == 6 and {t.training_key for t in toy} == {job.key}
    # resources change where a job runs, not what it learns: same job key, same trial keys
    more = expand(load_text(text.replace("resources: {cpus: 1}", "resources: {cpus: 2}")))
    assert more.jobs[0].key == job.key and [t.key for t in more.trials] == [t.key for t in expansion.trials]
    assert more.jobs[0].params["resources"]["cpus"] == 2
    # the training seed is the job's seed, and part of its key
    other = expand(load_text(text.replace("seed: 0\n", "seed: 4\n")))
    assert other.jobs[0].seed == 4 and other.jobs[0].key != job.key


def test_rl_job_runs_on_ray_then_its_trials_checkpoints_and_curve_are_stored(
    graspcamp_home: Path, tmp_path: Path
) -> None:
    path = toy_spec(tmp_path, "toy", params={"total_timesteps": 400, "checkpoint_every": 100}, seed=2)
    with Store() as store:
        prepare_campaign(store, path)
        snapshots: list[dict[str, Any]] = []
        summary = run_campaign(store, "toy", on_progress=snapshots.append)
        assert summary.state == "done" and store.counts("toy")["done"] == 12
        [job] = store.jobs("toy")
        assert (job["kind"], job["state"]) == ("rl", "done")
        points = curve(store, job["key"])
        assert [p["step"] for p in points] == [100, 200, 300, 400]
        assert points[-1]["mean_return"] == pytest.approx(1.0 + 2)  # step/total + seed
        [progress] = training_progress(store, "toy")
        assert progress["policy"] == "toy" and progress["timesteps"] == progress["total_timesteps"] == 400
        assert snapshots[-1]["training"][0]["state"] == "done"
    store_ = artifacts(graspcamp_home)
    assert json.loads(store_.get(job["key"])) == {"steps": 400, "resumed_from": 0, "seed": 2}
    assert store_.checkpoint_steps(job["key"]) == [300, 400]  # the newest two are kept


def test_a_rerun_resumes_from_the_last_checkpoint_not_from_zero(graspcamp_home: Path, tmp_path: Path) -> None:
    path = toy_spec(tmp_path, "again", params={"total_timesteps": 500, "checkpoint_every": 100})
    with Store() as store:
        prepare_campaign(store, path)
        key = store.jobs("again")[0]["key"]
    # what a killed attempt leaves: a durable checkpoint at step 300
    artifacts(graspcamp_home).put_checkpoint(key, 300, json.dumps({"step": 300}).encode())
    with Store() as store:
        assert run_campaign(store, "again").state == "done"
        assert [p["step"] for p in curve(store, key)] == [400, 500]
    assert json.loads(artifacts(graspcamp_home).get(key))["resumed_from"] == 300


def test_nan_return_errors_the_job_and_its_trials_say_why(graspcamp_home: Path, tmp_path: Path) -> None:
    path = toy_spec(tmp_path, "nan", params={"total_timesteps": 400, "checkpoint_every": 100, "nan_at": 200})
    with Store() as store:
        prepare_campaign(store, path)
        assert run_campaign(store, "nan").state == "done"
        [job] = store.jobs("nan")
        assert job["state"] == "errored" and "diverged: mean_return is nan at step 200" in job["error"]
        rows = store.trial_rows("nan")
        toy = [r for r in rows if r["policy"] == "toy"]
        assert {r["state"] for r in toy} == {"errored"}
        assert all("diverged" in (store.trial(r["key"])["error"] or "") for r in toy)
        assert {r["state"] for r in rows if r["policy"] == "calm"} == {"done"}  # the others went on
        [progress] = training_progress(store, "nan")
        assert progress["state"] == "errored" and "diverged" in progress["error"]


def test_a_job_asking_for_a_gpu_the_cluster_lacks_waits_with_the_reason(
    graspcamp_home: Path, tmp_path: Path
) -> None:
    path = toy_spec(tmp_path, "gpu", params={"total_timesteps": 100, "checkpoint_every": 100},
                    resources="{cpus: 1, gpus: 1}")  # fmt: skip
    with Store() as store:
        prepare_campaign(store, path)
        stop = StopSignal()
        thread = threading.Thread(target=run_campaign, args=(store, "gpu"), kwargs={"stop": stop})
        thread.start()
        try:
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                note = store.campaign("gpu").note or ""
                if "needs 1 GPU(s); the cluster has 0" in note and store.counts("gpu")["done"] == 6:
                    break
                time.sleep(0.1)
            assert "needs 1 GPU(s); the cluster has 0" in (store.campaign("gpu").note or "")
            assert store.jobs("gpu")[0]["state"] == "waiting"
            assert store.counts("gpu")["done"] == 6  # trials that need no artifact went on
        finally:
            stop.set()
            thread.join(60)
        assert store.counts("gpu")["pending"] == 6


def test_worker_killed_mid_training_is_retried_and_resumes(graspcamp_home: Path, tmp_path: Path) -> None:
    pid_file = tmp_path / "pid"
    params = {"total_timesteps": 1000, "checkpoint_every": 100, "slice_s": 0.15, "pid_file": str(pid_file)}
    path = toy_spec(tmp_path, "kill", params=params)
    with Store() as store:
        prepare_campaign(store, path)
        key = store.jobs("kill")[0]["key"]
    store_ = artifacts(graspcamp_home)
    result: dict[str, Any] = {}

    def run() -> None:
        with Store() as s:
            result["summary"] = run_campaign(s, "kill")

    thread = threading.Thread(target=run)
    thread.start()
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(store_.checkpoint_steps(key)) < 2:
        time.sleep(0.02)
    steps = store_.checkpoint_steps(key)
    assert steps, "no checkpoint before the deadline"
    os.kill(int(pid_file.read_text()), signal.SIGKILL)  # the Ray worker training the job
    thread.join(120)
    assert result["summary"].state == "done"
    trained = json.loads(store_.get(key))
    assert trained["steps"] == 1000 and trained["resumed_from"] >= steps[-1] > 0
    with Store() as store:
        assert store.counts("kill")["done"] == 12
        assert [p["step"] for p in curve(store, key)] == list(range(100, 1001, 100))


def test_a_2x2_ppo_sweep_on_the_grasp_env_trains_evaluates_and_reports(
    graspcamp_home: Path, tmp_path: Path
) -> None:
    from orchestrator.cli.main import main
    from results.tensorboard import read_scalars

    spec = tmp_path / "ppo.yaml"
    spec.write_text("""\
name: ppo_sweep
seed: 3
objects: [navel_orange, plum_tomato]
policies:
  ppo:
    type: ppo-grasp-v1
    params: {hidden: [8]}
    train:
      objects: [navel_orange]
      params: {total_timesteps: 128, n_envs: 2, checkpoint_every: 64, n_steps: 32, batch_size: 64, n_epochs: 1,
               eval_every: 64, eval_episodes: 1}
    sweep: {train.params.learning_rate: [0.001, 0.0003], train.seed: [0, 1]}
blocks:
  - name: eval
    policies: [ppo]
    trials: 1
sim: {duration_s: 0.4}
analysis:
  comparisons:  # each learning rate across its two seeds
    - {a: "ppo[learning_rate=0.001]", b: "ppo[learning_rate=0.0003]"}
""")
    with pytest.raises(SystemExit) as code:
        main(["run", str(spec), "-q"])
    assert code.value.code in (0, None)
    with Store() as store:
        jobs = store.jobs("ppo_sweep")
        assert len(jobs) == 4 and {j["state"] for j in jobs} == {"done"}
        rows = store.trial_rows("ppo_sweep")
        assert sorted(r["policy"] for r in rows) == sorted(2 * [  # two test objects
            "ppo[learning_rate=0.0003,seed=0]", "ppo[learning_rate=0.0003,seed=1]",
            "ppo[learning_rate=0.001,seed=0]", "ppo[learning_rate=0.001,seed=1]",
        ])  # fmt: skip
        assert {r["state"] for r in rows} == {"done"}
        for row in rows:  # real MuJoCo trials, logged, the trained networks acting
            summary = read_summary(store.trial(row["key"])["mcap_path"])
            assert summary["metadata"]["policy_type"] == "ppo-grasp-v1"
        for job in jobs:
            points = curve(store, job["key"])
            assert [p["step"] for p in points] == [64, 128]
            # the best evaluation's model, kept through the sink beside the last checkpoint
            best = artifacts(graspcamp_home).best_model(job["key"])
            assert best is not None and best[1] == max(p["eval_return"] for p in points)
            assert artifacts(graspcamp_home).checkpoint_steps(job["key"]) == [64, 128]
    out = graspcamp_home / "ppo_sweep"
    report = json.loads((out / "report.json").read_text())
    assert [t["policy"] for t in report["training"]] == ["ppo[learning_rate=0.001]", "ppo[learning_rate=0.0003]"]
    for row in report["training"]:
        assert row["seeds"] == [0, 1] and row["timesteps"] == 128 and len(row["iqm_ci"]) == 2
    [comparison] = report["comparisons"]
    assert (comparison["a"], comparison["b"]) == ("ppo[learning_rate=0.001]", "ppo[learning_rate=0.0003]")
    assert comparison["a_policies"] == ["ppo[learning_rate=0.001,seed=0]", "ppo[learning_rate=0.001,seed=1]"]
    assert comparison["n_pairs"] == 2  # per test object, the rates of both seeds' trials pooled
    assert (out / "learning_curves.png").stat().st_size > 1000 and "## Training" in (out / "report.md").read_text()
    events = sorted((out / "tensorboard").glob("ppo*/events.out.tfevents.*"))
    assert len(events) == 4
    scalars = read_scalars(events[0].read_bytes())
    assert [s for s, tag, _ in scalars if tag == "rollout/ep_rew_mean"] == [64, 128]
    assert any(tag.startswith("train/") for _, tag, _ in scalars)  # SB3's losses


def test_kill_9_of_graspcamp_run_mid_training_then_resume_continues_the_job(
    graspcamp_home: Path, tmp_path: Path
) -> None:
    from tests.orchestrator.test_resume import cli, spawn_run

    params = {"total_timesteps": 1200, "checkpoint_every": 100, "slice_s": 0.25}
    path = toy_spec(tmp_path, "crash", params=params)
    with Store() as store:
        prepare_campaign(store, path)
        key = store.jobs("crash")[0]["key"]
    store_ = artifacts(graspcamp_home)
    proc = spawn_run(path, graspcamp_home, start_new_session=True)
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and proc.poll() is None and len(store_.checkpoint_steps(key)) < 2:
            time.sleep(0.05)
        assert proc.poll() is None, f"the run ended before it could be killed: {proc.stderr.read()!r}"  # type: ignore[union-attr]
        os.killpg(proc.pid, signal.SIGKILL)  # `graspcamp run` and everything in its process group
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    killed_at = store_.checkpoint_steps(key)[-1]
    assert 0 < killed_at < 1200 and not store_.has(key)

    assert cli("resume", "crash", "-q", "--no-report") == 0
    trained = json.loads(store_.get(key))
    assert trained["steps"] == 1200
    assert trained["resumed_from"] >= killed_at  # continued, not from zero: at most one slice lost
    with Store() as store:
        [job] = store.jobs("crash")
        assert job["state"] == "done"
        rows = store.trial_rows("crash")
        assert {r["state"] for r in rows} == {"done"} and {r["attempts"] for r in rows} == {1}  # evaluated once
        assert [p["step"] for p in curve(store, key)] == list(range(100, 1201, 100))
    assert [i.key for i in store_.entries() if i.kind == "rl"] == [key]  # exactly one final artifact


def test_a_graceful_stop_makes_the_trainer_checkpoint_and_return_unfinished(
    graspcamp_home: Path, tmp_path: Path
) -> None:
    params = {"total_timesteps": 2000, "checkpoint_every": 100, "slice_s": 0.1}
    path = toy_spec(tmp_path, "stop", params=params)
    with Store() as store:
        prepare_campaign(store, path)
        key = store.jobs("stop")[0]["key"]
    store_ = artifacts(graspcamp_home)
    stop = StopSignal()
    result: dict[str, Any] = {}

    def run() -> None:
        with Store() as s:
            result["summary"] = run_campaign(s, "stop", stop=stop)

    thread = threading.Thread(target=run)
    thread.start()
    deadline = time.monotonic() + 180  # a cold Ray worker on a loaded machine takes a while
    while time.monotonic() < deadline and not store_.checkpoint_steps(key):
        time.sleep(0.02)
    stop.set()  # the first Ctrl-C
    thread.join(180)
    assert store_.checkpoint_steps(key), "no checkpoint before the deadline"
    assert result["summary"].state == "stopped"
    stopped_at = store_.checkpoint_steps(key)[-1]
    assert 0 < stopped_at < 2000 and not store_.has(key)  # an unfinished model is no artifact
    with Store() as store:
        assert store.jobs("stop")[0]["state"] == "pending"
        assert run_campaign(store, "stop").state == "done"
    assert json.loads(store_.get(key))["resumed_from"] == stopped_at
