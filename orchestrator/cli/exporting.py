"""Trial records out of the store: CSV / Parquet export and the ``trial show`` view.

Files are written to a temporary name, fsynced and renamed
(``orchestrator.store.durable_files``), so an interrupted export never leaves half a
file under the requested name.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from orchestrator.errors import GraspcampError
from orchestrator.store.durable_files import replacing
from orchestrator.store.sqlite import EXPORT_COLUMNS

_FLOAT_COLUMNS = (
    "prehensile_score", "quality_score", "peak_force_n", "lift_height_m", "duration_s",
    "slip_time_s", "grasped_weight_g",
)  # fmt: skip
_INT_COLUMNS = ("seed", "attempts")


def _csv_value(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    return value


def export_rows(rows: Sequence[Mapping[str, Any]], output: Path, fmt: str) -> None:
    """Write ``Store.trial_rows`` output as ``csv`` or ``parquet`` (columns ``EXPORT_COLUMNS``)."""
    output = Path(output)
    if not output.parent.is_dir():
        raise GraspcampError(f"cannot write {output}: {output.parent} is not a directory")
    if fmt not in ("csv", "parquet"):
        raise GraspcampError(f"unknown export format {fmt!r}", hint="use csv or parquet")
    with replacing(output) as tmp:
        if fmt == "csv":
            with open(tmp, "w", newline="", encoding="utf-8") as fh:
                writer = csv.DictWriter(fh, fieldnames=list(EXPORT_COLUMNS))
                writer.writeheader()
                for r in rows:
                    writer.writerow({c: _csv_value(r.get(c)) for c in EXPORT_COLUMNS})
        else:
            _write_parquet(rows, tmp)


def _write_parquet(rows: Sequence[Mapping[str, Any]], path: Path) -> None:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as e:  # pragma: no cover - pyarrow is a dependency
        raise GraspcampError("parquet export needs pyarrow", hint="pip install pyarrow") from e

    def kind(col: str) -> Any:
        if col in _FLOAT_COLUMNS:
            return pa.float64()
        if col in _INT_COLUMNS:
            return pa.int64()
        if col == "success":
            return pa.bool_()
        return pa.string()

    schema = pa.schema([(c, kind(c)) for c in EXPORT_COLUMNS])
    columns = {c: [r.get(c) for r in rows] for c in EXPORT_COLUMNS}
    pq.write_table(pa.table(columns, schema=schema), path)


def trial_report(row: Mapping[str, Any]) -> dict[str, Any]:
    """What ``graspcamp trial show`` prints: the record, and the MCAP log's summary."""
    record_keys = (
        "key", "campaign", "block", "policy", "policy_type", "trained_on", "object", "condition",
        "seed", "backend", "state", "attempts", "node", "wall_s", "success", "prehensile_score",
        "quality_score", "peak_force_n", "lift_height_m", "duration_s", "slip_time_s",
        "grasped_weight_g", "extras", "mcap_path", "error",
    )  # fmt: skip
    info: dict[str, Any] = {"record": {k: row.get(k) for k in record_keys}}
    path = row.get("mcap_path")
    if path:
        from workers.errors import WorkerError
        from workers.mcap_log import read_summary

        try:
            info["log"] = read_summary(path)
        except (WorkerError, OSError) as e:
            info["log_error"] = f"cannot read {path}: {e}"
    return info
