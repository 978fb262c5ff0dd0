#!/usr/bin/env python3
"""Reads a Parquet file with pyarrow (an independent reader of our own writer,
crates/telemetry/src/parquet.rs; issue 21 item 4) and prints what it found as JSON:
row and row-group counts (each row group read on its own, as a streaming reader does),
`created_by`, the footer's key/value metadata, and per column the Parquet physical type,
the Arrow type and nullability, and its values - floating-point and integer columns as the
hex of their little-endian bytes (bit for bit, NaN payloads and negative zero included),
booleans as a list. Used by `pyarrow_reads_our_parquet_bit_for_bit` in
crates/telemetry/tests/files.rs; run with the python of scripts/install-pyarrow.sh."""
import json
import sys

import pyarrow as pa
import pyarrow.parquet as pq


def values_hex(arr, typ):
    """The hex of a fixed-width array's values (little-endian bytes as stored)."""
    width = typ.bit_width // 8
    buf = arr.buffers()[1]
    data = b"" if buf is None else buf.to_pybytes()
    return data[arr.offset * width:(arr.offset + len(arr)) * width].hex()


def main(path):
    pf = pq.ParquetFile(path)
    md = pf.metadata
    groups = [pf.read_row_group(i) for i in range(md.num_row_groups)]
    table = pq.read_table(path)
    out = {
        "num_rows": md.num_rows,
        "num_row_groups": md.num_row_groups,
        "row_group_rows": [g.num_rows for g in groups],
        "created_by": md.created_by,
        "metadata": {k.decode(): v.decode() for k, v in (md.metadata or {}).items()},
        "columns": {},
        "order": table.column_names,
    }
    for i, field in enumerate(table.schema):
        # every row group's pieces, in order, against the whole-file read
        pieces = [c for g in groups for c in g.column(i).chunks]
        whole = table.column(i).chunks
        arr = pa.concat_arrays(pieces) if pieces else pa.array([], type=field.type)
        arr_whole = pa.concat_arrays(whole) if whole else pa.array([], type=field.type)
        col = {
            "physical_type": pf.schema.column(i).physical_type,
            "arrow_type": str(field.type),
            "nullable": field.nullable,
            "null_count": arr.null_count,
        }
        if pa.types.is_boolean(field.type):
            col["values"] = arr.to_pylist()
            col["same_as_whole_read"] = col["values"] == arr_whole.to_pylist()
        else:
            # the bytes, not `equals` (NaN != NaN)
            col["hex"] = values_hex(arr, field.type)
            col["same_as_whole_read"] = col["hex"] == values_hex(arr_whole, field.type)
        out["columns"][field.name] = col
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])
