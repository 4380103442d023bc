"""Trial records from a CSV file a lab recorded, all or nothing.

A CSV with one bad cell raises a ``CsvImportError`` naming the file, line, row and
column, and yields no records. ``import_digest`` identifies an import of a file into a
campaign, so the store can refuse the same file twice.
"""

from __future__ import annotations

import csv
import hashlib
import io
from typing import Any

from results.errors import ResultsError, did_you_mean
from results.records import (
    FIELD_PARSERS,
    FieldError,
    TrialRecord,
    check_finished,
    condition_label,
    parse_int,
    text_value,
)

CSV_REQUIRED = ("policy", "object", "success")
# An export of a campaign that stopped half-way re-imports; only "running" makes no sense in a file.
IMPORTABLE_STATES = ("done", "errored", "cancelled", "pending")

CSV_OPTIONAL = (
    "trial",
    "condition",
    "trained_on",
    "block",
    "seed",
    "prehensile_score",
    "quality_score",
    "peak_force_n",
    "grasped_weight_g",
)
# Columns of `graspcamp results export` that the import also understands, so export -> import
# round-trips. `campaign` is dropped: the rows belong to the campaign named on the command line.
CSV_ROUND_TRIP = (
    "key",
    "campaign",
    "state",
    "attempts",
    "lift_height_m",
    "duration_s",
    "slip_time_s",
    "extras",
    "error",
)
CSV_KNOWN = CSV_REQUIRED + CSV_OPTIONAL + CSV_ROUND_TRIP

# An import stops collecting errors after this many: the first ones are what a user fixes first.
_MAX_ERRORS = 50


class CsvImportError(ResultsError):
    """A CSV that cannot be imported; ``errors`` lists every located problem found (first first)."""

    def __init__(self, errors: list[str], *, truncated: bool = False) -> None:
        more = len(errors) - 1
        hint = "nothing was imported"
        if more:
            hint = f"{more}{'+' if truncated else ''} more error{'s' if more > 1 else ''}; {hint}"
        super().__init__(errors[0], hint=hint)
        self.errors = errors


def normalized_csvtext_value(data: bytes | str) -> str:
    """The CSV's text with BOM and line-ending differences removed (what the digest covers)."""
    if isinstance(data, bytes):
        try:
            data = data.decode("utf-8-sig")
        except UnicodeDecodeError as e:
            raise ResultsError(
                f"not UTF-8 text (byte {e.start})", hint="save the CSV as UTF-8"
            ) from e
    data = data.removeprefix("\ufeff")
    return data.replace("\r\n", "\n").replace("\r", "\n").rstrip("\n") + "\n"


def csv_digest(data: bytes | str) -> str:
    """A content digest of a CSV file: the same file, re-saved with other line endings, has the same one."""
    return hashlib.sha256(normalized_csvtext_value(data).encode("utf-8")).hexdigest()


def import_digest(data: bytes | str, campaign: str) -> str:
    """The digest of importing this CSV into ``campaign``: the store refuses it a second time.

    Scoped by campaign, so the same file may go into two campaigns but never twice into one.
    """
    return hashlib.sha256(f"{campaign}\n{csv_digest(data)}".encode()).hexdigest()


def _check_header(header: list[str], where: str) -> list[str]:
    errors = []
    names = [name.strip() for name in header]
    seen: set[str] = set()
    for col, name in enumerate(names, start=1):
        if not name:
            errors.append(f"{where}: column {col} has no name")
        elif name in seen:
            errors.append(f"{where}: column {name!r} appears twice")
        seen.add(name)
    for name in CSV_REQUIRED:
        if name in seen:
            continue
        unknown = [n for n in names if n not in CSV_KNOWN]
        hint = did_you_mean(name, unknown, ignore_case=True)
        hint = f" ({hint})" if hint else ""
        errors.append(
            f"{where}: missing required column {name!r}{hint}; required: {', '.join(CSV_REQUIRED)}"
        )
    return errors


def parse_csv(data: bytes | str, *, source: str = "<csv>", campaign: str = "") -> list[TrialRecord]:
    """Parse a CSV of trials into records, all or nothing (see ``parse_csv_located``)."""
    return [record for _, record in parse_csv_located(data, source=source, campaign=campaign)]


def parse_csv_located(
    data: bytes | str, *, source: str = "<csv>", campaign: str = ""
) -> list[tuple[str, TrialRecord]]:
    """Parse a CSV of trials into (``source:line (row N)``, record) pairs, all or nothing.

    Required columns: ``policy``, ``object``, ``success`` (0/1/true/false). Optional:
    ``trial``, ``condition``, ``trained_on``, ``block``, ``seed``, ``prehensile_score`` and
    ``quality_score`` (0-4, fractions allowed), ``peak_force_n``, ``grasped_weight_g``, and
    the other columns of ``graspcamp results export`` (so an export re-imports). Every
    other column is kept, as text, in ``extras``. Rows without a ``key`` get one derived
    from ``import_digest(data, campaign)`` and the row number.

    Args:
        data: the file's bytes (UTF-8, BOM allowed) or text.
        source: the file name used in error messages.
        campaign: the campaign the records are imported into.

    Raises:
        CsvImportError: ``source:line (row N), column C: problem`` for every bad cell found.
    """
    text = normalized_csvtext_value(data)
    digest = import_digest(text, campaign)
    reader = csv.reader(io.StringIO(text), strict=True)
    header: list[str] = []
    try:
        while not any(cell.strip() for cell in header):
            header = next(reader)
    except StopIteration:
        raise CsvImportError([f"{source}: the file is empty"]) from None
    except csv.Error as e:
        raise CsvImportError([f"{source}:{reader.line_num}: {e}"]) from e
    header_line = reader.line_num
    errors = _check_header(header, f"{source}:{header_line}")
    if errors:
        raise CsvImportError(errors)
    names = [name.strip() for name in header]
    records: list[tuple[str, TrialRecord]] = []
    keys: dict[str, int] = {}
    row_number = 0
    while len(errors) < _MAX_ERRORS:
        start = reader.line_num + 1
        try:
            cells = next(reader)
        except StopIteration:
            break
        except csv.Error as e:
            errors.append(f"{source}:{start}: {e}")
            break
        if not any(cell.strip() for cell in cells):
            continue  # blank lines between rows are not rows
        row_number += 1
        where = f"{source}:{start} (row {row_number})"
        if len(cells) != len(names):
            errors.append(f"{where}: {len(cells)} fields, the header has {len(names)}")
            continue
        row = dict(zip(names, cells, strict=True))
        try:
            record = _record_from_csv_row(row, where, digest, row_number, campaign)
        except _LocatedError as e:
            errors.append(str(e))
            continue
        if record.key in keys:
            errors.append(
                f"{where}, column 'key': {record.key!r} already used by row {keys[record.key]}"
            )
            continue
        keys[record.key] = row_number
        records.append((where, record))
    if errors:
        raise CsvImportError(errors, truncated=len(errors) >= _MAX_ERRORS)
    if not records:
        raise CsvImportError([f"{source}: no trial rows after the header"])
    return records


class _LocatedError(ValueError):
    pass


def _record_from_csv_row(
    row: dict[str, str], where: str, digest: str, row_number: int, campaign: str
) -> TrialRecord:
    values: dict[str, Any] = {"campaign": campaign}
    extras: dict[str, Any] = {}
    for name in ("policy", "object"):
        text = text_value(row[name])
        if text is None:
            raise _LocatedError(f"{where}, column {name!r}: empty; every row needs a {name}")
        values[name] = text
    for name in ("block", "trained_on", "condition", "error"):
        values[name] = text_value(row.get(name))
    values["condition"] = condition_label(values["condition"])
    values["key"] = text_value(row.get("key")) or f"csv-{digest[:16]}-{row_number:06d}"
    parsers: dict[str, Any] = dict(FIELD_PARSERS)
    parsers["trial"] = lambda v: parse_int(v, low=0)
    for name, parse in parsers.items():
        if name not in row:
            continue
        try:
            parsed = parse(row[name])
        except FieldError as e:
            raise _LocatedError(f"{where}, column {name!r}: {e}") from e
        if name == "extras":
            extras.update(parsed)
        elif name == "trial":
            if parsed is not None:
                extras["trial"] = parsed
        elif parsed is not None:
            values[name] = parsed
    values.setdefault("state", "done")
    if values["state"] not in IMPORTABLE_STATES:
        raise _LocatedError(
            f"{where}, column 'state': a {values['state']!r} trial cannot be imported; "
            f"states: {', '.join(IMPORTABLE_STATES)} (export after the campaign stopped)"
        )
    try:
        check_finished(values)
    except FieldError as e:
        raise _LocatedError(f"{where}, column 'success': {e}") from e
    for name, cell in row.items():
        if name not in CSV_KNOWN and cell.strip():
            extras[name] = cell.strip()
    values["extras"] = extras
    return TrialRecord(**values)
