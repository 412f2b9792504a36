"""The arm as capsules, for planners that keep it clear of pillars (Bug2 chooses its side with it).

The verifier judges clearance with its own implementation (:mod:`planner.checks.geometry`).
"""

from __future__ import annotations

import numpy as np


def segment_circle_clearance(A: np.ndarray, B: np.ndarray, center: np.ndarray, radius: float) -> np.ndarray:
    """Distance in the xy plane from segments A->B (..., 3) to a vertical cylinder's surface, in [m]."""
    a, b = A[..., :2], B[..., :2]
    ab = b - a
    L2 = np.einsum("...j,...j->...", ab, ab)
    u = np.where(L2 > 0, np.einsum("...j,...j->...", center - a, ab) / np.maximum(L2, 1e-300), 0.0)
    u = np.clip(u, 0.0, 1.0)
    closest = a + u[..., None] * ab
    return np.linalg.norm(closest - center, axis=-1) - radius


def link_names(robot) -> list[str]:
    """Names of the capsules between chain points: the base column, then link 1..n."""
    return ["base"] + [f"link {i + 1}" for i in range(robot.n_joints)]
