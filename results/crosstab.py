"""Two-way success tables (the form of seed 004's Table II) and their comparison with a reference.

:func:`crosstab` counts finished trials by two fields (e.g. the ``contact`` axis
of the condition x ``object``) with both margins and the total. A reference is
either another campaign's table (:func:`compare_tables`, cell by cell: a
simulated campaign against a lab's imported one) or the margins a paper prints
(:func:`load_reference`, :func:`compare_with_reference`), since papers often
print only the margins, as seed 004 does: the sections of its reference file
(:mod:`results.reference_file`) marked ``margin: contact`` / ``margin: object``,
whose findings carry ``{successes: 58, failures: 8}``.

Each compared entry shows both rates, their difference, the Wilson interval of
ours and Fisher's exact p of the 2x2 table (ours vs theirs); the summary adds the
Spearman rank correlation of the rates (do the same zones come out hard?).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from results.aggregate import wilson_interval
from results.errors import ResultsError
from results.records import TrialRecord

if TYPE_CHECKING:
    from results.reference_file import Reference as PaperReference

RECORD_FIELDS = ("policy", "object", "block", "trained_on")


@dataclass(frozen=True, slots=True)
class Tally:
    successes: int = 0
    n: int = 0

    @property
    def rate(self) -> float | None:
        return self.successes / self.n if self.n else None

    def add(self, success: bool) -> Tally:
        return Tally(self.successes + int(success), self.n + 1)


def field_value(record: TrialRecord, name: str) -> str | None:
    """A record field (policy, object, block, trained_on) or an axis of its condition label."""
    if name in RECORD_FIELDS:
        value = getattr(record, name)
        return None if value is None else str(value)
    for part in record.condition.split(","):
        key, sep, value = part.partition("=")
        if sep and key == name:
            return value
    return None


@dataclass(frozen=True, slots=True)
class CrossTab:
    """Success counts by ``row_field`` x ``col_field`` over the trials that matched the filters."""

    row_field: str
    col_field: str
    rows: tuple[str, ...]
    cols: tuple[str, ...]
    cells: Mapping[tuple[str, str], Tally]
    row_margins: Mapping[str, Tally]
    col_margins: Mapping[str, Tally]
    total: Tally
    filters: Mapping[str, str] = field(default_factory=dict)

    def margin(self, name: str) -> Mapping[str, Tally]:
        if name == self.row_field:
            return self.row_margins
        if name == self.col_field:
            return self.col_margins
        raise ResultsError(f"the table has no field {name!r}",
                           hint=f"it is {self.row_field} x {self.col_field}")


def _natural(value: str) -> tuple[Any, ...]:
    """D2 before D10: letters, then the number."""
    head = value.rstrip("0123456789")
    tail = value[len(head):]
    return (head, int(tail) if tail else -1, value)


def crosstab(records: Iterable[TrialRecord], rows: str, cols: str,
             filters: Mapping[str, str] | None = None) -> CrossTab:
    """Count the finished (``done``) trials by ``rows`` x ``cols``, keeping those matching ``filters``.

    Raises:
        ResultsError: no finished trial has both fields (names the fields seen).
    """
    filters = dict(filters or {})
    cells: dict[tuple[str, str], Tally] = {}
    seen_axes: set[str] = set()
    for r in records:
        if r.state != "done" or r.success is None:
            continue
        seen_axes.update(p.partition("=")[0] for p in r.condition.split(",") if "=" in p)
        if any(field_value(r, k) != v for k, v in filters.items()):
            continue
        a, b = field_value(r, rows), field_value(r, cols)
        if a is None or b is None:
            continue
        cells[(a, b)] = cells.get((a, b), Tally()).add(bool(r.success))
    if not cells:
        known = ", ".join([*RECORD_FIELDS, *sorted(seen_axes)])
        raise ResultsError(f"no finished trial has both {rows!r} and {cols!r}"
                           + (f" with {filters}" if filters else ""), hint=f"fields: {known}")
    row_keys = tuple(sorted({a for a, _ in cells}, key=_natural))
    col_keys = tuple(sorted({b for _, b in cells}, key=_natural))
    row_m = {a: _sum(cells.get((a, b)) for b in col_keys) for a in row_keys}
    col_m = {b: _sum(cells.get((a, b)) for a in row_keys) for b in col_keys}
    total = _sum(row_m.values())
    return CrossTab(rows, cols, row_keys, col_keys, cells, row_m, col_m, total, filters)


def _sum(tallies: Iterable[Tally | None]) -> Tally:
    s = n = 0
    for t in tallies:
        if t is not None:
            s, n = s + t.successes, n + t.n
    return Tally(s, n)


# ---------------------------------------------------------------------------------- references


@dataclass(frozen=True, slots=True)
class Reference:
    """Published counts: the total, margins per field, and cells when the source prints them."""

    source: str
    total: Tally | None
    margins: Mapping[str, Mapping[str, Tally]]
    cells: Mapping[tuple[str, str], Tally] = field(default_factory=dict)
    extra: Mapping[str, Any] = field(default_factory=dict)


def crosstab_reference(ref: PaperReference) -> Reference:
    """The margins of a paper's two-way table from its reference file's ``margin`` sections.

    Each finding with counts (``successes`` / ``failures``) of a section with ``margin: F``
    is the paper's entry ``F = finding id``; ``margin: total`` gives the total, and when the
    paper prints no total count the total is the sum of a margin (Table II's 1645 / 1914).

    Raises:
        ResultsError: no section of the file carries a margin with counts.
    """
    margins: dict[str, dict[str, Tally]] = {}
    total: Tally | None = None
    for section, finding in ref.findings():
        count = finding.paper.count
        if section.margin is None or count is None:
            continue
        if section.margin == "total":
            total = Tally(*count)
        else:
            margins.setdefault(section.margin, {})[finding.id] = Tally(*count)
    if not margins and total is None:
        raise ResultsError(f"{ref.path}: no section with a margin and counts",
                           hint="mark a section `margin: FIELD` and give its findings successes and failures")
    if total is None:
        total = _sum(next(iter(margins.values())).values())
    return Reference(ref.path, total, margins)


def load_reference(path: str | Path) -> Reference:
    """The two-way table margins of a reference file (see :func:`crosstab_reference`)."""
    from results.reference_file import load_reference as load_file

    return crosstab_reference(load_file(path))


@dataclass(frozen=True, slots=True)
class Compared:
    """One entry compared: ours against theirs."""

    field: str
    key: str
    ours: Tally
    theirs: Tally
    p_value: float | None

    @property
    def difference(self) -> float | None:
        a, b = self.ours.rate, self.theirs.rate
        return None if a is None or b is None else a - b

    @property
    def ours_ci(self) -> tuple[float, float] | None:
        return wilson_interval(self.ours.successes, self.ours.n) if self.ours.n else None


def _fisher(a: Tally, b: Tally) -> float | None:
    if not a.n or not b.n:
        return None
    from scipy.stats import fisher_exact

    table = [[a.successes, a.n - a.successes], [b.successes, b.n - b.successes]]
    return float(fisher_exact(table)[1])


def _spearman(pairs: Sequence[Compared]) -> float | None:
    xs = [(c.ours.rate, c.theirs.rate) for c in pairs if c.ours.n and c.theirs.n]
    if len(xs) < 3:
        return None
    from scipy.stats import spearmanr

    rho = spearmanr([x for x, _ in xs], [y for _, y in xs]).statistic
    return None if rho != rho else float(rho)  # NaN when one side is constant


@dataclass(frozen=True, slots=True)
class Comparison:
    """A table against a reference: the total, each margin, each cell where both have it."""

    against: str
    total: Compared | None
    margins: Mapping[str, tuple[Compared, ...]]
    cells: tuple[Compared, ...]

    def rank_correlation(self, name: str) -> float | None:
        return _spearman(self.margins.get(name, ()))


def _entries(name: str, ours: Mapping[str, Tally], theirs: Mapping[str, Tally],
             *, both: bool = False) -> tuple[Compared, ...]:
    keys = sorted(set(ours) & set(theirs) if both else set(ours) | set(theirs), key=_natural)
    return tuple(Compared(name, k, ours.get(k, Tally()), theirs.get(k, Tally()),
                          _fisher(ours.get(k, Tally()), theirs.get(k, Tally()))) for k in keys)


def compare_with_reference(tab: CrossTab, ref: Reference) -> Comparison:
    """The table's total, margins (those the reference has) and cells against the reference's."""
    # Only the entries this table has: a reduced campaign is compared on what it ran.
    margins = {name: _entries(name, tab.margin(name), counts, both=True)
               for name, counts in ref.margins.items() if name in (tab.row_field, tab.col_field)}
    if not margins and not ref.cells and ref.total is None:
        raise ResultsError(f"{ref.source} has no margin of {tab.row_field!r} or {tab.col_field!r}",
                           hint="its by_<field> names must match the table's fields")
    cells = tuple(Compared("cell", f"{a}/{b}", tab.cells.get((a, b), Tally()), t,
                           _fisher(tab.cells.get((a, b), Tally()), t)) for (a, b), t in ref.cells.items())
    total = Compared("total", "all", tab.total, ref.total, _fisher(tab.total, ref.total)) if ref.total else None
    return Comparison(ref.source, total, margins, cells)


def compare_tables(ours: CrossTab, theirs: CrossTab, name: str) -> Comparison:
    """Cell by cell and margin by margin, two campaigns' tables of the same two fields."""
    if (ours.row_field, ours.col_field) != (theirs.row_field, theirs.col_field):
        raise ResultsError("the two tables count different fields",
                           hint=f"{ours.row_field} x {ours.col_field} vs {theirs.row_field} x {theirs.col_field}")
    keys = sorted(set(ours.cells) | set(theirs.cells), key=lambda k: (_natural(k[0]), _natural(k[1])))
    cells = tuple(Compared("cell", f"{a}/{b}", ours.cells.get((a, b), Tally()),
                           theirs.cells.get((a, b), Tally()),
                           _fisher(ours.cells.get((a, b), Tally()), theirs.cells.get((a, b), Tally())))
                  for a, b in keys)
    margins = {ours.row_field: _entries(ours.row_field, ours.row_margins, theirs.row_margins),
               ours.col_field: _entries(ours.col_field, ours.col_margins, theirs.col_margins)}
    return Comparison(name, Compared("total", "all", ours.total, theirs.total, _fisher(ours.total, theirs.total)),
                      margins, cells)
