"""Tolerances and defaults shared by code and tests (one place, so they cannot drift apart)."""

#: Geometric tolerance (normalised length units).  A link closer than this to an object's boundary
#: counts as touching, not overlapping; a penetration deeper than this is an overlap.
TOL_CONTACT = 1e-9

#: Default pinion radius of a rack-and-pinion prismatic joint (normalised units, the documentation (The model, The energy forward model)):
#: its transmission ratio is K = 1 / r.
DEFAULT_PINION_RADIUS = 0.15

#: Energies below this fraction of U_max are treated as "no contact" when deciding reachability.
ENERGY_EPS = 1e-9

#: Stated accuracy of the fast engine against the reference solver, as a fraction of U_max
#: (99th percentile / maximum over random pose and set-point pairs; see tests/energy).
FAST_TOL_P99 = 0.005
FAST_TOL_MAX = 0.02

#: Why 2 orientations of a rotating object are refused (pose grids, sweep configs, ``--nbeta``): beta is
#: periodic, so both neighbours of each orientation are the other one and the rotation derivative is 0.
NBETA_MESSAGE = ("nbeta must be 1 or at least 3 (with 2 orientations the rotation derivative is the difference "
                 "of one neighbour with itself)")
