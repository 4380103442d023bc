"""The one base exception of the ``results`` package, and its one "did you mean"."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class ResultsError(Exception):
    """Base of every error raised on purpose by ``results``; ``hint`` says how to fix it."""

    def __init__(self, message: str, *, hint: str = "") -> None:
        super().__init__(message)
        self.message = message
        self.hint = hint

    def __str__(self) -> str:
        return f"{self.message} ({self.hint})" if self.hint else self.message


def did_you_mean(word: str, candidates: Iterable[str], *, ignore_case: bool = False) -> str:
    """``did you mean 'x'?`` for the closest candidate, or ``""`` when none is close.

    With ``ignore_case`` a candidate equal to ``word`` but for case comes first.
    """
    known = list(candidates)
    close = [c for c in known if c.lower() == word] if ignore_case else []
    close = close or difflib.get_close_matches(word, known, n=1, cutoff=0.6)
    return f"did you mean {close[0]!r}?" if close else ""
