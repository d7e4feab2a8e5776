"""Trace files: CSV that loads anywhere (one header line, one row per control step)."""
import numpy as np


def write_csv(path, trace, columns):
    data = np.column_stack([trace[c] for c in columns])
    # 17 significant digits: a float64 survives the round trip bit for bit.
    np.savetxt(path, data, delimiter=",", header=",".join(columns), comments="", fmt="%.17g")


def read_csv(path):
    """A dict of column arrays; raises ValueError with the reason on a malformed file."""
    with open(path) as fh:
        header = fh.readline().strip()
    if not header:
        raise ValueError(f"{path}: empty file")
    names = [h.strip().strip('"') for h in header.split(",")]
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[0] == 0:
        raise ValueError(f"{path}: no data rows")
    if data.shape[1] != len(names):
        raise ValueError(f"{path}: {len(names)} header names but {data.shape[1]} columns")
    return {n: data[:, i] for i, n in enumerate(names)}
