"""The verifier's own machinery: finite differences of the samples, its clearance geometry,
typed violation records and the trajectory CSV reader."""
