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
:func:`sweep` gain sets against the claims of Section IV-C, :func:`calibrate` the paper's
unknown setup to Table II (``PRESETS``: the normalised default, the free ``calibrated`` fit and
the saturated setup;
``METRIC_CHOICES``: the metric definitions, any of them a valid ``metrics=``);
:class:`FuzzyPID` (and the :class:`PID` baseline) to step one axis yourself. Figures:
``it2fpid.plots`` (needs the ``plot`` extra, imported only when used).

The paper's facts and the study's defaults, stated once in the Rust core: ``PAPER_SETTINGS``
(PS-1..3 as ``(alpha1, alpha2)``), ``PAPER_TABLE_II`` (the printed Table II), ``DEFAULT_GAINS``,
``DEFAULT_SWEEP`` (the default sweep grid), ``CLAIMS`` (of Section IV-C) and ``ENVELOPE`` (the
divergence limits). :func:`dryden_gusts` samples Dryden turbulence (MIL-F-8785C, low altitude).

Uncertainty (the paper's future work): every flight takes ``wind=`` (``"light"``,
``"moderate"``, ``"severe"`` or a dict: mean wind, Dryden turbulence, 1-cosine gusts; it acts
through the rotor drag of RotorS) and ``noise=`` (``"consumer"`` or a dict of standard
deviations: GNSS position with a Gauss-Markov bias, velocity, attitude, gyro, a rate and a
delay), seeded by ``seed=`` and ``run=``. :func:`tune` tunes a DI-IT2-FPID (alpha fixed or
free), the type-1 FPID or the PID with the same cost and search; :func:`montecarlo` flies
controllers through the same random realisations and summarises them with bootstrap intervals
and paired differences. ``it2fpid robustness`` runs the standard study.
:func:`control_system` turns a :class:`FuzzyPID` into a python-control
``nlsys`` (``control`` extra).

All array functions broadcast like numpy ufuncs, accept scalars, lists and any real dtype, and
return float64 (``region``: int8). Large calls run on :func:`get_num_threads` threads
(:func:`set_num_threads`; ``RAYON_NUM_THREADS`` at import) with the widest vector
instructions the CPU has, giving the same bits as one thread and plain SSE2. Python's error
convention: a wrong type or an unknown keyword raises ``TypeError``, a bad value
``ValueError``; both name the parameter. Every class pickles and copies with its full state,
and saves to JSON with it: ``obj.to_dict()`` / ``Class.from_dict(d)``, :func:`save` /
:func:`load` (``it2fpid.io``). :func:`to_frame` turns the results of the study into pandas
DataFrames with units in the column names (``table`` extra).
"""

from ._core import (
    CALIBRATE_DEFAULTS,
    CLAIMS,
    CONTROLLERS,
    DEFAULT_GAINS,
    DEFAULT_SWEEP,
    ENVELOPE,
    METRIC_CHOICES,
    MONTECARLO_DEFAULT_RUNS,
    MONTECARLO_QUANTITIES,
    NOISE_PRESETS,
    PAPER_SETTINGS,
    PAPER_TABLE_II,
    PID,
    PRESETS,
    ROBUSTNESS_DESIGN,
    ROTORS_ROTOR_DRAG,
    SWEEP_GRIDS,
    TABLE_ENTRIES,
    WIND_LEVELS,
    FlightDivergedError,
    FuzzyPID,
    FuzzySystem,
    Stepper,
    Steppers,
    Tricopter,
    VelocityController,
    VelocitySteps,
    Waypoint,
    __version__,
    aggressiveness,
    alpha_product_for_aggressiveness,
    contours,
    dryden_gusts,
    fly,
    fuzzy_map,
    get_num_threads,
    gradient,
    karnik_mendel,
    region,
    reproduce,
    set_num_threads,
    simulate,
    type_reduce,
)
from .distributed import calibrate, montecarlo, sweep, tune
from .interop import control_system, state_vector
from .io import load, save
from .table import to_frame

__all__ = [
    "CALIBRATE_DEFAULTS",
    "CLAIMS",
    "CONTROLLERS",
    "MONTECARLO_DEFAULT_RUNS",
    "ROBUSTNESS_DESIGN",
    "MONTECARLO_QUANTITIES",
    "NOISE_PRESETS",
    "ROTORS_ROTOR_DRAG",
    "WIND_LEVELS",
    "montecarlo",
    "tune",
    "DEFAULT_GAINS",
    "DEFAULT_SWEEP",
    "SWEEP_GRIDS",
    "ENVELOPE",
    "METRIC_CHOICES",
    "PAPER_SETTINGS",
    "PAPER_TABLE_II",
    "PID",
    "PRESETS",
    "TABLE_ENTRIES",
    "FlightDivergedError",
    "FuzzyPID",
    "FuzzySystem",
    "Stepper",
    "Steppers",
    "Tricopter",
    "VelocityController",
    "VelocitySteps",
    "Waypoint",
    "__version__",
    "aggressiveness",
    "alpha_product_for_aggressiveness",
    "calibrate",
    "contours",
    "control_system",
    "dryden_gusts",
    "fly",
    "fuzzy_map",
    "get_num_threads",
    "gradient",
    "karnik_mendel",
    "load",
    "region",
    "reproduce",
    "save",
    "set_num_threads",
    "simulate",
    "state_vector",
    "sweep",
    "to_frame",
    "type_reduce",
]
