"""The C master's shortest-digits formatter (fmu_src/master/shortest.c, Schubfach), which
writes every trace CSV: its text is Python's repr(float) for every double tried: 10^6 random
bit patterns (every exponent, both signs), every power of two and its two neighbours (the
asymmetric intervals), subnormals, integers to 2^53 and beyond, the classic hard cases; with
and without unsigned __int128, and on the cross-compiled platforms under qemu and wine. Its
power-of-ten table is its generator's output."""
import ctypes
import importlib.util
import subprocess

import numpy as np
import pytest

from conftest import require_tool
from test_platforms import NO_PYTHON_ENV, platform_marks, runner, wine_ready  # noqa: F401
from fxsmc import resources
from fxsmc.fmi import master_library, platforms
from fxsmc.fmi.shared_library import SharedLibrary

MASTER = resources.source(master_library.MASTER)
HARD = [0.1, 0.2, 0.3, 1 / 3, 2 / 3, 1e22, 1e23, 9007199254740993.0, 2.0 ** 53, 5e-324,
        1e-323, 2.2250738585072014e-308, 2.225073858507201e-308, 1.7976931348623157e308,
        0.0, -0.0, np.inf, -np.inf, 1e16, 9999999999999998.0, 1e15, 1e-4, 1e-5, 0.0001234,
        123.0, 1e21, 1.5, 100.0, 1125899906842624.25, 1125899906842624.75,
        4.35, 2.675, 5e-310, 1.2345678901234567e-300, 299792458.0, 0.3 - 0.1]


def nans():
    """NaNs of both signs, quiet and signalling payloads: repr says "nan" for each."""
    bits = np.array([0x7ff8000000000000, 0xfff8000000000000, 0x7ff0000000000001,
                     0xfff0000000000001, 0x7fffffffffffffff, 0xffffffffffffffff],
                    dtype=np.uint64)
    return bits.view(np.float64)


def corpus(n_random=10 ** 6, seed=20250101):
    rng = np.random.default_rng(seed)
    random_bits = rng.integers(0, 2 ** 64, size=n_random, dtype=np.uint64,
                               endpoint=False).view(np.float64)
    powers = np.ldexp(1.0, np.arange(-1074, 1024))
    around = np.concatenate([powers, np.nextafter(powers, np.inf),
                             np.nextafter(powers, -np.inf)])
    subnormals = np.concatenate([
        np.arange(1, 5000, dtype=np.uint64),                                  # the smallest
        (2 ** 52 - np.arange(1, 5000, dtype=np.uint64)),                      # the largest
        rng.integers(1, 2 ** 52, size=20000, dtype=np.uint64)]).view(np.float64)
    integers = np.concatenate([
        np.arange(0, 20000, dtype=float), 2.0 ** 53 + np.arange(-3000, 3000, dtype=float),
        rng.integers(0, 2 ** 53, size=20000).astype(float),
        rng.integers(0, 2 ** 63, size=20000).astype(float),
        10.0 ** np.arange(0, 309)])
    decimals = np.concatenate([10.0 ** np.arange(-323, 0), np.arange(20000) * 1e-3,
                               rng.normal(size=20000)])
    finite = np.concatenate([around, subnormals, integers, decimals, HARD])
    return np.concatenate([random_bits, finite, -finite, nans()])


def c_texts(lib, values):
    """fxm_csv's text of each value (one column: a line each)."""
    data = np.ascontiguousarray(values, dtype=float)
    buf = ctypes.create_string_buffer(data.size * 25 + 1)
    n = lib.fxm_csv(data.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), data.size, 1, buf,
                    len(buf))
    assert n > 0
    return buf.raw[:n].decode("ascii").split("\n")[:-1]


def mismatches(values, texts):
    expected = list(map(repr, np.asarray(values, dtype=float).tolist()))
    assert len(texts) == len(expected)
    return [(e, t) for e, t in zip(expected, texts) if e != t]


@pytest.fixture(scope="module")
def lib():
    from fxsmc.engines import cmaster
    return cmaster.library(master_library.ensure())


def test_the_power_of_ten_table_is_its_generators_output():
    spec = importlib.util.spec_from_file_location("shortest_pow10",
                                                  MASTER / "shortest_pow10.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    assert (MASTER / "shortest_pow10.h").read_text() == gen.header()
    # negative control: one entry one unit off is another text
    assert gen.header().replace(f"{gen.g(0) & (2 ** 64 - 1):016x}",
                                f"{(gen.g(0) + 1) & (2 ** 64 - 1):016x}") != gen.header()


@pytest.mark.slow
def test_the_c_text_is_pythons_repr_for_every_kind_of_double(lib):
    values = corpus()
    texts = c_texts(lib, values)
    assert mismatches(values, texts) == []
    assert max(map(len, texts)) <= 24 == len("-2.2250738585072014e-308")
    assert texts[-len(nans()):] == ["nan"] * len(nans())
    some = [repr(v) for v in (1e16, 1e-5, 5e-324, 0.0001, 123.0, -0.0, 1e23)]
    assert some == ["1e+16", "1e-05", "5e-324", "0.0001", "123.0", "-0.0", "1e+23"]
    assert c_texts(lib, [1e16, 1e-5, 5e-324, 0.0001, 123.0, -0.0, 1e23]) == some


@pytest.mark.slow
def test_a_wrong_text_is_caught(lib):
    """Negative controls of the comparison: a formatter that drops a digit, and the old
    "%.17g" text, are caught."""
    values = np.random.default_rng(3).normal(size=1000)
    texts = c_texts(lib, values)
    dropped = [t[:-1] for t in texts]                               # the last digit gone
    assert len(mismatches(values, dropped)) == len(values)
    assert mismatches([0.1], ["%.17g" % 0.1]) == [("0.1", "0.10000000000000001")]
    assert mismatches([1e16], ["1e16"]) and mismatches([float("nan")], ["-nan"])


def fallback_sources():
    """The master's sources, shortest.c told that the compiler has no unsigned __int128."""
    sources = master_library.LIBRARY.sources()
    sources["shortest.c"] = ("#define FXM_SHORTEST_NO_INT128\n"
                             + sources["shortest.c"].read_text())
    return sources


@pytest.mark.slow
def test_the_portable_128_bit_product_gives_the_same_text(tmp_path):
    from fxsmc.engines import cmaster
    built = SharedLibrary("libfxsmc_master_no_int128", "C master without __int128", "-",
                          fallback_sources, lambda: [], master_library.LIBRARY.include_dirs)
    lib = cmaster.library(built.build(tmp_path, log=lambda line: None))
    values = corpus(n_random=300_000, seed=5)
    assert mismatches(values, c_texts(lib, values)) == []


# A program of the formatter alone for another platform: reads doubles from a file, writes
# one text a line.
PROGRAM = r"""
#include <stdio.h>
#include "shortest.c"
int main(int argc, char **argv)
{
    FILE *in, *out;
    double x;
    char text[FXM_SHORTEST_MAX + 1];
    if (argc != 3 || !(in = fopen(argv[1], "rb")) || !(out = fopen(argv[2], "wb")))
        return 2;
    while (fread(&x, sizeof x, 1, in) == 1) {
        const int n = fxm_shortest(x, text);
        text[n] = '\n';
        fwrite(text, 1, (size_t)n + 1, out);
    }
    return fclose(out) != 0;
}
"""


@pytest.mark.parametrize("platform", [pytest.param(p, id=p.name, marks=platform_marks(p))
                                      for p in platforms.PLATFORMS if p.runner])
def test_the_cross_compiled_formatter_gives_the_same_text(platform, tmp_path, request):
    require_tool(platform.cc)
    prefix = runner(platform, request)          # (wine booted first)
    (tmp_path / "main.c").write_text(PROGRAM)
    exe = platforms.compile_executable(platform, tmp_path / "main.c", tmp_path / "shortest",
                                       include_dirs=[MASTER])
    values = corpus(n_random=100_000, seed=11)
    values.astype("<f8").tofile(tmp_path / "in.bin")
    subprocess.run([*prefix, str(exe), str(tmp_path / "in.bin"), str(tmp_path / "out.txt")],
                   check=True, env=platform.run_env(NO_PYTHON_ENV), timeout=600,
                   capture_output=True)
    texts = (tmp_path / "out.txt").read_bytes().decode("ascii").split("\n")[:-1]
    assert mismatches(values, texts) == []
