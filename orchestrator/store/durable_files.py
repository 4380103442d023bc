"""Files that are either complete or absent: temporary name, fsync, rename.

Every file graspcamp writes for others to read (trial MCAP logs, training
artifacts and their sidecars, reports, exports) goes through ``replacing`` or
``write_atomic``: the data is written beside the target under a hidden
temporary name (``.<name>.<random>.tmp``), fsynced and renamed over the target,
so a reader never sees half a file and a crash leaves the previous version (or
nothing) plus at most a stray temporary file. Renames survive a power cut only
once their directory is synced: ``fsync_dir``, once per batch of writes.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path


@contextlib.contextmanager
def replacing(path: Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on a clean exit it is fsynced and renamed over ``path``.

    For writers that want a path of their own (CSV, Parquet). On any error the temporary
    file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        yield Path(tmp)
        _fsync_file(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_atomic(path: Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` durably (temporary name, fsync, rename); returns ``path``.

    The directory is not synced: call ``fsync_dir`` once after a batch.
    """
    with replacing(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def fsync_dir(directory: Path) -> None:
    """Make the renames into ``directory`` durable."""
    _fsync_file(directory)


def _fsync_file(path: str | Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
