"""Where graspcamp keeps its state: ``$GRASPCAMP_HOME`` if set, else ``./runs/``."""

from __future__ import annotations

import os
from pathlib import Path

STORE_FILE = "graspcamp.sqlite"
ARTIFACTS_DIR = "artifacts"


def reserved_name(name: str) -> str | None:
    """Why ``name`` cannot be a campaign's (its folder would be the state directory's own
    store or artifact store), or None. Compared case-insensitively, for macOS and Windows."""
    folded = name.casefold()
    if folded.startswith(STORE_FILE):  # the database and its -wal, -shm, -journal files
        return f"is reserved: {STORE_FILE}* is the store's own file in the state directory"
    if folded == ARTIFACTS_DIR:
        return f"is reserved: {ARTIFACTS_DIR}/ is the artifact store in the state directory"
    return None


def home() -> Path:
    """The state directory (not created here: callers that write create it)."""
    return Path(os.environ.get("GRASPCAMP_HOME") or "runs").resolve()


def store_path() -> Path:
    """The SQLite store of campaigns, trials and artifacts."""
    return home() / STORE_FILE


def campaign_dir(campaign: str) -> Path:
    """Reports and trial logs of one campaign: ``<home>/<campaign>/``."""
    return home() / campaign


def artifacts_dir() -> Path:
    """Training artifacts, content-addressed by key."""
    return home() / ARTIFACTS_DIR
