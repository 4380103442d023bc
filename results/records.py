"""Typed trial records, parsed and validated from store rows.

A ``TrialRecord`` carries the export columns every owner agreed on (key,
campaign, block, policy, trained_on, object, condition, seed, state, attempts,
outcome fields, extras, error). The field parsers here are shared with
``results.csv_import``, which reads the same records from a CSV a lab recorded.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from results.errors import ResultsError, did_you_mean

#: The columns of a trial record, in order: ``TrialRecord.to_row`` writes them and the orchestrator's
#: store exports its trials with them, so an exported CSV reads back as records column for column.
EXPORT_COLUMNS = (
    "key",
    "campaign",
    "block",
    "policy",
    "trained_on",
    "object",
    "condition",
    "seed",
    "state",
    "attempts",
    "success",
    "prehensile_score",
    "quality_score",
    "peak_force_n",
    "lift_height_m",
    "duration_s",
    "slip_time_s",
    "grasped_weight_g",
    "extras",
    "error",
)

#: Trial states a record may have (the store's too); only ``done`` trials count, ``errored`` ones apart.
STATES = ("pending", "running", "done", "errored", "cancelled")
FINISHED_STATES = ("done", "errored")
SCORE_RANGE = (0.0, 4.0)
NO_CONDITION = "-"
_TRUE = {"1", "true"}
_FALSE = {"0", "false"}


@dataclass(frozen=True, slots=True)
class TrialRecord:
    """One trial as ``results`` sees it.

    ``success`` is None only for trials that did not finish (errored, pending, ...).
    Scores are on seed 000's 0-4 scales and may be fractional (averaged ratings).
    ``condition`` is the label ``approach=D1,noise=0`` (``"-"`` for none, as ``graspcamp
    expand`` prints it); ``block`` and ``trained_on`` are None when there is none (an
    imported trial's ``""`` block reads as None).
    """

    key: str
    policy: str
    object: str
    campaign: str = ""
    block: str | None = None
    trained_on: str | None = None
    condition: str = NO_CONDITION
    seed: int | None = None
    state: str = "done"
    attempts: int = 1
    success: bool | None = None
    prehensile_score: float | None = None
    quality_score: float | None = None
    peak_force_n: float | None = None
    lift_height_m: float | None = None
    duration_s: float | None = None
    slip_time_s: float | None = None
    grasped_weight_g: float | None = None
    extras: Mapping[str, Any] = field(default_factory=dict)
    error: str | None = None

    @property
    def trial(self) -> int | None:
        """The trial index within its cell, when the record carries one (CSV ``trial`` column)."""
        value = self.extras.get("trial")
        return value if isinstance(value, int) and not isinstance(value, bool) else None

    def value(self, name: str) -> Any:
        """The value of a grouping field (``policy``, ``trained_on``, ``object``, ``condition``, ``block``)."""
        return getattr(self, name)

    def to_row(self, campaign: str | None = None) -> dict[str, Any]:
        """The export columns of this record (``extras`` as JSON text), e.g. for ``Store.import_trials``."""
        row: dict[str, Any] = {name: getattr(self, name) for name in EXPORT_COLUMNS}
        row["campaign"] = self.campaign if campaign is None else campaign
        row["success"] = None if self.success is None else int(self.success)
        row["extras"] = json.dumps(dict(self.extras), sort_keys=True) if self.extras else None
        return row


class FieldError(ValueError):
    """A value that does not parse; the caller adds where it is (a trial key, a CSV cell)."""


def text_value(raw: object) -> str | None:
    if raw is None:
        return None
    text = str(raw).strip()
    return text or None


def condition_label(label: str | None) -> str:
    # "-" is how TrialSpec.condition_label, the store and `graspcamp expand` say "no condition".
    return label or NO_CONDITION


def _parse_bool(raw: object) -> bool | None:
    if isinstance(raw, bool):
        return raw
    if isinstance(raw, int) and raw in (0, 1):
        return bool(raw)
    text = text_value(raw)
    if text is None:
        return None
    low = text.lower()
    if low in _TRUE:
        return True
    if low in _FALSE:
        return False
    raise FieldError(f"{text!r} is not 0, 1, true or false")


def _parse_float(
    raw: object, *, low: float | None = None, high: float | None = None
) -> float | None:
    if isinstance(raw, bool):
        raise FieldError(f"{raw!r} is not a number")
    if raw is None:
        return None
    if isinstance(raw, int | float):
        value = float(raw)
    else:
        text = text_value(raw)
        if text is None:
            return None
        try:
            value = float(text)
        except ValueError as e:
            raise FieldError(f"{text!r} is not a number") from e
    if not math.isfinite(value):
        raise FieldError(f"{value!r} is not a finite number")
    if low is not None and high is not None and not low <= value <= high:
        raise FieldError(f"{value:g} is outside {low:g}..{high:g}")
    if low is not None and value < low:
        raise FieldError(f"{value:g} is below {low:g}")
    return value


def _parse_score(raw: object) -> float | None:
    return _parse_float(raw, low=SCORE_RANGE[0], high=SCORE_RANGE[1])


def _parse_nonnegative(raw: object) -> float | None:
    return _parse_float(raw, low=0.0)


def parse_int(raw: object, *, low: int | None = None) -> int | None:
    if isinstance(raw, bool):
        raise FieldError(f"{raw!r} is not an integer")
    if raw is None or isinstance(raw, int):
        value = raw
    else:
        text = text_value(raw)
        if text is None:
            return None
        try:
            value = int(text)
        except ValueError:
            # Spreadsheets write integers as "3.0"; accept those, refuse "3.5".
            number = _parse_float(text)
            if number is None or not number.is_integer():
                raise FieldError(f"{text!r} is not an integer") from None
            value = int(number)
    if value is not None and low is not None and value < low:
        raise FieldError(f"{value} is below {low}")
    return value


def _parse_extras(raw: object) -> dict[str, Any]:
    if raw is None:
        return {}
    if isinstance(raw, Mapping):
        return dict(raw)
    text = text_value(raw)
    if text is None:
        return {}
    try:
        value = json.loads(text)
    except json.JSONDecodeError as e:
        raise FieldError(f"not valid JSON ({e.msg} at char {e.pos})") from e
    if not isinstance(value, dict):
        raise FieldError("must be a JSON object")
    return value


def _parse_state(raw: object) -> str:
    text = text_value(raw) or "done"
    if text not in STATES:
        hint = did_you_mean(text, STATES)
        hint = f" ({hint})" if hint else ""
        raise FieldError(f"unknown state {text!r}{hint}; one of {', '.join(STATES)}")
    return text


FIELD_PARSERS: dict[str, Any] = {
    "seed": parse_int,
    "attempts": lambda v: parse_int(v, low=0),
    "success": _parse_bool,
    "prehensile_score": _parse_score,
    "quality_score": _parse_score,
    "peak_force_n": _parse_nonnegative,
    "lift_height_m": _parse_float,
    "duration_s": _parse_nonnegative,
    "slip_time_s": _parse_nonnegative,
    "grasped_weight_g": _parse_nonnegative,
    "extras": _parse_extras,
    "state": _parse_state,
}


def check_finished(values: dict[str, Any]) -> None:
    if values["state"] == "done" and values.get("success") is None:
        raise FieldError("a done trial needs a success value (0, 1, true or false)")


def record_from_row(row: Mapping[str, Any], *, where: str = "row") -> TrialRecord:
    """A record from a mapping with (some of) the export columns, e.g. one of ``Store.trial_rows``.

    Raises:
        ResultsError: naming ``where`` and the column when a value is missing or malformed.
    """
    values: dict[str, Any] = {}
    for name in ("key", "policy", "object"):
        text = text_value(row.get(name))
        if text is None:
            raise ResultsError(f"{where}: column {name!r} is empty")
        values[name] = text
    for name in ("campaign", "block", "trained_on", "condition", "error"):
        values[name] = text_value(row.get(name))
    values["campaign"] = values["campaign"] or ""
    values["condition"] = condition_label(values["condition"])
    for name, parse in FIELD_PARSERS.items():
        try:
            parsed = parse(row.get(name))
        except FieldError as e:
            raise ResultsError(f"{where}: column {name!r}: {e}") from e
        if parsed is not None:
            values[name] = parsed
    try:
        check_finished(values)
    except FieldError as e:
        raise ResultsError(f"{where}: column 'success': {e}") from e
    return TrialRecord(**values)


def records_from_rows(rows: Iterable[Mapping[str, Any]]) -> list[TrialRecord]:
    """Records from store rows (``Store.trial_rows``); an error names the trial key."""
    out = []
    for i, row in enumerate(rows):
        out.append(record_from_row(row, where=f"trial {row.get('key') or f'#{i}'}"))
    return out


def number_trials(records: Iterable[TrialRecord]) -> list[TrialRecord]:
    """Give each record without a trial index its position within its cell.

    For records in expansion order (``Store.trial_rows`` returns them so), the position
    within (block, policy, trained_on, object, condition) is the trial index the
    expansion gave; McNemar pairs by it when the policies' seeds differ.
    """
    seen: dict[tuple[str | None, ...], int] = {}
    out = []
    for r in records:
        cell = (r.block, r.policy, r.trained_on, r.object, r.condition)
        position = seen.get(cell, 0)
        seen[cell] = position + 1
        if r.trial is None:
            r = replace(r, extras={**r.extras, "trial": position})
        out.append(r)
    return out
