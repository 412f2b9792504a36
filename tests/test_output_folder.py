"""An output folder as a new user meets it: the README's quick start leaves a clone clean, outputs
name paths relative to the working directory and are readable by all, a folder keeps every problem
solved into it, and Ctrl-C stops a batch at once without half-written folders."""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from planner.cli import main
from planner.outputs import STAGE_MARK
from planner.report import read_csv

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent  # the installed ``planner`` script


def run(argv: list) -> int:
    try:
        return main([str(a) for a in argv])
    except SystemExit as e:
        return e.code


def problems_in(out: Path) -> list[str]:
    return sorted({r["problem"] for r in read_csv((out / "summary.csv").read_text())})


def readme_solve_command() -> list[str]:
    """The solve step of the README's quick start (the command after the install)."""
    readme = (ROOT / "README.md").read_text()
    line = next(ln for ln in readme.splitlines() if ln.startswith("python -m pip install") and "planner solve" in ln)
    return shlex.split(line.split("&&", 1)[1])


# One problem of each kind of output (trajectories, analyses' figures, unreachable and invalid rows): the
# whole folder takes one to two minutes, and every writer is among these.
QUICK_SUBSET = ("m_free", "m_seed", "bug2_goal_inside", "dynamics_seed", "workspace_seed_ranges",
                "parallel_config_pi18")


@pytest.mark.skipif(shutil.which("git") is None or not (ROOT / ".git").exists(), reason="needs git and the repository")
def test_quick_start_leaves_a_clone_clean(tmp_path):
    """The README's solve command, run in a fresh clone with the installed planner, leaves `git status` empty.

    The clone checks out a subset of problems/ (a sparse checkout, which git status does not report as
    deleted files), so that the command runs as written in a few seconds.
    """
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True, timeout=120)
    subprocess.run(["git", "sparse-checkout", "set", "--no-cone", "/*", "!/problems/*",
                    *(f"/problems/{name}.yaml" for name in QUICK_SUBSET)], cwd=clone, check=True, timeout=60)
    assert sorted(p.stem for p in (clone / "problems").glob("*.yaml")) == sorted(QUICK_SUBSET)
    argv = readme_solve_command()
    assert argv[:2] == ["planner", "solve"] and "results" not in " ".join(argv)
    env = dict(os.environ, PATH=f"{BIN}{os.pathsep}{os.environ['PATH']}")
    proc = subprocess.run(argv, cwd=clone, env=env, capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0, proc.stderr[-2000:]
    status = subprocess.run(["git", "status", "--porcelain"], cwd=clone, capture_output=True, text=True, check=True)
    assert status.stdout == ""
    out = clone / argv[argv.index("--out") + 1]
    assert len(problems_in(out)) == len(list((clone / "problems").glob("*.yaml")))


def test_outputs_name_paths_relative_to_the_working_directory(tmp_path, monkeypatch):
    """Solved from the repository root, problem.json and result.json name models/ and problems/ relatively."""
    monkeypatch.chdir(ROOT)
    out = tmp_path / "out"
    assert run(["solve", "problems/dynamics_seed.yaml", "--out", out, "--workers", "0", "--no-plots"]) == 0
    resolved = json.loads((out / "dynamics_seed" / "problem.json").read_text())
    result = json.loads((out / "dynamics_seed" / "result.json").read_text())
    assert resolved["robot_file"] == "models/planar3r.yaml"
    assert result["source"] == "problems/dynamics_seed.yaml"


def test_bench_quick_writes_its_own_files():
    """`bench --quick` writes benchmarks_quick.*, never the committed benchmarks.md/.csv; git ignores them."""
    from planner.bench.run import bench_files

    assert [p.name for p in bench_files(Path("results"), quick=True)] == ["benchmarks_quick.md", "benchmarks_quick.csv"]
    assert [p.name for p in bench_files(Path("results"))] == ["benchmarks.md", "benchmarks.csv"]
    if shutil.which("git") and (ROOT / ".git").exists():
        ignored = subprocess.run(["git", "check-ignore", "results/benchmarks_quick.md", "results/benchmarks_quick.csv",
                                  "out/summary.md"], cwd=ROOT, capture_output=True, text=True)
        assert ignored.stdout.split() == ["results/benchmarks_quick.md", "results/benchmarks_quick.csv",
                                          "out/summary.md"]


def test_two_runs_into_one_folder_are_both_listed(tmp_path, write_problem, capsys):
    """Two solves into one folder: summary.csv, summary.md and `report` list both; a re-solve replaces its rows."""
    out = tmp_path / "out"
    write_problem(tmp_path / "first", "a")
    b = write_problem(tmp_path / "second", "b")
    assert run(["solve", tmp_path / "first", "--out", out, "--workers", "0", "--no-plots"]) == 0
    assert run(["solve", tmp_path / "second", "--out", out, "--workers", "0", "--no-plots"]) == 0
    assert problems_in(out) == ["a", "b"]
    md = (out / "summary.md").read_text()
    assert "## a  (expected: feasible; met)" in md and "## b  (expected: feasible; met)" in md
    capsys.readouterr()
    assert run(["report", out]) == 0
    printed = capsys.readouterr().out
    assert "## a " in printed and "## b " in printed

    before = {(r["problem"], r["planner"]): float(r["duration_s"]) for r in read_csv((out / "summary.csv").read_text())}
    b.write_text(b.read_text().replace("velocity: 2.0", "velocity: 1.0"))
    assert run(["solve", b, "--out", out, "--workers", "0", "--no-plots"]) == 0
    rows = read_csv((out / "summary.csv").read_text())
    assert sorted((r["problem"], r["planner"]) for r in rows) == sorted(before)  # replaced, not added
    after = {(r["problem"], r["planner"]): float(r["duration_s"]) for r in rows}
    assert after[("a", "toppra")] == before[("a", "toppra")]
    assert after[("b", "toppra")] > before[("b", "toppra")]  # half the velocity limit: slower


def test_report_rebuilds_a_missing_summary_from_the_folders(tmp_path, write_problem, capsys):
    """`report` on a folder whose summary.md is gone (a run stopped early) lists its problem folders."""
    out = tmp_path / "out"
    write_problem(tmp_path / "in", "a")
    assert run(["solve", tmp_path / "in", "--out", out, "--workers", "0", "--no-plots"]) == 0
    (out / "summary.md").unlink()
    capsys.readouterr()
    assert run(["report", out]) == 0
    assert "## a  (expected: feasible; met)" in capsys.readouterr().out


def test_output_files_are_readable_by_all(tmp_path, write_problem):
    """Under umask 022 every output file is 0644 and every folder 0755 (temporary files would give 0600)."""
    old = os.umask(0o022)
    try:
        write_problem(tmp_path / "in", "a")
        assert run(["solve", tmp_path / "in", "--out", tmp_path / "out", "--workers", "0"]) == 0
    finally:
        os.umask(old)
    paths = list((tmp_path / "out").rglob("*"))
    modes = {p.relative_to(tmp_path).as_posix(): stat.S_IMODE(p.stat().st_mode) for p in paths}
    assert {"out/summary.csv", "out/a/toppra.csv", "out/a/result.json", "out/a/toppra.png"} <= set(modes)
    assert {k: oct(m) for k, m in modes.items() if m != (0o755 if (tmp_path / k).is_dir() else 0o644)} == {}


def test_a_timed_out_problem_leaves_no_folder(tmp_path, write_problem):
    """A problem stopped by --timeout leaves neither its folder nor a staging folder behind."""
    write_problem(tmp_path / "in", "a")
    out = tmp_path / "out"
    run(["solve", tmp_path / "in", "--out", out, "--workers", "0", "--no-plots", "--timeout", "0.001"])
    assert [p.name for p in out.iterdir() if p.is_dir()] == []


def test_ctrl_c_stops_the_batch_keeps_the_finished_and_resume_carries_on(tmp_path, write_problem):
    """SIGINT to the command's process group mid-batch: exit 130, a summary of exactly the finished problems,
    no half-written or staging folder; --resume then solves the rest."""
    src, out = tmp_path / "in", tmp_path / "out"
    for name in ("a", "b"):
        write_problem(src, name)
    m_line = (ROOT / "problems" / "m_line.yaml").read_text()
    for name in ("slow1", "slow2", "slow3"):  # a few seconds each: still running when the signal comes
        write_problem(src, name, re.sub(r"(?m)^name: .*$", f"name: {name}", m_line))
    argv = [str(BIN / "planner"), "solve", str(src), "--out", str(out), "--workers", "2"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        first = proc.stdout.readline()  # "[1/5] a: feasible, as expected": one problem finished
        assert first.startswith("[1/5]"), first + proc.stderr.read()
        os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C does: the whole foreground group
        t0 = time.perf_counter()
        rest, err = proc.communicate(timeout=60)  # a hang guard only
        exit_s = time.perf_counter() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    print(f"exit {exit_s:.2f} s after SIGINT")
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "--resume" in err
    folders = sorted(p.name for p in out.iterdir() if p.is_dir())
    assert not [f for f in folders if STAGE_MARK in f or f.startswith(".")]
    assert folders and all((out / f / "result.json").exists() for f in folders)
    assert set(folders) < {"a", "b", "slow1", "slow2", "slow3"}  # stopped mid-batch
    assert problems_in(out) == folders

    resumed = subprocess.run([*argv, "--resume", "--no-plots"], capture_output=True, text=True, timeout=900)
    assert resumed.returncode == 0, resumed.stderr
    assert all(f"{name}: skipped (complete)" in resumed.stdout for name in folders)
    assert problems_in(out) == ["a", "b", "slow1", "slow2", "slow3"]
