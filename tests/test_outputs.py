"""Trajectory CSVs: the values numpy.savetxt would write, plain or gzip-compressed, read back either way."""

import gzip
import io
import re

import numpy as np

from planner.cli import main
from planner.outputs import (
    read_trajectory_csv,
    round_significant,
    trajectory_csv,
    trajectory_file,
    write_trajectory_csv,
)


def _samples(rng, N=257, n=5):
    t = np.arange(N) * 1e-3
    q, qd, qdd, tau = (rng.normal(scale=s, size=(N, n)) for s in (1.0, 2.0, 7.0, 30.0))
    q[3, 2] = -0.0  # never written as "-0"
    return t, q, qd, qdd, tau


def _savetxt(t, q, qd, qdd, tau, n=5):
    buf = io.StringIO()
    header = ",".join(["t"] + [f"{p}{j + 1}" for p in ("q", "qd", "qdd", "tau") for j in range(n)])
    fmt = ["%.9g"] + ["%.17g"] * n + ["%.9g"] * (3 * n)
    np.savetxt(buf, np.column_stack([t, q, qd, qdd, tau]) + 0.0, fmt=fmt, delimiter=",", header=header,
               comments="")
    return buf.getvalue()


def test_csv_values_equal_savetxt():
    """The CSV holds, bit for bit, the values numpy.savetxt writes with positions at %.17g and the rest at
    %.9g, header included; the positions read back exactly, and no value is written "-0"."""
    t, q, qd, qdd, tau = _samples(np.random.default_rng(0))
    reference = _savetxt(t, q, qd, qdd, tau)
    text = trajectory_csv(t, q, qd, qdd, tau)
    assert text.partition("\n")[0] == reference.partition("\n")[0] and text.endswith("\n")
    ours, theirs = (np.loadtxt(io.StringIO(x), delimiter=",", skiprows=1) for x in (text, reference))
    assert ours.tobytes() == theirs.tobytes()
    np.testing.assert_array_equal(ours[:, 1:6], q + 0.0)
    assert not re.search(r"(^|,)-0(\.0)?(,|$)", text, re.M)
    assert len(text) < len(reference)  # shortest forms


def test_round_significant_is_the_printf_rounding():
    """round_significant(x) == float("%.9g" % x) on random magnitudes and on the hard cases: powers of ten,
    values just below them, exact ties at 9 digits, subnormals, zeros, huge and non-finite values."""
    rng = np.random.default_rng(3)
    x = rng.normal(size=20000) * 10.0 ** rng.integers(-30, 30, 20000)
    hard = [10.0 ** k for k in range(-20, 25)] + [np.nextafter(10.0 ** k, 0) for k in range(-20, 25)]
    hard += [1.000000005, 2.0000000050000001, 123456789.5, 0.1234567895, 5e-324, 0.0, -0.0, 1e300, -9.9999999995]
    x = np.concatenate([x, hard, -np.asarray(hard), [np.inf, -np.inf, np.nan]])
    expected = np.array([float(f"{v:.9g}") for v in x])
    np.testing.assert_array_equal(round_significant(x), expected)
    for digits in (3, 6):
        expected = [float(f"{v:.{digits}g}") for v in x[:2000]]
        np.testing.assert_array_equal(round_significant(x[:2000], digits), expected)


def test_non_finite_samples_still_write():
    """A sample holding nan or inf (which orjson cannot write), or no sample at all, is written by the format
    operation."""
    t, q, qd, qdd, tau = _samples(np.random.default_rng(2))
    tau[5, 1], qd[7, 0] = np.nan, np.inf
    text = trajectory_csv(t, q, qd, qdd, tau)
    assert text == _savetxt(t, q, qd, qdd, tau)
    back = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1)
    assert np.isnan(back[5, 17]) and np.isinf(back[7, 6])
    empty = trajectory_csv(t[:0], q[:0], qd[:0], qdd[:0], tau[:0])
    assert empty == _savetxt(t[:0], q[:0], qd[:0], qdd[:0], tau[:0]) == empty.partition("\n")[0] + "\n"


def test_gzip_round_trip_and_reproducible(tmp_path):
    """A .csv.gz holds exactly the CSV text, the same bytes every time, and reads back like the plain file."""
    text = trajectory_csv(*_samples(np.random.default_rng(1)))
    plain = write_trajectory_csv(tmp_path / "a" / "toppra.csv", text)
    packed = write_trajectory_csv(tmp_path / "b" / "toppra.csv", text, compress=True)
    assert plain.name == "toppra.csv" and packed.name == "toppra.csv.gz"
    assert gzip.decompress(packed.read_bytes()).decode() == text
    first = packed.read_bytes()
    assert write_trajectory_csv(tmp_path / "b" / "toppra.csv", text, compress=True).read_bytes() == first
    (h1, d1), (h2, d2) = read_trajectory_csv(plain), read_trajectory_csv(packed)
    assert h1 == h2 and h1[0] == "t" and np.array_equal(d1, d2) and d1.shape == (257, 21)
    assert trajectory_file(tmp_path / "b", "toppra") == packed and trajectory_file(tmp_path / "b", "ruckig") is None


def test_cli_gzip_writes_only_compressed_trajectories(tmp_path, write_problem):
    """``planner solve --gzip`` writes <planner>.csv.gz (and removes a plain CSV left by an earlier run)."""
    f = write_problem(tmp_path, "p")
    out = tmp_path / "out"
    assert main(["solve", str(f), "--out", str(out), "--planners", "cubic", "--no-plots", "--workers", "0"]) == 0
    assert (out / "p" / "cubic.csv").exists()
    plain = read_trajectory_csv(out / "p" / "cubic.csv")
    assert main(["solve", str(f), "--out", str(out), "--planners", "cubic", "--no-plots", "--workers", "0",
                 "--gzip"]) == 0
    assert (out / "p" / "cubic.csv.gz").exists() and not (out / "p" / "cubic.csv").exists()
    packed = read_trajectory_csv(out / "p" / "cubic.csv.gz")
    assert plain[0] == packed[0] and np.array_equal(plain[1], packed[1])
