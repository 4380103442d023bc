"""Condition combinations of a block: enumerated lazily, counted by arithmetic.

``combinations(cond)`` yields them in expansion order (cartesian axes in
sorted name order, the zip group last, excluded ones dropped);
``count_combinations(cond)`` says how many there are without building one,
so a spec of 10^8 combinations is refused in milliseconds, and
``contains(cond, combo)`` tests membership without enumerating.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterator, Mapping
from typing import Any, cast

from orchestrator.campaign.models import Conditions


def value_key(value: Any) -> tuple[str, Any]:
    """Equality of condition values as the user means it: 1 == 1.0, but True != 1."""
    if isinstance(value, bool):
        return ("b", value)
    if isinstance(value, int | float):
        return ("n", float(value))
    return ("s", value)


def combinations(cond: Conditions | None) -> Iterator[dict[str, Any]]:
    """Condition combinations, axes in sorted order (``{}`` alone without conditions).

    A generator: a block of a million combinations costs one at a time. Count
    them with :func:`count_combinations`, never with ``len(list(...))``. With
    exclusions the walk enters only branches that hold a surviving combination,
    so its time follows what it yields, not the product of the axes.
    """
    if cond is None:
        yield {}
        return
    grid = _Grid(cond)
    axes = sorted(cond.cartesian)
    zipped = sorted(cond.zip)
    zip_rows = list(zip(*(cond.zip[a] for a in zipped), strict=False)) if zipped else [()]
    indices: Iterator[tuple[int, ...]]
    if grid.boxes:
        indices = _Union(grid.sizes, grid.boxes).outside()
    else:
        indices = itertools.product(*(range(size) for size in grid.sizes))
    for index in indices:
        combo = {a: cond.cartesian[a][index[i]] for i, a in enumerate(axes)}
        if zipped:
            combo.update(zip(zipped, cast(tuple[Any, ...], zip_rows[index[-1]]), strict=True))
        yield dict(sorted(combo.items()))


class TooComplexToCount(ValueError):
    """The exclusions of a block overlap in too many ways to count within the budget."""


MAX_COUNT_WORK = 50_000
"""Box visits the count of one block may take (well under a second), then it gives up."""


class _Grid:
    """A block's combinations as a grid (one dimension per cartesian axis, one for the
    zip group's rows) and its ``exclude`` entries as boxes: per dimension, the set of
    indices an entry allows, or None where it leaves the dimension free."""

    def __init__(self, cond: Conditions) -> None:
        axes = sorted(cond.cartesian)
        zipped = sorted(cond.zip)
        # value -> indices, per dimension: building a box never scans an axis.
        self.where: list[dict[Any, frozenset[int]]] = [_positions(cond.cartesian[a]) for a in axes]
        self.sizes = [len(cond.cartesian[a]) for a in axes]
        n_rows = min((len(cond.zip[a]) for a in zipped), default=0)  # unequal: refused elsewhere
        zip_where = {a: _positions(cond.zip[a][:n_rows]) for a in zipped}
        if zipped:
            self.sizes.append(n_rows)
        dimension = {a: i for i, a in enumerate(axes)}
        self.boxes: list[list[frozenset[int] | None]] = []
        for ex in cond.exclude:
            if any(a not in dimension and a not in cond.zip for a in ex):
                continue  # names an axis the block lacks: matches nothing
            box: list[frozenset[int] | None] = [None] * len(self.sizes)
            for a, v in ex.items():
                if a in dimension:
                    box[dimension[a]] = self.where[dimension[a]].get(value_key(v), frozenset())
            rows = [
                zip_where[a].get(value_key(v), frozenset()) for a, v in ex.items() if a in cond.zip
            ]
            if rows:
                box[-1] = frozenset.intersection(*rows)
            if all(s is None or s for s in box):
                self.boxes.append(box)

    def masks(self) -> list[list[int]]:
        """Per dimension and index, the bitmask of the boxes that index stays inside."""
        out = []
        for i, size in enumerate(self.sizes):
            free = sum(1 << b for b, box in enumerate(self.boxes) if box[i] is None)
            row = [free] * size
            for b, box in enumerate(self.boxes):
                for j in box[i] or ():
                    row[j] |= 1 << b
            out.append(row)
        return out


def _positions(values: tuple[Any, ...]) -> dict[Any, frozenset[int]]:
    found: dict[Any, set[int]] = {}
    for j, v in enumerate(values):
        found.setdefault(value_key(v), set()).add(j)
    return {k: frozenset(js) for k, js in found.items()}


def count_combinations(cond: Conditions | None) -> int:
    """How many combinations :func:`combinations` yields, by arithmetic.

    The product of the axis lengths (the zip group counts as one axis of its
    rows) minus the combinations some ``exclude`` entry matches. Each entry is a
    box (a set of allowed values per axis); their union is counted by splitting
    on one axis at a time into classes of values that keep the same boxes alive,
    memoised on (axis, boxes alive). Time depends on the exclusions, never on the
    product.

    Raises:
        TooComplexToCount: more than :data:`MAX_COUNT_WORK` box visits (hostile
            exclusions); the spec checks turn it into a located refusal.
    """
    if cond is None:
        return 1
    grid = _Grid(cond)
    return math.prod(grid.sizes) - _Union(grid.sizes, grid.boxes).inside(
        0, frozenset(range(len(grid.boxes)))
    )


class _Union:
    """The union of a grid's boxes, per (dimension, boxes still possible) state.

    ``inside(axis, alive)`` counts the points of dimensions ``axis..`` that lie in
    some box of ``alive`` (memoised; each new state costs ``len(alive)`` of the
    work budget), ``child(axis, alive, j)`` is the state after fixing index ``j``.
    """

    def __init__(self, sizes: list[int], boxes: list[list[frozenset[int] | None]]) -> None:
        self.sizes = sizes
        self.boxes = boxes
        n = len(sizes)
        self.suffix = [1] * (n + 1)
        for i in range(n - 1, -1, -1):
            self.suffix[i] = self.suffix[i + 1] * sizes[i]
        self.last = [max((i for i, s in enumerate(b) if s is not None), default=-1) for b in boxes]
        self.memo: dict[tuple[int, frozenset[int]], int] = {}
        self.work = 0

    def inside(self, axis: int, alive: frozenset[int]) -> int:
        if not alive:
            return 0
        if any(self.last[b] < axis for b in alive):
            return self.suffix[axis]  # a box leaves every remaining axis free: all of it
        key = (axis, alive)
        if key in self.memo:
            return self.memo[key]
        self.work += len(alive)
        if self.work > MAX_COUNT_WORK:
            raise TooComplexToCount(f"more than {MAX_COUNT_WORK} box visits")
        free = frozenset(b for b in alive if self.boxes[b][axis] is None)
        classes: dict[frozenset[int], int] = {}
        mentioned: dict[int, set[int]] = {}
        for b in alive - free:
            for v in cast(frozenset[int], self.boxes[b][axis]):
                mentioned.setdefault(v, set()).add(b)
        for members in mentioned.values():
            sig = free | frozenset(members)
            classes[sig] = classes.get(sig, 0) + 1
        unmentioned = self.sizes[axis] - len(mentioned)
        if unmentioned:
            classes[free] = classes.get(free, 0) + unmentioned
        result = sum(c * self.inside(axis + 1, sig) for sig, c in classes.items())
        self.memo[key] = result
        return result

    def child(self, axis: int, alive: frozenset[int], j: int) -> frozenset[int]:
        return frozenset(b for b in alive if (s := self.boxes[b][axis]) is None or j in s)

    def outside(
        self, axis: int = 0, alive: frozenset[int] | None = None
    ) -> Iterator[tuple[int, ...]]:
        """Index tuples of dimensions ``axis..`` in no box, in grid order.

        Output-sensitive: a branch is entered only if it holds a point outside
        every box, so 2^40 points of which 2 survive cost two short walks.
        """
        if alive is None:
            alive = frozenset(range(len(self.boxes)))
        if axis == len(self.sizes):
            if not alive:
                yield ()
            return
        for j in range(self.sizes[axis]):
            sub = self.child(axis, alive, j)
            if self.inside(axis + 1, sub) < self.suffix[axis + 1]:
                for rest in self.outside(axis + 1, sub):
                    yield (j, *rest)


def membership(cond: Conditions | None) -> Callable[[Mapping[str, Any]], bool]:
    """A test of whether a combination is one of ``cond``'s (values compared by value_key).

    Built once, then each test costs a few lookups and bitmask ANDs: streaming a
    million combinations of one block against another's stays linear.
    """
    if cond is None:
        return lambda combo: not combo
    grid = _Grid(cond)
    axes = sorted(cond.cartesian)
    zipped = sorted(cond.zip)
    names = set(axes) | set(zipped)
    rows: dict[tuple[Any, ...], int] = {}
    for r, row in enumerate(zip(*(cond.zip[a] for a in zipped), strict=False)):
        rows.setdefault(tuple(value_key(v) for v in row), r)
    masks = grid.masks()
    everything = (1 << len(grid.boxes)) - 1

    def test(combo: Mapping[str, Any]) -> bool:
        if set(combo) != names:
            return False
        index = []
        for i, a in enumerate(axes):
            found = grid.where[i].get(value_key(combo[a]))
            if not found:
                return False
            index.append(min(found))
        if zipped:
            r = rows.get(tuple(value_key(combo[a]) for a in zipped))
            if r is None:
                return False
            index.append(r)
        alive = everything
        for i, j in enumerate(index):
            alive &= masks[i][j]
        return not alive

    return test


def contains(cond: Conditions | None, combo: Mapping[str, Any]) -> bool:
    """Whether ``combo`` is one of ``cond``'s combinations (one test: see :func:`membership`)."""
    return membership(cond)(combo)


__all__ = [
    "MAX_COUNT_WORK",
    "TooComplexToCount",
    "combinations",
    "contains",
    "count_combinations",
    "membership",
    "value_key",
]
