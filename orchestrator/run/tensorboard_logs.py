"""TensorBoard event files of a campaign's rl jobs: ``<campaign dir>/tensorboard/<policy>/``.

``tensorboard --logdir runs/<campaign>/tensorboard`` shows one run per policy
variant (``ppo[seed=1]``), with SB3's tags (``rollout/ep_rew_mean``,
``rollout/success_rate``, ``train/value_loss``...). Each job has one file,
``events.out.tfevents.<job key>``: the scheduler's sink appends a record per curve
point while the job trains (TensorBoard follows appended files live); the report
writes the whole file from the stored curve when none exists (a job trained by
``graspcamp train`` or cached from another campaign). Records are encoded by
:mod:`results.tensorboard` (TensorBoard itself is not a dependency).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

from orchestrator.store.durable_files import write_atomic
from results.tensorboard import EVENT_FILE_PREFIX, event_file, header, point_record


def run_dir(root: Path, label: str) -> Path:
    """The run directory of a policy variant (``/`` cannot be part of a directory name)."""
    return Path(root) / label.replace("/", "_").replace(os.sep, "_")


def event_path(root: Path, label: str, key: str) -> Path:
    return run_dir(root, label) / f"{EVENT_FILE_PREFIX}{key}"


def append_point(root: Path, label: str, key: str, point: Mapping[str, float]) -> None:
    """Append one curve point to the job's event file (created with its header)."""
    path = event_path(root, label, key)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "ab") as fh:
        if fh.tell() == 0:
            fh.write(header(float(point["at"])))
        fh.write(point_record(point))


def write_missing(root: Path, label: str, key: str, points: list[Mapping[str, float]]) -> Path | None:
    """Write the job's whole event file from its stored curve, unless it exists already."""
    path = event_path(root, label, key)
    if path.exists() or not points:
        return None
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_atomic(path, event_file(points))


__all__ = ["append_point", "event_path", "run_dir", "write_missing"]
