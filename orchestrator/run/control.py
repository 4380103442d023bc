"""What a caller of ``orchestrator.run.scheduler.run_campaign`` holds: the signal that
stops a run (graceful, then immediate, as two Ctrl-C) and the summary it returns."""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Any, Protocol


class StopLike(Protocol):
    """What ``run_campaign`` polls: a :class:`StopSignal` or a ``threading.Event``."""

    def is_set(self) -> bool: ...


class StopSignal:
    """Ctrl-C semantics: ``request()`` once = graceful, twice = immediate.

    Also works where a ``threading.Event`` is expected (``set``/``is_set``).
    """

    def __init__(self) -> None:
        self._level = 0
        self._lock = threading.Lock()

    def request(self) -> int:
        """Escalate one level; returns the new level (1 graceful, 2 immediate)."""
        with self._lock:
            self._level = min(self._level + 1, 2)
            return self._level

    def set(self) -> None:
        with self._lock:
            self._level = max(self._level, 1)

    def set_immediate(self) -> None:
        with self._lock:
            self._level = 2

    def is_set(self) -> bool:
        return self._level >= 1

    @property
    def immediate(self) -> bool:
        return self._level >= 2


@dataclass(frozen=True, slots=True)
class RunSummary:
    """What ``run_campaign`` did.

    Attributes:
        state: the campaign's state afterwards: done, stopped or cancelled.
        recorded: trial results recorded by this run (retried errors count once each).
        rate: recorded / elapsed_s.
    """

    campaign: str
    state: str
    counts: dict[str, Any]
    recorded: int
    elapsed_s: float
    rate: float
    nodes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {
            "campaign": self.campaign, "state": self.state, "counts": self.counts,
            "recorded": self.recorded, "elapsed_s": self.elapsed_s, "rate": self.rate,
            "nodes": list(self.nodes),
        }  # fmt: skip
