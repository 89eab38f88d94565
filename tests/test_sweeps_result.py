"""Sweep results (sweeps/result.py): rows, columns, ranking, self-checks, and the CSV and
Parquet files read back by other tools."""

from __future__ import annotations

import csv
import io
import math
import sys

import numpy as np
import pytest

from pkmtorque.errors import MissingDependency, NameNotFound
from pkmtorque.sweeps import SweepResult

COLUMNS = (
    "design",
    "l1",
    "variant",
    "max_abs_minnorm",
    "max_abs_minmax",
    "sigma_min",
    "error",
    "error_type",
    "error_sample",
)


def row(k, l1, variant, mn, mm, err="", kind="", sample=None):
    return dict(zip(COLUMNS, (k, l1, variant, mn, mm, None if err else 0.5, err, kind, sample)))


@pytest.fixture
def res():
    rows = [
        row(0, 0.18, "a", 0.3, 0.2),
        row(1, 0.18, "b", None, None, "the path crosses, a, b", "SingularityError", 12),
        row(2, 0.2, "a", 0.35, 0.1 + 0.2),
        row(3, 0.2, "b", 0.2, 0.15),
    ]
    return SweepResult("t", "m", ("l1", "variant"), ("minnorm", "minmax"), COLUMNS, rows, total=5)


def test_counts_and_ranking(res):
    assert len(res) == 4 and not res.complete and res.best_method == "minmax"
    assert [r["design"] for r in res.failed] == [1]
    assert res.failures() == {"SingularityError": 1}
    assert [r["design"] for r in res.best()] == [3, 0, 2, 1]
    assert [r["design"] for r in res.best("minnorm", 2)] == [3, 0]
    with pytest.raises(NameNotFound):
        res.best("nonredundant")


def test_columns_as_arrays(res):
    mm = res.column("max_abs_minmax")
    assert mm.dtype == float and math.isnan(mm[1]) and mm[2] == 0.1 + 0.2
    assert list(res.column("variant")) == ["a", "b", "a", "b"]
    assert res.column("error_sample")[1] == 12
    with pytest.raises(NameNotFound) as info:
        res.column("max_abs")
    assert "max_abs_minmax" in info.value.valid


def test_check_finds_what_is_wrong(res):
    assert res.check() == []
    res.rows[0]["max_abs_minmax"] = 0.31  # above minnorm's 0.3: not a min-max optimum
    res.rows[1]["max_abs_minnorm"] = 1.0  # a failed design with a peak
    res.rows.append(res.rows[3])  # repeated
    problems = res.check()
    assert any("above max_abs_minnorm" in p for p in problems)
    assert any("failed but has a peak" in p for p in problems)
    assert any("design order" in p for p in problems)


def test_csv_round_trips_every_value(res):
    text = res.to_csv()
    back = list(csv.DictReader(io.StringIO(text)))
    assert list(back[0]) == list(COLUMNS)
    assert float(back[2]["max_abs_minmax"]) == 0.1 + 0.2  # full precision
    assert back[1]["max_abs_minmax"] == "" and back[1]["error"] == "the path crosses, a, b"
    assert back[1]["error_sample"] == "12" and back[0]["error_sample"] == ""


def test_parquet_is_typed_with_nulls(res):
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    table = pq.read_table(io.BytesIO(res.to_parquet()))
    assert table.column_names == list(COLUMNS)
    types = dict(zip(table.column_names, table.schema.types))
    assert types["design"] == pa.int64() and types["error_sample"] == pa.int64()
    assert types["l1"] == pa.float64() and types["variant"] == pa.string()
    assert types["max_abs_minmax"] == pa.float64() and types["error"] == pa.string()
    assert table.to_pylist() == res.rows


def test_parquet_without_pyarrow_says_how(res, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    with pytest.raises(MissingDependency, match="pip install pyarrow"):
        res.to_parquet()
    assert res.to_bytes(".csv") == res.to_csv()


def test_to_pandas(res, monkeypatch):
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(MissingDependency, match="pip install pandas"):
            res.to_pandas()
    else:
        df = res.to_pandas()
        assert list(df.columns) == list(COLUMNS) and np.isnan(df["max_abs_minmax"][1])
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(MissingDependency, match="result.rows"):
        res.to_pandas()


def test_to_dict_is_json_ready(res):
    import json

    d = json.loads(json.dumps(res.to_dict()))
    assert d["designs"] == 5 and d["finished"] == 4 and d["complete"] is False
    assert d["rows"][1]["error_type"] == "SingularityError" and d["columns"] == list(COLUMNS)
