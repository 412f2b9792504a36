"""The ``planner`` command: exit codes (0 all met, 1 some not, 2 usage, 3 invalid files), the
``file:line: field: message`` report of bad files, the outputs of the good ones, ``validate``,
``report`` and ``--resume``. Runs in-process through ``planner.cli.main`` with ``--workers 0``;
one run goes through the installed console script."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from planner.cli import main
from planner.report import COLUMNS, read_csv

Q_START = [0.0, 0.5, -0.5, 0.0, 0.0]
Q_END = [0.5, 0.8, -0.9, 0.2, 0.3]  # conftest.FREE_PROBLEM with q1_end=0.5
HEADER = ",".join(["t"] + [f"{p}{j}" for p in ("q", "qd", "qdd", "tau") for j in range(1, 6)])


def run(argv: list[str]) -> int:
    """``planner ARGV`` in this process; argparse's SystemExit counts as the exit code."""
    try:
        return main([str(a) for a in argv])
    except SystemExit as e:
        return e.code


def solve(paths, out: Path, *extra) -> int:
    return run(["solve", *paths, "--out", out, "--workers", "0", "--no-plots", *extra])


def summary(out: Path) -> list[dict]:
    return read_csv((out / "summary.csv").read_text())


def test_all_met_exits_0(tmp_path, write_problem, capsys):
    """Every problem meets its expected status: exit 0, one summary row per problem and planner."""
    write_problem(tmp_path / "in", "a")
    write_problem(tmp_path / "in", "b", q1_end=-0.4)
    assert solve([tmp_path / "in"], tmp_path / "out") == 0
    rows = summary(tmp_path / "out")
    assert [(r["problem"], r["planner"], r["status"]) for r in rows] == [
        ("a", "cubic", "feasible"), ("a", "toppra", "feasible"),
        ("b", "cubic", "feasible"), ("b", "toppra", "feasible")]
    assert "2/2 problems met their expected status" in capsys.readouterr().out


def test_unmet_expectation_exits_1(tmp_path, write_problem, capsys):
    """A problem whose expected status is wrong: exit 1, and stderr says what was expected."""
    write_problem(tmp_path / "in", "good")
    write_problem(tmp_path / "in", "wrong", status="infeasible")
    assert solve([tmp_path / "in"], tmp_path / "out") == 1
    err = capsys.readouterr().err
    assert "wrong: expected infeasible, got feasible" in err and "good:" not in err
    met = {r["problem"]: r["met_expected"] for r in summary(tmp_path / "out")}
    assert met == {"good": "true", "wrong": "false"}


@pytest.mark.parametrize("argv", [
    ["frobnicate"],
    [],
    ["solve"],
    ["solve", "{good}", "--frobnicate"],
    ["solve", "{good}", "--workers", "two"],
    ["solve", "{good}", "--planners", "cubic,warp"],
    ["solve", "{tmp}/missing.yaml"],
    ["solve", "{good}", "{tmp}/missing.yaml"],
    ["solve", "{tmp}/empty"],
    ["report", "{tmp}/nothing_here"],
    ["validate"],
    ["validate", "{tmp}/missing.yaml"],
    ["validate", "{tmp}/empty"],
    ["solve", "{good}", "--workers", "-1"],
    ["solve", "{good}", "--timeout", "-1"],
    ["solve", "{good}", "--timeout", "0"],
    ["solve", "{good}", "--timeout", "nan"],
    ["solve", "{good}", "--out", "{good}"],
    ["workspace", "lynxmotion", "--samples", "0", "--out", "{tmp}/out"],
    ["workspace", "rrr3", "--out", "{tmp}/out"],
], ids=["unknown command", "no command", "solve without paths", "unknown flag", "bad flag value", "unknown planner",
        "missing path", "one path missing", "empty folder", "report without summary", "validate without paths",
        "validate missing path", "validate empty folder", "negative workers", "negative timeout", "zero timeout",
        "NaN timeout", "out is a file", "workspace without samples", "workspace of a parallel robot"])
def test_usage_errors_exit_2(tmp_path, write_problem, capsys, monkeypatch, argv):
    """Usage errors exit 2 with a message on stderr, without a traceback and without solving anything."""
    good = write_problem(tmp_path, "good")
    (tmp_path / "empty").mkdir()
    argv = [a.format(good=good, tmp=tmp_path) for a in argv]
    if argv[:1] == ["solve"] and "--out" not in argv:
        argv += ["--out", str(tmp_path / "out")]
    monkeypatch.chdir(tmp_path)  # the default --out is out/: nothing may appear there either
    assert run(argv) == 2
    err = capsys.readouterr().err
    assert err.strip() and "Traceback" not in err
    assert not (tmp_path / "out").exists() and not (tmp_path / "results").exists()


def test_unknown_planner_lists_the_available_ones(tmp_path, write_problem, capsys):
    """``--planners`` with an unknown name names it and the valid alternatives."""
    from planner.timing import PLANNERS

    assert solve([write_problem(tmp_path, "p")], tmp_path / "out", "--planners", "toppra, warp") == 2
    err = capsys.readouterr().err
    assert "warp" in err and all(p in err for p in PLANNERS)


def _check_problem_outputs(d: Path, planners=("cubic", "toppra")) -> None:
    """problem.json (resolved), one trajectory CSV per planner that starts and ends at the waypoints, result.json."""
    resolved = json.loads((d / "problem.json").read_text())
    assert resolved["task"]["joint_waypoints"] == [Q_START, Q_END]
    assert resolved["limits"]["velocity"] == [2.0] * 5 and resolved["limits"]["acceleration"] == [7.0] * 5
    assert resolved["limits"]["jerk"] == [50.0] * 5 and resolved["payload"] == 0.9  # models/lynxmotion.yaml
    result = json.loads((d / "result.json").read_text())
    assert set(result["planners"]) == set(planners) and result["status"] == "feasible"
    for name in planners:
        lines = (d / f"{name}.csv").read_text().splitlines()
        assert lines[0] == HEADER
        data = np.loadtxt(lines[1:], delimiter=",")
        assert data.shape[1] == 21
        t = data[:, 0]
        assert t[0] == 0.0 and np.allclose(np.diff(t)[:-1], 1e-3) and 0 < t[-1] - t[-2] <= 1e-3 + 1e-12
        assert t[-1] == pytest.approx(result["planners"][name]["duration_s"], abs=1e-8)  # the last sample: the end
        np.testing.assert_allclose(data[0, 1:6], Q_START, atol=1e-9)
        np.testing.assert_allclose(data[-1, 1:6], Q_END, atol=1e-6)
        np.testing.assert_allclose(data[[0, -1], 6:11], 0.0, atol=1e-6)  # at rest at both ends
        assert np.all(np.abs(data[:, 6:11]) <= 2.0 * (1 + 1e-6))  # the problem's 2 rad/s
        assert np.all(np.abs(data[:, 11:16]) <= 7.0 * (1 + 1e-6))  # and 7 rad/s^2


def test_folder_with_bad_files_exits_3(tmp_path, write_problem, bad_problems, capsys):
    """Bad files: exit 3, each reported as ``file:line: field: message`` on stderr; the good ones are solved."""
    src = tmp_path / "in"
    write_problem(src, "good")
    expected = bad_problems(src)
    out = tmp_path / "out"
    assert solve([src], out) == 3
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err + cap.out
    err_lines = cap.err.splitlines()
    for path, line in expected.items():
        assert line in err_lines, f"{path.name}: {line!r} not in stderr"
    rows = summary(out)
    assert {(r["problem"], r["planner"], r["status"]) for r in rows} == {("good", "cubic", "feasible"),
                                                                       ("good", "toppra", "feasible")}
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["good"]
    _check_problem_outputs(out / "good")
    assert not list(out.rglob("*.png")), "--no-plots writes no figure"


def test_summary_columns_follow_the_contract(tmp_path, write_problem):
    """summary.csv begins with exactly planner.report.COLUMNS, in order."""
    assert solve([write_problem(tmp_path, "p")], tmp_path / "out") == 0
    header = (tmp_path / "out" / "summary.csv").read_text().splitlines()[0].split(",")
    assert header[:len(COLUMNS)] == COLUMNS
    rows = summary(tmp_path / "out")
    assert [r["planner"] for r in rows] == ["cubic", "toppra"]
    assert float(rows[0]["duration_s"]) == 2.0  # cubic baseline: 2 s per segment
    assert float(rows[1]["duration_s"]) < 2.0 and float(rows[1]["speedup"]) > 1.0


def test_validate_exit_codes(tmp_path, write_problem, bad_problems, capsys):
    """``validate``: 0 and an ok line per good file; 3 with the bad files' messages on stderr."""
    good = tmp_path / "good"
    write_problem(good, "a")
    write_problem(good, "b")
    assert run(["validate", good]) == 0
    cap = capsys.readouterr()
    assert cap.out.count(": ok (free, robot lynxmotion)") == 2 and not cap.err
    mixed = tmp_path / "mixed"
    write_problem(mixed, "a")
    expected = bad_problems(mixed)
    assert run(["validate", mixed]) == 3
    cap = capsys.readouterr()
    assert sorted(cap.err.splitlines()) == sorted(expected.values())
    assert cap.out.count(": ok") == 1
    assert not (tmp_path / "results").exists()


def test_report_prints_the_summary(tmp_path, write_problem, capsys):
    """``report DIR`` prints summary.md of a solved folder: the problem, its verdict, its planners."""
    out = tmp_path / "out"
    assert solve([write_problem(tmp_path, "p")], out) == 0
    capsys.readouterr()
    assert run(["report", out]) == 0
    printed = capsys.readouterr().out
    assert printed.strip() == (out / "summary.md").read_text().strip()
    assert "## p  (expected: feasible; met)" in printed and "| cubic |" in printed and "| toppra |" in printed


def test_console_script_exit_code_and_stderr(tmp_path, write_problem, bad_problems):
    """The installed ``planner`` script exits 3 on a mixed folder, reports bad files without a traceback."""
    script = Path(sys.executable).with_name("planner")
    src = tmp_path / "in"
    write_problem(src, "good")
    expected = bad_problems(src)
    proc = subprocess.run([str(script), "solve", str(src), "--out", str(tmp_path / "out"), "--workers", "0",
                           "--no-plots"], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert proc.returncode == 3, proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout
    for line in expected.values():
        assert line in proc.stderr.splitlines()
    assert "1/1 problems met their expected status; 7 invalid file(s)" in proc.stdout
    assert (tmp_path / "out" / "good" / "result.json").exists()


def test_version(capsys):
    import planner

    assert run(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"planner {planner.__version__}"


def test_console_script_stops_quietly_when_its_reader_leaves(tmp_path, write_problem):
    """``planner validate DIR | head -1``: once the pipe's reader has gone, the script stops with 128 + SIGPIPE
    (as a shell tool killed by it), without a traceback."""
    script = Path(sys.executable).with_name("planner")
    for name in ("a", "b", "c"):
        write_problem(tmp_path / "in", name)
    proc = subprocess.Popen([str(script), "validate", str(tmp_path / "in")], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, cwd=tmp_path)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # the reader leaves before the first line
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141, err
    assert "Traceback" not in err and "BrokenPipeError" not in err


def test_resume_skips_complete_problems_and_resolves_changed_ones(tmp_path, write_problem, capsys):
    """--resume skips complete problems (result.json untouched) and re-solves a problem whose file changed."""
    src, out = tmp_path / "in", tmp_path / "out"
    write_problem(src, "a")
    b = write_problem(src, "b")
    assert solve([src], out) == 0
    before = summary(out)
    old = 1_000_000_000_000_000_000  # ns: 2001; a rewrite would set "now"
    for name in ("a", "b"):
        os.utime(out / name / "result.json", ns=(old, old))
    capsys.readouterr()

    assert solve([src], out, "--resume") == 0
    printed = capsys.readouterr().out
    assert "a: skipped (complete)" in printed and "b: skipped (complete)" in printed
    assert all((out / n / "result.json").stat().st_mtime_ns == old for n in ("a", "b"))
    assert summary(out) == before

    b.write_text(b.read_text().replace("velocity: 2.0", "velocity: 1.0"))
    assert solve([src], out, "--resume") == 0
    printed = capsys.readouterr().out
    assert "a: skipped (complete)" in printed and "b: skipped" not in printed and "b: feasible" in printed
    assert (out / "a" / "result.json").stat().st_mtime_ns == old
    assert (out / "b" / "result.json").stat().st_mtime_ns != old
    assert json.loads((out / "b" / "problem.json").read_text())["limits"]["velocity"] == [1.0] * 5
    after = {(r["problem"], r["planner"]): float(r["duration_s"]) for r in summary(out)}
    was = {(r["problem"], r["planner"]): float(r["duration_s"]) for r in before}
    assert after[("a", "toppra")] == was[("a", "toppra")]
    assert after[("b", "toppra")] > was[("b", "toppra")]  # half the velocity limit: slower


def test_resume_resolves_a_problem_whose_outputs_are_incomplete(tmp_path, write_problem, capsys):
    """--resume re-solves a problem whose result.json is missing (an interrupted run)."""
    src, out = tmp_path / "in", tmp_path / "out"
    write_problem(src, "a")
    assert solve([src], out) == 0
    (out / "a" / "result.json").unlink()
    capsys.readouterr()
    assert solve([src], out, "--resume") == 0
    assert "a: feasible, as expected" in capsys.readouterr().out
    assert (out / "a" / "result.json").exists()


def test_resume_draws_the_figures_a_no_plots_run_left_out(tmp_path, write_problem, capsys):
    """A problem solved with --no-plots is complete for a --resume --no-plots run, not for one that asks for
    the figures: that one solves it again and draws them."""
    src, out = tmp_path / "in", tmp_path / "out"
    write_problem(src, "a")
    assert solve([src], out) == 0
    assert solve([src], out, "--resume") == 0
    assert "a: skipped (complete)" in capsys.readouterr().out
    assert run(["solve", str(src), "--out", str(out), "--workers", "0", "--resume"]) == 0
    assert "a: feasible, as expected" in capsys.readouterr().out
    assert (out / "a" / "toppra.png").exists() and (out / "a" / "comparison.png").exists()
    assert run(["solve", str(src), "--out", str(out), "--workers", "0", "--resume"]) == 0
    assert "a: skipped (complete)" in capsys.readouterr().out
    assert solve([src], out, "--resume") == 0  # figures drawn: complete for --no-plots too
    assert "a: skipped (complete)" in capsys.readouterr().out


def test_terminal_table_names_the_fastest_feasible_planner(tmp_path, write_problem, capsys):
    """The end-of-solve table (shown on a terminal) gives each problem's fastest feasible planner and speed-up."""
    from planner.batch import run_batch
    from planner.cli import _print_table

    write_problem(tmp_path / "in", "p")
    batch = run_batch([tmp_path / "in"], None, workers=0, plots=False)
    (toppra,) = [r for r in batch.rows if r.planner == "toppra"]
    capsys.readouterr()
    _print_table(batch.rows)
    line = next(ln for ln in capsys.readouterr().out.splitlines() if ln.strip("│ ").startswith("p "))
    assert "feasible" in line and "toppra" in line and f"{toppra.duration_s:.3f}" in line
    assert f"×{toppra.speedup:.2f}" in line
