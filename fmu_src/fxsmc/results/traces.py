"""Trace files: CSV that loads anywhere (one header line, one row per control step); a name
ending in .gz is the same CSV gzip-compressed (the golden traces: every control step)."""
import gzip
import io

import numpy as np


def _open(path, mode):
    if str(path).endswith(".gz"):
        # No name and mtime=0 in the gzip header: the same trace gives the same bytes.
        raw = gzip.GzipFile("", mode[0] + "b", compresslevel=9, fileobj=open(path, mode[0] + "b"),
                            mtime=0)
        raw.myfileobj = raw.fileobj             # closed with the GzipFile
        return io.TextIOWrapper(raw, encoding="ascii", newline="\n")
    return open(path, mode)


def _savetxt(fh, trace, columns):
    data = np.column_stack([trace[c] for c in columns])
    # 17 significant digits: a float64 survives the round trip bit for bit.
    np.savetxt(fh, data, delimiter=",", header=",".join(columns), comments="", fmt="%.17g")


def write_csv(path, trace, columns):
    with _open(path, "w") as fh:
        _savetxt(fh, trace, columns)


def csv_text(trace, columns):
    """The CSV as text, for a file made in memory (a download)."""
    buf = io.StringIO()
    _savetxt(buf, trace, columns)
    return buf.getvalue()


def read_csv(path):
    """A dict of column arrays; raises ValueError with the reason on a malformed file."""
    try:
        with _open(path, "r") as fh:
            header = fh.readline().strip()
            if not header:
                raise ValueError(f"{path}: empty file")
            names = [h.strip().strip('"') for h in header.split(",")]
            data = np.loadtxt(fh, delimiter=",", ndmin=2)
    except (EOFError, gzip.BadGzipFile) as exc:
        raise ValueError(f"{path}: not a gzip-compressed CSV: {exc}") from None
    if data.shape[0] == 0:
        raise ValueError(f"{path}: no data rows")
    if data.shape[1] != len(names):
        raise ValueError(f"{path}: {len(names)} header names but {data.shape[1]} columns")
    return {n: data[:, i] for i, n in enumerate(names)}
