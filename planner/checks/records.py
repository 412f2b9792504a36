"""Typed violation records: what failed, on which joint, when, by how much.

The verifier's findings are data, not prose: each failed check is a :class:`Violation`
``(kind, joint, t, value, limit)``. ``str(v)`` formats it as the sentence the summary tables
have always shown (``"velocity on joint 2 at t = 0.250 s: |3| rad/s exceeds 2 rad/s (ratio 1.5000)"``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

#: kind -> unit of ``value`` and ``limit`` (the judged rates and torque)
RATE_UNITS = {"velocity": "rad/s", "acceleration": "rad/s^2", "jerk": "rad/s^3", "torque": "N m"}

KINDS = (*RATE_UNITS, "position_limit", "position_jump", "velocity_jump", "rest_start", "rest_end",
         "waypoint", "path", "clearance_tool", "clearance_arm", "orientation", "derivative_mismatch")


@dataclass(frozen=True)
class Violation:
    """One failed check.

    Attributes:
        kind: One of :data:`KINDS`.
        joint: The joint, 1-based, or None for checks of the whole arm (waypoints, clearance).
        t: Time of the worst sample in [s], or None (a waypoint missed altogether).
        value: The measured value at the worst sample (signed for rates and torques; rad, m or
            rad/s as the kind implies).
        limit: The bound it broke (a clearance's margin, a range's violated end).
        where: What the record is about beyond the joint: ``"link 3"``, ``"pillar 0"``,
            ``"waypoint 2"``, ``"orientation"`` or ``"tool axis"``, the derivative a mismatch
            concerns (``"qd"``), or a range
            ``"[lo, hi]"`` for a position limit.
    """

    kind: str
    joint: int | None
    t: float | None
    value: float
    limit: float
    where: str = ""

    @property
    def ratio(self) -> float:
        """|value| / limit, the measure a rate, torque or mismatch is judged by."""
        return abs(self.value) / self.limit if self.limit else float("inf")

    def to_dict(self) -> dict:
        return {**asdict(self), "message": str(self)}

    def __str__(self) -> str:  # noqa: C901 - one sentence per kind
        k, j, t = self.kind, self.joint, self.t
        if k in RATE_UNITS:
            u = RATE_UNITS[k]
            return (f"{k} on joint {j} at t = {t:.3f} s: |{self.value:.4g}| {u} exceeds {self.limit:.4g} {u} "
                    f"(ratio {self.ratio:.4f})")
        if k == "position_limit":
            return f"position limit on joint {j} at t = {t:.3f} s: q = {self.value:.4f} rad outside {self.where}"
        if k in ("position_jump", "velocity_jump"):  # value: the rate beyond what the next derivative explains
            what, rate, by = ("positions", "rad/s", "velocity") if k == "position_jump" else \
                ("velocities", "rad/s^2", "acceleration")
            return (f"{k.split('_')[0]} jump on joint {j} at t = {t:.3f} s: the {what} change {self.value:.4g} {rate} "
                    f"faster than the {by} (claimed, or from the samples) explains")
        if k in ("rest_start", "rest_end"):
            return f"not at rest at the {k[5:]}: |qd| = {self.value:.3g} rad/s"
        if k == "waypoint":
            return f"{self.where} missed by {self.value * 1e3:.3f} mm (allowed {self.limit * 1e3:.3f} mm)"
        if k == "path":
            return f"path deviation {self.value * 1e3:.2f} mm at t = {t:.3f} s exceeds {self.limit * 1e3:.2f} mm"
        if k == "clearance_tool":
            return (f"tool {self.value * 1e3:.1f} mm from {self.where} at t = {t:.3f} s "
                    f"(margin {self.limit * 1e3:.1f} mm)")
        if k == "clearance_arm":
            link, pillar = self.where.split(" / ")
            return f"{link} hits {pillar} at t = {t:.3f} s (penetration {-self.value * 1e3:.1f} mm)"
        if k == "orientation":
            return f"tool {self.where} error {self.value:.4g} rad at t = {t:.3f} s exceeds {self.limit:g} rad"
        if k == "derivative_mismatch":
            ref = "inverse dynamics of the samples" if self.where == "tau" else "the positions' finite differences"
            return (f"claimed {self.where} on joint {j} at t = {t:.3f} s disagrees with {ref} by "
                    f"{abs(self.value):.4g} (tolerance {self.limit:.4g})")
        return f"{k} on joint {j} at t = {t}: {self.value:.4g} (limit {self.limit:.4g}) {self.where}".strip()


def messages(violations: list) -> list[str]:
    """The violations as sentences; plain strings (checks not yet typed) pass through."""
    return [str(v) for v in violations]
