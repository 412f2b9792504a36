"""Geometric paths: waypoints to paths q(s) or Cartesian curves p(s)."""
