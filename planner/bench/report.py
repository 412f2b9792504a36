"""``benchmarks.md``: the header, one table per section, and the reading (section 5)."""

from __future__ import annotations

from planner.bench.aggregate import GAP_TARGET_PCT
from planner.bench.methods import FIXED, FIXED_TORQUE, README, README_TORQUE
from planner.bench.reading import reading
from planner.bench.speed import speed_table
from planner.bench.table import Row, fmt, md_table, one, pick, ratio_of, value_of
from planner.bench.task_space import task_space_section

LABELS = {
    "toppra": "toppra (ours)", "ruckig": "ruckig (ours)", "topp_jerk": "topp_jerk (ours)",
    README: "(b) toppra README", README_TORQUE: "(c) toppra JointTorqueConstraint",
    FIXED: "(b') (b) + ParametrizeConstAccel", FIXED_TORQUE: "(c') (c) + Interpolation + ParametrizeConstAccel",
    "lspb": "lspb (2 s/segment)", "cubic": "cubic (2 s/segment)", "spline": "spline (2 s/segment)",
}


TASK_SPACE_TEXT = (
    "Tool speed, tool acceleration and liquid tilt (issue 12). No other time-parameterisation tool has a "
    "liquid-tilt constraint, so the peer is what a user does today: the unconstrained time-optimal trajectory "
    "slowed down uniformly (one time factor k for the whole trajectory, the smallest after which every "
    "segment holds the exact limits). Ours imposes the cones as inner 32-gons; its conservatism is measured "
    "as the duration against 256-gons. Where Drake is installed (`pip install drake`, the optional extra), "
    "Drake's Toppra runs with its frame acceleration limit: a box on the tool's acceleration, here the box "
    "inside the tilt cone of an upright glass (|a_x|, |a_y| <= tan(theta) (g - c) / sqrt(2), a_z >= -c), the "
    "shortest verified over c in {0.02, 0.05, 0.1, 0.2} g, on the same 400-interval grids.")


def label(method: str) -> str:
    return LABELS.get(method, method)


def to_markdown(rows: list[Row], header: dict) -> str:
    """The whole report."""
    s = header["settings"]
    parts = [
        "# Benchmarks",
        f"`planner bench{' --quick' if s['quick'] else ''}`, started {header['started']}, wall time "
        f"{header['wall_s']:.0f} s. Every figure is a median over up to {s['repeats']} runs (after two, a method "
        f"stops repeating once its runs took {s['budget_s']:g} s); every ratio is against a peer measured in the "
        "same run (column `ratio_to` of `benchmarks.csv`, one row per measurement). Verification: "
        "`planner.verify` at 1 kHz, a ratio <= 1 + 1e-6 passes. Section wall times: "
        + ", ".join(f"{k} {v:.0f} s" for k, v in header.get("sections_s", {}).items()) + ".",
        _machine(header),
        "## 1. Trajectory quality",
        _legend(),
        "### M problems", _quality_table(rows, ["m_free", "m_line", "m_line_blend", "m_line_torque"]),
        "### Random 5-DoF free paths",
        f"{s['n_random']} seeded paths through 5 joint waypoints (uniform in [-1.5, 1.5] rad), v = 2 rad/s, "
        "a = 7 rad/s^2, resting at each waypoint; the torque twin bounds each joint at 85% of our unconstrained "
        "toppra's peak torque, at least a quarter of the way from the static gravity torque along the path to "
        "that peak. Per method: paths feasible, paths with any ratio above 1, duration against ours (median, "
        "range over paths), gap to the optimum, and the worst verifier ratios over the paths.",
        _random_table(rows),
        "## 2. Solve time", _solve_tables(rows),
        "## 3. Batch scaling", _batch_table(rows),
        "## 4. Convergence against the grid size",
        "Our `solve_segment` (what the `toppra` planner runs per segment, its self-check between grid points "
        "included) on "
        "`grid_for(path, N)`: N uniform intervals merged with the spline's knots (grid points below). Duration as "
        "a gap to the converged optimum; time as a ratio to N = 400, the planner's default for spline paths.",
        _convergence_tables(rows),
        "## 5. Speed at the limit",
        "Wall times of `planner` in fresh interpreters (medians) and our solvers against their peers, all from "
        "this run; `results/` as committed at HEAD.",
        speed_table(rows),
        "## 6. Reading",
        "Each statement below is computed from the rows above.",
        "\n".join(f"- {line}" for line in reading(rows)),
        "## 7. Task-space limits",
        TASK_SPACE_TEXT,
        task_space_section(rows),
    ]
    return "\n\n".join(parts) + "\n"


def _machine(header: dict) -> str:
    m, v = header["machine"], header["versions"]
    body = [["CPU", m["cpu"]], ["cores", f"{m['cores']} logical, {m['usable_cores']} usable"], ["Python", m["python"]],
            ["OS", m["os"]], ["load average at start (1, 5, 15 min)", m["load_average"]]]
    return ("## Machine and versions\n\n" + md_table(["", ""], body) + "\n\n"
            + md_table(list(v), [list(v.values())]))


def _legend() -> str:
    return ("Methods: (a) our `toppra`; (b) toppra as its README shows it (`SplineInterpolator` through the path's "
            "knots, default `JointVelocityConstraint` + `JointAccelerationConstraint`, default gridpoints and "
            "parametrizer); (c) (b) plus `JointTorqueConstraint` (default Collocation) with Pinocchio's `rnea`, on "
            "torque-bounded cases; (d) our `ruckig` (jerk-limited, 50 rad/s^3) and `topp_jerk` where registered; "
            "(e) the 2 s-per-segment baselines. (b') and (c') change the two toppra defaults named, to show where "
            "(b) and (c) overshoot from. Gap: duration over the converged optimum (our toppra, margin 0, grid "
            "doubled until the duration changes by < 0.01%), minus 1.")


def _quality_table(rows: list[Row], cases: list[str]) -> str:
    body = []
    for case in cases:
        opt = one(rows, section="quality", case=case, method="optimum", metric="duration_s")
        conv = one(rows, section="quality", case=case, method="optimum", metric="converged")
        if opt is not None:
            nf = one(rows, section="quality", case=case, method="optimum", metric="n_final")
            body.append([case, "optimum", f"({'converged' if value_of(conv) else 'cap'} at N = "
                         f"{fmt(value_of(nf), '.0f')})", fmt(opt.value, ".4f"), "", "", "", "", ""])
            ex = one(rows, section="quality", case=case, method="optimum", metric="extrapolated_duration_s")
            if ex is not None:
                body.append([case, "optimum, extrapolated", "", fmt(ex.value, ".4f"), "", "", "", "", ""])
        for r in pick(rows, section="quality", case=case, metric="ok"):
            m = r.method
            get = lambda metric: one(rows, section="quality", case=case, method=m, metric=metric)  # noqa: E731
            d, gap, feas = get("duration_s"), get("gap_to_optimum_pct"), get("feasible")
            v, a, t = get("max_vel_ratio"), get("max_acc_ratio"), get("max_torque_ratio")
            body.append([case, label(m), "yes" if value_of(feas) else ("no" if feas else "failed"),
                         fmt(value_of(d), ".4f"), fmt(ratio_of(d), ".4f"), fmt(value_of(gap), "+.3f"),
                         fmt(value_of(v), ".5f"), fmt(value_of(a), ".5f"), fmt(value_of(t), ".5f")])
    return md_table(["case", "method", "feasible", "duration s", "x ours", "gap %", "max v/v_max", "max a/a_max",
                     "max tau/tau_max"], body)


def _random_table(rows: list[Row]) -> str:
    out = []
    groups = list(dict.fromkeys(r.case for r in rows if r.metric == "feasible_count"))
    for g in groups:
        body = []
        for r in pick(rows, section="quality", case=g, metric="feasible_count"):
            m = r.method
            get = lambda metric: one(rows, case=g, method=m, metric=metric)  # noqa: E731
            over, paths = get("overshoot_count"), get("paths")
            dmed, dmin = get("duration_vs_toppra_median"), get("duration_vs_toppra_min")
            dmax = get("duration_vs_toppra_max")
            gmed, gmax = get("gap_to_optimum_pct_median"), get("gap_to_optimum_pct_max")
            n = int(paths.value) if paths else 0
            rng = f"{fmt(value_of(dmin), '.4f')} - {fmt(value_of(dmax), '.4f')}" if dmin else ""
            body.append([label(m), f"{int(r.value)}/{n}", f"{int(over.value)}/{n}" if over else "",
                         fmt(value_of(dmed), ".4f"), rng, fmt(value_of(gmed), "+.3f"),
                         fmt(value_of(gmax), "+.3f"),
                         *(fmt(value_of(x), ".5f") for x in (get("max_vel_ratio_max"), get("max_acc_ratio_max"),
                                                             get("max_torque_ratio_max")))])
        out.append(f"**{g}**\n\n" + md_table(
            ["method", "feasible", "overshoots", "duration x ours (median)", "range", "gap % median", "gap % max",
             "worst v/v_max", "worst a/a_max", "worst tau/tau_max"], body))
        w = one(rows, case=g, method="toppra", metric=f"within_{GAP_TARGET_PCT}pct_count")
        total = one(rows, case=g, method="toppra", metric="paths")
        if w is not None and total is not None:
            out[-1] += (f"\n\nOur toppra within {GAP_TARGET_PCT}% of the optimum on {int(w.value)}/{int(total.value)} "
                        "paths.")
    return "\n\n".join(out)


def _solve_tables(rows: list[Row]) -> str:
    parts = []
    body = []
    for case in ["m_free", "m_line", "m_line_blend", "m_line_torque"]:
        for r in pick(rows, section="solve_time", case=case, metric="solve_ms"):
            if r.method in ("lspb", "cubic", "spline"):
                continue
            body.append([case, label(r.method), fmt(r.value, ".2f"), fmt(r.ratio, ".3f")])
        tc = one(rows, section="solve_time", case=case, method="toppra", metric="torque_cost")
        if tc is not None:
            body.append([case, "toppra: with torque / without (m_line)", "", fmt(tc.value, ".3f")])
    parts.append("Per M problem (solve ms, median; x ours):\n\n"
                 + md_table(["case", "method", "solve ms", "x ours"], body))
    body = []
    for r in pick(rows, section="solve_time", metric="solve_ms_median"):
        body.append([r.case, label(r.method), fmt(r.value, ".2f"), fmt(r.ratio, ".3f")])
    for r in pick(rows, section="solve_time", metric="one_pass_share_median"):
        body.append([r.case, f"{label(r.method)}: one pass without self-check, share", "", fmt(r.value, ".3f")])
    for r in pick(rows, section="solve_time", metric="torque_cost_median"):
        body.append([r.case, f"{label(r.method)}: torque cost (with / without torque)", "", fmt(r.value, ".3f")])
    parts.append("Random paths (median over paths of each path's median; x ours is the median of the per-path "
                 "ratios):\n\n" + md_table(["paths", "method", "solve ms", "x ours"], body))
    body = []
    for r in pick(rows, section="micro", metric=lambda x: x in ("us_per_calculate", "verify_ms_per_traj_s")):
        what = ("ruckig `calculate`, us per call" if r.metric == "us_per_calculate"
                else "verifier, ms per second of trajectory")
        body.append([what, r.case, fmt(r.value, ".2f"), fmt(r.ratio, ".4f"), r.ratio_to])
    parts.append(md_table(["piece", "measured on", "value", "ratio", "ratio to"], body))
    body = []
    for r in pick(rows, section="micro", case="m_line"):
        name = r.metric if r.method == "end_to_end" else f"plan_ms: {r.method}"
        body.append([name, fmt(r.value, ".1f"), fmt(r.ratio, ".3f")])
    parts.append("m_line end to end (load, IK and joint paths, every planner, verification, outputs with figures "
                 "to a temp dir; verification is the rest of `solve`):\n\n"
                 + md_table(["part", "ms", "share of total"], body))
    body = []
    for r in pick(rows, section="micro", method=lambda m: m in ("ik_path", "per_point")):
        body.append([f"{r.method}: {r.metric}", r.case, fmt(r.value, ".3g"), fmt(r.ratio, ".3f"), r.ratio_to])
    if body:
        parts.append("IK along a Panda line (the full pose at every sample; `per_point`: one robust solve per "
                     "sample, seeded by the previous one):\n\n"
                     + md_table(["piece", "measured on", "value", "ratio", "ratio to"], body))
    return "\n\n".join(parts)


def _batch_table(rows: list[Row]) -> str:
    body = []
    for r in pick(rows, section="batch", metric="problems_per_s"):
        st = one(rows, section="batch", case=r.case, metric="startup_s")
        met = one(rows, section="batch", case=r.case, metric="problems_met")
        body.append([r.case, fmt(r.value, ".2f"), fmt(r.ratio, ".3f"), fmt(value_of(st), ".2f"),
                     f"{int(met.value)}" if met else ""])
    return ("Generated free-motion problems (2-3 joint waypoints, planners cubic and toppra, outputs without "
            "figures); the executor is started and warmed before the clock starts.\n\n"
            + md_table(["executor", "problems/s", "x 1 worker", "start-up s", "met expected"], body))


def _convergence_tables(rows: list[Row]) -> str:
    out = []
    for case in dict.fromkeys(r.case for r in rows if r.section == "convergence"):
        opt = one(rows, section="convergence", case=case, method="optimum", metric="duration_s")
        body = []
        for r in pick(rows, section="convergence", case=case, metric="duration_s"):
            if r.method == "optimum":
                continue
            g, t, n = (one(rows, section="convergence", case=case, method=r.method, metric=metric)
                       for metric in ("gap_to_optimum_pct", "solve_ms", "grid_points"))
            body.append([r.method.replace("toppra ", ""), fmt(value_of(n), ".0f"), fmt(r.value, ".6f"),
                         fmt(value_of(g), "+.4f"), fmt(value_of(t), ".1f"), fmt(ratio_of(t), ".3f")])
        ex = one(rows, section="convergence", case=case, method="optimum", metric="extrapolated_duration_s")
        nf = one(rows, section="convergence", case=case, method="optimum", metric="n_final")
        lc = one(rows, section="convergence", case=case, method="optimum", metric="last_change_pct")
        note = f", refined to N = {fmt(value_of(nf), '.0f')}"
        if lc is not None and lc.value >= 0.01:
            note += f", last change {lc.value:.4f}%, not settled to 0.01%"
        if ex is not None:
            note += f"; extrapolated limit {ex.value:.6f} s"
        out.append(f"**{case}** (optimum {fmt(value_of(opt), '.6f')} s{note})\n\n"
                   + md_table(["N", "grid points", "duration s", "gap %", "solve ms", "x N=400"], body))
    return "\n\n".join(out)
