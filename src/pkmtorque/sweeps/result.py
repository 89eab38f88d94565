"""The rows of a sweep, one per design, and the files they are written to.

A :class:`SweepResult` holds its rows as plain dicts (``result.rows``, in design order) with
the same columns each: ``design`` (its number), the parameter values, ``layout`` (with
layouts), ``max_abs_<method>`` per method [N·m or N], ``sigma_min`` (the smallest singular
value of ``j`` over the path or region), ``points``/``reachable``/``singular`` (grids), and
``error``, ``error_type``, ``error_sample`` (empty when the design worked). A value that is not
defined (a failed design, a method undefined on the path) is ``None``. Tables for other
tools: :meth:`~SweepResult.to_pandas` (if pandas is installed), :meth:`~SweepResult.column`
(numpy arrays), :meth:`~SweepResult.to_csv` and :meth:`~SweepResult.to_parquet` (pyarrow).
"""

from __future__ import annotations

import csv
import io
import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import MissingDependency, NameNotFound

__all__ = ["SweepResult", "OUTPUT_SUFFIXES", "INTEGER_COLUMNS"]

#: the file kinds a sweep writes, by suffix
OUTPUT_SUFFIXES = (".csv", ".parquet")
#: the columns that hold integers (or nothing) whatever the rows
INTEGER_COLUMNS = ("design", "error_sample", "points", "reachable", "singular")


@dataclass
class SweepResult:
    """The rows of a sweep (see the module docstring).

    Attributes:
        name: the sweep's name.
        mechanism: the mechanism's name.
        parameters: the swept parameters.
        methods: the distribution methods.
        columns: the columns of every row, in order.
        rows: one dict per finished design, in design order.
        total: the designs the sweep enumerates (``len(rows) < total`` when interrupted).
        info: JSON-ready description (designs, study, arguments, execution).
    """

    name: str
    mechanism: str
    parameters: tuple[str, ...]
    methods: tuple[str, ...]
    columns: tuple[str, ...]
    rows: list[dict[str, Any]] = field(default_factory=list)
    total: int = 0
    info: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.rows)

    @property
    def complete(self) -> bool:
        """Every design has its row (the sweep was not interrupted)."""
        return len(self.rows) == self.total

    @property
    def failed(self) -> list[dict[str, Any]]:
        """The rows of the designs that failed."""
        return [r for r in self.rows if r["error"]]

    def failures(self) -> dict[str, int]:
        """How many designs failed, per error type."""
        return dict(Counter(r["error_type"] for r in self.rows if r["error"]))

    @property
    def best_method(self) -> str:
        """The method designs are ranked by: ``minmax`` if run, else the first one."""
        return "minmax" if "minmax" in self.methods else self.methods[0]

    def column(self, name: str) -> np.ndarray:
        """One column over the rows: floats (NaN for ``None``) for numbers, else objects.

        Raises:
            NameNotFound: not a column.
        """
        if name not in self.columns:
            raise NameNotFound("column", name, self.columns, key="column")
        values = [r[name] for r in self.rows]
        numeric = all(
            v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) for v in values
        )
        if numeric:
            return np.array([np.nan if v is None else float(v) for v in values], dtype=float)
        return np.array(values, dtype=object)

    def best(self, method: str | None = None, count: int | None = None) -> list[dict[str, Any]]:
        """The rows sorted by ``max_abs_<method>`` (default minmax, or the first method),
        the smallest first; rows without a value last, in design order.

        Raises:
            NameNotFound: a method the sweep did not run.
        """
        method = method or self.best_method
        if method not in self.methods:
            raise NameNotFound("method", method, self.methods, key="method")
        col = f"max_abs_{method}"
        ranked = sorted(self.rows, key=lambda r: (r[col] is None, r[col] or 0.0, r["design"]))
        return ranked if count is None else ranked[:count]

    def check(self, rtol: float = 1e-9) -> list[str]:
        """Self-check: rows in design order with every column; a failed design has no peak;
        a finished one has its minmax peak, at most every other method's. Returns the
        problems found."""
        problems = []
        designs = [r.get("design") for r in self.rows]
        if designs != sorted(set(designs)) or any(not 0 <= k < self.total for k in designs):
            problems.append("rows not in design order, repeated or out of range")
        peaks = [f"max_abs_{m}" for m in self.methods]
        for r in self.rows:
            if tuple(r) != self.columns:
                problems.append(f"design {r.get('design')}: columns {tuple(r)}")
                continue
            if r["error"]:
                if any(r[p] is not None for p in peaks):
                    problems.append(f"design {r['design']} failed but has a peak")
                continue
            mm = r.get("max_abs_minmax")
            if "minmax" in self.methods and (mm is None or not math.isfinite(mm)):
                problems.append(f"design {r['design']}: no minmax peak")
            elif mm is not None:
                for p in peaks:
                    if r[p] is not None and mm > r[p] * (1 + rtol) + 1e-300:
                        problems.append(f"design {r['design']}: minmax {mm!r} above {p} {r[p]!r}")
        return problems

    # ---------------------------------------------------------------- output
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the sweep's description and its rows."""
        return {
            "name": self.name,
            "mechanism": self.mechanism,
            "parameters": list(self.parameters),
            "methods": list(self.methods),
            "designs": self.total,
            "finished": len(self.rows),
            "complete": self.complete,
            "failures": self.failures(),
            **self.info,
            "columns": list(self.columns),
            "rows": [dict(r) for r in self.rows],
        }

    def to_pandas(self):
        """The rows as a ``pandas.DataFrame`` (``None`` -> NaN in numeric columns).

        Raises:
            MissingDependency: pandas is not installed.
        """
        try:
            import pandas as pd
        except ImportError:
            raise MissingDependency(
                "SweepResult.to_pandas needs pandas: pip install pandas (or use "
                "result.rows, result.column(name))"
            ) from None
        return pd.DataFrame(self.rows, columns=list(self.columns))

    def to_csv(self) -> str:
        """The rows as CSV text: a header of the columns, numbers at full precision
        (``repr``), an empty cell for ``None``."""
        buf = io.StringIO()
        out = csv.writer(buf, lineterminator="\n")
        out.writerow(self.columns)
        for r in self.rows:
            out.writerow(["" if r[c] is None else _cell(r[c]) for c in self.columns])
        return buf.getvalue()

    def to_parquet(self) -> bytes:
        """The rows as a Parquet file's bytes (typed columns, nulls for ``None``).

        Raises:
            MissingDependency: pyarrow is not installed.
        """
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise MissingDependency(
                "writing Parquet needs pyarrow: pip install pyarrow (or pkmtorque[parquet]); "
                "or write CSV (.csv)"
            ) from None
        arrays = {}
        for c in self.columns:
            values = [r[c] for r in self.rows]
            kind = pa.int64() if c in INTEGER_COLUMNS else _arrow_type(pa, values)
            if kind == pa.string():
                values = [None if v is None else str(v) for v in values]
            arrays[c] = pa.array(values, type=kind)
        buf = io.BytesIO()
        table = pa.table(arrays)
        table = table.replace_schema_metadata({"pkmtorque.sweep": self.name})
        pq.write_table(table, buf)
        return buf.getvalue()

    def to_bytes(self, suffix: str) -> bytes | str:
        """The file of a suffix in :data:`OUTPUT_SUFFIXES` (``.csv`` text or Parquet)."""
        if suffix == ".parquet":
            return self.to_parquet()
        if suffix == ".csv":
            return self.to_csv()
        raise NameNotFound("output suffix", suffix, OUTPUT_SUFFIXES, key="out")


def _cell(v: Any) -> str:
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _arrow_type(pa, values: list[Any]):
    """One Arrow type for a column: int64, float64, bool or string (nulls allowed)."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return pa.bool_()
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return pa.int64()
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return pa.float64()
    return pa.string()
