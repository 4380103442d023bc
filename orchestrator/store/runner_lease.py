"""Who runs a campaign: a lease on its row, held by one ``host:pid[:thread]`` runner.

The runner refreshes ``heartbeat_at`` every few seconds (``Store.heartbeat``); another
runner may take the campaign once that heartbeat is older than ``stale_s``, or at
once when the holder ran on this host and its process is gone (``kill -9``), so a
crashed run never blocks a resume.
"""

from __future__ import annotations

import os
import socket
import sqlite3

from orchestrator.store.errors import CampaignBusyError
from orchestrator.store.schema import CampaignRecord


def claim(
    conn: sqlite3.Connection, record: CampaignRecord, runner: str, *, now: float, stale_s: float
) -> None:
    """Give ``record``'s campaign to ``runner`` inside the caller's transaction.

    Raises:
        CampaignBusyError: another live runner's heartbeat is younger than ``stale_s``.
    """
    held = record.runner and record.runner != runner and record.heartbeat_at
    fresh = now - (record.heartbeat_at or 0.0) < stale_s
    if held and fresh and runner_alive(record.runner or "") is not False:
        raise CampaignBusyError(
            f"campaign {record.name!r} is being run by {record.runner}",
            hint="watch it with `graspcamp watch`, or stop that process first",
        )
    conn.execute(
        "UPDATE campaigns SET runner = ?, heartbeat_at = ? WHERE name = ?",
        (runner, now, record.name),
    )


def runner_alive(runner: str) -> bool | None:
    """Whether a ``host:pid[:...]`` runner's process lives; None when it is on another host."""
    host, _, rest = runner.partition(":")
    pid = rest.partition(":")[0]
    if host != socket.gethostname() or not pid.isdigit():
        return None
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True
