"""What `simulate` writes, at a cost that stays below the run's: trace.csv formatted in C
(the C master's fxm_csv) with Python's repr of each value, the bytes of the fallback where its
library is not built, and plot.png drawn from each curve's
envelope (plots.envelope), which keeps every bucket's extremes."""
import io

import numpy as np
import pytest

from conftest import require_extras
from fxsmc import engines, scenarios
from fxsmc.results import plots, traces

pytestmark = pytest.mark.slow          # the C master's library is built


def repr_text(trace, columns):
    """The CSV as Python writes it: a header, each row's values as repr (the shortest text
    that reads back as the same double), "," between them."""
    rows = np.column_stack([trace[c] for c in columns]).tolist()
    return "".join(line + "\n" for line in [",".join(columns)] +
                   [",".join(map(repr, row)) for row in rows])


def test_the_c_csv_is_pythons_repr_byte_for_byte(monkeypatch, tmp_path):
    from fxsmc.fmi import master_library
    master_library.ensure()                 # built (a trace alone never builds it)...
    traces._C_CSV.clear()                   # ...and looked for again
    assert traces._c_csv() is not None, "the C formatter is in use where its library is built"
    for name in ("example1-case1", "example2-li", "example1-noisy"):
        trace = engines.run(scenarios.values(name, stop=2.0), "native")
        assert traces.csv_text(trace, list(trace)) == repr_text(trace, list(trace)), name
    rng = np.random.default_rng(7)
    odd = {"a": np.concatenate([rng.normal(size=5000) * 10.0 ** rng.integers(-320, 300, 5000),
                                [np.nan, -np.nan, np.inf, -np.inf, -0.0, 5e-324]]),
           "b": rng.uniform(-1, 1, 5006)}
    assert traces.csv_text(odd, ["a", "b"]) == repr_text(odd, ["a", "b"])
    # more rows than one C call formats, and the file reads back bit for bit
    long = {"time": np.arange(3 * traces.CSV_CHUNK + 5) * 1e-3,
            "x": rng.normal(size=3 * traces.CSV_CHUNK + 5)}
    text = traces.csv_text(long, ["time", "x"])
    assert text == repr_text(long, ["time", "x"])
    traces.write_csv(tmp_path / "t.csv.gz", long, ["time", "x"])
    back = traces.read_csv(tmp_path / "t.csv.gz")
    assert all(np.array_equal(back[c].view(np.uint64), long[c].view(np.uint64)) for c in long)
    # without the C library: Python writes the same bytes
    monkeypatch.setattr(traces, "_C_CSV", [None])
    assert traces.csv_text(long, ["time", "x"]) == text
    assert traces.csv_text(odd, ["a", "b"]) == repr_text(odd, ["a", "b"])
    # negative control: one ulp is a different text
    bumped = dict(long, x=np.nextafter(long["x"], np.inf))
    assert traces.csv_text(bumped, ["time", "x"]) != text


def test_a_c_formatter_with_other_bytes_is_not_used():
    """The probe: a library whose fxm_csv writes "%.17g" (the one before this formatter) is
    not used, and Python writes the files."""
    import ctypes

    class Old:
        @staticmethod
        def fxm_csv(data, n_rows, n_cols, buf, size):
            values = np.ctypeslib.as_array(data, shape=(n_rows * n_cols,))
            text = "".join("%.17g" % v + ("," if (i + 1) % n_cols else "\n")
                           for i, v in enumerate(values.tolist())).encode()
            ctypes.memmove(buf, text, len(text))
            return len(text)
    assert traces._c_formatter(Old()) is None
    from fxsmc.engines import cmaster
    from fxsmc.fmi import master_library
    assert traces._c_formatter(cmaster.library(master_library.ensure())) is not None


def test_a_long_runs_plot_keeps_each_curves_extremes(tmp_path, monkeypatch):
    require_extras("matplotlib")
    trace = engines.run(scenarios.values("example1-case1", stop=60.0), "native")
    trace["u"][31234] = 500.0                # one spike a plain stride would miss
    drawn, save = [], plots.save
    monkeypatch.setattr(plots, "save", lambda f, path, dpi=110: (drawn.append(f),
                                                                  save(f, path, dpi)))
    plots.trace_figure(tmp_path / "plot.png", trace, "t")
    lines = [line for ax in drawn[0].axes for line in ax.get_lines()]
    u = next(line for line in lines if line.get_label() == "u [N m]")
    assert len(u.get_ydata()) <= 2 * plots.PLOT_BUCKETS + 2 < len(trace["u"])
    assert u.get_ydata().max() == 500.0 and u.get_ydata().min() == trace["u"].min()
    assert (tmp_path / "plot.png").stat().st_size > 10_000
    assert trace["u"][::60].max() < 500.0     # the negative control: striding loses it
