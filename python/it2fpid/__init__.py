"""it2fpid: interval type-2 fuzzy PID controllers, exactly and fast.

The maths is in the Rust core (``it2fpid._core``); this package re-exports it and adds only
Python conveniences (the ``it2fpid`` command line).

Fuzzy map of the seed paper (Sections II and III), Table I rule base:

* :func:`fuzzy_map` - phi(s1, s2) of eqs. (11) and (14), closed form.
* :func:`type_reduce` - (yl, yr) of eq. (12), closed form.
* :func:`region` - Omega 1, 2, 3 of eq. (13).
* :func:`contours` - omega12 and omega23 of eq. (17), corrected.
* :func:`gradient` - grad phi where it exists.
* :func:`aggressiveness`, :func:`alpha_product_for_aggressiveness` - eq. (18) and its inverse.
* :class:`FuzzySystem` - the general rule grid with exact Karnik-Mendel type reduction.
* :func:`karnik_mendel` - eq. (12) for arbitrary firing intervals.

Y6 coaxial tricopter and inner loop of the case study (Section IV-A, Fig. 6):

* :class:`Tricopter` - rigid body on SO(3), six rotors, first-order motors, RK4.
* :class:`VelocityController` - geometric SE(3) velocity controller (Lee, Leok, McClamroch).
* :func:`simulate` - closed-loop flight under a Python callable or a built-in velocity source
  (:class:`VelocitySteps`, :class:`Waypoint`, a constant velocity); raises
  :class:`FlightDivergedError` (a ``ValueError``) when the state leaves its envelope.

The case study (Section IV): :func:`fly` one flight of three DI-IT2-FPID position
sub-controllers through the eq. (22) waypoints, :func:`reproduce` PS-1..3 and Table II,
:func:`sweep` gain sets against the claims of Section IV-C; :class:`FuzzyPID` (and the
:class:`PID` baseline) to step one axis yourself. Figures: ``it2fpid.plots`` (needs
the ``plot`` extra, imported only when used).

All array functions broadcast like numpy ufuncs, accept scalars, lists and any real dtype, and
return float64 (``region``: int8). Bad parameters raise ``ValueError`` naming the parameter;
in the fuzzy-map functions a wrong type (a non-real dtype) raises ``TypeError`` naming it.
"""

from ._core import (
    PID,
    FlightDivergedError,
    FuzzyPID,
    FuzzySystem,
    Tricopter,
    VelocityController,
    VelocitySteps,
    Waypoint,
    __version__,
    aggressiveness,
    alpha_product_for_aggressiveness,
    contours,
    fly,
    fuzzy_map,
    gradient,
    karnik_mendel,
    region,
    reproduce,
    simulate,
    sweep,
    type_reduce,
)

__all__ = [
    "PID",
    "FlightDivergedError",
    "FuzzyPID",
    "FuzzySystem",
    "Tricopter",
    "VelocityController",
    "VelocitySteps",
    "Waypoint",
    "__version__",
    "aggressiveness",
    "alpha_product_for_aggressiveness",
    "contours",
    "fly",
    "fuzzy_map",
    "gradient",
    "karnik_mendel",
    "region",
    "reproduce",
    "simulate",
    "sweep",
    "type_reduce",
]
