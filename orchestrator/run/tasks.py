"""The bodies of the Ray tasks the scheduler submits.

They import only ``workers`` and the scheduler ships this module to Ray by value
(``cloudpickle.register_pickle_by_value``), so a lab machine with only the
``workers`` package installed can run them. Artifacts arrive as top-level
arguments (``*artifacts``) because Ray resolves only top-level ``ObjectRef``s:
each artifact is ``ray.put`` once and every task that needs it gets the ref.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from workers.contract import TrainingJob


def run_batch(
    spec_jsons: Sequence[str], artifact_keys: Sequence[str], *artifacts: bytes
) -> bytes:
    """Run a batch of trials in order; never raises for a trial's own failure.

    Specs arrive as the store's JSON and results leave as one pickle: both are
    much cheaper for the driver than Ray pickling thousands of dataclasses.
    """
    import json
    import pickle

    from workers.contract import TrialSpec
    from workers.trial import run_trials

    _note_started()
    specs = [TrialSpec.from_dict(json.loads(s)) for s in spec_jsons]
    results = run_trials(specs, dict(zip(artifact_keys, artifacts, strict=True)))
    node = _ray_node()
    if node:  # hostnames repeat on one machine (loopback clusters); Ray's node id does not
        for r in results:
            r.node = f"{r.node}@{node}"
    return pickle.dumps(results, protocol=pickle.HIGHEST_PROTOCOL)


STARTED_NAMESPACE = "graspcamp"
STARTED_PREFIX = "started:"


def _note_started() -> None:
    """Tell the scheduler which node runs this task (``orchestrator.run.node_loss`` reads it).

    One small write to the GCS's key-value store, keyed by task id; its value, the node
    id, is overwritten when Ray retries the task elsewhere. Best effort: a task that
    cannot write it still runs (the scheduler then leaves its node's loss to Ray).
    """
    try:
        import ray
        from ray.experimental.internal_kv import _internal_kv_put

        context = ray.get_runtime_context()
        _internal_kv_put(
            f"{STARTED_PREFIX}{context.get_task_id()}", context.get_node_id(), namespace=STARTED_NAMESPACE
        )
    except Exception:  # not inside Ray (a direct call), or the GCS is busy: run anyway
        return


def _ray_node() -> str:
    try:
        import ray

        return str(ray.get_runtime_context().get_node_id())[:12]
    except Exception:  # not inside Ray (a direct call): the hostname says enough
        return ""


def train(job: TrainingJob, dependency_keys: Sequence[str], *inputs: bytes) -> bytes:
    """Run one training job on the artifacts it depends on."""
    from workers.trial import run_training_job

    return run_training_job(job, dict(zip(dependency_keys, inputs, strict=True)))


def train_rl(job: TrainingJob, sink: object) -> tuple[str, bytes | None, str, str]:
    """Run one ``rl`` job with a session talking to the scheduler's sink actor.

    Returns ``(status, artifact, error, traceback)``: ``("done", bytes, "", "")``;
    ``("stopped", None, "", "")`` when the run asked the trainer to stop early (its
    checkpoint is durable; the artifact would be unfinished); ``("errored", None,
    message, traceback)`` for a trainer's own failure (NaN, a bad hyper-parameter).
    A dead worker is not caught here: Ray retries the task, which resumes.
    """
    import traceback as tb

    from workers.training.jobs import rl_job
    from workers.training.remote_session import RemoteSession
    from workers.trial import run_training_job

    session = RemoteSession(rl_job(job), sink)
    try:
        data = run_training_job(job, {}, session)
        session.flush()
    except Exception as e:
        return "errored", None, f"{type(e).__name__}: {e}", tb.format_exc()
    if session.stop_requested():
        return "stopped", None, "", ""
    return "done", data, "", ""
