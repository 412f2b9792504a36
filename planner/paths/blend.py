"""Corner blending of a Cartesian polyline with a bounded deviation.

Each interior corner is replaced by the circular arc tangent to both lines whose distance from
the corner is the tolerance delta (the idea of Kunz & Stilman's blend radius, "Time-optimal
trajectory generation for path following with bounded acceleration and velocity", RSS 2012,
§IV). For an interior angle theta at the corner: the arc radius is
R = delta sin(theta/2) / (1 - sin(theta/2)) and it meets the lines at l = R / tan(theta/2) from the
corner; l is capped at half of each adjacent line, shrinking R (and the deviation) to fit.
"""

from __future__ import annotations

import numpy as np

from planner.paths.cartesian import Arc3, Curve, Line3


def blend_polyline(points: np.ndarray, tolerance: float) -> tuple[Curve, list[float]]:
    """Lines and arcs through ``points`` with every interior corner rounded.

    Args:
        points: Waypoints in [m]. Shape (k, 3), consecutive points distinct.
        tolerance: Largest distance from a corner to its arc in [m].

    Returns:
        The curve and, per interior corner, its actual deviation in [m] (below ``tolerance``
        where the adjacent lines are too short for the full arc; 0 for collinear corners).
    """
    P = np.asarray(points, float)
    k = len(P)
    starts = [P[0]]
    prims: list = []
    deviations: list[float] = []
    cursor = P[0]
    for i in range(1, k - 1):
        a, b, c = P[i - 1], P[i], P[i + 1]
        d1 = (b - a) / np.linalg.norm(b - a)
        d2 = (c - b) / np.linalg.norm(c - b)
        cos_turn = float(np.clip(d1 @ d2, -1.0, 1.0))
        theta = np.pi - np.arccos(cos_turn)  # interior angle at the corner
        if np.pi - theta < 1e-9 or theta < 1e-6:
            deviations.append(0.0)
            continue
        half = theta / 2
        R = tolerance * np.sin(half) / (1 - np.sin(half))
        ell = R / np.tan(half)
        cap = 0.5 * min(np.linalg.norm(b - cursor), np.linalg.norm(c - b))
        if ell > cap:
            ell = cap
            R = ell * np.tan(half)
        t1 = b - d1 * ell
        t2 = b + d2 * ell
        bis = (d2 - d1) / np.linalg.norm(d2 - d1)  # towards the inside of the corner
        center = b + bis * (R / np.sin(half))
        e1 = (t1 - center) / R
        e2 = d1  # the arc starts moving along the incoming direction
        sweep = np.pi - theta
        prims.append(Line3(cursor, t1))
        prims.append(Arc3(center, e1, e2, float(R), 0.0, float(sweep)))
        deviations.append(float(R / np.sin(half) - R))
        cursor = t2
    prims.append(Line3(cursor, P[-1]))
    del starts
    return Curve(tuple(p for p in prims if p.length > 0)), deviations
