"""Run a stored campaign on Ray: training jobs first, then trials, each recorded once.

``run_campaign(store, name)`` takes the campaign's pending (and stale running)
trials from the store and keeps a bounded window of Ray tasks in flight:

- short trials are batched into one task; the batch size follows the measured
  per-trial time so that a task lasts about ``TARGET_TASK_S`` (one trial per
  task for seconds-long MuJoCo trials, thousands for no-op ones);
- results are group-committed: one transaction (one fsync) per ``COMMIT_EVERY_S``,
  after their MCAP files are durable (``orchestrator.run.recording``);
- training jobs run as Ray tasks in dependency order; their artifacts go to the
  ``ArtifactStore`` and are ``ray.put`` once; trials that need an artifact wait
  for it, the others start at once; reinforcement-learning jobs run with their
  spec's resources and checkpoint through a sink actor (``orchestrator.run.rl_jobs``),
  and a graceful stop asks them to checkpoint and return;
- station trials ask Ray for ``{"station:<name>": 1}`` (and no CPU), one at a
  time, only while ``workers.stations.station_ready(name)`` says the station is
  ready; an interrupted station trial is re-queued without counting an attempt;
- a worker that dies is Ray's business (``max_retries``); when Ray gives up the
  batch is split and retried trial by trial, so one crashing trial cannot take
  its batch-mates down with it; application errors are retried per ``retries``;
- a node that Ray declares dead (a cut link, a crashed machine) is the
  scheduler's: the trials in flight there are re-queued, no attempt counted, and
  run again exactly once (``orchestrator.run.node_loss``); so is a task that
  fails with ``NodeDiedError``.

Stopping: ``stop.is_set()`` (first Ctrl-C, or a ``threading.Event``) stops
submitting and waits for the trials in flight; ``stop.immediate`` (second
Ctrl-C) cancels them at once. Either way the campaign stays resumable: a
trial is pending or done, never both. ``graspcamp cancel`` (campaign state
``cancelled`` in the store) is noticed within ``POLL_S``.
"""

from __future__ import annotations

import logging
import math
import os
import pickle
import socket
import threading
import time
from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from orchestrator.errors import GraspcampError
from orchestrator.run.cluster import connect_ray, remote_functions
from orchestrator.run.control import RunSummary, StopLike, StopSignal
from orchestrator.run.inflight import InflightTask, errored_result
from orchestrator.run.node_loss import NodeLoss, NodeLossRecovery
from orchestrator.run.progress import RateMeter, snapshot
from orchestrator.run.recording import persist_logs, remove_stale_temp_files
from orchestrator.run.rl_jobs import RLJobs
from orchestrator.run.stations_gate import StationGate, station_resource
from orchestrator.run.training_graph import Failure, TrainingGraph

if TYPE_CHECKING:
    from orchestrator.store.sqlite import PendingTrial, Store
    from workers.contract import TrainingJob, TrialResult

__all__ = ["RunSummary", "StopSignal", "connect_ray", "run_campaign"]  # re-exported: callers import the run from here

log = logging.getLogger(__name__)

TARGET_TASK_S = 0.25  # long enough to amortise ~1 ms of Ray overhead per task
MAX_BATCH = 2000
COMMIT_EVERY_S = 0.1
PROGRESS_EVERY_S = 0.5
POLL_S = 0.5
HEARTBEAT_S = 5.0
RAY_MAX_RETRIES = 3  # system failures only (dead worker or node)


def run_campaign(
    store: Store,
    name: str,
    *,
    ray_address: str | None = None,
    on_progress: Callable[[dict[str, Any]], None] | None = None,
    stop: StopLike | None = None,
) -> RunSummary:
    """Run (or resume) the stored campaign ``name`` until done, stopped or cancelled.

    Safe to call from any thread (the service's worker thread): nothing here
    touches signals. Connects to Ray if this process has not (``ray_address`` or
    a local instance). ``on_progress`` is called from this thread about twice a
    second with ``Progress.to_dict()`` (keys: campaign, state, total, pending,
    running, done, errored, cancelled, rate, eta_s, elapsed_s, policies [policy,
    total, done, successes, errored, success_rate], training [one dict per rl job:
    job, policy, state, timesteps, total_timesteps, mean_return, steps_per_s,
    eta_s...], training_states {state: n}, note);
    the same dict the service streams and ``orchestrator.cli.progress_view`` draws.

    Raises:
        UnknownCampaignError, CampaignBusyError: before anything runs.
    """
    record = store.campaign(name)
    if record.state == "imported":
        raise GraspcampError(
            f"campaign {name!r} holds imported records only; there is nothing to run"
        )
    runner = f"{socket.gethostname()}:{os.getpid()}:{threading.get_ident()}"
    counts = store.counts(name)
    if counts["pending"] + counts["running"] + counts["cancelled"] == 0:
        # Nothing left to run: finishing needs no Ray (start-up costs seconds).
        store.claim_runner(name, runner)
        try:
            store.set_campaign_state(name, "done")
        finally:
            store.release_runner(name, runner)
        return RunSummary(name, "done", store.counts(name), 0, 0.0, 0.0)
    connect_ray(ray_address)
    store.claim_runner(name, runner)
    try:
        return _CampaignRun(store, name, runner, on_progress, stop).execute()
    finally:
        store.release_runner(name, runner)


class _CampaignRun(NodeLossRecovery):
    def __init__(
        self,
        store: Store,
        name: str,
        runner: str,
        on_progress: Callable[[dict[str, Any]], None] | None,
        stop: StopLike | None,
    ) -> None:
        import ray

        from orchestrator.store.artifacts import ArtifactStore

        self.ray = ray
        self.store = store
        self.name = name
        self.runner = runner
        self.on_progress = on_progress
        self.stop = stop
        self.retries = store.campaign(name).retries
        self.artifacts = ArtifactStore(store.layout.artifacts)
        self.trial_remote, self.train_remote = remote_functions()
        self.inflight: dict[Any, InflightTask] = {}
        self.queue: deque[PendingTrial] = deque()
        self.alone: deque[PendingTrial] = deque()  # survivors of a failed batch, one per task
        self.stations: dict[str, deque[PendingTrial]] = {}
        self.gate = StationGate(self.ray)
        self.node_loss = NodeLoss(self.ray)
        self.losses: dict[str, int] = {}  # trial key -> nodes that died under it
        self.specs: dict[str, PendingTrial] = {}
        self.training = TrainingGraph(ray, store, name, self.artifacts, retries=self.retries)
        self.rl = RLJobs(ray, store, self.artifacts, name)
        self.cluster: dict[str, float] = {}
        self._stops_sent = False
        self.results: list[TrialResult] = []
        self.final_errors: list[TrialResult] = []
        self.dispatched: list[str] = []
        self.trial_s: float | None = None
        self.recorded = 0
        self.nodes: set[str] = set()
        self.cancelled = False
        self.cpus = 1.0
        self.meter = RateMeter()
        self._gone: dict[str, float] = {}  # station -> when its resource disappeared
        self._last = {"commit": 0.0, "progress": 0.0, "poll": 0.0, "beat": time.monotonic()}

    # ------------------------------------------------------------------ setup
    def _load(self) -> None:
        reopened = self.store.reopen(self.name)
        remove_stale_temp_files(self.store, self.name)
        self.training.load()
        specs = self.store.pending_trials(self.name)
        self.specs = {s.key: s for s in specs}
        self._route(specs)
        if reopened:
            self.store.add_event(self.name, "resume", f"{reopened} interrupted trials back to pending")

    def _route(self, specs: list[PendingTrial]) -> None:
        """Put trials where they wait: blocked on training, a station queue, or ready."""
        for s in specs:
            wait = self.training.admit(s)
            if wait == "blocked":
                continue
            if wait is not None:
                self.final_errors.append(errored_result(s, wait))
            elif s.station:
                self.stations.setdefault(s.station, deque()).append(s)
            else:
                self.queue.append(s)

    def _lose(self, failures: list[Failure]) -> None:
        for spec, message, trace in failures:
            self.final_errors.append(errored_result(spec, message, trace))

    # ---------------------------------------------------------------- the loop
    def execute(self) -> RunSummary:
        t0 = time.monotonic()
        self.store.set_campaign_state(self.name, "running")
        self.store.add_event(self.name, "run", f"run started by {self.runner}")
        self._load()
        self._refresh_cpus()
        state = "stopped"
        try:
            self._submit_ready_jobs()
            while True:
                now = time.monotonic()
                self._control(now)
                if self.cancelled or (self.stop is not None and getattr(self.stop, "immediate", False)):
                    self._abandon_inflight()
                    break
                stopping = self.stop is not None and self.stop.is_set()
                if not stopping:
                    self._fill()
                elif not self._stops_sent:  # training jobs checkpoint and return early
                    self._stops_sent = True
                    self.rl.request_stop(t.job.key for t in self.inflight.values() if t.job is not None)
                if not self.inflight:
                    self._commit(force=True)
                    if stopping or not self._has_work():
                        break
                    if not (self.queue or self.alone):
                        self._progress(now, force=False)
                        time.sleep(0.2)  # only held station trials remain: wait for the station
                    continue
                for ref in self._wait():
                    self._collect(ref)
                self._commit(force=False)
                self._progress(time.monotonic(), force=False)
            self._commit(force=True)
            counts = self.store.counts(self.name)
            if self.cancelled or self.store.campaign(self.name).state == "cancelled":
                state = "cancelled"
            elif counts["pending"] + counts["running"] == 0:
                state = "done"
        finally:
            if self.inflight:  # an exception escaped the loop: leave nothing running
                try:
                    self._abandon_inflight()
                except Exception:
                    log.warning("could not hand back in-flight trials", exc_info=True)
            if state != "cancelled":
                self.store.set_campaign_state(self.name, state)
            self._progress(time.monotonic(), force=True)
            self.rl.close()
        elapsed = time.monotonic() - t0
        self.store.add_event(self.name, state, f"run ended: {state}, {self.recorded} recorded")
        return RunSummary(
            self.name, state, self.store.counts(self.name), self.recorded, elapsed,
            self.recorded / elapsed if elapsed > 0 else 0.0, tuple(sorted(self.nodes)),
        )  # fmt: skip

    def _has_work(self) -> bool:
        return bool(
            self.queue or self.alone or any(self.stations.values()) or self.results
            or self.final_errors or self.training.waiting
        )  # fmt: skip

    def _control(self, now: float) -> None:
        if now - self._last["poll"] >= POLL_S:
            self._last["poll"] = now
            record = self.store.find_campaign(self.name)
            if record is None or record.state == "cancelled":
                self.cancelled = True
            self._refresh_cpus()
            self._requeue_tasks_of_dead_nodes()
            if self.rl.waiting:  # a node with the missing resource may have joined
                self._submit_ready_jobs()
        if now - self._last["beat"] >= HEARTBEAT_S:
            self._last["beat"] = now
            self.store.heartbeat(self.name, self.runner)

    def _refresh_cpus(self) -> None:
        try:
            resources = self.ray.cluster_resources()
        except Exception:  # a GCS hiccup while a node leaves: keep the last values
            log.debug("cluster_resources failed", exc_info=True)
            return
        self.cpus = max(1.0, float(resources.get("CPU", 1.0)))
        self.cluster = dict(resources)
        self._drop_orphaned_station_tasks(resources)

    def _window(self) -> int:
        return max(2, math.ceil(2 * self.cpus))

    def _batch_size(self) -> int:
        if self.trial_s is None:
            return 1
        size = TARGET_TASK_S / max(self.trial_s, 1e-6)
        fair = math.ceil(len(self.queue) / self.cpus)  # keep every CPU busy at the tail
        return int(max(1, min(MAX_BATCH, size, fair)))

    def _fill(self) -> None:
        cpu_tasks = sum(1 for t in self.inflight.values() if t.kind == "trials" and t.station is None)
        window = self._window()
        while cpu_tasks < window and (self.alone or self.queue):
            if self.alone:
                batch = [self.alone.popleft()]
            else:
                n = self._batch_size()
                batch = [self.queue.popleft() for _ in range(min(n, len(self.queue)))]
            self._submit_trials(batch, None)
            cpu_tasks += 1
        busy = {t.station for t in self.inflight.values() if t.station}
        waiting: list[tuple[str, str]] = []
        for station, q in self.stations.items():
            if not q or station in busy:
                continue
            ok, reason = self.gate.ready(station)
            if ok:
                self._submit_trials([q.popleft()], station)
            else:
                waiting.append((station, reason))
        self.gate.publish(self.store, self.name, waiting, sorted(set(self.rl.waiting.values())))

    def _submit_trials(self, batch: list[PendingTrial], station: str | None) -> None:
        keys = sorted({s.training_key for s in batch if s.training_key})
        refs = [self.training.refs[k] for k in keys]
        opts: dict[str, Any] = {"max_retries": RAY_MAX_RETRIES, "retry_exceptions": False}
        if station:
            opts.update(num_cpus=0, resources={station_resource(station): 1})
        else:
            opts.update(num_cpus=1)
        ref = self.trial_remote.options(**opts).remote([s.spec_json for s in batch], keys, *refs)
        self.inflight[ref] = InflightTask("trials", batch, station=station, submitted=time.monotonic())
        self.dispatched.extend(s.key for s in batch)

    def _submit_ready_jobs(self) -> None:
        if self.stop is not None and self.stop.is_set():
            return  # stopping: nothing new starts (a stopped rl job would be resubmitted at once)
        self._lose(self.training.unreachable())
        for job, deps in self.training.startable():
            if job.kind == "rl":
                ref = self.rl.submit(job, self.cluster)
                if ref is None:
                    continue  # waits for a resource the cluster lacks (rl.waiting says which)
            else:
                ref = self.train_remote.options(num_cpus=1, max_retries=RAY_MAX_RETRIES).remote(
                    job, list(job.depends_on), *deps
                )
            self.inflight[ref] = InflightTask("job", job=job, submitted=time.monotonic())
            self.training.started(job)

    def _wait(self) -> list[Any]:
        refs = list(self.inflight)
        ready, rest = self.ray.wait(refs, num_returns=1, timeout=0.05)
        if ready and rest:
            more, _ = self.ray.wait(rest, num_returns=len(rest), timeout=0)
            ready += more
        return ready

    def _collect(self, ref: Any) -> None:
        task = self.inflight.pop(ref)
        if task.kind == "trials":
            self.node_loss.forget(ref)
        try:
            value = self.ray.get(ref)
        except Exception as e:  # the task itself failed: dead worker beyond retries, lost node
            self._task_failed(task, e)
            return
        if task.kind == "job" and task.job is not None:
            if task.job.kind == "rl":
                self._rl_finished(task.job, value)
            else:
                self._route(self.training.finished(task.job, ref, value))
            self._submit_ready_jobs()
            return
        results: list[TrialResult] = pickle.loads(value)  # our own worker's bytes (tasks.run_batch)
        wall = sum(r.wall_s for r in results)
        per_trial = wall / max(1, len(results))
        self.trial_s = per_trial if self.trial_s is None else 0.7 * self.trial_s + 0.3 * per_trial
        for r in results:
            if r.node:
                self.nodes.add(r.node.rpartition("@")[2] or r.node)
            if r.status == "interrupted" and task.station:
                self.gate.lost(task.station, r.error or "station lost")
        self.results.extend(results)

    def _rl_finished(self, job: TrainingJob, value: tuple[str, bytes | None, str, str]) -> None:
        status, data, message, trace = value
        if status == "done" and data is not None:
            self._route(self.training.finished(job, None, data))
        elif status == "stopped":
            self.training.abandoned(job)
        else:
            self._lose(self.training.failed(job, message, trace))

    def _task_failed(self, task: InflightTask, error: Exception) -> None:
        import traceback as tb

        trace = "".join(tb.format_exception(error))
        if task.kind == "job" and task.job is not None:
            self._lose(self.training.failed(task.job, f"{type(error).__name__}: {error}", trace))
            self._submit_ready_jobs()
            return
        self.store.add_event(
            self.name, "task_failed", f"{type(error).__name__} on a batch of {len(task.specs)}",
        )
        from ray.exceptions import NodeDiedError

        if isinstance(error, NodeDiedError):  # the node went, not the trial's fault: run it again
            self._interrupt(task, f"its node died: {error}")
            return
        if len(task.specs) > 1:  # isolate the culprit: rerun each trial in its own task
            self.alone.extend(task.specs)
            self.store.requeue([s.key for s in task.specs])
            return
        spec = task.specs[0]
        self.results.append(errored_result(spec, f"worker died: {type(error).__name__}: {error}", trace))

    def _abandon_inflight(self) -> None:
        keys = []
        for ref, task in self.inflight.items():
            self.ray.cancel(ref, force=True)
            if task.kind == "trials":
                self.node_loss.forget(ref)
            keys += [s.key for s in task.specs]
            if task.job is not None:
                self.training.abandoned(task.job)
        self.inflight.clear()
        self._commit(force=True)
        if keys and not self.cancelled:
            self.store.requeue(keys)

    # -------------------------------------------------------------- recording
    def _commit(self, *, force: bool) -> None:
        """Group commit: MCAP files made durable, then ONE transaction for everything."""
        now = time.monotonic()
        if not (self.results or self.final_errors or self.dispatched):
            return
        if not force and now - self._last["commit"] < COMMIT_EVERY_S:
            return
        self._last["commit"] = now
        results, self.results = self.results, []
        final, self.final_errors = self.final_errors, []
        dispatched, self.dispatched = self.dispatched, []
        recorded = persist_logs(self.store, self.name, results)
        recorded_final = persist_logs(self.store, self.name, final)
        finished = {r.key for r in results}
        with self.store.transaction():
            # a trial dispatched and finished within one group goes straight to done
            self.store.mark_running([k for k in dispatched if k not in finished])
            changed = self.store.record_results(recorded, retries=self.retries)
            # an interrupted trial went back to pending: re-queued, not a result
            self.recorded += changed - sum(1 for r in results if r.status == "interrupted")
            self.recorded += self.store.record_results(recorded_final, retries=0)
        retry = [r.key for r in results if r.status != "done"]
        if retry and not self.cancelled:
            for key, state in self.store.states(retry).items():
                if state == "pending":  # an error with retries left, or an interrupted trial
                    spec = self.specs[key]
                    if spec.station:
                        self.stations.setdefault(spec.station, deque()).append(spec)
                    else:
                        self.alone.append(spec)

    def _progress(self, now: float, *, force: bool) -> None:
        if self.on_progress is None or (not force and now - self._last["progress"] < PROGRESS_EVERY_S):
            return
        self._last["progress"] = now
        try:
            self.on_progress(snapshot(self.store, self.name, self.meter).to_dict())
        except Exception:  # a broken display must not stop a campaign
            log.warning("progress callback failed", exc_info=True)
