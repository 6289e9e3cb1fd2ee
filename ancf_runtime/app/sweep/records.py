"""Case records (one JSON per finished case) and the sweep table assembled from them."""

from __future__ import annotations

import csv
import importlib.util
import io
import json
import os
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ... import __version__
from ..output import write_text
from .cases import CaseOutcome
from .collect import Collector, collect_from_folder
from .spec import Case, SweepSpec
from .values import toml_value


# ---------------------------------------------------------------------------- records and the table
def _record_path(out: Path, case: Case) -> Path:
    return out / "records" / f"{case.folder_name}.json"


def _read_record(out: Path, case: Case) -> dict[str, Any] | None:
    try:
        record = json.loads(_record_path(out, case).read_text())
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) and record.get("case_hash") == case.digest else None


def _save_record(out: Path, case: Case, record: dict[str, Any]) -> None:
    write_text(_record_path(out, case), json.dumps(record, indent=1, default=str) + "\n")


def done_record(
    out: Path, case: Case, collectors: tuple[Collector, ...], summary_only: bool
) -> dict[str, Any] | None:
    """The record of a case an earlier run finished, brought up to date; None: run it again."""
    record = _read_record(out, case)
    if record is None or record.get("status") not in ("ok", "failed"):
        return None
    folder = out / record["folder"] if record.get("folder") else None
    has_folder = folder is not None and (folder / "summary.json").is_file()
    if record.get("has_results") and not summary_only and not has_folder:
        return None  # the earlier run was --summary-only; this one wants the result folder
    scalars = record.setdefault("scalars", {})
    missing = [c for c in collectors if c.kind != "fixed" and c.name not in scalars]
    if missing and record["status"] == "ok":
        if not (has_folder and (folder / "result.npz").is_file()):
            return None
        scalars.update(collect_from_folder(missing, folder))
        _save_record(out, case, record)
    scalars.update({c.name: None for c in missing if c.name not in scalars})
    return record


def save_case(out: Path, case: Case, outcome: CaseOutcome) -> dict[str, Any]:
    """Write the case's result folder, then its record: a record means a complete case."""
    record = {
        "case": case.index,
        "case_hash": case.digest,
        "parameters": dict(case.parameters),
        "overrides": list(case.overrides),
        **outcome.record,
        "folder": None,
        "ancf_version": __version__,
    }
    if outcome.files:
        target = out / "cases" / case.folder_name
        staging = Path(tempfile.mkdtemp(prefix=f".{case.folder_name}.", dir=target.parent))
        for name, content in outcome.files.items():
            (staging / name).write_bytes(content)
        shutil.rmtree(target, ignore_errors=True)
        os.replace(staging, target)
        record["folder"] = f"cases/{case.folder_name}"
    _save_record(out, case, record)
    return record


def _cell(value: Any) -> Any:
    """A table cell: scalars as they are, arrays and tables as their TOML text."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return toml_value(value)


def table_rows(
    spec: SweepSpec, cases: list[Case], records: Mapping[str, dict[str, Any]]
) -> tuple[list[str], list[list[Any]]]:
    """Columns and rows of the tidy table: one row per case."""
    names = [c.name for c in spec.collectors if c.kind != "fixed"]
    columns = ["case", "case_hash", *spec.parameters, *names, "status", "message", "wall_time"]
    pending = {
        "status": "pending",
        "message": "not run (the sweep was interrupted, or its Dask worker was lost): rerun it",
    }
    rows = []
    for case in cases:
        record = records.get(case.digest, pending)
        scalars = record.get("scalars", {})
        rows.append(
            [
                case.index,
                case.digest,
                *(_cell(v) for _, v in case.parameters),
                *(scalars.get(n) for n in names),
                record["status"],
                record.get("message", ""),
                record.get("wall_time"),
            ]
        )
    return columns, rows


def write_table(out: Path, columns: list[str], rows: list[list[Any]]) -> list[Path]:
    """DIR/sweep.csv, and DIR/sweep.parquet when pyarrow is importable; both atomically."""
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(columns)
    writer.writerows([["" if v is None else v for v in row] for row in rows])
    write_text(out / "sweep.csv", text.getvalue())
    written = [out / "sweep.csv"]
    if importlib.util.find_spec("pyarrow") is not None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        arrays = {}
        for j, name in enumerate(columns):
            values = [row[j] for row in rows]
            if any(isinstance(v, float) for v in values) and all(
                v is None or (isinstance(v, int | float) and not isinstance(v, bool))
                for v in values
            ):
                values = [None if v is None else float(v) for v in values]
            try:
                arrays[name] = pa.array(values)
            except (pa.ArrowInvalid, pa.ArrowTypeError):  # mixed types: text
                arrays[name] = pa.array([None if v is None else str(v) for v in values])
        partial = out / ".sweep.parquet.partial"
        pq.write_table(pa.table(arrays), partial)
        os.replace(partial, out / "sweep.parquet")
        written.append(out / "sweep.parquet")
    return written
