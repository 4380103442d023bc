"""Rules on a block's ``conditions``: axes, values, exclusions, and how many combinations.

Split from ``orchestrator.campaign.checks`` (which calls :func:`check_conditions`
for every block). The number of combinations is counted by arithmetic
(``orchestrator.campaign.conditions``) and refused over :data:`MAX_COMBINATIONS`
before anything is built; exclusions too tangled to count are refused too.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from pydantic import ValidationError

from orchestrator.campaign.conditions import TooComplexToCount, count_combinations, value_key
from orchestrator.campaign.errors import SpecIssue, issue, unknown
from orchestrator.campaign.models import Conditions, Randomization, Sim
from orchestrator.campaign.validation import describe_error
from orchestrator.errors import did_you_mean

MAX_COMBINATIONS = 1_000_000
"""Condition combinations of one block; counted by arithmetic, so refusing costs nothing."""
MAX_AXES = 64
"""Cartesian axes of one block (each a level of the count's and the expansion's walk)."""


def check_conditions(cond: Conditions, base: tuple[str | int, ...]) -> list[SpecIssue]:
    """Every problem of one block's ``conditions`` at field path ``base``; counts, never builds."""
    out: list[SpecIssue] = []
    if not cond.cartesian and not cond.zip:
        return [
            issue(
                base,
                "conditions need at least one axis",
                "add 'cartesian: {axis: [values]}' or 'zip: {...}'",
            )
        ]
    axes: dict[str, tuple[Any, ...]] = {}
    for group in ("cartesian", "zip"):
        for axis, values in getattr(cond, group).items():
            if axis in axes:
                out.append(
                    issue(
                        (*base, group, axis),
                        f"axis {axis!r} is in cartesian and zip",
                        "an axis belongs to one group",
                        at_key=True,
                    )
                )
            axes[axis] = values
            out += listed_twice((*base, group, axis), values)
            for section, model in (("randomization", Randomization), ("sim", Sim)):
                if axis in model.model_fields:
                    out += _setting_values(section, axis, values, (*base, group, axis))
    lengths = {a: len(v) for a, v in cond.zip.items()}
    if len(set(lengths.values())) > 1:
        first = min(lengths)
        for axis, n in lengths.items():
            if n != lengths[first]:
                out.append(
                    issue(
                        (*base, "zip", axis),
                        f"has {n} values but {first!r} has {lengths[first]}",
                        "zip axes walk together: equal lengths",
                    )
                )
    known = {axis: {value_key(v) for v in values} for axis, values in axes.items()}
    for k, ex in enumerate(cond.exclude):
        for axis, value in ex.items():
            path = (*base, "exclude", k, axis)
            if axis not in axes:
                out.append(unknown(path, "axis", axis, axes, at_key=True))
            elif value_key(value) not in known[axis]:
                out.append(
                    issue(
                        path,
                        f"{value!r} is not a value of axis {axis!r}",
                        did_you_mean(str(value), [str(v) for v in axes[axis]]),
                    )
                )
    if len(cond.cartesian) + bool(cond.zip) > MAX_AXES:
        out.append(
            issue(
                (*base, "cartesian"),
                f"has {len(axes)} axes (limit {MAX_AXES} cartesian axes and a zip group)",
                "fewer axes; walk related settings together in a zip group",
            )
        )
    if out:
        return out
    try:
        n = count_combinations(cond)
    except TooComplexToCount:
        return [
            issue(
                (*base, "exclude"),
                f"{len(cond.exclude)} exclude entries overlap in too many ways to count",
                "exclude fewer, broader combinations (or split the block)",
            )
        ]
    if not n:
        out.append(
            issue((*base, "exclude"), "excludes every combination", "remove an exclude entry")
        )
    elif n > MAX_COMBINATIONS:
        sizes = " x ".join(str(len(v)) for _, v in sorted(cond.cartesian.items()))
        out.append(
            issue(
                base,
                f"has {n} condition combinations ({sizes or 'zip'}; limit {MAX_COMBINATIONS})",
                "fewer axes or values, or a zip group instead of a cartesian product",
            )
        )
    return out


def listed_twice(path: tuple[str | int, ...], values: Sequence[Any]) -> list[SpecIssue]:
    """An issue for each value listed again (equal as :func:`value_key` compares)."""
    seen: set[Any] = set()
    out = []
    for i, v in enumerate(values):
        key = value_key(v)
        if key in seen:
            out.append(issue((*path, i), f"{v!r} is listed twice"))
        seen.add(key)
    return out


def _setting_values(
    section: str, axis: str, values: Sequence[Any], path: tuple[str | int, ...]
) -> list[SpecIssue]:
    """Values of an axis that sets ``randomization.<axis>`` or ``sim.<axis>`` per trial."""
    model = Randomization if section == "randomization" else Sim
    out = []
    for j, value in enumerate(values):
        try:
            model.model_validate({axis: value})
        except ValidationError as e:
            message, hint = describe_error(e.errors(include_url=False)[0], (axis,))
            out.append(issue((*path, j), f"as {section}.{axis}: {message}", hint))
    return out


__all__ = ["MAX_AXES", "MAX_COMBINATIONS", "check_conditions", "listed_twice"]
