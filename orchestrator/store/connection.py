"""How graspcamp talks to one SQLite file: per-thread connections, explicit transactions.

Every connection runs in WAL mode with ``synchronous=FULL`` and autocommit, so
transactions are explicit: writers take ``BEGIN IMMEDIATE`` (never a deadlock on a
lock upgrade) and readers ``BEGIN DEFERRED``, which never takes the write lock.
``orchestrator.store.sqlite.Store`` is this plus the campaign and trial tables.
"""

from __future__ import annotations

import sqlite3
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Self


class Database:
    """Connections to the SQLite file ``path``, one per thread; a context manager.

    Args:
        path: the database file (its directory must exist).
        timeout_s: how long a writer waits for another process's lock.
    """

    def __init__(self, path: Path, *, timeout_s: float = 60.0) -> None:
        self.path = path
        self._timeout_s = timeout_s
        self._local = threading.local()
        self._all: list[sqlite3.Connection] = []
        self._lock = threading.Lock()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close every connection this store opened (in any thread)."""
        with self._lock:
            for conn in self._all:
                conn.close()
            self._all.clear()
        self._local = threading.local()

    def _conn(self) -> sqlite3.Connection:
        conn: sqlite3.Connection | None = getattr(self._local, "conn", None)
        if conn is None:
            # Autocommit mode: transactions are explicit (BEGIN IMMEDIATE) so that
            # readers never hold a write lock and writers never deadlock on upgrade.
            conn = sqlite3.connect(
                self.path, timeout=self._timeout_s, isolation_level=None, check_same_thread=False
            )
            conn.row_factory = sqlite3.Row
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA synchronous=FULL")
            conn.execute("PRAGMA foreign_keys=ON")
            conn.execute(f"PRAGMA busy_timeout={int(self._timeout_s * 1000)}")
            self._local.conn = conn
            self._local.depth = 0
            with self._lock:
                self._all.append(conn)
        return conn

    @contextmanager
    def transaction(self) -> Iterator[sqlite3.Connection]:
        """One write transaction (``BEGIN IMMEDIATE``); commits on exit, rolls back on error.

        Yields the calling thread's ``sqlite3.Connection`` (rows are
        ``sqlite3.Row``). Nested calls in the same thread join the outer
        transaction. Use it for extension tables: create them with
        ``CREATE TABLE IF NOT EXISTS`` inside a transaction.
        """
        conn = self._conn()
        if self._local.depth:
            self._local.depth += 1
            try:
                yield conn
            finally:
                self._local.depth -= 1
            return
        conn.execute("BEGIN IMMEDIATE")
        self._local.depth = 1
        try:
            yield conn
        except BaseException:
            conn.execute("ROLLBACK")
            raise
        else:
            conn.execute("COMMIT")
        finally:
            self._local.depth = 0

    @contextmanager
    def read(self) -> Iterator[sqlite3.Connection]:
        """One read transaction: a consistent snapshot, without the write lock (WAL).

        Inside ``transaction()`` it joins the write transaction.
        """
        conn = self._conn()
        if self._local.depth:
            yield conn
            return
        conn.execute("BEGIN DEFERRED")
        try:
            yield conn
        finally:
            conn.execute("COMMIT")
