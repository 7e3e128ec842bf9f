#!/usr/bin/env python3
"""Read a foadrc sweep dataset as a data scientist would, and check every row against the CSV
table foadrc wrote beside it (`--table csv`).

Usage: read_dataset.py DATASET_DIR CSV_FILE
Reads DATASET_DIR/chunks (the Parquet parts) with pyarrow.dataset, else polars, else DuckDB,
whichever is installed; exits 3 with a message when none is. Checks: the schema's types (f64
floats, int64 counts, boolean certified, dictionary or string verdict/controller), the row count,
and every cell equal to the CSV's (floats exactly: the CSV holds shortest round-trip digits).
Prints the reader used and the number of rows checked.
"""
import csv
import math
import sys

INTS = {"index", "p", "q", "unstable_count_eig", "zero_roots"}
TEXTS = {"controller", "verdict"}
BOOLS = {"certified"}


def read_with_pyarrow(path):
    import pyarrow.dataset as ds

    table = ds.dataset(path, format="parquet").to_table()
    types = {f.name: str(f.type) for f in table.schema}
    return "pyarrow", types, table.to_pylist()


def read_with_polars(path):
    import polars as pl

    df = pl.read_parquet(path + "/*.parquet")
    types = {n: str(t) for n, t in zip(df.columns, df.dtypes)}
    return "polars", types, df.to_dicts()


def read_with_duckdb(path):
    import duckdb

    rel = duckdb.sql(f"SELECT * FROM read_parquet('{path}/*.parquet')")
    cols = rel.columns
    types = {c: str(t) for c, t in zip(cols, rel.types)}
    return "duckdb", types, [dict(zip(cols, row)) for row in rel.fetchall()]


def main():
    dataset, csv_path = sys.argv[1], sys.argv[2]
    parts = dataset + "/chunks"
    for reader in (read_with_pyarrow, read_with_polars, read_with_duckdb):
        try:
            name, types, rows = reader(parts)
            break
        except ImportError:
            continue
    else:
        print("none of pyarrow, polars, duckdb is installed", file=sys.stderr)
        sys.exit(3)
    rows.sort(key=lambda r: r["index"])
    with open(csv_path, newline="") as f:
        expected = list(csv.DictReader(f))
    assert len(rows) == len(expected), (len(rows), len(expected))
    for col, t in types.items():
        t = t.lower()
        if col in INTS:
            assert "int64" in t, (col, t)
        elif col in BOOLS:
            assert "bool" in t, (col, t)
        elif col in TEXTS:
            assert "dictionary" in t or "string" in t or "utf8" in t or "varchar" in t or "categorical" in t, (col, t)
        else:
            assert "double" in t or "float64" in t, (col, t)
    for got, want in zip(rows, expected):
        for col, cell in want.items():
            value = got[col]
            if cell == "":
                assert value is None or (col in TEXTS and value == ""), (col, cell, value)
            elif col in INTS:
                assert value == int(cell), (col, cell, value)
            elif col in BOOLS:
                assert value == (cell == "true"), (col, cell, value)
            elif col in TEXTS:
                assert value == cell, (col, cell, value)
            else:
                x = float(cell)
                assert value == x or (math.isnan(x) and math.isnan(value)), (col, cell, value)
    print(f"{name}: {len(rows)} rows, every cell equal to the CSV")


if __name__ == "__main__":
    main()
