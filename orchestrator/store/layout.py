"""Every path of a state directory, from one :class:`Layout`.

A state directory holds the SQLite store, the artifact store and one folder per
campaign (its report, ``trials/`` with the MCAP logs, ``tensorboard/``)::

    <root>/graspcamp.sqlite          the store (and its -wal, -shm files)
    <root>/artifacts/                training artifacts, content-addressed by key
    <root>/<campaign>/               the campaign's report files
    <root>/<campaign>/trials/        one MCAP file per done trial
    <root>/<campaign>/tensorboard/   the campaign's TensorBoard runs

The root is ``$GRASPCAMP_HOME`` if set, else ``./runs/`` (:meth:`Layout.from_env`),
or the directory of a store opened at another path (:meth:`Layout.for_store`): a
``Store`` carries its layout, so whatever runs on a store writes beside it and a
store kept elsewhere never splits its state across two roots.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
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


@dataclass(frozen=True, slots=True)
class Layout:
    """The paths of one state directory (nothing is created here: writers create them).

    Attributes:
        root: the state directory.
        store_file: the store's file name in it.
    """

    root: Path
    store_file: str = STORE_FILE

    @classmethod
    def from_env(cls) -> Layout:
        """``$GRASPCAMP_HOME`` if set, else ``./runs``, made absolute."""
        return cls(Path(os.environ.get("GRASPCAMP_HOME") or "runs").resolve())

    @classmethod
    def for_store(cls, store: str | Path) -> Layout:
        """The layout whose store is the file ``store``: its directory is the root."""
        path = Path(store)
        return cls(path.parent, path.name)

    @property
    def store(self) -> Path:
        """The SQLite store of campaigns, trials and jobs."""
        return self.root / self.store_file

    @property
    def artifacts(self) -> Path:
        """Training artifacts, content-addressed by key, shared by every campaign."""
        return self.root / ARTIFACTS_DIR

    def campaign_dir(self, campaign: str) -> Path:
        """Reports and logs of one campaign: ``<root>/<campaign>/``."""
        return self.root / campaign

    def trials_dir(self, campaign: str) -> Path:
        """The campaign's MCAP files: ``<root>/<campaign>/trials/``."""
        return self.campaign_dir(campaign) / "trials"

    def tensorboard_dir(self, campaign: str) -> Path:
        """The campaign's TensorBoard runs: ``<root>/<campaign>/tensorboard/``."""
        return self.campaign_dir(campaign) / "tensorboard"

    def relative(self, path: Path) -> str:
        """``path`` as the store keeps it: relative to the root, so a moved root still resolves."""
        return str(path.relative_to(self.root))

    def resolve(self, stored: str) -> Path:
        """An absolute path for a path the store kept (relative to the root)."""
        p = Path(stored)
        return p if p.is_absolute() else self.root / p
