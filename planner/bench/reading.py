"""Section 5: what the measured numbers say, as sentences computed from the rows.

Every number in a sentence is read from a row; words such as "shorter", "slower" or "ahead"
are chosen by comparing those numbers, never written in advance.
"""

from __future__ import annotations

from planner.bench.aggregate import GAP_TARGET_PCT, overshoot
from planner.bench.cases import M_PROBLEMS
from planner.bench.methods import FIXED, FIXED_TORQUE, README, README_TORQUE
from planner.bench.table import Row, one, pick, with_ratio
from planner.verify import RATIO_TOL

_LIMIT = {"max_vel_ratio": "velocity", "max_acc_ratio": "acceleration", "max_torque_ratio": "torque"}


def _worst(rows: list[Row], cases: list[str], method: str) -> tuple[float, str, str] | None:
    """Largest verifier ratio of ``method`` over ``cases``: (ratio, limit name, case)."""
    best = None
    for r in rows:
        if r.section == "quality" and r.method == method and r.case in cases and r.metric in _LIMIT:
            if best is None or r.value > best[0]:
                best = (r.value, _LIMIT[r.metric], r.case)
    return best


def _pct(x: float) -> str:
    return f"{100 * (x - 1):.1f}%"


def _group(rows: list[Row], prefix: str) -> str | None:
    for r in rows:
        if r.metric == "feasible_count" and r.case.startswith(prefix + " ("):
            return r.case
    return None


def _feasible(rows: list[Row], case: str, method: str) -> bool:
    r = one(rows, section="quality", case=case, method=method, metric="feasible")
    return r is not None and r.value == 1.0


def _cases_of(rows: list[Row], kind_suffix: str) -> list[str]:
    return list(dict.fromkeys(r.case for r in rows if r.section == "quality" and r.metric == "ok"
                              and r.case.startswith("rand") and r.case.endswith("+tau") == (kind_suffix == "+tau")))


def feasibility(rows: list[Row]) -> list[str]:
    """Ours against (b) and (c): overshoots, and our feasibility on those paths."""
    out = []
    for prefix, peer, suffix, name in (("random", README, "", "(b)"), ("random+tau", README_TORQUE, "+tau", "(c)")):
        g = _group(rows, prefix)
        cases = _cases_of(rows, suffix)
        if g is None or not cases:
            continue
        n = len(cases)
        over = [c for c in cases if (overshoot(rows, c, peer) or 0.0) > 1 + RATIO_TOL]
        ours = [c for c in cases if _feasible(rows, c, "toppra")]
        ours_where = [c for c in over if c in ours]
        w = _worst(rows, cases, peer)
        txt = (f"{'With' if suffix else 'Without'} torque bounds ({n} random paths): {name} overshoots on "
               f"{len(over)}/{n}")
        if w is not None and over:
            txt += f", by up to {_pct(w[0])} in {w[1]} ({w[2]})"
        txt += f"; our toppra is feasible on {len(ours)}/{n}"
        if over:
            txt += f", and on {len(ours_where)}/{len(over)} of the paths where {name} overshoots"
        ow = _worst(rows, cases, "toppra")
        if ow is not None:
            txt += f" (its largest ratio: {ow[0]:.6f}, {ow[1]})"
        out.append(txt + ".")
    m_cases = [c for c in M_PROBLEMS if one(rows, case=c, method="toppra", metric="ok")]
    if m_cases:
        bits = []
        for peer, name in ((README, "(b)"), (README_TORQUE, "(c)")):
            ran = [c for c in m_cases if one(rows, case=c, method=peer, metric="ok")]
            over = [c for c in ran if (overshoot(rows, c, peer) or 0.0) > 1 + RATIO_TOL]
            if ran:
                w = _worst(rows, ran, peer)
                bits.append(f"{name} overshoots on {len(over)}/{len(ran)}"
                            + (f" (worst {_pct(w[0])} in {w[1]}, {w[2]})" if w and over else ""))
        feas = [c for c in m_cases if _feasible(rows, c, "toppra")]
        out.append(f"On the M problems {', '.join(bits)}; our toppra is feasible on {len(feas)}/{len(m_cases)}.")
    return out


def optimality(rows: list[Row]) -> list[str]:
    """Our gap to the converged optimum, and (b)/(c) durations against ours."""
    out = []
    gaps = pick(rows, section="quality", method="toppra", metric="gap_to_optimum_pct")
    if gaps:
        k = sum(r.value <= GAP_TARGET_PCT for r in gaps)
        worst = max(gaps, key=lambda r: r.value)
        unconv = [r.case for r in pick(rows, section="quality", method="optimum", metric="converged") if r.value == 0]
        txt = (f"Our toppra is within {GAP_TARGET_PCT}% of the converged optimum on {k}/{len(gaps)} cases "
               f"(largest gap {worst.value:+.3f}%, {worst.case})")
        out.append(txt + ".")
        if unconv:
            caps = {r.case: r.value for r in pick(rows, section="quality", method="optimum", metric="n_final")}
            ex = [(k, r) for k, r in with_ratio(pick(rows, section="quality", method="optimum",
                                                     metric="extrapolated_duration_s")) if k]
            txt = (f"On {len(unconv)} case(s) the refinement reached its cap (N = {max(caps[c] for c in unconv):.0f}) "
                   "before the duration settled to 0.01%")
            if ex:
                k_min, worst = min(ex, key=lambda kr: kr[0])  # the extrapolated limit furthest below ours
                txt += (f"; against the geometric extrapolation of its last refinements our largest gap is "
                        f"{100 * (1 / k_min - 1):+.3f}% ({worst.case})")
            out.append(txt + ".")
    for g_prefix, peer, name in (("random", README, "(b)"), ("random+tau", README_TORQUE, "(c)")):
        g = _group(rows, g_prefix)
        med = one(rows, case=g, method=peer, metric="duration_vs_toppra_median") if g else None
        lo = one(rows, case=g, method=peer, metric="duration_vs_toppra_min") if g else None
        if med is None or lo is None:
            continue
        word = "shorter" if med.value < 1 else "longer"
        gp = one(rows, case=g, method=peer, metric="gap_to_optimum_pct_median")
        go = one(rows, case=g, method="toppra", metric="gap_to_optimum_pct_median")
        txt = (f"{name}'s trajectories are {word} than ours by a median {abs(100 * (med.value - 1)):.3f}% "
               f"({g}; shortest {lo.value:.4f}x ours)")
        if gp is not None and go is not None:
            txt += f"; median gap to the optimum {gp.value:+.3f}% for {name}, {go.value:+.3f}% for ours"
        out.append(txt + ".")
    for peer, name in ((README, "(b)"), (README_TORQUE, "(c)")):
        d = [kr for kr in with_ratio(pick(rows, section="quality", method=peer, metric="duration_s"))
             if kr[1].case in M_PROBLEMS]
        if d:
            (k_lo, lo), (k_hi, hi) = min(d, key=lambda kr: kr[0]), max(d, key=lambda kr: kr[0])
            if lo is hi:
                out.append(f"On {lo.case} {name} takes {k_lo:.4f}x our duration.")
            else:
                out.append(f"On the M problems {name} takes {k_lo:.4f}x ({lo.case}) to {k_hi:.4f}x "
                           f"({hi.case}) our duration.")
    for fixed, peer, name in ((FIXED, README, "(b')"), (FIXED_TORQUE, README_TORQUE, "(c')")):
        cases = list(dict.fromkeys(r.case for r in pick(rows, section="quality", method=fixed, metric="ok")))
        w_fixed, w_peer = _worst(rows, cases, fixed), _worst(rows, cases, peer)
        if w_fixed and w_peer:
            word = "falls" if w_fixed[0] < w_peer[0] else "does not fall"
            out.append(f"Changing toppra's defaults as in {name}: the worst ratio over the same {len(cases)} cases "
                       f"{word} from {w_peer[0]:.4f} ({w_peer[1]}) to {w_fixed[0]:.4f} ({w_fixed[1]}).")
    return out


def other_methods(rows: list[Row]) -> list[str]:
    """Ruckig and the baselines against ours."""
    out = []
    for g in dict.fromkeys(r.case for r in rows if r.metric == "duration_vs_toppra_median"):
        for m in ("ruckig", "topp_jerk"):
            r = one(rows, case=g, method=m, metric="duration_vs_toppra_median")
            f = one(rows, case=g, method=m, metric="feasible_count")
            if r is not None and f is not None:
                n = round(f.value / f.ratio) if f.ratio else 0
                out.append(f"{m} (jerk-limited) on {g}: median duration {r.value:.3f}x ours, feasible on "
                           f"{int(f.value)}/{n}.")
    m_ruck = [r for r in pick(rows, section="quality", method="ruckig", metric="duration_s") if r.case in M_PROBLEMS]
    if m_ruck:
        worst = max(m_ruck, key=lambda r: r.ratio or 0)
        out.append(f"ruckig's longest M-problem duration against ours: {worst.case}, {worst.value:.3f} s = "
                   f"{worst.ratio:.2f}x ours.")
    for g in dict.fromkeys(r.case for r in rows if r.metric == "duration_vs_toppra_median"):
        found = [(m, one(rows, case=g, method=m, metric="duration_vs_toppra_median"),
                  one(rows, case=g, method=m, metric="feasible_count")) for m in ("lspb", "cubic", "spline")]
        base = [(m, d, f) for m, d, f in found if d is not None and f is not None]
        if base:
            out.append(f"Baselines on {g}: median duration " + ", ".join(
                f"{m} {d.value:.2f}x ours (feasible {int(f.value)}/{round(f.value / f.ratio) if f.ratio else 0})"
                for m, d, f in base) + ".")
    return out


def speed(rows: list[Row]) -> list[str]:
    """Solve times, the torque constraint's cost, Ruckig, the verifier, batch scaling, convergence."""
    out = []
    for g_prefix, peer, name in (("random", README, "(b)"), ("random+tau", README_TORQUE, "(c)")):
        g = _group(rows, g_prefix)
        r = one(rows, case=g, method=peer, metric="solve_ms_median") if g else None
        ours = one(rows, case=g, method="toppra", metric="solve_ms_median") if g else None
        if r is None or ours is None or r.ratio is None:
            continue
        word = "ahead" if r.ratio > 1 else "behind"
        out.append(f"Solve time on {g}: ours {ours.value:.1f} ms, {name} {r.value:.1f} ms (median per-path ratio "
                   f"{r.ratio:.2f}x ours): we are {word} (our time includes the self-check between grid points "
                   "and its re-solves).")
    shares = pick(rows, section="solve_time", method="toppra", metric="one_pass_share_median")
    if shares:
        out.append("One toppra pass (parameterize on the planner's grid, no self-check) is a median "
                   + ", ".join(f"{100 * r.value:.0f}% ({r.case})" for r in shares)
                   + " of our solve time; the rest is the self-check between grid points and its re-solves.")
    for g in dict.fromkeys(r.case for r in rows if r.metric == "torque_cost_median"):
        costs = {r.method: r.value for r in pick(rows, case=g, metric="torque_cost_median")}
        if "toppra" in costs:
            txt = f"The torque constraint multiplies our solve time by {costs['toppra']:.2f} ({g})"
            if README_TORQUE in costs:
                txt += f"; toppra's JointTorqueConstraint multiplies (b)'s by {costs[README_TORQUE]:.2f}"
            out.append(txt + ".")
    r = one(rows, section="micro", method="ruckig", metric="us_per_calculate")
    if r is not None:
        out.append(f"ruckig: {r.value:.1f} us per calculation on random 5-DoF states"
                   + (f", {r.ratio:.2g} of our toppra's time per free-motion segment" if r.ratio else "") + ".")
    r = one(rows, section="micro", method="verify", metric="verify_ms_per_traj_s")
    if r is not None:
        out.append(f"The verifier needs {r.value:.1f} ms per second of trajectory at 1 kHz (median over {r.case}).")
    tot = one(rows, section="micro", case="m_line", metric="total_ms")
    if tot is not None:
        parts = [kr for kr in with_ratio(pick(rows, section="micro", case="m_line")) if kr[1].metric != "total_ms"]
        if parts:
            share, big = max(parts, key=lambda kr: kr[0])
            name = big.metric if big.method == "end_to_end" else f"{big.method} planning"
            out.append(f"m_line end to end takes {tot.value / 1e3:.2f} s; the largest part is {name} "
                       f"({100 * share:.0f}%).")
    two = one(rows, section="batch", case="2 workers", metric="problems_per_s")
    dask = one(rows, section="batch", case="dask LocalCluster, 2 workers", metric="problems_per_s")
    if two is not None and two.ratio is not None:
        txt = f"Batch: 2 local workers run {two.ratio:.2f}x the problems per second of 1"
        if dask is not None and dask.ratio is not None:
            txt += f"; the dask LocalCluster with 2 workers {dask.ratio:.2f}x"
        out.append(txt + ".")
    for case in dict.fromkeys(r.case for r in rows if r.section == "convergence"):
        gaps = [r for r in pick(rows, section="convergence", case=case, metric="gap_to_optimum_pct")]
        times = {r.method: r for r in pick(rows, section="convergence", case=case, metric="solve_ms")}
        if len(gaps) >= 2:
            lo, hi = gaps[0], gaps[-1]
            t_hi = times.get(hi.method)
            out.append(f"Convergence on {case}: the gap falls from {lo.value:+.3f}% at {lo.method.split()[-1]} to "
                       f"{hi.value:+.4f}% at {hi.method.split()[-1]}"
                       + (f", at {t_hi.ratio:.1f}x the solve time of N=400" if t_hi and t_hi.ratio else "") + ".")
    return out


def reading(rows: list[Row]) -> list[str]:
    """Every statement of section 5."""
    return feasibility(rows) + optimality(rows) + other_methods(rows) + speed(rows)
