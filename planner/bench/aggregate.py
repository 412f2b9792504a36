"""Summary rows over the random paths, computed from the per-path rows (and only from them)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from planner.bench.table import Row, one
from planner.verify import RATIO_TOL

if TYPE_CHECKING:
    from planner.bench.quality import CaseResult

GAP_TARGET_PCT = 0.3  # the duration gap to the optimum our toppra is counted against


def overshoot(rows: list[Row], case: str, method: str) -> float | None:
    """Largest verifier ratio (velocity, acceleration, torque) of ``method`` on ``case``, or None."""
    vals = [r.value for r in rows if r.case == case and r.method == method and r.section == "quality"
            and r.metric in ("max_vel_ratio", "max_acc_ratio", "max_torque_ratio")]
    return max(vals) if vals else None


def is_feasible(rows: list[Row], case: str, method: str) -> bool:
    r = one(rows, section="quality", case=case, method=method, metric="feasible")
    return r is not None and r.value == 1.0


def group_label(kind: str, n: int) -> str:
    return f"{kind} ({n} paths)"


def aggregate(rows: list[Row], kind: str, cases: list[str], peer: str) -> list[Row]:
    """Rows over ``cases`` (one random variant): per method counts, medians and worst values.

    ``peer`` is toppra's README form on this variant, (b) or (c): the rows
    ``feasible_where_peer_overshoots`` count the paths where it overshoots and ours is feasible.
    """
    if not cases:
        return []
    label = group_label(kind, len(cases))
    out: list[Row] = []
    in_group = set(cases)
    q = [r for r in rows if r.case in in_group]
    methods = list(dict.fromkeys(r.method for r in q if r.metric == "ok"))
    for m in methods:
        mine = [r for r in q if r.method == m]

        def vals(metric, field="value"):
            return [getattr(r, field) for r in mine if r.metric == metric and getattr(r, field) is not None]

        ran = [r.case for r in mine if r.metric == "ok"]
        feas = sum(vals("feasible"))
        over = [c for c in ran if (overshoot(q, c, m) or 0.0) > 1 + RATIO_TOL]
        out += [Row("quality", label, m, "paths", float(len(ran))),
                Row("quality", label, m, "feasible_count", float(feas), feas / len(ran), "paths"),
                Row("quality", label, m, "overshoot_count", float(len(over)), len(over) / len(ran), "paths")]
        if m != "toppra" and vals("duration_s", "ratio"):
            d = vals("duration_s", "ratio")
            out += [Row("quality", label, m, "duration_vs_toppra_median", float(np.median(d)), float(np.median(d)),
                        "toppra"),
                    Row("quality", label, m, "duration_vs_toppra_max", float(np.max(d)), float(np.max(d)), "toppra"),
                    Row("quality", label, m, "duration_vs_toppra_min", float(np.min(d)), float(np.min(d)), "toppra")]
        gaps = vals("gap_to_optimum_pct")
        if gaps:
            out += [Row("quality", label, m, "gap_to_optimum_pct_median", float(np.median(gaps)),
                        1 + float(np.median(gaps)) / 100, "optimum"),
                    Row("quality", label, m, "gap_to_optimum_pct_max", float(np.max(gaps)),
                        1 + float(np.max(gaps)) / 100, "optimum")]
            if m == "toppra":
                k = sum(g <= GAP_TARGET_PCT for g in gaps)
                out.append(Row("quality", label, m, f"within_{GAP_TARGET_PCT}pct_count", float(k), k / len(gaps),
                               "paths"))
        for metric in ("max_vel_ratio", "max_acc_ratio", "max_torque_ratio"):
            if vals(metric):
                out.append(Row("quality", label, m, metric + "_max", float(np.max(vals(metric))),
                               float(np.max(vals(metric))), "limit"))
        solve = [r for r in q if r.method == m and r.metric == "solve_ms"]
        if solve:
            rat = [r.ratio for r in solve if r.ratio is not None]
            out.append(Row("solve_time", label, m, "solve_ms_median", float(np.median([r.value for r in solve])),
                           float(np.median(rat)) if rat else None,
                           "toppra (median of per-path ratios)" if rat else ""))
        share = [r.ratio for r in q if r.method == m and r.metric == "one_pass_ms" and r.ratio is not None]
        if share:
            med = float(np.median(share))
            out.append(Row("solve_time", label, m, "one_pass_share_median", med, med, "toppra solve_ms"))
        cost = [r.value for r in q if r.method == m and r.metric == "torque_cost"]
        if cost:
            med = float(np.median(cost))
            out.append(Row("solve_time", label, m, "torque_cost_median", med, med, "same method without torque bounds"))
    peer_over = [c for c in cases if (overshoot(q, c, peer) or 0.0) > 1 + RATIO_TOL]
    if peer_over:
        k = sum(is_feasible(q, c, "toppra") for c in peer_over)
        out.append(Row("quality", label, "toppra", "feasible_where_peer_overshoots", float(k), k / len(peer_over),
                       peer))
    return out


def verify_cost(results: Iterable[CaseResult]) -> Row | None:
    """Median verifier wall time per second of trajectory over every verification of the run."""
    per_s = [ms / res.reports[m].duration_s for res in results for m, ms in res.verify_ms.items()
             if res.reports[m].duration_s > 0]
    if not per_s:
        return None
    v = float(np.median(per_s))
    return Row("micro", f"{len(per_s)} verifications", "verify", "verify_ms_per_traj_s", v, v / 1e3,
               "real time (1000 ms per s)")
