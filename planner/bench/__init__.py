"""Benchmarks: ``planner bench [--quick]`` writes ``results/benchmarks.md`` and ``benchmarks.csv``.

One module per concern: ``cases`` (the M problems and seeded random paths), ``methods`` (ours and
toppra the way its README shows), ``optimum`` (the converged duration), ``quality`` (sections 1
and 2 per case), ``micro`` (Ruckig, the verifier, m_line end to end), ``scaling`` (batch),
``convergence`` (grid size), ``aggregate`` and ``reading`` (what the numbers say), ``report``
(Markdown), ``table`` (rows and CSV), ``machine`` (the header), ``run`` (all of it).
"""

from planner.bench.run import FULL, QUICK, Settings, measure, run_bench

__all__ = ["FULL", "QUICK", "Settings", "measure", "run_bench"]
