"""API tokens of the HTTP service: created once, stored only as hashes.

A token is ``gct_`` + 32 random bytes (URL-safe base64). It is printed once by
``graspcamp token create`` and never stored: the ``tokens`` table, an extension
table of the store, keeps its SHA-256. A salted slow hash buys nothing here,
since the secret has 256 bits of entropy and cannot be guessed from its hash.
"""

from __future__ import annotations

import hashlib
import re
import secrets
import sqlite3
import time
from contextlib import AbstractContextManager
from dataclasses import dataclass
from typing import Any, Protocol

from orchestrator.errors import GraspcampError

TOKEN_PREFIX = "gct_"
NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,63}")



class TransactionalStore(Protocol):
    """What auth needs of ``orchestrator.store.sqlite.Store`` (whose migrations make ``tokens``)."""

    def transaction(self) -> AbstractContextManager[sqlite3.Connection]: ...

    def read(self) -> AbstractContextManager[sqlite3.Connection]: ...


@dataclass(frozen=True, slots=True)
class User:
    """Who a request acts for: a token's name and whether it is an admin."""

    name: str
    admin: bool = False

    def may_see(self, owner: str | None) -> bool:
        """Users see (and cancel) their own campaigns; admins every one."""
        return self.admin or owner == self.name


def check_token_name(name: str) -> str:
    """Refuse token names that would not read well in listings and ownership."""
    if not NAME_PATTERN.fullmatch(name):
        raise GraspcampError(
            f"token name {name!r} is not allowed",
            hint="use 1-64 letters, digits, '.', '_' or '-', starting with a letter or digit",
        )
    return name


def hash_token(token: str) -> str:
    """The stored form of a token."""
    return hashlib.sha256(token.encode()).hexdigest()


def create_token(store: TransactionalStore, name: str, *, admin: bool = False) -> str:
    """Create the token of ``name`` and return it; only its hash is kept.

    Raises:
        GraspcampError: the name is malformed or already has a token.
    """
    check_token_name(name)
    token = TOKEN_PREFIX + secrets.token_urlsafe(32)
    try:
        with store.transaction() as conn:
            conn.execute(
                "INSERT INTO tokens (name, token_sha256, admin, created_at) VALUES (?, ?, ?, ?)",
                (name, hash_token(token), int(admin), time.time()),
            )
    except sqlite3.IntegrityError as e:
        raise GraspcampError(
            f"a token named {name!r} exists already",
            hint=f"revoke it first with `graspcamp token revoke {name}`, or pick another name",
        ) from e
    return token


def revoke_token(store: TransactionalStore, name: str) -> bool:
    """Delete the token of ``name``; False when there was none."""
    with store.transaction() as conn:
        return conn.execute("DELETE FROM tokens WHERE name = ?", (name,)).rowcount > 0


def list_tokens(store: TransactionalStore) -> list[dict[str, Any]]:
    """Every token's name, role and creation time (never the hash)."""
    with store.read() as conn:
        rows = conn.execute("SELECT name, admin, created_at FROM tokens ORDER BY name").fetchall()
    return [{"name": r[0], "admin": bool(r[1]), "created_at": r[2]} for r in rows]


def authenticate(store: TransactionalStore, token: str) -> User | None:
    """The user a presented token belongs to, or None for an unknown token."""
    if not token.startswith(TOKEN_PREFIX) or len(token) > 128:
        return None
    with store.read() as conn:
        row = conn.execute(
            "SELECT name, admin FROM tokens WHERE token_sha256 = ?", (hash_token(token),)
        ).fetchone()
    return None if row is None else User(row[0], bool(row[1]))


def bearer_token(header: str | None) -> str | None:
    """The token of an ``Authorization: Bearer <token>`` header, else None."""
    if not header:
        return None
    scheme, _, value = header.strip().partition(" ")
    if scheme.lower() != "bearer" or not value.strip():
        return None
    return value.strip()

