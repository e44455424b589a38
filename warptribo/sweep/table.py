"""The sweep table: one row per point, inputs beside summary values.

Columns, in order: ``point`` (index in the sweep), ``point_id``, ``status`` (``ok``,
``failed`` or ``pending``), ``error``, the varied parameters (their own names), then the
scalar summary values of each point in order of first appearance (one level of named
values flattened as ``name.key``; lists stay in the point's ``summary.json``). A summary
value whose name equals a varied parameter's is written as ``summary.NAME``.

The table is written atomically (temporary file + rename) as ``table.csv`` and, when
pyarrow can be imported, ``table.parquet``, so a reader (or a Ctrl-C) never sees half a
table.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path

BASE_COLUMNS = ("point", "point_id", "status", "error")


def _scalar(v) -> bool:
    return v is None or isinstance(v, (bool, int, float, str))


def flatten_summary(summary: dict) -> dict:
    """Scalar values of a summary, one level of named dicts flattened as ``name.key``."""
    out = {}
    for k, v in (summary or {}).items():
        if _scalar(v):
            out[k] = v
        elif isinstance(v, dict):
            for kk, vv in v.items():
                if _scalar(vv):
                    out[f"{k}.{kk}"] = vv
    return out


def build_rows(points, records: dict, parameter_names: list[str]) -> tuple[list[str], list[dict]]:
    """Columns and rows for every point of the sweep (``records``: point_id -> record)."""
    columns = list(BASE_COLUMNS) + [n for n in parameter_names if n not in BASE_COLUMNS]
    seen = set(columns)
    rows = []
    for p in points:
        rec = records.get(p.point_id) or {}
        row = {"point": p.index, "point_id": p.point_id, "status": rec.get("status", "pending"),
               "error": rec.get("error")}
        row.update(p.inputs)
        for k, v in flatten_summary(rec.get("summary") or {}).items():
            if k in ("status", "error", "traceback"):   # the record's own; tracebacks stay in summary.json
                continue
            key = f"summary.{k}" if k in p.inputs or k in BASE_COLUMNS else k
            row[key] = v
            if key not in seen:
                seen.add(key)
                columns.append(key)
        rows.append(row)
    return columns, rows


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return str(v)


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def write_csv(path, columns: list[str], rows: list[dict]) -> Path:
    path = Path(path)
    buf = io.StringIO()
    wr = csv.writer(buf, lineterminator="\n")
    wr.writerow(columns)
    for r in rows:
        wr.writerow([_cell(r.get(c)) for c in columns])
    _atomic_write_bytes(path, buf.getvalue().encode())
    return path


def _column_values(columns, rows):
    """Per column: a list of values with one type (numbers to float when mixed, others to str)."""
    out = {}
    for c in columns:
        vals = [r.get(c) for r in rows]
        present = [v for v in vals if v is not None]
        if c in ("point",):
            out[c] = vals
        elif present and all(isinstance(v, bool) for v in present):
            out[c] = vals
        elif present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
            if all(isinstance(v, int) for v in present):
                out[c] = vals
            else:
                out[c] = [None if v is None else float(v) for v in vals]
        else:
            out[c] = [None if v is None else (v if isinstance(v, str) else _cell(v)) for v in vals]
    return out


def write_parquet(path, columns: list[str], rows: list[dict]) -> Path | None:
    """Write the table as Parquet when pyarrow is available (else return None)."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return None
    path = Path(path)
    cols = _column_values(columns, rows)
    table = pa.table({c: pa.array(cols[c]) for c in columns})
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)
    return path


def write_table(out_dir, points, records: dict, parameter_names: list[str], parquet: bool = True) -> dict:
    """Write ``table.csv`` (and ``table.parquet``) into ``out_dir``; return the written paths."""
    out_dir = Path(out_dir)
    columns, rows = build_rows(points, records, parameter_names)
    paths = {"csv": write_csv(out_dir / "table.csv", columns, rows)}
    if parquet:
        pq = write_parquet(out_dir / "table.parquet", columns, rows)
        if pq is not None:
            paths["parquet"] = pq
    return paths


def read_csv(path) -> list[dict]:
    """Rows of a table.csv as dicts of strings (empty cells as None)."""
    with open(path, newline="") as fh:
        return [{k: (v if v != "" else None) for k, v in r.items()} for r in csv.DictReader(fh)]
