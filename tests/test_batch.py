"""Batches: the same rows in-process, on the local process pool and on a dask cluster; a problem
that raises, times out or kills its worker becomes a row with its status while the others complete."""

from __future__ import annotations

import os
import signal
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest
from conftest import UNREACHABLE

from planner import batch as batch_mod
from planner.batch import make_executor, run_batch

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"

# --- stand-ins submitted through run_batch's own code path (module level: they pickle by name) ----

_REAL_GUARDED = batch_mod._guarded
_REAL_SOLVE_FILE = batch_mod.solve_file


def _solve_file_or_raise(path, *args):
    """solve_file, except that files named ``*boom*`` hit a bug (an unexpected RuntimeError)."""
    if "boom" in Path(path).stem:
        raise RuntimeError("a bug in one problem")
    return _REAL_SOLVE_FILE(path, *args)


def _guarded_with_bug(path, *args):
    """batch._guarded over _solve_file_or_raise, in whichever process runs it."""
    batch_mod.solve_file = _solve_file_or_raise
    return _REAL_GUARDED(path, *args)


def _guarded_or_die(path, *args):
    """batch._guarded, except that the worker process dies on files named ``*die*``."""
    if "die" in Path(path).stem:
        os._exit(13)
    return _REAL_GUARDED(path, *args)


# --- helpers -------------------------------------------------------------------------------------

@pytest.fixture
def folder(tmp_path, write_problem):
    """Three feasible free motions and one unreachable target."""
    src = tmp_path / "in"
    for name, q1 in (("a", 0.5), ("b", -0.4), ("c", 1.2)):
        write_problem(src, name, q1_end=q1)
    write_problem(src, "far", text=UNREACHABLE)
    return src


def _key(rows):
    return [(r.problem, r.planner, r.status, r.feasible) for r in rows]


def _durations(rows):
    return [r.duration_s for r in rows]


def _status(batch):
    """{problem: set of row statuses}."""
    out: dict[str, set] = {}
    for r in batch.rows:
        out.setdefault(r.problem, set()).add(r.status)
    return out


def _assert_same_rows(rows, ref):
    assert _key(rows) == _key(ref)
    for d, d_ref in zip(_durations(rows), _durations(ref)):
        assert (d is None and d_ref is None) or d == pytest.approx(d_ref, abs=1e-9)


# --- tests ---------------------------------------------------------------------------------------

def test_process_pool_and_dask_give_the_in_process_rows(folder, tmp_path):
    """workers=0, a 2-process pool and a 2-worker dask LocalCluster give the same rows and durations."""
    ref = run_batch([folder], tmp_path / "o0", workers=0, plots=False)
    assert _key(ref.rows) == [("a", "cubic", "feasible", True), ("a", "toppra", "feasible", True),
                              ("b", "cubic", "feasible", True), ("b", "toppra", "feasible", True),
                              ("c", "cubic", "feasible", True), ("c", "toppra", "feasible", True),
                              ("far", "free", "unreachable", False)]
    assert ref.exit_code == 0 and all(ref.met.values()) and len(ref.met) == 4
    pool = run_batch([folder], tmp_path / "o2", workers=2, plots=False)
    _assert_same_rows(pool.rows, ref.rows)
    assert pool.met == ref.met and pool.exit_code == 0

    executor, close = make_executor(2, "local")
    try:
        dask = run_batch([folder], tmp_path / "od", workers=2, plots=False, executor=executor)
    finally:
        close()
    _assert_same_rows(dask.rows, ref.rows)
    assert dask.met == ref.met and dask.exit_code == 0
    assert (tmp_path / "od" / "a" / "toppra.csv").exists() and (tmp_path / "od" / "far" / "result.json").exists()


@pytest.mark.parametrize("workers", [0, 2])
def test_unexpected_error_becomes_an_error_row(folder, tmp_path, monkeypatch, write_problem, workers):
    """A problem whose solve raises RuntimeError is a row with status error; the others complete."""
    write_problem(folder, "boom")
    monkeypatch.setattr(batch_mod, "solve_file", _solve_file_or_raise)
    monkeypatch.setattr(batch_mod, "_guarded", _guarded_with_bug)
    seen = []
    b = run_batch([folder], tmp_path / "out", workers=workers, plots=False, progress=lambda p, o: seen.append(p))
    assert _status(b) == {"a": {"feasible"}, "b": {"feasible"}, "boom": {"error"}, "c": {"feasible"},
                          "far": {"unreachable"}}
    (row,) = [r for r in b.rows if r.problem == "boom"]
    assert row.message.startswith("RuntimeError: a bug in one problem (") and row.met_expected is False
    assert b.met["boom"] is False and b.exit_code == 1
    assert sorted(Path(p).stem for p in seen) == ["a", "b", "boom", "c", "far"]
    assert not (tmp_path / "out" / "boom").exists()


def test_a_dead_worker_fails_only_its_problem(folder, tmp_path, monkeypatch, write_problem):
    """A problem that kills its worker process (twice) is an error row; the pool is rebuilt and the rest complete."""
    write_problem(folder, "b_die")
    write_problem(folder, "d")
    write_problem(folder, "e")
    monkeypatch.setattr(batch_mod, "_guarded", _guarded_or_die)
    b = run_batch([folder], tmp_path / "out", workers=2, plots=False)
    st = _status(b)
    assert st.pop("b_die") == {"error"}
    assert st == {"a": {"feasible"}, "b": {"feasible"}, "c": {"feasible"}, "d": {"feasible"}, "e": {"feasible"},
                  "far": {"unreachable"}}
    (row,) = [r for r in b.rows if r.problem == "b_die"]
    assert "worker process died" in row.message
    assert b.exit_code == 1 and sum(b.met.values()) == 6


def test_a_dead_worker_in_a_given_pool_leaves_no_problem_unreported(folder, tmp_path, monkeypatch, write_problem):
    """On a caller's pool (not rebuilt), the problems lost with a dead worker are error rows, none missing."""
    write_problem(folder, "b_die")
    monkeypatch.setattr(batch_mod, "_guarded", _guarded_or_die)
    with ProcessPoolExecutor(max_workers=2) as pool:
        b = run_batch([folder], tmp_path / "out", plots=False, executor=pool)
    st = _status(b)
    assert set(st) == {"a", "b", "b_die", "c", "far"}
    assert st["b_die"] == {"error"} and b.met["b_die"] is False and b.exit_code == 1
    assert all(s <= {"feasible", "unreachable", "error"} and len(s) == 1 for s in st.values())


@pytest.mark.parametrize("workers", [0, 2, "dask"])
def test_too_short_timeout_gives_a_timeout_row(folder, tmp_path, workers):
    """A problem that needs longer than the per-problem timeout is a timeout row; the batch completes.

    In-process and on the local pool the alarm cuts it short; a dask worker runs tasks in threads,
    where the solver's loops check the deadline instead.
    """
    # m_line_blend with a 200 000-interval toppra grid per segment: toppra alone takes over 30 s, far longer than
    # the 8 s timeout; 8 s leaves a cold worker room to import and solve the cheap problems on a loaded machine
    slow = (PROBLEMS / "m_line_blend.yaml").read_text() + "options: {toppra: {grid: 200000}}\n"
    (folder / "slow.yaml").write_text(slow)
    executor, close = make_executor(2, "local") if workers == "dask" else (None, lambda: None)
    try:
        b = run_batch([folder], tmp_path / "out", workers=2 if workers == "dask" else workers, plots=False,
                      timeout=8.0, executor=executor)
    finally:
        close()
    # Cut short, not run to the end: a timeout row, one only, in place of the problem's planner rows.
    st = _status(b)
    assert st.pop("m_line_blend") == {"timeout"}
    assert st == {"a": {"feasible"}, "b": {"feasible"}, "c": {"feasible"}, "far": {"unreachable"}}
    (row,) = [r for r in b.rows if r.problem == "m_line_blend"]
    assert row.message == "timed out after 8 s" and row.expected == "feasible"
    assert b.met["m_line_blend"] is False and b.exit_code == 1
    assert not (tmp_path / "out" / "m_line_blend" / "result.json").exists()  # so --resume retries it


def test_timeout_inside_a_back_end_is_not_swallowed(tmp_path, write_problem, monkeypatch):
    """A timeout that strikes inside TOPPRA (which wraps the back-end's exceptions) is still a timeout row."""
    import planner.timing.toppra_ as toppra_mod
    import planner.timing.toppra_lib as toppra_lib

    def slow_toppra(*args, **kwargs):
        time.sleep(5.0)
        raise AssertionError("the timeout did not strike")

    monkeypatch.setattr(toppra_mod.reach, "solve", lambda *args: None)  # toppra's own solver, the fallback
    monkeypatch.setattr(toppra_lib.algo, "TOPPRA", slow_toppra)
    path = write_problem(tmp_path / "in", "p")
    path.write_text(path.read_text().replace("[cubic, toppra]", "[toppra]"))
    b = run_batch([path], tmp_path / "out", workers=0, plots=False, timeout=0.5)
    assert [(r.problem, r.status) for r in b.rows] == [("p", "timeout")]


def test_a_file_without_expected_is_expected_feasible(tmp_path, write_problem):
    """No expected: block means feasible is expected: a target out of reach makes the file invalid (exit 3),
    where the same file expecting unreachable is solved and met."""
    src = tmp_path / "in"
    write_problem(src, "mine", text=UNREACHABLE.replace("name: far", "name: mine").replace(
        "expected: {status: unreachable}\n", ""))
    b = run_batch([src], None, workers=0, plots=False)
    assert b.met == {} and b.exit_code == 3
    ((_, message),) = b.invalid
    assert "the task is unreachable (if that is the point, say so with expected: {status: unreachable})" in message


def test_invalid_files_are_reported_and_the_rest_solved(tmp_path, write_problem, bad_problems):
    """run_batch lists each invalid file with its message (exit code 3) and solves the valid ones."""
    src = tmp_path / "in"
    write_problem(src, "good")
    expected = bad_problems(src)
    b = run_batch([src], None, workers=0, plots=False)
    assert sorted(b.invalid) == sorted((str(p), m) for p, m in expected.items())
    assert _status(b) == {"good": {"feasible"}} and b.exit_code == 3


def _no_pool(*args, **kwargs):
    raise AssertionError("a process pool was started")


def test_one_problem_or_one_worker_runs_in_this_process(folder, tmp_path, monkeypatch, write_problem):
    """A single problem on 2 workers, or many on 1 worker, start no pool and give the in-process rows."""
    ref = run_batch([folder], tmp_path / "o0", workers=0, plots=False)
    monkeypatch.setattr(batch_mod, "make_executor", _no_pool)
    one = run_batch([folder / "a.yaml"], tmp_path / "o1", workers=2, plots=False)
    assert _key(one.rows) == [k for k in _key(ref.rows) if k[0] == "a"]
    _assert_same_rows(run_batch([folder], tmp_path / "o2", workers=1, plots=False).rows, ref.rows)


def _swallows_ctrl_c(path, *args):
    """solve_file in a back end that turns the KeyboardInterrupt of a Ctrl-C into its own error."""
    if "b" in Path(path).stem:
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(5.0)
        except KeyboardInterrupt:
            raise RuntimeError("the back end's own error") from None
    return _REAL_SOLVE_FILE(path, *args)


def test_ctrl_c_in_process_stops_the_batch_even_when_a_back_end_swallows_it(folder, tmp_path, monkeypatch):
    """In-process, Ctrl-C during a problem stops the batch (exit 130) with the problems before it, even when
    the back end turns the KeyboardInterrupt into an error of its own."""
    monkeypatch.setattr(batch_mod, "solve_file", _swallows_ctrl_c)
    b = run_batch([folder], tmp_path / "out", workers=0, plots=False)
    assert b.interrupted and b.exit_code == 130
    assert set(_status(b)) == {"a"}  # the files in order: a, b (struck), c, far
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
