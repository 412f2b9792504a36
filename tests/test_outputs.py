"""Trajectory CSVs: the text numpy.savetxt would write, plain or gzip-compressed, read back either way."""

import gzip
import io

import numpy as np

from planner.cli import main
from planner.outputs import read_trajectory_csv, trajectory_csv, trajectory_file, write_trajectory_csv


def _samples(rng, N=257, n=5):
    t = np.arange(N) * 1e-3
    q, qd, qdd, tau = (rng.normal(scale=s, size=(N, n)) for s in (1.0, 2.0, 7.0, 30.0))
    q[3, 2] = -0.0  # never written as "-0"
    return t, q, qd, qdd, tau


def test_csv_text_equals_savetxt():
    """The one-format-call CSV text equals numpy.savetxt with positions at %.17g and the rest at %.9g,
    header included; the positions read back exactly."""
    t, q, qd, qdd, tau = _samples(np.random.default_rng(0))
    buf = io.StringIO()
    header = ",".join(["t"] + [f"{p}{j + 1}" for p in ("q", "qd", "qdd", "tau") for j in range(5)])
    fmt = ["%.9g"] + ["%.17g"] * 5 + ["%.9g"] * 15
    np.savetxt(buf, np.column_stack([t, q, qd, qdd, tau]) + 0.0, fmt=fmt, delimiter=",", header=header,
               comments="")
    back = np.loadtxt(io.StringIO(buf.getvalue()), delimiter=",", skiprows=1)
    np.testing.assert_array_equal(back[:, 1:6], q + 0.0)
    assert trajectory_csv(t, q, qd, qdd, tau) == buf.getvalue()
    assert ",-0," not in trajectory_csv(t, q, qd, qdd, tau)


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
