"""Located campaign-spec problems: ``SpecIssue`` and the ``SpecError`` that carries them.

A spec problem names where it is (file, 1-based line and column), which field
(``blocks[2].trials``) and what to do about it. ``SpecError`` collects every
problem found in one pass so ``graspcamp validate`` can list them all; ``str()``
of the error is one line (the first problem and how many more), which is what
``orchestrator.cli.main`` prints for any command that loads a spec.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace

from orchestrator.errors import GraspcampError, did_you_mean

# A field path: mapping keys (str) and list indices (int), from the document root.
FieldPath = tuple[str | int, ...]

_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def format_path(path: Sequence[str | int]) -> str:
    """``("blocks", 2, "trials")`` -> ``blocks[2].trials``; ``()`` -> ``<root>``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        elif _IDENT.match(part):
            out += f".{part}" if out else part
        else:
            out += f"[{part!r}]"
    return out or "<root>"


@dataclass(frozen=True, slots=True)
class SpecIssue:
    """One problem in a spec.

    Attributes:
        path: field path from the root (empty for whole-file problems).
        message: what is wrong, phrased about the value (``must be >= 1``).
        hint: how to fix it (may be empty).
        at_key: point at the mapping key rather than its value (unknown keys,
            unknown ids used as keys).
        file: source name (set by the loader).
        line: 1-based line, 0 when unknown (set by the loader).
        column: 1-based column, 0 when unknown (set by the loader).
    """

    path: FieldPath
    message: str
    hint: str = ""
    at_key: bool = False
    file: str = ""
    line: int = 0
    column: int = 0

    def located(self, file: str, line: int, column: int) -> SpecIssue:
        return replace(self, file=file, line=line, column=column)

    @property
    def field(self) -> str:
        return format_path(self.path)

    def __str__(self) -> str:
        where = self.file or "<spec>"
        if self.line:
            where += f":{self.line}:{self.column}"
        text = f"{where}: {self.field}: {self.message}" if self.path else f"{where}: {self.message}"
        return f"{text} ({self.hint})" if self.hint else text


class SpecError(GraspcampError):
    """A campaign spec that cannot be used; carries every problem found.

    Attributes:
        issues: the problems, in file order once located.
    """

    def __init__(self, issues: Sequence[SpecIssue]) -> None:
        if not issues:
            raise ValueError("SpecError needs at least one issue")
        self.issues: tuple[SpecIssue, ...] = tuple(issues)
        first = self.issues[0]
        more = len(self.issues) - 1
        hint = first.hint
        if more:
            extra = f"{more} more problem{'s' if more > 1 else ''}: run `graspcamp validate`"
            hint = f"{hint}; {extra}" if hint else extra
        text = str(replace(first, hint=""))
        super().__init__(text, hint=hint)


def issue(
    path: Sequence[str | int], message: str, hint: str = "", *, at_key: bool = False
) -> SpecIssue:
    """Shorthand for an unlocated :class:`SpecIssue`."""
    return SpecIssue(tuple(path), message, hint, at_key)


def unknown(
    path: Sequence[str | int],
    kind: str,
    word: str,
    known: Iterable[str],
    *,
    at_key: bool = False,
    where: str = "",
) -> SpecIssue:
    """``unknown <kind> '<word>'<where>`` with a did-you-mean over ``known``."""
    return issue(path, f"unknown {kind} {word!r}{where}", did_you_mean(word, known), at_key=at_key)
