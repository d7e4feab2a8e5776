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
    data = np.column_stack([trace[c] for c in columns]).astype(float)
    fh.write(",".join(columns) + "\n")
    c_csv = _c_csv()
    for i in range(0, len(data), CSV_CHUNK):
        chunk = data[i:i + CSV_CHUNK]
        fh.write(c_csv(chunk) if c_csv is not None else _repr_rows(chunk))


def _repr_rows(data):
    """The rows of a 2-D array as CSV text, each value Python's repr (the shortest text that
    reads back as the same float64, bit for bit): the bytes of the C formatter, which writes
    the files where its library is built."""
    return "".join(",".join(map(repr, row)) + "\n" for row in data.tolist())


# Rows formatted per call of the C formatter: about 2 MB of text for 10 columns.
CSV_CHUNK = 8192
CSV_WIDTH = 25  # bytes that always hold a value and its separator (master.h's FXM_CSV_WIDTH)
_C_CSV = []     # [the C formatter], or [None]: _repr_rows writes the files


def _c_csv():
    """The C master's fxm_csv (repr's bytes, from its shortest-digits formatter shortest.c,
    in a twentieth of repr's time) as a function of a 2-D array to its CSV rows, where its
    library is built here (an installed package's, or a checkout's up to date with its
    sources: none is built for a trace) and writes _repr_rows's bytes for a probe of awkward
    values; None otherwise."""
    if not _C_CSV:
        from fxsmc.engines import cmaster
        lib = cmaster.library_if_built()
        _C_CSV.append(None if lib is None else _c_formatter(lib))
    return _C_CSV[0]


def _c_formatter(lib):
    import ctypes

    def rows(data):
        data = np.ascontiguousarray(data, dtype=float)
        # not zeroed, and only the n bytes written copied out: at 0.04 us a value, the
        # buffer's handling would otherwise cost as much as the formatting
        buf = np.empty(data.size * CSV_WIDTH + 1, dtype=np.uint8)
        n = lib.fxm_csv(data.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), data.shape[0],
                        data.shape[1], buf.ctypes.data_as(ctypes.c_char_p), buf.size)
        if n < 0:
            raise RuntimeError("fxm_csv: the buffer is too small")
        return buf[:n].tobytes().decode("ascii")

    probe = np.array([[0.1, -0.0, 1e-5, 5e-324, 2.0 / 3.0, 1e16],
                      [1.5e300, np.nan, np.inf, -np.inf, -np.nan, 0.0001],
                      [123456789012345678.0, -1e-310, 1.0, 0.0, 1e22,
                       -2.2250738585072014e-308]])
    return rows if rows(probe) == _repr_rows(probe) else None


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
