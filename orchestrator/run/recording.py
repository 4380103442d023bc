"""Exactly-once recording of trial results: durable MCAP files first, then one commit.

The order is what makes a crash harmless. For a group of results:

1. each MCAP file is written to a hidden temporary name beside its final name
   (``.<key>.mcap.<random>.tmp``), fsynced, then renamed over ``<key>.mcap``
   (rename is atomic; ``orchestrator.store.durable_files``);
2. the directory is fsynced once, so the renames survive a power cut;
3. one store transaction marks the whole group done (``Store.record_results``,
   called by the scheduler's group commit).

A crash before step 3 leaves the trials pending (a file may exist; the rerun
replaces it with its own); a crash after it leaves them done with their files.
Recording a trial that is already done changes nothing.
"""

from __future__ import annotations

import contextlib
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from orchestrator.store.durable_files import fsync_dir, write_atomic
from orchestrator.store.sqlite import RecordedResult, Store

if TYPE_CHECKING:
    from workers.contract import TrialResult


def trials_dir(store: Store, campaign: str) -> Path:
    """Where a campaign's MCAP files live: ``<store dir>/<campaign>/trials/``."""
    return store.layout.trials_dir(campaign)


def persist_logs(store: Store, campaign: str, results: Sequence[TrialResult]) -> list[RecordedResult]:
    """Steps 1-2: make every done result's MCAP durable; returns what to commit.

    Paths are stored relative to the store's directory so a moved home still resolves.
    """
    directory = trials_dir(store, campaign)
    out: list[RecordedResult] = []
    wrote = False
    for r in results:
        path: str | None = None
        if r.status == "done" and r.mcap:
            if not wrote:
                directory.mkdir(parents=True, exist_ok=True)
            final = write_atomic(directory / f"{r.key}.mcap", r.mcap)
            path = store.layout.relative(final)
            wrote = True
        out.append(RecordedResult(r, path))
    if wrote:
        fsync_dir(directory)
    return out


def remove_stale_temp_files(store: Store, campaign: str) -> int:
    """Delete temporary MCAP files a crashed run left (never a finished ``.mcap``)."""
    directory = trials_dir(store, campaign)
    if not directory.is_dir():
        return 0
    n = 0
    # ``.<key>.mcap.<random>.tmp`` (and ``.<key>.mcap.tmp``, the older fixed name).
    for tmp in directory.glob(".*.mcap*.tmp"):
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
            n += 1
    return n
