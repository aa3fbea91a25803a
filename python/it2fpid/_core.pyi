"""Type stubs of the compiled core, ``it2fpid._core`` (checked by ``mypy.stubtest`` in CI)."""

from collections.abc import Callable, Sequence
from typing import Any, Literal, TypedDict, final, overload

import numpy as np
import numpy.typing as npt
from numpy.typing import ArrayLike, NDArray

from .fls import TSK, Mamdani

# a numpy scalar for scalar inputs, an ndarray otherwise (ufunc convention)
FloatOut = np.float64 | npt.NDArray[np.float64]
IntOut = np.int8 | npt.NDArray[np.int8]

__version__: str

# --- facts of the paper and defaults of the study, stated once in the Rust core -----------
PAPER_SETTINGS: dict[str, tuple[float, float]]
"""PS-1..3 of Section IV-C as (alpha1, alpha2)."""
PAPER_TABLE_II: dict[str, dict[str, float | None]]
"""Table II as printed: mse, overshoot, rise_time, settling_time (None: "-") per setting."""
DEFAULT_GAINS: dict[str, float]
"""kp, kd, ka, kb used by fly / reproduce unless given (the default preset's)."""
PRESETS: dict[str, dict[str, Any]]
"""Named setups ("normalised", the default, "calibrated" and "saturated"): kp, kd, ka, kb,
reference ("step" / "line"), speed (None for a step), metric (a name of METRIC_CHOICES),
definitions."""
METRIC_CHOICES: list[str]
"""The stated list of metric definitions calibrate chooses from, named
events/error/rise/origin (e.g. "all/mse/10-90/step"); any of them is a valid metrics=."""
TABLE_ENTRIES: list[str]
"""The eleven entries of Table II calibrate matches, in order."""
DEFAULT_SWEEP: dict[str, list[float]]
"""The default sweep grid: the values of kp, kd, ka, kb (400 gain sets, each gain of the
default preset times 0.5-2)."""
SWEEP_GRIDS: dict[str, dict[str, list[float]]]
"""The default sweep grid of each preset."""
CLAIMS: list[str]
"""The seven claims of Section IV-C tested by sweep, in order."""
ENVELOPE: dict[str, float]
"""Divergence limits: max_position [m], max_velocity [m/s], max_angular_velocity [rad/s]."""
WIND_LEVELS: list[str]
"""The names wind= takes: "calm", "light", "moderate", "severe" (MIL-F-8785C intensities)."""
NOISE_PRESETS: dict[str, NoiseSpec]
"""Sensor presets: "consumer" (u-blox NEO-M8 GNSS, ADIS16448 gyro; see rust/uav/sensors.rs)."""
ROTORS_ROTOR_DRAG: float
"""RotorS firefly rotor_drag_coefficient [N s/m per rad/s]: the drag windy flights use."""
CONTROLLERS: list[str]
"""The controller names montecarlo and tune take: PS-1..3, T1 (type-1 FPID), PID."""
MONTECARLO_QUANTITIES: list[str]
"""What montecarlo summarises per controller, in order."""
MONTECARLO_DEFAULT_RUNS: int
"""The runs of a montecarlo by default."""
CALIBRATE_DEFAULTS: dict[str, Any]
"""The options of calibrate by default (budget, seed, chains, ...)."""
ROBUSTNESS_DESIGN: dict[str, int]
"""The decisive study's design by default: per_stratum_in, per_stratum_out, budget,
resamples (docs/robustness.md)."""

# --- threads and CPU dispatch of the element-wise functions ------------------------------
def set_num_threads(n: int) -> None:
    """Split large element-wise calls over `n` threads from now on.

    The element-wise functions (:func:`fuzzy_map`, :func:`type_reduce`, :func:`region`,
    :func:`contours`, :func:`gradient`, :func:`aggressiveness`,
    :func:`alpha_product_for_aggressiveness`) and the :class:`FuzzySystem` methods cut a call
    of enough work (about 65,536 points of :func:`fuzzy_map`) into spans computed on a pool of
    ``n`` threads. Every point is computed by the same code whichever thread runs it, so the
    results are the same bits for every ``n``; 1 is the serial code. At import the count is
    ``RAYON_NUM_THREADS`` if that is a positive integer, else the number of CPUs the process
    may run on. :func:`sweep` keeps rayon's global pool (``RAYON_NUM_THREADS`` alone).

    Parameters
    ----------
    n : int
        The number of threads, 1 to 1024. Anything with ``__index__`` (a numpy integer) is
        read as an int; a bool is not.

    Returns
    -------
    None

    Raises
    ------
    TypeError
        If ``n`` is not an int.
    ValueError
        If ``n`` is outside 1..1024.
    RuntimeError
        If the operating system will not start ``n`` threads.

    Examples
    --------
    >>> import it2fpid
    >>> before = it2fpid.get_num_threads()
    >>> it2fpid.set_num_threads(2)
    >>> it2fpid.get_num_threads()
    2
    >>> it2fpid.set_num_threads(before)
    """

def get_num_threads() -> int:
    """The number of threads the element-wise functions split large calls over.

    Returns
    -------
    int
        The count :func:`set_num_threads` set last; before any call of it, the one read at
        import (``RAYON_NUM_THREADS`` if a positive integer, else the number of CPUs).

    Examples
    --------
    >>> import it2fpid
    >>> it2fpid.get_num_threads() >= 1
    True
    """

def _simd_paths() -> list[str]:
    """The CPU dispatch levels this machine has, narrowest first (hidden: for tests and
    benchmarks). `baseline` is the portable x86-64 build (SSE2), `v2` SSE4.2, `v3` AVX2,
    `v4` AVX-512; every level gives the same bits.
    """

def _simd_path() -> str:
    """The level the kernels run at now."""

def _set_simd_path(name: str | None) -> None:
    """Run the kernels at level `name` from now on (`None`: the best one again); a level this
    CPU lacks, or an unknown name, is a ValueError.
    """

def _set_par_min(n: int | None) -> None:
    """Split calls from `n` units of work on (hidden, for benchmarks; `None`: the default,
    65,536 points of `fuzzy_map`, again). The results do not change, only the speed.
    """

def _set_lanes(n: int | None) -> None:
    """Let `reproduce` and `sweep` fly at most `n` flights in one lockstep run from now on
    (`None`: the default again; 1: each flight alone): a hidden hook for benchmarks, every
    setting gives the same bits.
    """

def _lanes() -> int:
    """The setting of `_set_lanes`."""

# --- the fuzzy map ------------------------------------------------------------------------
def fuzzy_map(s1: ArrayLike, s2: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike) -> FloatOut:
    """The fuzzy map phi(s1, s2) of the Table I controller, eqs. (11) and (14), in closed form.

    The centre of the type-reduced interval of eq. (12), computed piecewise over the regions of eq.
    (13); the same values as :class:`FuzzySystem` with Table I rules, without the Karnik-Mendel
    search. All the inputs broadcast together like the inputs of a numpy ufunc (scalars, lists,
    arrays of any real dtype).

    Parameters
    ----------
    s1, s2 : array_like
        The normalised inputs of the controller (dimensionless): the scaled error and its rate,
        saturated to [-1, 1] (a value beyond is read as the edge). Any real dtype; NaN gives NaN.
    alpha1, alpha2 : array_like
        The heights of the lower membership functions of eq. (10), each in (0, 1], their
        product at least 1e-150; 1 and 1 is the type-1 controller. Every element is checked.

    Returns
    -------
    numpy.float64 or numpy.ndarray of float64
        phi in [-1, 1] (dimensionless), of the broadcast shape; a numpy scalar when every input
        is a scalar.

    Raises
    ------
    TypeError
        If an input is not real numbers (strings, complex, objects, ...), naming it.
    ValueError
        If an alpha is outside (0, 1] or NaN (or their product below 1e-150), if the shapes
        do not broadcast, or if the output would have more than 2**60 - 1 elements; naming
        the input and showing its value or shape.
    MemoryError
        If the output cannot be allocated (before any work).

    Examples
    --------
    >>> import it2fpid
    >>> round(float(it2fpid.fuzzy_map(0.5, 0.2, 0.5, 0.5)), 6)
    0.564935
    >>> it2fpid.fuzzy_map([0.5, -0.5], 0.2, 0.5, 0.5).round(4).tolist()
    [0.5649, -0.3409]
    """

def type_reduce(
    s1: ArrayLike, s2: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike
) -> tuple[FloatOut, FloatOut]:
    """The type-reduced interval (yl, yr) of eq. (12) for the Table I controller, in closed form.

    phi of :func:`fuzzy_map` is its centre, eq. (11). All the inputs broadcast together like the
    inputs of a numpy ufunc (scalars, lists, arrays of any real dtype).

    Parameters
    ----------
    s1, s2 : array_like
        The normalised inputs of the controller (dimensionless): the scaled error and its rate,
        saturated to [-1, 1] (a value beyond is read as the edge). Any real dtype; NaN gives NaN.
    alpha1, alpha2 : array_like
        The heights of the lower membership functions of eq. (10), each in (0, 1], their
        product at least 1e-150; 1 and 1 is the type-1 controller. Every element is checked.

    Returns
    -------
    yl, yr : numpy.float64 or numpy.ndarray of float64
        The left and right ends of the interval (dimensionless, yl <= yr), each of the broadcast
        shape; numpy scalars when every input is a scalar.

    Raises
    ------
    TypeError
        If an input is not real numbers (strings, complex, objects, ...), naming it.
    ValueError
        If an alpha is outside (0, 1] or NaN (or their product below 1e-150), if the shapes
        do not broadcast, or if the output would have more than 2**60 - 1 elements; naming
        the input and showing its value or shape.
    MemoryError
        If the output cannot be allocated (before any work).

    Examples
    --------
    >>> import it2fpid
    >>> yl, yr = it2fpid.type_reduce(0.5, 0.2, 0.5, 0.5)
    >>> round(float(yl), 6), round(float(yr), 6)
    (0.272727, 0.857143)
    """

def region(s1: ArrayLike, s2: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike) -> IntOut:
    """The region of eq. (13) each input pair lies in: 1, 2 or 3 for Omega1, Omega2, Omega3.

    The regions are bounded by the switching contours of eq. (17) (see :func:`contours`); on each,
    phi has its own closed form. All the inputs broadcast together like the inputs of a numpy ufunc
    (scalars, lists, arrays of any real dtype).

    Parameters
    ----------
    s1, s2 : array_like
        The normalised inputs of the controller (dimensionless): the scaled error and its rate,
        saturated to [-1, 1] (a value beyond is read as the edge). Any real dtype; NaN gives NaN.
    alpha1, alpha2 : array_like
        The heights of the lower membership functions of eq. (10), each in (0, 1], their
        product at least 1e-150; 1 and 1 is the type-1 controller. Every element is checked.

    Returns
    -------
    numpy.int8 or numpy.ndarray of int8
        1, 2 or 3, of the broadcast shape; 0 where an input is NaN. A numpy scalar when every
        input is a scalar.

    Raises
    ------
    TypeError
        If an input is not real numbers (strings, complex, objects, ...), naming it.
    ValueError
        If an alpha is outside (0, 1] or NaN (or their product below 1e-150), if the shapes
        do not broadcast, or if the output would have more than 2**60 - 1 elements; naming
        the input and showing its value or shape.
    MemoryError
        If the output cannot be allocated (before any work).

    Examples
    --------
    >>> import it2fpid
    >>> it2fpid.region([0.1, 0.5, 0.9], 0.05, 0.5, 0.5).tolist()
    [3, 3, 3]
    """

def contours(s1: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike) -> tuple[FloatOut, FloatOut]:
    """The switching contours (omega12(s1), omega23(s1)) of eq. (17), corrected.

    The printed omega12 has its two branches swapped; this is the corrected one (the printed
    form is kept in the core, ``it2fpid::fuzzy::printed``, for the tests that show where it
    fails). Inputs broadcast like the inputs of a numpy ufunc.

    Parameters
    ----------
    s1 : array_like
        The first normalised input (dimensionless), saturated to [-1, 1]. Any real dtype.
    alpha1, alpha2 : array_like
        The heights of the lower membership functions of eq. (10), each in (0, 1], their
        product at least 1e-150.

    Returns
    -------
    omega12, omega23 : numpy.float64 or numpy.ndarray of float64
        The s2 values (dimensionless) of the contour between Omega1 and Omega2 and of the one
        between Omega2 and Omega3, each of the broadcast shape; numpy scalars when every input
        is a scalar.

    Raises
    ------
    TypeError
        If an input is not real numbers (strings, complex, objects, ...), naming it.
    ValueError
        If an alpha is outside (0, 1] or NaN (or their product below 1e-150), if the shapes
        do not broadcast, or if the output would have more than 2**60 - 1 elements; naming
        the input and showing its value or shape.
    MemoryError
        If the output cannot be allocated (before any work).

    Examples
    --------
    >>> import it2fpid
    >>> w12, w23 = it2fpid.contours(0.5, 0.5, 0.5)
    >>> round(float(w12), 6), round(float(w23), 6)
    (-0.8, -0.2)
    """

def gradient(
    s1: ArrayLike, s2: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike
) -> tuple[FloatOut, FloatOut]:
    """The gradient (dphi/ds1, dphi/ds2) of the fuzzy map of :func:`fuzzy_map`, eq. (14).

    Exact where phi is differentiable; NaN on its kink set (the axes, the edges |s| = 1 and the
    switching contours of eq. (17)), 0 for a saturated input. All the inputs broadcast together like
    the inputs of a numpy ufunc (scalars, lists, arrays of any real dtype).

    Parameters
    ----------
    s1, s2 : array_like
        The normalised inputs of the controller (dimensionless): the scaled error and its rate,
        saturated to [-1, 1] (a value beyond is read as the edge). Any real dtype; NaN gives NaN.
    alpha1, alpha2 : array_like
        The heights of the lower membership functions of eq. (10), each in (0, 1], their
        product at least 1e-150; 1 and 1 is the type-1 controller. Every element is checked.

    Returns
    -------
    dphi_ds1, dphi_ds2 : numpy.float64 or numpy.ndarray of float64
        The partial derivatives (dimensionless), each of the broadcast shape; numpy scalars when
        every input is a scalar.

    Raises
    ------
    TypeError
        If an input is not real numbers (strings, complex, objects, ...), naming it.
    ValueError
        If an alpha is outside (0, 1] or NaN (or their product below 1e-150), if the shapes
        do not broadcast, or if the output would have more than 2**60 - 1 elements; naming
        the input and showing its value or shape.
    MemoryError
        If the output cannot be allocated (before any work).

    Examples
    --------
    >>> import it2fpid
    >>> g1, g2 = it2fpid.gradient(0.5, 0.2, 0.5, 0.5)
    >>> round(float(g1), 6), round(float(g2), 6)
    (0.53466, 0.334163)
    """

def aggressiveness(alpha1: ArrayLike, alpha2: ArrayLike) -> FloatOut:
    """The aggressiveness of eq. (18): the slope of phi at the origin along the diagonal.

    (sqrt(2)/2)(a + 1/a) with a = alpha1 * alpha2; sqrt(2) for the type-1 controller
    (a = 1), larger for smaller a. Inputs broadcast like the inputs of a numpy ufunc.

    Parameters
    ----------
    alpha1, alpha2 : array_like
        The heights of the lower membership functions of eq. (10), each in (0, 1], their
        product at least 1e-150.

    Returns
    -------
    numpy.float64 or numpy.ndarray of float64
        The slope (dimensionless, >= sqrt(2)), of the broadcast shape; a numpy scalar when both
        inputs are scalars.

    Raises
    ------
    TypeError
        If an input is not real numbers, naming it.
    ValueError
        If an alpha is outside (0, 1] or NaN, or the shapes do not broadcast, naming it.

    Examples
    --------
    >>> import it2fpid
    >>> round(float(it2fpid.aggressiveness(0.5, 0.5)), 6)
    3.005204
    """

def alpha_product_for_aggressiveness(value: ArrayLike) -> FloatOut:
    """The inverse of eq. (18): the product alpha1 * alpha2 that gives an aggressiveness.

    The root a in (0, 1] of (sqrt(2)/2)(a + 1/a) = value; any alpha1, alpha2 in (0, 1] with
    that product design a controller of that slope at the origin. Broadcasts like a ufunc.

    Parameters
    ----------
    value : array_like
        The aggressiveness (dimensionless), each element at least sqrt(2).

    Returns
    -------
    numpy.float64 or numpy.ndarray of float64
        The product in (0, 1], of the shape of ``value``; a numpy scalar for a scalar.

    Raises
    ------
    TypeError
        If ``value`` is not real numbers.
    ValueError
        If an element is below sqrt(2) or NaN, naming ``value`` and showing it.

    Examples
    --------
    >>> import it2fpid
    >>> a = it2fpid.alpha_product_for_aggressiveness(2.0)
    >>> round(float(a), 6)
    0.414214
    >>> round(float(it2fpid.aggressiveness(a, 1.0)), 12)
    2.0
    """

def karnik_mendel(
    lower: ArrayLike, upper: ArrayLike, consequents: ArrayLike
) -> tuple[float, float]:
    """The type-reduced interval (yl, yr) of eq. (12) for any rules, by exact Karnik-Mendel.

    The optimum over every switch point of the rules sorted by consequent, not an iterate:
    ``yl`` is the least and ``yr`` the greatest weighted mean of the consequents with weights
    within the firing intervals. Exact over the whole float range (subnormal to the largest
    float64). Large calls run without the GIL and answer Ctrl-C (KeyboardInterrupt).

    Parameters
    ----------
    lower, upper : array_like
        The lower and upper firing degrees of eq. (5), 1-D of one length, with
        0 <= lower <= upper < inf; any order of the rules.
    consequents : array_like
        The singleton consequent of each rule (finite), 1-D of the same length.

    Returns
    -------
    (float, float)
        yl <= yr, within the consequents of the rules that fire.

    Raises
    ------
    TypeError
        If an input is not real numbers, naming it.
    ValueError
        If the inputs are not 1-D of one length, if an interval or a consequent is invalid
        (naming the rule), or if no rule fires (every upper degree 0).
    MemoryError
        If the rules cannot be gathered into memory.

    Examples
    --------
    >>> import it2fpid
    >>> yl, yr = it2fpid.karnik_mendel([0.2, 0.5], [0.6, 1.0], [-1.0, 1.0])
    >>> round(yl, 6), round(yr, 6)
    (-0.090909, 0.666667)
    """

@final
class FuzzySystem:
    """The general double-input interval type-2 fuzzy system of Section II.

    An (n2, n1) grid of singleton consequents (rows follow sigma2, columns sigma1, as Table I is
    printed) over triangular IT2 partitions of each input (eqs. 6-10), product t-norm firing
    intervals (eq. 5), exact Karnik-Mendel type reduction (eq. 12) and the centre output
    (eq. 11). With the default rules it is the Table I controller, whose output
    :func:`fuzzy_map` gives in closed form. Immutable; picklable.

    Parameters
    ----------
    rules : array_like, optional
        The consequent grid, 2-D of shape (n2, n1), each finite; default None, Table I (3 x 3).
    alpha1, alpha2 : float, optional
        The heights of the lower membership functions of eq. (10), each in (0, 1], their
        product at least 1e-150; default 1.0 (None too), the type-1 sets.
    cores1, cores2 : array_like, optional
        Keyword only. The cores of the n1 (n2) sets of each input (dimensionless), 1-D,
        finite and strictly increasing, one per column (row) of ``rules``; default None,
        evenly spaced on [-1, 1].

    Raises
    ------
    TypeError
        If an argument is of a wrong type (an alpha that is an array, say), naming it.
    ValueError
        If a value is invalid (an alpha outside (0, 1], a grid that is not 2-D, cores of the
        wrong length or order), naming the argument and showing the value.

    Examples
    --------
    >>> import it2fpid
    >>> fs = it2fpid.FuzzySystem(None, 0.5, 0.5)
    >>> round(float(fs.evaluate(0.5, 0.2)), 6)
    0.564935
    >>> fs.rules.shape
    (3, 3)
    """

    def __new__(
        cls,
        rules: ArrayLike | None = None,
        alpha1: float | None = 1.0,
        alpha2: float | None = 1.0,
        *,
        cores1: ArrayLike | None = None,
        cores2: ArrayLike | None = None,
    ) -> FuzzySystem: ...
    @property
    def alpha1(self) -> float:
        """The height of the lower membership functions of the first input, eq. (10)."""
    @property
    def alpha2(self) -> float:
        """The height of the lower membership functions of the second input, eq. (10)."""
    @property
    def rules(self) -> npt.NDArray[np.float64]:
        """The consequent grid, shape (n2, n1): rows sigma2, columns sigma1."""
    @property
    def cores1(self) -> npt.NDArray[np.float64]:
        """The cores of the sets of the first input (dimensionless), strictly increasing."""
    @property
    def cores2(self) -> npt.NDArray[np.float64]:
        """The cores of the sets of the second input (dimensionless), strictly increasing."""
    def evaluate(self, s1: ArrayLike, s2: ArrayLike) -> FloatOut:
        """The output phi = (yl + yr) / 2 of eq. (11), by exact Karnik-Mendel (eq. 12).

        Parameters
        ----------
        s1, s2 : array_like
            The normalised inputs (dimensionless), saturated to [-1, 1]; they broadcast together
            like the inputs of a numpy ufunc. NaN gives NaN.

        Returns
        -------
        numpy.float64 or numpy.ndarray of float64
            phi, of the broadcast shape; a numpy scalar when both inputs are scalars.

        Raises
        ------
        TypeError
            If an input is not real numbers, naming it.
        ValueError
            If the shapes do not broadcast or the output would be too big.

        Examples
        --------
        >>> import it2fpid
        >>> fs = it2fpid.FuzzySystem()
        >>> fs.evaluate([0.0, 1.0], 0.0).tolist()
        [0.0, 1.0]
        """
    def type_reduce(self, s1: ArrayLike, s2: ArrayLike) -> tuple[FloatOut, FloatOut]:
        """The type-reduced interval (yl, yr) of eq. (12), by exact Karnik-Mendel.

        Parameters
        ----------
        s1, s2 : array_like
            The normalised inputs (dimensionless), saturated to [-1, 1]; they broadcast together
            like the inputs of a numpy ufunc.

        Returns
        -------
        yl, yr : numpy.float64 or numpy.ndarray of float64
            The ends of the interval (yl <= yr), each of the broadcast shape; numpy scalars when
            both inputs are scalars.

        Raises
        ------
        TypeError
            If an input is not real numbers, naming it.
        ValueError
            If the shapes do not broadcast or the output would be too big.

        Examples
        --------
        >>> import it2fpid
        >>> yl, yr = it2fpid.FuzzySystem(None, 0.5, 0.5).type_reduce(0.5, 0.2)
        >>> round(float(yl), 6), round(float(yr), 6)
        (0.272727, 0.857143)
        """
    def firing(
        self, s1: ArrayLike, s2: ArrayLike
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """The firing intervals (lower, upper) of eq. (5) of every rule.

        Parameters
        ----------
        s1, s2 : array_like
            The normalised inputs (dimensionless), saturated to [-1, 1]; they broadcast together
            like the inputs of a numpy ufunc.

        Returns
        -------
        lower, upper : numpy.ndarray of float64
            The product t-norm firing degrees, in [0, 1], each of shape
            ``broadcast(s1, s2).shape + (n2, n1)``, laid out like ``rules``.

        Raises
        ------
        TypeError
            If an input is not real numbers, naming it.
        ValueError
            If the shapes do not broadcast or the outputs would have more than 2**60 - 1 elements
            each (counted before any work).
        MemoryError
            If the outputs cannot be allocated.

        Examples
        --------
        >>> import it2fpid
        >>> lower, upper = it2fpid.FuzzySystem(None, 0.5, 0.5).firing(0.5, 0.2)
        >>> lower.shape, round(float(lower[1, 1]), 6), round(float(upper[1, 1]), 6)
        ((3, 3), 0.1, 0.4)
        """
    def __getnewargs_ex__(self) -> tuple[tuple[Any, ...], dict[str, Any]]:
        """The constructor arguments, for pickling and copying (the system has no memory)."""
    def to_dict(self) -> dict[str, Any]: ...
    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> FuzzySystem: ...

# --- Y6 tricopter simulator (rust/python/sim.rs) ---------------------------------------
# Conventions: SI units, world ENU (z up), body FLU, `rotation` maps body -> world,
# `angular_velocity` in body axes, rotor speeds in rad/s (non-negative).

_F = NDArray[np.float64]
_VelocityReturn = ArrayLike | tuple[ArrayLike, float]

class FlightDivergedError(ValueError):
    """The simulated state became non-finite or left the sane envelope
    (|position| > 1e4 m, |velocity| > 500 m/s or |angular_velocity| > 1000 rad/s); the
    message names the time and the state.
    """

@final
class Tricopter:
    """Y6 coaxial tricopter: a rigid body on SO(3) with first-order motors, integrated by RK4.

    Rotor gyroscopic torques and the reaction torques of rotor spin-up and spin-down are not
    modelled. Every parameter is a keyword; a missing one (``...`` in the signature) takes
    the RotorS-Firefly-based default, and ``Tricopter().params`` lists them all.

    Parameters
    ----------
    mass : float, optional
        Mass in kg, > 0. Default 1.5.
    inertia : array_like, shape (3, 3), optional
        Inertia tensor in kg m^2 (body axes), symmetric positive definite. Default
        diag(0.034756, 0.045893, 0.0977).
    rotor_positions : array_like, shape (6, 3), optional
        Rotor positions in m (body axes FLU: x forward, y left, z up). Default three arms at
        120 deg, 0.215 m long, each with an upper and a lower rotor 0.03 m above and below.
    rotor_directions : array_like, shape (6,), optional
        Spin direction of each rotor: +1 counter-clockwise seen from above, -1 clockwise.
        Default ``[1, -1, 1, -1, 1, -1]``.
    thrust_coefficients : array_like, shape (6,), optional
        Thrust per squared rotor speed, in N/(rad/s)^2, each > 0, the lower-rotor loss
        included. Default 8.54858e-6 upper, 0.7 times that lower. Their sum times
        ``max_rotor_speed**2`` (the full-speed thrust) must stay at most 1e200 N.
    moment_coefficients : array_like, shape (6,), optional
        Drag moment per squared rotor speed, in N m/(rad/s)^2, each >= 0. Default 1.367773e-7.
    motor_time_constant : float, optional
        Sets both ``motor_time_constant_up`` and ``motor_time_constant_down`` (s); the specific
        keys, if also given, win.
    motor_time_constant_up : float, optional
        First-order motor time constant while spinning up, in s, > 0. Default 0.0125.
    motor_time_constant_down : float, optional
        First-order motor time constant while spinning down, in s, > 0. Default 0.025.
    min_rotor_speed : float, optional
        Lowest rotor speed in rad/s, >= 0. Default 0.
    max_rotor_speed : float, optional
        Highest rotor speed in rad/s, > ``min_rotor_speed`` and at most 1e100 with the
        full-speed thrust and moments at most 1e200 and ``thrust_to_weight`` finite.
        Default 838.
    gravity : float, optional
        Gravitational acceleration in m/s^2, >= 0. Default 9.81.
    linear_drag : float, optional
        Linear drag in N s/m: the force is ``-linear_drag * v_a``, v_a the air-relative
        velocity. Default 0.
    rotor_drag : float, optional
        RotorS rotor drag in N s/m per rad/s: ``-rotor_drag * sum(w_i)`` times v_a in the rotor
        plane, >= 0. Default 0 (``ROTORS_ROTOR_DRAG`` in the uncertainty studies).
    body_drag_area : float or array_like, shape (3,), optional
        Drag area C_d A of the body per body axis in m^2, each >= 0: the quadratic drag
        ``-0.5 * air_density * |v_a| * R (CdA * (R^T v_a))``. Default 0 (0.05 in the
        uncertainty studies).
    air_density : float, optional
        Air density of the body drag in kg/m^3, > 0. Default 1.225.

    Raises
    ------
    TypeError
        An unknown keyword, or a value of the wrong type, naming it.
    ValueError
        A value outside its domain, naming the parameter and the value.

    Examples
    --------
    >>> from it2fpid import Tricopter
    >>> t = Tricopter(mass=1.6)
    >>> t.step(t.hover_rotor_speeds(), 0.01)
    >>> t.time, bool(abs(t.state["velocity"]).max() < 1e-9)  # hovering
    (0.01, True)
    """

    def __new__(
        cls,
        *,
        mass: float = ...,
        inertia: ArrayLike = ...,
        rotor_positions: ArrayLike = ...,
        rotor_directions: ArrayLike = ...,
        thrust_coefficients: ArrayLike = ...,
        moment_coefficients: ArrayLike = ...,
        motor_time_constant: float = ...,
        motor_time_constant_up: float = ...,
        motor_time_constant_down: float = ...,
        min_rotor_speed: float = ...,
        max_rotor_speed: float = ...,
        gravity: float = ...,
        linear_drag: float = ...,
        rotor_drag: float = ...,
        body_drag_area: float | ArrayLike = ...,
        air_density: float = ...,
    ) -> Tricopter: ...
    def reset(
        self,
        *,
        position: ArrayLike = ...,
        velocity: ArrayLike = ...,
        rotation: ArrayLike = ...,
        angular_velocity: ArrayLike = ...,
        rotor_speeds: ArrayLike = ...,
    ) -> None:
        """Reset the state and set the time to 0.

        Parameters
        ----------
        position : array_like, shape (3,), optional
            World position in m. Default the origin.
        velocity : array_like, shape (3,), optional
            World velocity in m/s. Default at rest.
        rotation : array_like, shape (3, 3), optional
            Body-to-world rotation matrix. Default level (the identity).
        angular_velocity : array_like, shape (3,), optional
            Body angular velocity in rad/s. Default 0.
        rotor_speeds : array_like, shape (6,), optional
            Rotor speeds in rad/s, within the limits. Default the hover speeds.

        Raises
        ------
        TypeError
            An unknown keyword or a value of the wrong type.
        ValueError
            A wrong shape, a non-finite entry, a matrix that is not a rotation or a rotor
            speed outside the limits.

        Examples
        --------
        >>> from it2fpid import Tricopter
        >>> t = Tricopter()
        >>> t.reset(position=[0.0, 0.0, -2.0])
        >>> t.state["position"].tolist(), t.time
        ([0.0, 0.0, -2.0], 0.0)
        """
    def step(self, rotor_speed_commands: ArrayLike, dt: float) -> None:
        """Advance one RK4 step with the rotor-speed commands held constant.

        Parameters
        ----------
        rotor_speed_commands : array_like, shape (6,)
            Commanded rotor speeds in rad/s, clamped to the rotor-speed limits.
        dt : float
            Step in s, finite and > 0.

        Raises
        ------
        FlightDivergedError
            The state would become non-finite or leave the envelope; it is left unchanged.
        ValueError
            A bad ``dt`` or a non-finite or misshapen command.
        RuntimeError
            The call re-enters this vehicle while another of its methods runs.

        Examples
        --------
        >>> from it2fpid import Tricopter
        >>> t = Tricopter()
        >>> t.step(t.hover_rotor_speeds() * 1.1, 0.1)
        >>> bool(t.state["velocity"][2] > 0)  # climbing (world z up)
        True
        """
    @property
    def state(self) -> dict[str, _F]:
        """The state as a dict of copies: ``position`` (3,) in m, ``velocity`` (3,) in m/s,
        ``rotation`` (3, 3) body to world, ``angular_velocity`` (3,) body in rad/s,
        ``rotor_speeds`` (6,) in rad/s.
        """
    @property
    def time(self) -> float:
        """Time since the last reset, in s."""
    @property
    def params(self) -> dict[str, Any]:
        """Every parameter as a dict; ``Tricopter(**t.params)`` builds the same vehicle."""
    def hover_rotor_speeds(self) -> _F:
        """The rotor speeds giving thrust m g and zero moment.

        Returns
        -------
        numpy.ndarray, shape (6,)
            Rotor speeds in rad/s.

        Raises
        ------
        ValueError
            Hover needs a rotor speed outside the limits.

        Examples
        --------
        >>> from it2fpid import Tricopter
        >>> Tricopter().hover_rotor_speeds().round(2).tolist()
        [580.96, 580.96, 580.96, 580.96, 580.96, 580.96]
        """
    @property
    def allocation_matrix(self) -> _F:
        """The allocation matrix A, shape (4, 6): ``[thrust, Mx, My, Mz] = A @ rotor_speeds**2``
        (N and N m for rad/s).
        """
    @property
    def thrust_to_weight(self) -> float:
        """The full-speed thrust over the weight (dimensionless): finite, inf for a weightless
        vehicle (gravity 0).
        """
    def wrench(self, rotor_speeds: ArrayLike) -> _F:
        """The wrench produced by the given rotor speeds.

        Parameters
        ----------
        rotor_speeds : array_like, shape (6,)
            Rotor speeds in rad/s, each in [0, max_rotor_speed].

        Returns
        -------
        numpy.ndarray, shape (4,)
            Thrust in N, then the moments Mx, My, Mz in N m (body axes).

        Raises
        ------
        ValueError
            A speed outside [0, max_rotor_speed], naming ``rotor_speeds[i]``.

        Examples
        --------
        >>> from it2fpid import Tricopter
        >>> t = Tricopter()
        >>> f = t.wrench(t.hover_rotor_speeds())
        >>> round(float(f[0]), 6)  # m g
        14.715
        """
    def allocate(self, wrench: ArrayLike) -> _F:
        """The rotor speeds for a wrench, within the motor limits.

        On saturation roll and pitch come first, then the thrust (lowered freely, raised at
        most to m g), and yaw is sacrificed first (see ``docs/allocation.md``).

        Parameters
        ----------
        wrench : array_like, shape (4,)
            Thrust in N and the moments Mx, My, Mz in N m (body axes), finite.

        Returns
        -------
        numpy.ndarray, shape (6,)
            Rotor speeds in rad/s, each within the limits.

        Raises
        ------
        ValueError
            A misshapen or non-finite wrench.

        Examples
        --------
        >>> from it2fpid import Tricopter
        >>> t = Tricopter()
        >>> t.allocate([14.715, 0.0, 0.0, 0.0]).round(2).tolist()
        [580.96, 580.96, 580.96, 580.96, 580.96, 580.96]
        """
    def __getnewargs_ex__(self) -> tuple[tuple[()], dict[str, Any]]:
        """Pickle and copy: the parameters as constructor keywords ..."""
    def __getstate__(self) -> tuple[dict[str, _F], float]:
        """... and the state and time, restored by `__setstate__`."""
    def __setstate__(self, state: tuple[dict[str, ArrayLike], float], /) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Tricopter: ...

@final
class VelocityController:
    """Geometric SE(3) velocity controller (Lee, Leok, McClamroch 2010), with Omega_d = 0.

    The vehicle supplies the model (mass, inertia, allocation, limits). The attitude error is
    sin(theta) n up to 90 deg and sqrt(2) sin(theta / 2) n beyond (Lee et al.'s improved error:
    a 180 deg yaw command or an inverted start is recovered); the thrust command is floored at
    10 % of the weight. Its one memory is the velocity integral (``k_vi``, off by default):
    ``command(..., dt=...)`` advances it, ``velocity_integral`` reads and writes it, and it is
    part of the pickled state; the gains never change after construction.

    Parameters
    ----------
    vehicle : Tricopter, dict or None, optional
        The internal model: a ``Tricopter``, a dict of its parameters or None (default), the
        default Y6.
    k_v : float or array_like, shape (3,), optional, keyword
        Velocity gain in 1/s, per axis or one for all, each > 0. Default 2.
    k_vi : float or array_like, shape (3,), optional, keyword
        Velocity-integral gain in 1/s^2, per axis or one for all, each >= 0. Default 0 (no
        integral, the paper's loop); the uncertainty studies fly 1.
    max_velocity_integral : float, optional, keyword
        Anti-windup bound of the integral in m/s^2 of commanded acceleration, per axis, >= 0
        (clamped after each update). Default 7, about g tan(35 deg).
    k_r : float or array_like, shape (3,), optional, keyword
        Attitude gain in N m/rad, each > 0. Default: a natural frequency of 16 rad/s (yaw
        4 rad/s) for the vehicle's inertia.
    k_omega : float or array_like, shape (3,), optional, keyword
        Angular-rate gain in N m s/rad, each > 0. Default: damping ratio 1 with ``k_r``'s
        default.
    max_tilt : float, optional, keyword
        Largest commanded tilt in rad, in (0, pi/2). Default 35 deg.
    min_vertical_acceleration : float, optional, keyword
        Lower bound in m/s^2 of the commanded upward acceleration, > 0. Default 1.

    Raises
    ------
    TypeError
        An unknown gain, or a value of the wrong type, naming it.
    ValueError
        A value outside its domain, naming the parameter and the value.

    Examples
    --------
    >>> from it2fpid import Tricopter, VelocityController
    >>> t = Tricopter()
    >>> c = VelocityController(t, k_v=3.0)
    >>> c.gains["k_v"].tolist()
    [3.0, 3.0, 3.0]
    >>> bool((c.command(t.state, [0.0, 0.0, 0.0]) == t.hover_rotor_speeds()).all())
    True
    """

    def __new__(
        cls,
        vehicle: Tricopter | dict[str, Any] | None = None,
        *,
        k_v: float | ArrayLike = ...,
        k_vi: float | ArrayLike = ...,
        max_velocity_integral: float = ...,
        k_r: float | ArrayLike = ...,
        k_omega: float | ArrayLike = ...,
        max_tilt: float = ...,
        min_vertical_acceleration: float = ...,
    ) -> VelocityController: ...
    def command(
        self,
        state: dict[str, ArrayLike],
        desired_velocity: ArrayLike,
        desired_yaw: float | None = None,
        dt: float | None = None,
    ) -> _F:
        """The rotor-speed commands for a state and a desired velocity and yaw.

        Parameters
        ----------
        state : dict
            The keys of ``Tricopter.state`` (position, velocity, rotation, angular_velocity,
            rotor_speeds); missing ones are hover at the origin.
        desired_velocity : array_like, shape (3,)
            World velocity in m/s (ENU: z up), finite.
        desired_yaw : float or None, optional
            Yaw in rad, finite. Default None, 0.
        dt : float or None, optional
            The time in s to the next command, finite and > 0: the velocity integral is
            advanced by it after this command (a flight's loop calls this every attitude
            period). Default None: the integral is used but left as it is.

        Returns
        -------
        numpy.ndarray, shape (6,)
            Rotor-speed commands in rad/s, within the vehicle's limits.

        Raises
        ------
        TypeError
            ``state`` not a dict (or with a key that is not a str), an unknown state key or a
            value of the wrong type.
        ValueError
            A misshapen or non-finite value, or a matrix that is not a rotation.

        Examples
        --------
        >>> from it2fpid import VelocityController
        >>> w = VelocityController().command({}, [1.0, 0.0, 0.0], 0.0)
        >>> w.shape
        (6,)
        """
    @property
    def velocity_integral(self) -> _F:
        """The velocity integral in m/s^2 of commanded acceleration, shape (3,) (read and write;
        writing checks it is finite and within ``max_velocity_integral``).
        """
    @velocity_integral.setter
    def velocity_integral(self, value: ArrayLike) -> None: ...
    def reset(self) -> None:
        """Clear the velocity integral."""
    def __getstate__(self) -> tuple[list[float]]:
        """The memory, ``(velocity_integral,)`` with the integral as a list; ``__setstate__``
        restores it.
        """
    def __setstate__(self, state: tuple[ArrayLike], /) -> None: ...
    @property
    def gains(self) -> dict[str, Any]:
        """The gains as a dict: ``k_v``, ``k_vi``, ``k_r``, ``k_omega`` per axis (3,),
        ``max_velocity_integral``, ``max_tilt``, ``min_vertical_acceleration``.
        """
    @property
    def params(self) -> dict[str, Any]:
        """The parameters of the internal model, as ``Tricopter.params``."""
    def __getnewargs_ex__(self) -> tuple[tuple[dict[str, Any]], dict[str, Any]]:
        """The constructor arguments, for pickling and copying (the integral goes by
        ``__getstate__``).
        """
    def to_dict(self) -> dict[str, Any]: ...
    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> VelocityController: ...

@final
class VelocitySteps:
    """Built-in piecewise-constant velocity schedule for `simulate`.

    Row k of ``velocities`` and ``yaws[k]`` apply from ``times[k]`` on; hover before
    ``times[0]``. It runs without the GIL.

    Parameters
    ----------
    times : array_like
        Switching times [s], (k,), finite and strictly increasing.
    velocities : array_like
        Desired velocities [m/s], (k, 3), world frame.
    yaws : array_like, optional
        Desired yaws [rad], (k,); default 0.

    Raises
    ------
    TypeError
        An argument that is not an array of real numbers.
    ValueError
        A wrong shape or a bad value, naming the parameter.

    Examples
    --------
    >>> steps = it2fpid.VelocitySteps([0.0, 1.0], [[0.5, 0, 0], [0, 0, 0]])
    >>> log = it2fpid.simulate(steps, 2.0)
    """

    def __new__(
        cls, times: ArrayLike, velocities: ArrayLike, yaws: ArrayLike | None = None
    ) -> VelocitySteps: ...
    def __getnewargs__(self) -> tuple[_F, _F, _F]:
        """The constructor arguments, for pickling and copying."""
    def to_dict(self) -> dict[str, Any]: ...
    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> VelocitySteps: ...

@final
class Waypoint:
    """Built-in proportional waypoint law for `simulate`: desired velocity
    ``gain * (position - p)`` saturated to ``|v| <= max_speed``, at a fixed ``yaw``.

    Parameters
    ----------
    position : array_like
        The waypoint [m], (3,), world frame.
    gain : float, optional
        Proportional gain [1/s], > 0; default 1.
    max_speed : float, optional
        Speed limit [m/s], > 0; default 2.
    yaw : float, optional
        Desired yaw [rad]; default 0.

    Raises
    ------
    TypeError
        An argument of the wrong type.
    ValueError
        A bad value, naming the parameter.

    Examples
    --------
    >>> log = it2fpid.simulate(it2fpid.Waypoint([1.0, 0, 0]), 3.0)
    """

    def __new__(
        cls,
        position: ArrayLike,
        gain: float | None = None,
        max_speed: float | None = None,
        yaw: float | None = None,
    ) -> Waypoint: ...
    def __getnewargs__(self) -> tuple[_F, float, float, float]:
        """The constructor arguments, for pickling and copying."""
    def to_dict(self) -> dict[str, Any]: ...
    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Waypoint: ...

class Observed(TypedDict):
    """What a :class:`Stepper` period ends with."""

    t: float
    observation: _F
    position: _F
    velocity: _F
    reference: _F
    last: bool

@final
class Stepper:
    """The Y6 of ``fly`` one position-control period at a time, its outer loop left to the caller.

    The plant, the geometric velocity controller (at 1 kHz), the wind and the sensors of
    ``fly`` with the same keywords, flown from hover at the course's first point; each
    :meth:`step` holds a velocity command for ``control_dt`` and returns what the position
    controller of ``fly`` would see next. Driven by the commands of ``fly``'s controller it flies
    ``fly``'s flight bit for bit. :meth:`step_rates` holds a collective thrust and body rates
    instead, flown by the rate part of the geometric controller's attitude law.
    ``it2fpid.gym.Y6Env`` is the gymnasium environment over it.

    Parameters
    ----------
    duration : float, optional
        Length of an episode [s], rounded up to whole control periods; default the course's.
    **options
        The course, vehicle and disturbance keywords of ``fly``: ``preset``, ``reference``,
        ``speed``, ``waypoints``, ``n_waypoints``, ``hover_time``, ``altitude``, ``estimator``,
        ``physics_dt``, ``control_dt``, ``vehicle``, ``velocity_gains``, ``wind``, ``noise``,
        ``seed``, ``run``. The keywords of ``fly``'s position controller (``kp``, ...,
        ``controller``, ``metrics``) are a TypeError: the caller is the position controller.

    Raises
    ------
    TypeError
        An unknown keyword or one of the wrong type.
    ValueError
        A bad value, naming the parameter.

    Examples
    --------
    >>> s = it2fpid.Stepper(n_waypoints=1, hover_time=1.0)
    >>> out = s.step(0.0, 0.0, 0.1, 0.0)
    >>> round(out["t"], 6), len(out["observation"])
    (0.01, 21)
    """

    OBSERVATION_LEN: int
    def __new__(cls, *, duration: float | None = None, **options: Any) -> Stepper: ...
    def reset(self, seed: int | None = None, run: int | None = None) -> Observed:
        """Back to the start: hover at the course's first point, the random streams of ``seed``
        and ``run`` (``None``: those of the last reset, at first the constructor's).

        Returns
        -------
        dict
            ``t`` [s], ``observation`` (21,), the true ``position`` and ``velocity`` (3,) and
            the ``reference`` position (3,) at ``t``, ``last`` (whether ``t`` ends the episode).
        """
    def step(self, vx: float, vy: float, vz: float, yaw: float = 0.0) -> Observed:
        """One control period with the velocity command ``(vx, vy, vz)`` [m/s, world] and yaw
        [rad] held.

        Returns
        -------
        dict
            As :meth:`reset`, at the end of the period.

        Raises
        ------
        ValueError
            A non-finite command (naming ``action``; nothing moves), a step after the
            episode's end or after a failed step; ``FlightDivergedError`` when the flight
            leaves the envelope (the episode is then over).
        """
    def step_rates(self, thrust: float, rates: ArrayLike) -> Observed:
        """One control period with the collective thrust ``thrust`` [N] (along the body z axis)
        and the body rates ``rates`` (3,) [rad/s, body axes] held, in place of the velocity
        command: the rate loop ``M = -k_Omega (Omega - Omega_d) + Omega x J Omega`` (the rate
        part of the geometric controller's attitude law, its gain ``k_Omega``) and the
        allocation give the rotor commands at the controller's rate; the motors, dynamics,
        wind and sensors are :meth:`step`'s. The log's desired velocity and yaw stay the last
        velocity command's.

        Returns
        -------
        dict
            As :meth:`reset`, at the end of the period.

        Raises
        ------
        ValueError
            A thrust outside ``[0, max_thrust]`` or not finite (naming ``thrust``), rates not
            finite or not of shape (3,) (naming ``rates``; nothing moves), a step after the
            episode's end or after a failed step; ``FlightDivergedError`` as for :meth:`step`.
        """
    def log(self) -> dict[str, _F]:
        """The flight so far, ``fly``'s columns (``t``, ``position``, ..., ``desired_velocity``),
        sampled at the start of every period flown.
        """
    @property
    def time(self) -> float:
        """Time at the start of the next period [s]."""
    @property
    def duration(self) -> float:
        """Length of an episode [s]."""
    @property
    def control_dt(self) -> float:
        """The position-control period [s]."""
    @property
    def waypoints(self) -> _F:
        """The course's waypoints, ``(n, 3)`` [m], the first one the start."""
    @property
    def hover_thrust(self) -> float:
        """The thrust that holds a level hover in calm air, the weight ``m g`` [N]."""
    @property
    def max_thrust(self) -> float:
        """The largest thrust :meth:`step_rates` accepts, every rotor at full speed [N]."""
    def __getnewargs_ex__(self) -> tuple[tuple[()], dict[str, Any]]:
        """The constructor's keywords, for pickling and copying."""
    def __getstate__(
        self,
    ) -> tuple[int, int, list[tuple[Literal["velocity", "thrust_rates"], list[float]]]]:
        """``(seed, run, commands)``: the last reset and the commands since, each
        ``("velocity", [vx, vy, vz, yaw])`` or ``("thrust_rates", [thrust, p, q, r])``.
        """
    def __setstate__(
        self,
        state: tuple[int, int, list[tuple[Literal["velocity", "thrust_rates"], list[float]]]],
        /,
    ) -> None:
        """Reset with the seed and run and fly the commands again."""

class StepsOut(TypedDict):
    """What a :class:`Steppers` step ends with, one row per vehicle."""

    t: _F
    observation: _F
    position: _F
    velocity: _F
    reference: _F
    last: list[bool]
    error: list[str | None]

@final
class Steppers:
    """``n`` copies of :class:`Stepper` stepped in one call: the engine of
    ``it2fpid.gym.Y6VectorEnv``. Vehicle ``i`` flies the bits a lone ``Stepper`` with the same
    keywords, seed, run and commands flies.

    Parameters
    ----------
    n : int
        Number of vehicles, >= 1.
    **options
        As :class:`Stepper` takes them.
    """

    def __new__(cls, n: int, **options: Any) -> Steppers: ...
    def __len__(self) -> int: ...
    def reset(self, i: int, seed: int, run: int | None = None) -> Observed:
        """Vehicle ``i`` back to its start with the random streams of ``seed`` and ``run``."""
    def step(self, commands: ArrayLike, active: list[bool]) -> StepsOut:
        """One control period of every vehicle whose ``active`` entry is true, vehicle ``i`` with
        the command ``commands[i] = (vx, vy, vz, yaw)`` held; an inactive one reports where it
        stands.

        Raises
        ------
        ValueError
            A command array of another shape than ``(n, 4)``, a non-finite command of an active
            vehicle (naming ``action``; no vehicle moves) or an active vehicle whose episode is
            over. A divergence is not raised: its message is the vehicle's ``error``.
        """
    def step_rates(self, commands: ArrayLike, active: list[bool]) -> StepsOut:
        """:meth:`step` with ``commands[i] = (thrust, p, q, r)`` [N, rad/s] held as
        :meth:`Stepper.step_rates` holds them.

        Raises
        ------
        ValueError
            A command array of another shape than ``(n, 4)``, a thrust outside
            ``[0, max_thrust]`` or rates not finite of an active vehicle (naming ``thrust[i]``
            or ``rates[i]``; no vehicle moves) or an active vehicle whose episode is over.
        """

def simulate(
    controller: Callable[[float, dict[str, _F]], _VelocityReturn]
    | VelocitySteps
    | Waypoint
    | ArrayLike,
    duration: float,
    *,
    physics_dt: float | None = None,
    control_dt: float | None = None,
    attitude_dt: float | None = None,
    log_dt: float | None = None,
    initial_state: dict[str, ArrayLike] | None = None,
    vehicle: Tricopter | dict[str, Any] | None = None,
    gains: VelocityController | dict[str, Any] | None = None,
    wind: str | WindSpec | None = None,
    noise: str | NoiseSpec | None = None,
    estimator: Literal["none", "ekf"] | None = None,
    seed: int | None = None,
    run: int | None = None,
) -> dict[str, _F]:
    """Closed-loop flight of the Y6 under a velocity source.

    The source is a callable ``f(t, state) -> v`` or ``(v, yaw)`` called every
    ``control_dt`` (a desired velocity (3,) [m/s], yaw [rad]), a built-in ``VelocitySteps``
    or ``Waypoint``, or a constant velocity (3,); the built-in ones run without the GIL. The
    flight lasts ``ceil(duration / physics_dt)`` physics steps; the log is sampled every
    ``log_dt`` from t = 0.

    Parameters
    ----------
    controller : callable, VelocitySteps, Waypoint or array_like
        The velocity source.
    duration : float
        Flight time [s], > 0.
    physics_dt : float, optional
        Physics step [s]; default 0.001.
    control_dt : float, optional
        Velocity-source step [s], a multiple of ``physics_dt``; default 0.01.
    attitude_dt : float, optional
        Attitude-loop step [s], a multiple of ``physics_dt``; default ``physics_dt``.
    log_dt : float, optional
        Log step [s], a multiple of ``physics_dt``; default ``control_dt``.
    initial_state : dict, optional
        ``position``, ``velocity``, ``rotation``, ``angular_velocity``, ``rotor_speeds``
        (any subset); default hover at the origin.
    vehicle : Tricopter or dict, optional
        The vehicle (its parameters); default the paper's Y6.
    gains : VelocityController or dict, optional
        The velocity controller (an instance is used as is), or its gains for ``vehicle``;
        default scaled to the vehicle.
    wind, noise : optional
        The wind and the sensor noise, as for ``fly`` (the wind's tables at the initial
        altitude; a windy flight's vehicle has the RotorS rotor drag unless it states its
        own); default calm air and exact sensors.
    estimator : {"none", "ekf"}, optional
        What the controllers see of position and velocity, as for ``fly``; default ``"none"``.
    seed, run : int, optional
        The random streams of the wind and the sensors, as for ``fly``; default 0.

    Returns
    -------
    dict
        ``t`` (n,), ``position`` (n, 3), ``velocity`` (n, 3), ``rotation`` (n, 3, 3),
        ``angular_velocity`` (n, 3), ``rotor_speeds`` (n, 6), ``rotor_commands`` (n, 6),
        ``desired_velocity`` (n, 3), ``desired_yaw`` (n,), numpy arrays; through a filter also
        ``measured_position``, ``estimated_position``, ``estimated_velocity`` (n, 3) and
        ``covariance_diagonal`` (n, 10) (else empty).

    Raises
    ------
    TypeError
        An argument of the wrong type.
    ValueError
        A bad value, naming the parameter; ``FlightDivergedError`` on divergence; an object
        in use by a call in progress. Exceptions raised by the callable propagate.

    Examples
    --------
    >>> log = it2fpid.simulate([0.5, 0.0, 0.0], 1.0)
    >>> log["position"].shape
    (101, 3)
    """

# --- case study (rust/python/study.rs) ---------------------------------------------------
# fly / reproduce / sweep take the 23 keywords of a flight by name (help(it2fpid.fly) gives
# their units, defaults and accepted values); an unknown keyword is a TypeError naming it and
# listing the known ones.

class TurbulenceSpec(TypedDict, total=False):
    intensity: Literal["light", "moderate", "severe"]  # the tables' intensity ("light")
    sigma: tuple[float, float, float]  # (su, sv, sw) [m/s], overrides the tables
    length_scales: tuple[float, float, float]  # (Lu, Lv, Lw) [m], overrides the tables

class GustSpec(TypedDict, total=False):
    amplitude: tuple[float, float, float]  # peak gust velocity, world [m/s] (required)
    length: float  # gust length [m] (required)
    start: float  # start time [s] (0)
    airspeed: float  # speed through the gust [m/s] (the wind's airspeed)
    symmetric: bool  # a bump that returns to zero instead of a held ramp (False)

class WindSpec(TypedDict, total=False):
    """wind= as a dict (every key optional; results echo mean, turbulence as sigma and
    length_scales, airspeed and gusts, a dict wind_from reads back)."""

    mean: float | tuple[float, float, float]  # steady wind, world [m/s]; a float: along +x
    # turns the whole wind about the vertical: degrees counter-clockwise from +x, or "random"
    # (a uniform angle per run of a Monte Carlo, from the run's own stream)
    direction: float | Literal["random"] | None
    turbulence: Literal["light", "moderate", "severe"] | TurbulenceSpec | None
    altitude: float  # altitude of the turbulence tables [m] (the course's start)
    airspeed: float  # speed of the frozen field past the vehicle [m/s] (max(|mean|, 1))
    gusts: list[GustSpec]  # "1 - cosine" gusts

class NoiseSpec(TypedDict, total=False):
    """noise= as a dict of standard deviations (omitted: 0)."""

    position: float  # white GNSS position noise, each axis [m]
    position_bias: float  # Gauss-Markov GNSS bias, stationary deviation [m]
    bias_time: float  # its correlation time [s] (60)
    velocity: float  # velocity noise [m/s]
    attitude: float  # attitude noise about each body axis [rad]
    rate: float  # gyro noise [rad/s]
    gnss_rate: float | None  # GNSS rate [Hz], held between samples (None: every control step)
    delay: float  # measurement delay [s], a multiple of physics_dt (0)
    accelerometer: float  # accelerometer noise density [m/s^2/sqrt(Hz)] (navigation filter)
    accelerometer_bias: float  # turn-on accelerometer bias [m/s^2] (navigation filter)
    accelerometer_walk: float  # accelerometer bias random walk [m/s^2/sqrt(s)]
    barometer: float  # barometer white noise [m] (navigation filter)
    barometer_drift: float  # barometer bias random walk [m/sqrt(s)]

class ControllerSetting(TypedDict, total=False):
    """A controller of montecarlo / tune (or one of CONTROLLERS by name)."""

    name: str
    controller: Literal["fpid", "pid"]  # ("fpid")
    alpha: float  # alpha1 = alpha2 of the FPID (1: type-1)
    kp: float
    kd: float
    ka: float
    kb: float  # FPID gains (default: the preset's)
    pid_gains: tuple[float, float, float]  # (kp, ki, kd) of the PID ((1, 0, 0))
    system: TSK | Mamdani  # a two-input fls system flown in place of Table I (no ``alpha``)

class Stat(TypedDict):
    n: int  # runs where the quantity is defined
    mean: float | None
    std: float | None  # sample standard deviation
    ci: tuple[float | None, float | None]  # 95 % percentile-bootstrap interval of the mean

class MonteCarloRun(TypedDict):
    controller: str
    run: int
    error: float | None
    overshoot: float | None
    max_error: float | None
    rise_time: float | None
    settling_time: float | None
    stable: bool
    bounded: bool  # completed with the error within the spec's bound
    command_rate: float | None  # RMS rate of the rotor-speed commands [rad/s^2]
    saturated_time: float | None  # time at a rotor-speed or tilt limit [s]
    crashed: bool  # the flight ended on the ground (a failed flight)
    instability: str | None
    failed: str | None  # why the flight stopped (a divergence), else None

class PairedDifference(Stat):
    a: str
    b: str
    quantity: str  # of MONTECARLO_QUANTITIES; the statistic is of a - b over paired runs

class MonteCarloResult(TypedDict):
    controllers: list[ControllerSetting]
    n_runs: int
    seed: int
    wind: WindSpec
    noise: NoiseSpec
    quantities: list[str]
    error_kind: str
    units: dict[str, str]
    confidence: float
    runs: list[MonteCarloRun]
    summary: dict[
        str, dict[str, Any]
    ]  # name -> {"n_failed": int, "n_crashed": int, quantity: Stat}
    differences: list[PairedDifference]

class TuneResult(TypedDict):
    controller: ControllerSetting  # the tuned controller, a valid controllers= item
    cost: float  # error + overshoot_weight x overshoot of the tuned gains
    initial_cost: float  # the same of the starting gains
    evaluations: int
    free_alpha: bool
    budget: int
    seed: int
    overshoot_weight: float
    metrics: Metrics

class MetricDefinitions(TypedDict, total=False):
    """What the metrics mean (every key optional in metrics=; all present in results)."""

    name: str  # the METRIC_CHOICES name, or "custom" (output only)
    axes: str  # counted axes, letters of "xyz" ("xyz")
    min_step: float  # smallest counted step |delta| [m] (0)
    max_step: float | None  # largest counted step [m] (None: no bound)
    origin: Literal["step", "arrival"]  # time origin of an event ("step")
    rise: tuple[float, float] | Literal["10-90", "0-100"]  # rise levels ((0.1, 0.9))
    band: float  # settling band, fraction of the step (0.05)
    error: Literal["mse", "rms", "mae"]  # the first row of Table II ("mse")
    tail: float  # window at the end of each hover for the residual oscillation [s] (2)
    divergence_factor: float  # unstable if |p* - p| > this x the largest step (2)
    growth_factor: float  # unstable if the oscillation grows by more over the hover (1.5)

class StepEvent(TypedDict):
    """One reference step on one axis."""

    axis: Literal["x", "y", "z"]
    t0: float  # the event's time origin (step time, or arrival) [s]
    delta: float  # target - start [m]
    overshoot: float  # [m]
    rise_time: float | None  # [s]; None: never reached the upper rise level
    settling_time: float | None  # from t0 [s]; None: never settled
    crossings: int  # crossings of the target from outside the band to outside it
    residual: float  # half peak-to-peak over the last `tail` seconds [m]
    offset: float  # mean of (y - target) sign(delta) over that window [m] (< 0: short)
    growth: float | None  # peak-to-peak over the last quarter of the hover / the second's
    # (None: the second quarter was flat)

class Metrics(TypedDict):
    """Table II for one flight (see docs/case_study.md for the definitions)."""

    mse: float  # mean squared error [m^2], every axis, whatever the definitions
    error: float  # the first row under the definitions (error_kind, counted axes)
    error_kind: Literal["mse", "rms", "mae"]
    overshoot: float  # mean over the counted step events [m]
    rise_time: float | None  # mean [s]; None if any event never rose
    settling_time: float | None  # mean [s]; None if any event never settled
    stable: bool
    instability: str | None  # why the flight is unstable, None if stable
    max_error: float  # largest |p* - p| [m]
    flight_time: float  # [s]
    definitions: MetricDefinitions
    steps: list[StepEvent]

class RelativeError(TypedDict):
    """ours / paper - 1 per entry; None: never reached, or PS-1's settling time (paper "-")."""

    error: float | None
    overshoot: float | None
    rise_time: float | None
    settling_time: float | None

class Table2Row(TypedDict):
    """One column of Table II as reproduced."""

    alpha1: float
    alpha2: float
    kp: float
    kd: float
    ka: float
    kb: float
    reference: Literal["step", "line"]
    speed: float | None
    mse: float
    error: float
    error_kind: Literal["mse", "rms", "mae"]
    overshoot: float
    rise_time: float | None
    settling_time: float | None
    flight_time: float
    stable: bool
    instability: str | None
    metric: str
    definitions: MetricDefinitions
    relative_error: RelativeError

class Effort(TypedDict):
    """What a flight spent: the RMS rate of its rotor-speed commands and the time it spent at
    the rotor-speed or tilt limits."""

    command_rate: float  # [rad/s^2]
    rotor_saturated_time: float  # [s]
    tilt_saturated_time: float  # [s], the tilt within 1 deg of the limit
    saturated_time: float  # [s], either

class Flight(TypedDict):
    """One flight: the log of `simulate` (n samples at control_dt) plus the reference and
    the metrics."""

    t: _F
    position: _F
    velocity: _F
    rotation: _F
    angular_velocity: _F
    rotor_speeds: _F
    rotor_commands: _F
    desired_velocity: _F
    desired_yaw: _F
    # through a navigation filter (estimator="ekf"), else (0, k) arrays: the latest GNSS fix
    # (n, 3) [m], the estimates the controllers see (n, 3) [m], [m/s], and the filter's
    # covariance diagonal (n, 10) (position, velocity, accelerometer bias, barometer bias)
    measured_position: _F
    estimated_position: _F
    estimated_velocity: _F
    covariance_diagonal: _F
    commands: _F  # the position controller's output: the desired velocity (n, 3) [m/s]
    reference: _F  # (n, 3) [m]
    metrics: Metrics
    effort: Effort
    alpha1: float | None  # None when a ``system`` was flown
    alpha2: float | None
    kp: float
    kd: float
    ka: float
    kb: float
    law: Literal["paper", "authors"]  # the FPID's law (``law=``)

class SweepResult(TypedDict):
    """The claims, the fraction of the stable gain sets where each holds, and every row (the
    gains, PS-1..3 summaries with their stability, error or None, and which claims hold)."""

    claims: list[str]
    fractions: dict[str, float]  # over the gain sets whose three flights are stable
    all_claims: float
    n_gain_sets: int
    n_failed: int  # a flight stopped with an error (e.g. diverged)
    n_unstable: int  # completed, but a flight is unstable (skipped by the fractions)
    definitions: MetricDefinitions
    rows: list[dict[str, Any]]

class CalibrationSetup(TypedDict):
    kp: float
    kd: float
    ka: float
    kb: float
    reference: Literal["step", "line"]
    speed: float | None
    metric: str
    definitions: MetricDefinitions

class Robustness(TypedDict):
    """The match under joint random perturbations of the gains by +-level."""

    level: float
    samples: int
    unstable: int  # samples with an unstable or diverged flight (skipped below)
    claim_fractions: dict[str, float]
    all_claims: float
    # per TABLE_ENTRIES, |ours / paper - 1|; None: no stable sample, or a time never reached
    median_error: dict[str, float | None]
    worst_error: dict[str, float | None]
    median_worst_entry: float | None
    worst_worst_entry: float | None

class CalibratedMatch(TypedDict):
    setup: CalibrationSetup
    objective: float
    table: dict[str, dict[str, Any]]  # PS-1..3 summaries under the chosen definitions
    relative_error: dict[str, float | None]  # per TABLE_ENTRIES
    claims: dict[str, bool]

class Calibration(TypedDict):
    setup: CalibrationSetup
    objective: float
    table: dict[str, dict[str, Any]]  # PS-1..3 summaries under the chosen definitions
    relative_error: dict[str, float | None]  # per TABLE_ENTRIES
    claims: dict[str, bool]
    # the best setup flown that satisfies "all claims hold" / "PS-1 never settles" (or None)
    alternatives: dict[str, CalibratedMatch | None]
    evaluations: int  # flight triples flown by the search
    budget: int
    seed: int
    robustness: list[Robustness]  # +-10 % and +-20 %

def dryden_gusts(
    n: int,
    dt: float,
    *,
    airspeed: float,
    altitude: float,
    intensity: Literal["light", "moderate", "severe"] | None = None,
    sigma: tuple[float, float, float] | None = None,
    length_scales: tuple[float, float, float] | None = None,
    seed: int | None = None,
) -> NDArray[np.float64]:
    """Samples of Dryden turbulence: the low-altitude form of MIL-F-8785C / MIL-HDBK-1797.

    Exactly discretised shaping filters (the samples have the continuous autocovariance at
    every lag), ``u``, ``v``, ``w`` from their own seeded streams; Ctrl-C interrupts it.

    Parameters
    ----------
    n : int
        Number of samples, 0 to 100,000,000.
    dt : float
        Time between samples [s], > 0.
    airspeed : float
        Speed of the vehicle through the frozen field [m/s], > 0.
    altitude : float
        Altitude of the tables [m], 0 to 304.8 (below 10 ft the 10 ft values).
    intensity : str, optional
        ``"light"``, ``"moderate"`` or ``"severe"``. Default (None): ``"light"``.
    sigma : tuple of float, optional
        ``(su, sv, sw)`` [m/s], overriding the tables. Default (None): the tables'.
    length_scales : tuple of float, optional
        ``(Lu, Lv, Lw)`` [m], overriding the tables. Default (None): the tables'.
    seed : int, optional
        Seed of the streams, >= 0. Default (None): 0.

    Returns
    -------
    numpy.ndarray
        An ``(n, 3)`` array of ``(u, v, w)`` [m/s], ``dt`` apart.

    Raises
    ------
    TypeError
        An argument of the wrong type.
    ValueError
        A bad value, naming the parameter.
    KeyboardInterrupt
        Ctrl-C.

    Examples
    --------
    >>> g = it2fpid.dryden_gusts(1000, 0.01, airspeed=5.0, altitude=10.0, seed=1)
    >>> g.shape
    (1000, 3)
    """

def fly(
    alpha1: float | None = None,
    alpha2: float | None = None,
    *,
    system: TSK | Mamdani | None = None,
    preset: Literal["normalised", "calibrated", "saturated"] | None = None,
    metrics: str | MetricDefinitions | None = None,
    kp: float | None = None,
    kd: float | None = None,
    ka: float | None = None,
    kb: float | None = None,
    law: Literal["paper", "authors"] | None = None,
    controller: Literal["fpid", "pid"] | None = None,
    pid_gains: tuple[float, float, float] | None = None,
    reference: Literal["step", "line"] | None = None,
    speed: float | None = None,
    waypoints: ArrayLike | None = None,
    n_waypoints: int | None = None,
    hover_time: float | None = None,
    altitude: float | None = None,
    estimator: Literal["none", "ekf"] | None = None,
    integral_limit: float | None = None,
    derivative_filter: float | None = None,
    physics_dt: float | None = None,
    control_dt: float | None = None,
    vehicle: dict[str, Any] | None = None,
    velocity_gains: dict[str, Any] | None = None,
    wind: str | WindSpec | None = None,
    noise: str | NoiseSpec | None = None,
    seed: int | None = None,
    run: int | None = None,
) -> Flight:
    """One flight of three DI-IT2-FPID position sub-controllers (Fig. 6) through the eq. (22)
    waypoints.

    Parameters
    ----------
    alpha1, alpha2 : float
        The FOU parameters of eq. (10), each in (0, 1] (1, 1: the type-1 FPID). Required
        unless ``system`` is given, and not given with it.
    system : it2fpid.fls.TSK or it2fpid.fls.Mamdani, optional
        Any two-input, one-output interval type-2 system flown in place of Table I: its first
        input is ``sigma1 = sat(kp e)``, its second ``sigma2 = sat(kd de)`` (both on [-1, 1]),
        its output phi (by the system's own reducer); the rest of Fig. 2 is unchanged. It must
        give a finite output on a 41 x 41 grid of [-1, 1]^2 (``ValueError`` naming
        ``system`` otherwise); ``law`` is then not given (``ValueError``).
    preset : str, optional
        A named setup of the paper's flight (gains, reference and metric definitions), one of
        ``PRESETS``: ``"normalised"`` (default), ``"calibrated"`` or ``"saturated"``. Applied
        first; the other keywords change it.
    metrics : str or MetricDefinitions, optional
        The metric definitions: a name of ``METRIC_CHOICES`` or a dict of definitions applied
        over the preset's (keys ``axes``, ``min_step``, ``max_step``, ``origin``, ``rise``,
        ``band``, ``error``, ``tail``, ``divergence_factor``, ``growth_factor``).
    kp, kd, ka, kb : float, optional
        Gains of the DI-IT2-FPID, eqs. (19)-(21): error scale ``kp`` [1/m], derivative scale
        ``kd`` [s/m], proportional output ``ka`` [m/s] and integral output ``kb`` [m/s^2].
        Default: the preset's.
    law : {"paper", "authors"}, optional
        Which map gives phi: ``"paper"`` (default) the definition, exact Karnik-Mendel type
        reduction of Table I (eq. 12) in closed form; ``"authors"`` the closed form coded in
        the authors' ROS node (``DI-IT2-FLC-FM.cpp``), exact only where e and de share a sign.
        Both integrate phi and output ``ka phi + kb int(phi) dt`` [m/s] at the position-loop
        rate (``docs/case_study.md``).
    reference : str, optional
        ``"step"`` (the reference jumps to each waypoint) or ``"line"`` (it travels each
        segment at ``speed``); default the preset's.
    speed : float, optional
        Travel speed of a line reference [m/s] (alone, it changes a line preset's speed; a step
        stays a step). Default the preset's, else 1 m/s.
    waypoints : array_like, optional
        An ``(n, 3)`` array of waypoints, world frame [m]; the first is the start.
    n_waypoints : int, optional
        The first ``n`` waypoints of eq. (22), 1..=6 (default 6).
    hover_time : float, optional
        Hover at each waypoint [s]; default 10.
    altitude : float, optional
        The height the eq. (22) waypoints are flown at [m], >= 0; default 1 (the paper's), 10
        for ``montecarlo`` and ``tune`` (the Dryden model's range, out of ground effect).
    estimator : {"none", "ekf"}, optional
        What the controllers see of position and velocity: ``"none"`` the sensors
        directly, ``"ekf"`` a GNSS/IMU/barometer navigation filter (delayed-horizon EKF with
        an output predictor). Default ``"none"`` for ``fly``, ``"ekf"`` for ``montecarlo``
        and ``tune``.
    integral_limit : float, optional
        Anti-windup clamp of the integral of phi [s]; default none.
    derivative_filter : float, optional
        Time constant of the derivative filter [s]; default none (raw difference).
    physics_dt : float, optional
        Physics (and attitude loop) step [s]; default 0.001.
    control_dt : float, optional
        Position-control and log step [s], a multiple of ``physics_dt``; default 0.01.
    vehicle : dict, optional
        Parameters of the Y6 (the keywords of ``Tricopter``); default the paper's vehicle (with
        RotorS rotor drag when the flight is windy).
    velocity_gains : dict, optional
        Gains of the geometric velocity controller (the keywords of ``VelocityController``);
        default scaled to the vehicle.

    controller : str, optional
        ``"fpid"`` (default, the DI-IT2-FPID) or ``"pid"`` (the conventional baseline).
    pid_gains : tuple of float, optional
        ``(kp, ki, kd)`` of the PID baseline [1/s, 1/s^2, 1]; default ``(1, 0, 0)``.
    wind : str or WindSpec, optional
        ``"calm"`` (default), ``"light"``, ``"moderate"``, ``"severe"`` (the
        MIL-F-8785C mean wind at the course's altitude along +x and the Dryden turbulence of
        that intensity) or a dict (mean wind [m/s], turbulence, 1-cosine gusts). It acts through
        rotor drag: a windy flight's default vehicle has ``ROTORS_ROTOR_DRAG``.
    noise : str or NoiseSpec, optional
        ``"off"`` (default), ``"consumer"`` (``NOISE_PRESETS``) or a dict of sensor
        standard deviations (omitted keys: off).
    seed : int, optional
        Seed of the wind and noise realisations, 0..=2**64-1; default 0.
    run : int, optional
        Index of the realisation for that seed; default 0.


    Returns
    -------
    Flight
        The log (``t``, ``position``, ``velocity``, ``rotation``, ``angular_velocity``,
        ``rotor_speeds``, ``rotor_commands``, ``desired_velocity``, ``desired_yaw``, numpy
        arrays), ``commands`` (the velocity commands), ``reference`` (n, 3) [m],
        ``metrics`` (Table II's quantities and the per-step events), ``alpha1``, ``alpha2``
        (None when a ``system`` was flown), ``kp``, ``kd``, ``ka``, ``kb``.

    Raises
    ------
    TypeError
        A keyword of the wrong type, or an unknown keyword.
    ValueError
        A bad value, naming the parameter; ``FlightDivergedError`` if the flight diverges.

    Examples
    --------
    >>> f = it2fpid.fly(0.5, 0.5, n_waypoints=2)
    >>> f["metrics"]["stable"]
    True
    >>> from it2fpid import fls
    >>> npz = {"N": fls.gauss(-1, (0.3, 0.5)), "Z": fls.gauss(0, (0.3, 0.5)),
    ...        "P": fls.gauss(1, (0.3, 0.5))}
    >>> rules = [f"if s1 is {a} and s2 is {b} then phi = {max(-1, min(1, i + j - 2))}"
    ...          for j, b in enumerate("NZP") for i, a in enumerate("NZP")]
    >>> g = it2fpid.fly(system=fls.TSK({"s1": npz, "s2": npz}, rules), n_waypoints=2)
    >>> g["metrics"]["stable"], g["alpha1"]
    (True, None)
    """

@overload
def reproduce(
    *,
    return_flights: Literal[False] = False,
    parallel: bool = True,
    preset: Literal["normalised", "calibrated", "saturated"] | None = None,
    metrics: str | MetricDefinitions | None = None,
    kp: float | None = None,
    kd: float | None = None,
    ka: float | None = None,
    kb: float | None = None,
    law: Literal["paper", "authors"] | None = None,
    controller: Literal["fpid", "pid"] | None = None,
    pid_gains: tuple[float, float, float] | None = None,
    reference: Literal["step", "line"] | None = None,
    speed: float | None = None,
    waypoints: ArrayLike | None = None,
    n_waypoints: int | None = None,
    hover_time: float | None = None,
    altitude: float | None = None,
    estimator: Literal["none", "ekf"] | None = None,
    integral_limit: float | None = None,
    derivative_filter: float | None = None,
    physics_dt: float | None = None,
    control_dt: float | None = None,
    vehicle: dict[str, Any] | None = None,
    velocity_gains: dict[str, Any] | None = None,
    wind: str | WindSpec | None = None,
    noise: str | NoiseSpec | None = None,
    seed: int | None = None,
    run: int | None = None,
) -> dict[str, Table2Row]:
    """Table II: PS-1, PS-2 and PS-3 flown with the same gains.

    PS-1 and PS-2 fly in lockstep on one core and PS-3 on the other (once PS-3 lands, the
    pair splits, one flight a core), unless ``parallel=False`` (one core; the result is the
    same, bit for bit).

    Parameters
    ----------
    return_flights : bool, default False
        Also return the three flights.
    parallel : bool, default True
        Fly on both cores.
    preset : str, optional
        A named setup of the paper's flight (gains, reference and metric definitions), one of
        ``PRESETS``: ``"normalised"`` (default), ``"calibrated"`` or ``"saturated"``. Applied
        first; the other keywords change it.
    metrics : str or MetricDefinitions, optional
        The metric definitions: a name of ``METRIC_CHOICES`` or a dict of definitions applied
        over the preset's (keys ``axes``, ``min_step``, ``max_step``, ``origin``, ``rise``,
        ``band``, ``error``, ``tail``, ``divergence_factor``, ``growth_factor``).
    kp, kd, ka, kb : float, optional
        Gains of the DI-IT2-FPID, eqs. (19)-(21): error scale ``kp`` [1/m], derivative scale
        ``kd`` [s/m], proportional output ``ka`` [m/s] and integral output ``kb`` [m/s^2].
        Default: the preset's.
    law : {"paper", "authors"}, optional
        Which map gives phi: ``"paper"`` (default) the definition, exact Karnik-Mendel type
        reduction of Table I (eq. 12) in closed form; ``"authors"`` the closed form coded in
        the authors' ROS node (``DI-IT2-FLC-FM.cpp``), exact only where e and de share a sign.
        Both integrate phi and output ``ka phi + kb int(phi) dt`` [m/s] at the position-loop
        rate (``docs/case_study.md``).
    reference : str, optional
        ``"step"`` (the reference jumps to each waypoint) or ``"line"`` (it travels each
        segment at ``speed``); default the preset's.
    speed : float, optional
        Travel speed of a line reference [m/s] (alone, it changes a line preset's speed; a step
        stays a step). Default the preset's, else 1 m/s.
    waypoints : array_like, optional
        An ``(n, 3)`` array of waypoints, world frame [m]; the first is the start.
    n_waypoints : int, optional
        The first ``n`` waypoints of eq. (22), 1..=6 (default 6).
    hover_time : float, optional
        Hover at each waypoint [s]; default 10.
    altitude : float, optional
        The height the eq. (22) waypoints are flown at [m], >= 0; default 1 (the paper's), 10
        for ``montecarlo`` and ``tune`` (the Dryden model's range, out of ground effect).
    estimator : {"none", "ekf"}, optional
        What the controllers see of position and velocity: ``"none"`` the sensors
        directly, ``"ekf"`` a GNSS/IMU/barometer navigation filter (delayed-horizon EKF with
        an output predictor). Default ``"none"`` for ``fly``, ``"ekf"`` for ``montecarlo``
        and ``tune``.
    integral_limit : float, optional
        Anti-windup clamp of the integral of phi [s]; default none.
    derivative_filter : float, optional
        Time constant of the derivative filter [s]; default none (raw difference).
    physics_dt : float, optional
        Physics (and attitude loop) step [s]; default 0.001.
    control_dt : float, optional
        Position-control and log step [s], a multiple of ``physics_dt``; default 0.01.
    vehicle : dict, optional
        Parameters of the Y6 (the keywords of ``Tricopter``); default the paper's vehicle (with
        RotorS rotor drag when the flight is windy).
    velocity_gains : dict, optional
        Gains of the geometric velocity controller (the keywords of ``VelocityController``);
        default scaled to the vehicle.

    controller : str, optional
        ``"fpid"`` (default, the DI-IT2-FPID) or ``"pid"`` (the conventional baseline).
    pid_gains : tuple of float, optional
        ``(kp, ki, kd)`` of the PID baseline [1/s, 1/s^2, 1]; default ``(1, 0, 0)``.
    wind : str or WindSpec, optional
        ``"calm"`` (default), ``"light"``, ``"moderate"``, ``"severe"`` (the
        MIL-F-8785C mean wind at the course's altitude along +x and the Dryden turbulence of
        that intensity) or a dict (mean wind [m/s], turbulence, 1-cosine gusts). It acts through
        rotor drag: a windy flight's default vehicle has ``ROTORS_ROTOR_DRAG``.
    noise : str or NoiseSpec, optional
        ``"off"`` (default), ``"consumer"`` (``NOISE_PRESETS``) or a dict of sensor
        standard deviations (omitted keys: off).
    seed : int, optional
        Seed of the wind and noise realisations, 0..=2**64-1; default 0.
    run : int, optional
        Index of the realisation for that seed; default 0.


    Returns
    -------
    dict[str, Table2Row] or tuple[dict[str, Table2Row], dict[str, Flight]]
        ``{"PS-1": row, "PS-2": row, "PS-3": row}``, each row with ``alpha1``, ``alpha2``,
        the gains, ``reference``, ``speed``, ``mse``, ``error``, ``error_kind``,
        ``overshoot``, ``rise_time``, ``settling_time``, ``flight_time``, ``stable``,
        ``instability``, ``metric``, ``definitions`` and ``relative_error``; with
        ``return_flights=True`` also the flights, keyed alike.

    Raises
    ------
    TypeError
        A keyword of the wrong type, or an unknown keyword.
    ValueError
        A bad value, naming the parameter.

    Examples
    --------
    >>> table = it2fpid.reproduce()
    >>> sorted(table)
    ['PS-1', 'PS-2', 'PS-3']
    """

@overload
def reproduce(
    *,
    return_flights: Literal[True],
    parallel: bool = True,
    preset: Literal["normalised", "calibrated", "saturated"] | None = None,
    metrics: str | MetricDefinitions | None = None,
    kp: float | None = None,
    kd: float | None = None,
    ka: float | None = None,
    kb: float | None = None,
    law: Literal["paper", "authors"] | None = None,
    controller: Literal["fpid", "pid"] | None = None,
    pid_gains: tuple[float, float, float] | None = None,
    reference: Literal["step", "line"] | None = None,
    speed: float | None = None,
    waypoints: ArrayLike | None = None,
    n_waypoints: int | None = None,
    hover_time: float | None = None,
    altitude: float | None = None,
    estimator: Literal["none", "ekf"] | None = None,
    integral_limit: float | None = None,
    derivative_filter: float | None = None,
    physics_dt: float | None = None,
    control_dt: float | None = None,
    vehicle: dict[str, Any] | None = None,
    velocity_gains: dict[str, Any] | None = None,
    wind: str | WindSpec | None = None,
    noise: str | NoiseSpec | None = None,
    seed: int | None = None,
    run: int | None = None,
) -> tuple[dict[str, Table2Row], dict[str, Flight]]: ...
def sweep(
    *,
    parallel: bool = True,
    preset: Literal["normalised", "calibrated", "saturated"] | None = None,
    metrics: str | MetricDefinitions | None = None,
    kp: float | list[float] | None = None,
    kd: float | list[float] | None = None,
    ka: float | list[float] | None = None,
    kb: float | list[float] | None = None,
    law: Literal["paper", "authors"] | None = None,
    controller: Literal["fpid", "pid"] | None = None,
    pid_gains: tuple[float, float, float] | None = None,
    reference: Literal["step", "line"] | None = None,
    speed: float | None = None,
    waypoints: ArrayLike | None = None,
    n_waypoints: int | None = None,
    hover_time: float | None = None,
    altitude: float | None = None,
    estimator: Literal["none", "ekf"] | None = None,
    integral_limit: float | None = None,
    derivative_filter: float | None = None,
    physics_dt: float | None = None,
    control_dt: float | None = None,
    vehicle: dict[str, Any] | None = None,
    velocity_gains: dict[str, Any] | None = None,
    wind: str | WindSpec | None = None,
    noise: str | NoiseSpec | None = None,
    seed: int | None = None,
    run: int | None = None,
) -> SweepResult:
    """Fly PS-1..3 for every combination of the given gain values and report which claims of
    Section IV-C hold.

    ``kp``, ``kd``, ``ka`` and ``kb`` are each a number or a list of numbers (default the
    preset's value); the grid is their product, at most ``MAX_GRID`` gain sets.

    Parameters
    ----------
    parallel : bool, default True
        Fly on both cores (the result is the same, bit for bit).
    preset : str, optional
        A named setup of the paper's flight (gains, reference and metric definitions), one of
        ``PRESETS``: ``"normalised"`` (default), ``"calibrated"`` or ``"saturated"``. Applied
        first; the other keywords change it.
    metrics : str or MetricDefinitions, optional
        The metric definitions: a name of ``METRIC_CHOICES`` or a dict of definitions applied
        over the preset's (keys ``axes``, ``min_step``, ``max_step``, ``origin``, ``rise``,
        ``band``, ``error``, ``tail``, ``divergence_factor``, ``growth_factor``).
    kp, kd, ka, kb : float, optional
        Gains of the DI-IT2-FPID, eqs. (19)-(21): error scale ``kp`` [1/m], derivative scale
        ``kd`` [s/m], proportional output ``ka`` [m/s] and integral output ``kb`` [m/s^2].
        Default: the preset's.
    law : {"paper", "authors"}, optional
        Which map gives phi: ``"paper"`` (default) the definition, exact Karnik-Mendel type
        reduction of Table I (eq. 12) in closed form; ``"authors"`` the closed form coded in
        the authors' ROS node (``DI-IT2-FLC-FM.cpp``), exact only where e and de share a sign.
        Both integrate phi and output ``ka phi + kb int(phi) dt`` [m/s] at the position-loop
        rate (``docs/case_study.md``).
    reference : str, optional
        ``"step"`` (the reference jumps to each waypoint) or ``"line"`` (it travels each
        segment at ``speed``); default the preset's.
    speed : float, optional
        Travel speed of a line reference [m/s] (alone, it changes a line preset's speed; a step
        stays a step). Default the preset's, else 1 m/s.
    waypoints : array_like, optional
        An ``(n, 3)`` array of waypoints, world frame [m]; the first is the start.
    n_waypoints : int, optional
        The first ``n`` waypoints of eq. (22), 1..=6 (default 6).
    hover_time : float, optional
        Hover at each waypoint [s]; default 10.
    altitude : float, optional
        The height the eq. (22) waypoints are flown at [m], >= 0; default 1 (the paper's), 10
        for ``montecarlo`` and ``tune`` (the Dryden model's range, out of ground effect).
    estimator : {"none", "ekf"}, optional
        What the controllers see of position and velocity: ``"none"`` the sensors
        directly, ``"ekf"`` a GNSS/IMU/barometer navigation filter (delayed-horizon EKF with
        an output predictor). Default ``"none"`` for ``fly``, ``"ekf"`` for ``montecarlo``
        and ``tune``.
    integral_limit : float, optional
        Anti-windup clamp of the integral of phi [s]; default none.
    derivative_filter : float, optional
        Time constant of the derivative filter [s]; default none (raw difference).
    physics_dt : float, optional
        Physics (and attitude loop) step [s]; default 0.001.
    control_dt : float, optional
        Position-control and log step [s], a multiple of ``physics_dt``; default 0.01.
    vehicle : dict, optional
        Parameters of the Y6 (the keywords of ``Tricopter``); default the paper's vehicle (with
        RotorS rotor drag when the flight is windy).
    velocity_gains : dict, optional
        Gains of the geometric velocity controller (the keywords of ``VelocityController``);
        default scaled to the vehicle.

    controller : str, optional
        ``"fpid"`` (default, the DI-IT2-FPID) or ``"pid"`` (the conventional baseline).
    pid_gains : tuple of float, optional
        ``(kp, ki, kd)`` of the PID baseline [1/s, 1/s^2, 1]; default ``(1, 0, 0)``.
    wind : str or WindSpec, optional
        ``"calm"`` (default), ``"light"``, ``"moderate"``, ``"severe"`` (the
        MIL-F-8785C mean wind at the course's altitude along +x and the Dryden turbulence of
        that intensity) or a dict (mean wind [m/s], turbulence, 1-cosine gusts). It acts through
        rotor drag: a windy flight's default vehicle has ``ROTORS_ROTOR_DRAG``.
    noise : str or NoiseSpec, optional
        ``"off"`` (default), ``"consumer"`` (``NOISE_PRESETS``) or a dict of sensor
        standard deviations (omitted keys: off).
    seed : int, optional
        Seed of the wind and noise realisations, 0..=2**64-1; default 0.
    run : int, optional
        Index of the realisation for that seed; default 0.


    Returns
    -------
    SweepResult
        ``claims`` (the names of ``CLAIMS``), ``fractions`` (per claim, of the stable gain
        sets), ``all_claims``, ``n_gain_sets``, ``n_failed``, ``n_unstable``,
        ``definitions`` and ``rows`` (per gain set: the gains, PS-1..3 summaries, ``error``
        and ``claims``).

    Raises
    ------
    TypeError
        A keyword of the wrong type, or an unknown keyword.
    ValueError
        A bad value, naming the parameter (``gains`` for too large a grid).

    Examples
    --------
    >>> r = it2fpid.sweep(kp=[0.1, 0.2], n_waypoints=2)
    >>> r["n_gain_sets"]
    2
    """

def _sweep_rows(
    start: int, stop: int, *, parallel: bool = True, **kwargs: Any
) -> tuple[int, bytes]:
    """Rows `start..stop` of a `sweep` call's grid as a record (bytes), and the grid's size:
    the unit of work of a distributed sweep. `stop = start` checks the arguments and flies
    nothing.
    """

def _sweep_result(records: list[bytes], **kwargs: Any) -> SweepResult:
    """The result of a `sweep` call from the row records of [`_sweep_rows`], gathered in grid
    order.
    """

def montecarlo(
    controllers: list[str | ControllerSetting] | None = None,
    n_runs: int | None = None,
    *,
    wind: Literal["calm", "light", "moderate", "severe"] | WindSpec | None = None,
    noise: Literal["off", "consumer"] | NoiseSpec | None = None,
    seed: int | None = None,
    parallel: bool = True,
    preset: Literal["normalised", "calibrated", "saturated"] | None = None,
    metrics: str | MetricDefinitions | None = None,
    kp: float | None = None,
    kd: float | None = None,
    ka: float | None = None,
    kb: float | None = None,
    law: Literal["paper", "authors"] | None = None,
    reference: Literal["step", "line"] | None = None,
    speed: float | None = None,
    waypoints: ArrayLike | None = None,
    n_waypoints: int | None = None,
    hover_time: float | None = None,
    altitude: float | None = None,
    estimator: Literal["none", "ekf"] | None = None,
    integral_limit: float | None = None,
    derivative_filter: float | None = None,
    physics_dt: float | None = None,
    control_dt: float | None = None,
    vehicle: dict[str, Any] | None = None,
    velocity_gains: dict[str, Any] | None = None,
) -> MonteCarloResult:
    """Fly controllers through paired Monte Carlo runs of wind and sensor noise.

    Run ``k`` of every controller meets the same realisation of ``wind`` and ``noise``
    (the streams of ``(seed, k)``), whatever ``n_runs`` and the threads, so that
    differences between controllers are measured on the same disturbances. Each flight
    keeps its metrics (no time series); per controller the mean, standard deviation and
    95 % percentile-bootstrap interval of each of ``MONTECARLO_QUANTITIES``, and the
    paired differences ``a - b`` for every pair. The vehicle has RotorS rotor drag
    (``ROTORS_ROTOR_DRAG``) unless ``vehicle`` sets ``rotor_drag``. Ctrl-C stops it.

    Parameters
    ----------
    controllers : list of str or ControllerSetting, optional
        The controllers compared, each a name of ``CONTROLLERS`` (``"PS-1"``, ``"PS-2"``,
        ``"PS-3"``, ``"T1"``, ``"PID"``: the fuzzy ones with this call's gains) or a dict
        (``name``, ``controller`` ``"fpid"`` or ``"pid"``, ``alpha``, ``kp``, ``kd``,
        ``ka``, ``kb``, ``pid_gains``, ``system``: an ``it2fpid.fls.TSK`` or ``fls.Mamdani``
        of two inputs and one output the FPID flies in place of Table I, as ``fly``'s
        ``system``); names must differ. Default (None): all of ``CONTROLLERS``.
    n_runs : int, optional
        Runs per controller, >= 1 (at most 10,000,000 flights in all). Default (None): 100.
    wind : str or WindSpec, optional
        ``"calm"``, ``"light"``, ``"moderate"``, ``"severe"`` (the MIL-F-8785C mean wind
        and Dryden turbulence at the course's altitude, along +x) or a dict (``mean``
        [m/s], ``turbulence``, ``altitude`` [m], ``airspeed`` [m/s], ``gusts``). Default
        (None): calm.
    noise : str or NoiseSpec, optional
        ``"off"``, ``"consumer"`` (``NOISE_PRESETS``) or a dict of standard deviations
        (``position`` [m], ``position_bias`` [m], ``bias_time`` [s], ``velocity`` [m/s],
        ``attitude`` [rad], ``rate`` [rad/s], ``gnss_rate`` [Hz], ``delay`` [s]). Default
        (None): exact sensors.
    seed : int, optional
        Seed of the realisations and of the bootstrap, >= 0. Default (None): 0.
    parallel : bool, default True
        Fly on every core (the result is the same bits either way).
    preset : str, optional
        A named setup of the paper's flight (gains, reference and metric definitions), one of
        ``PRESETS``: ``"normalised"`` (default), ``"calibrated"`` or ``"saturated"``. Applied
        first; the other keywords change it.
    metrics : str or MetricDefinitions, optional
        The metric definitions: a name of ``METRIC_CHOICES`` or a dict of definitions applied
        over the preset's (keys ``axes``, ``min_step``, ``max_step``, ``origin``, ``rise``,
        ``band``, ``error``, ``tail``, ``divergence_factor``, ``growth_factor``).
    kp, kd, ka, kb : float, optional
        Gains of the DI-IT2-FPID, eqs. (19)-(21): error scale ``kp`` [1/m], derivative scale
        ``kd`` [s/m], proportional output ``ka`` [m/s] and integral output ``kb`` [m/s^2].
        Default: the preset's.
    law : {"paper", "authors"}, optional
        Which map gives phi: ``"paper"`` (default) the definition, exact Karnik-Mendel type
        reduction of Table I (eq. 12) in closed form; ``"authors"`` the closed form coded in
        the authors' ROS node (``DI-IT2-FLC-FM.cpp``), exact only where e and de share a sign.
        Both integrate phi and output ``ka phi + kb int(phi) dt`` [m/s] at the position-loop
        rate (``docs/case_study.md``).
    reference : str, optional
        ``"step"`` (the reference jumps to each waypoint) or ``"line"`` (it travels each
        segment at ``speed``); default the preset's.
    speed : float, optional
        Travel speed of a line reference [m/s] (alone, it changes a line preset's speed; a step
        stays a step). Default the preset's, else 1 m/s.
    waypoints : array_like, optional
        An ``(n, 3)`` array of waypoints, world frame [m]; the first is the start.
    n_waypoints : int, optional
        The first ``n`` waypoints of eq. (22), 1..=6 (default 6).
    hover_time : float, optional
        Hover at each waypoint [s]; default 10.
    altitude : float, optional
        The height the eq. (22) waypoints are flown at [m], >= 0; default 1 (the paper's), 10
        for ``montecarlo`` and ``tune`` (the Dryden model's range, out of ground effect).
    estimator : {"none", "ekf"}, optional
        What the controllers see of position and velocity: ``"none"`` the sensors
        directly, ``"ekf"`` a GNSS/IMU/barometer navigation filter (delayed-horizon EKF with
        an output predictor). Default ``"none"`` for ``fly``, ``"ekf"`` for ``montecarlo``
        and ``tune``.
    integral_limit : float, optional
        Anti-windup clamp of the integral of phi [s]; default none.
    derivative_filter : float, optional
        Time constant of the derivative filter [s]; default none (raw difference).
    physics_dt : float, optional
        Physics (and attitude loop) step [s]; default 0.001.
    control_dt : float, optional
        Position-control and log step [s], a multiple of ``physics_dt``; default 0.01.
    vehicle : dict, optional
        Parameters of the Y6 (the keywords of ``Tricopter``); default the paper's vehicle (with
        RotorS rotor drag when the flight is windy).
    velocity_gains : dict, optional
        Gains of the geometric velocity controller (the keywords of ``VelocityController``);
        default scaled to the vehicle.


    Returns
    -------
    MonteCarloResult
        ``controllers`` (the settings flown), ``n_runs``, ``seed``, ``wind``, ``noise``
        (as dicts that read back), ``quantities``, ``error_kind``, ``units``,
        ``confidence``, ``runs`` (one record per flight: ``controller``, ``run``, each
        quantity, ``instability``, ``failed``), ``summary`` (per controller ``n_failed``
        and a ``Stat`` per quantity: ``n``, ``mean``, ``std``, ``ci``) and
        ``differences`` (``Stat`` with ``a``, ``b``, ``quantity``).

    Raises
    ------
    TypeError
        An argument of the wrong type, an unknown keyword, or ``run``, ``controller``,
        ``pid_gains`` (the study sets them).
    ValueError
        A bad value (``n_runs`` < 1, an unknown controller name, ...), naming it.
    KeyboardInterrupt
        Ctrl-C.

    Examples
    --------
    >>> mc = it2fpid.montecarlo(["PS-1", "PID"], 5, wind="light", noise="consumer")
    >>> sorted(mc["summary"])
    ['PID', 'PS-1']
    """

def _montecarlo_runs(
    controllers: list[str | ControllerSetting] | None,
    n_runs: int | None,
    start: int,
    stop: int,
    *,
    wind: Literal["calm", "light", "moderate", "severe"] | WindSpec | None = None,
    noise: Literal["off", "consumer"] | NoiseSpec | None = None,
    seed: int | None = None,
    parallel: bool = True,
    **kwargs: Any,
) -> tuple[int, bytes]:
    """`(n_runs, runs)`: the run count of a `montecarlo` call and its runs `start..stop` of every
    controller as bytes, the unit of work of a distributed Monte Carlo
    (`it2fpid.montecarlo(..., executor=...)`). `stop = start` checks the arguments and flies
    nothing.
    """

def _montecarlo_result(
    controllers: list[str | ControllerSetting] | None,
    n_runs: int | None,
    records: list[bytes],
    *,
    wind: Literal["calm", "light", "moderate", "severe"] | WindSpec | None = None,
    noise: Literal["off", "consumer"] | NoiseSpec | None = None,
    seed: int | None = None,
    **kwargs: Any,
) -> MonteCarloResult:
    """The result of a `montecarlo` call from the run records of [`_montecarlo_runs`] (gathered
    from workers, in any order).
    """

def tune(
    controller: str | ControllerSetting | None = None,
    *,
    free_alpha: bool = False,
    budget: int | None = None,
    seed: int | None = None,
    overshoot_weight: float | None = None,
    chains: int | None = None,
    optimiser: Literal["nelder-mead", "cmaes"] | None = None,
    parallel: bool = True,
    wind: Literal["calm", "light", "moderate", "severe"] | WindSpec | None = None,
    noise: Literal["off", "consumer"] | NoiseSpec | None = None,
    preset: Literal["normalised", "calibrated", "saturated"] | None = None,
    metrics: str | MetricDefinitions | None = None,
    kp: float | None = None,
    kd: float | None = None,
    ka: float | None = None,
    kb: float | None = None,
    law: Literal["paper", "authors"] | None = None,
    reference: Literal["step", "line"] | None = None,
    speed: float | None = None,
    waypoints: ArrayLike | None = None,
    n_waypoints: int | None = None,
    hover_time: float | None = None,
    altitude: float | None = None,
    estimator: Literal["none", "ekf"] | None = None,
    integral_limit: float | None = None,
    derivative_filter: float | None = None,
    physics_dt: float | None = None,
    control_dt: float | None = None,
    vehicle: dict[str, Any] | None = None,
    velocity_gains: dict[str, Any] | None = None,
) -> TuneResult:
    """Tune one controller's gains on the course, the same way for every controller, so that
    comparisons are between equally tuned controllers.

    Cost of a flight: its error (the metric definitions' first row) plus
    ``overshoot_weight`` times its mean overshoot [m]; an unstable or failed flight costs
    1000. The FPID's ``kp``, ``kd``, ``ka``, ``kb`` (and ``alpha`` in [0.05, 1] when
    ``free_alpha``) or the PID's ``kp``, ``ki``, ``kd`` are searched in a log box by
    ``chains`` Nelder-Mead chains, the first from the given gains, the others from seeded
    random points, ``budget`` flights in all; deterministic for a seed whatever the
    threads. The vehicle has RotorS rotor drag unless ``vehicle`` sets ``rotor_drag``.

    Parameters
    ----------
    controller : str or ControllerSetting, optional
        The controller whose gains start the search: a name of ``CONTROLLERS`` or a dict
        (as an item of ``montecarlo``'s ``controllers``). Default (None): ``"PS-2"``.
    free_alpha : bool, default False
        Search the FPID's ``alpha1 = alpha2`` too (else it stays the controller's); not for
        a controller with a ``system`` (``ValueError`` naming ``free_alpha``).
    budget : int, optional
        Flights the search may fly, at least 10 per chain and at most 1,000,000. Default
        (None): 1200.
    seed : int, optional
        Seed of the chains' random starts, >= 0. Default (None): 0.
    overshoot_weight : float, optional
        Weight of the mean overshoot in the cost [1], finite and >= 0. Default (None): 1.
    chains : int, optional
        Chains of the search, 1 to 64. Default (None): 4.
    optimiser : {"nelder-mead", "cmaes"}, optional
        The search: Nelder-Mead with restarts, or IPOP-CMA-ES (a generation's flights in
        parallel). Default (None): "nelder-mead".
    parallel : bool, default True
        Run the chains on every core (the result is the same bits either way).
    wind : str or WindSpec, optional
        The wind the course is flown in, as for ``montecarlo``. Default (None): calm.
    noise : str or NoiseSpec, optional
        The sensor noise, as for ``montecarlo``. Default (None): exact sensors.
    preset : str, optional
        A named setup of the paper's flight (gains, reference and metric definitions), one of
        ``PRESETS``: ``"normalised"`` (default), ``"calibrated"`` or ``"saturated"``. Applied
        first; the other keywords change it.
    metrics : str or MetricDefinitions, optional
        The metric definitions: a name of ``METRIC_CHOICES`` or a dict of definitions applied
        over the preset's (keys ``axes``, ``min_step``, ``max_step``, ``origin``, ``rise``,
        ``band``, ``error``, ``tail``, ``divergence_factor``, ``growth_factor``).
    kp, kd, ka, kb : float, optional
        Gains of the DI-IT2-FPID, eqs. (19)-(21): error scale ``kp`` [1/m], derivative scale
        ``kd`` [s/m], proportional output ``ka`` [m/s] and integral output ``kb`` [m/s^2].
        Default: the preset's.
    law : {"paper", "authors"}, optional
        Which map gives phi: ``"paper"`` (default) the definition, exact Karnik-Mendel type
        reduction of Table I (eq. 12) in closed form; ``"authors"`` the closed form coded in
        the authors' ROS node (``DI-IT2-FLC-FM.cpp``), exact only where e and de share a sign.
        Both integrate phi and output ``ka phi + kb int(phi) dt`` [m/s] at the position-loop
        rate (``docs/case_study.md``).
    reference : str, optional
        ``"step"`` (the reference jumps to each waypoint) or ``"line"`` (it travels each
        segment at ``speed``); default the preset's.
    speed : float, optional
        Travel speed of a line reference [m/s] (alone, it changes a line preset's speed; a step
        stays a step). Default the preset's, else 1 m/s.
    waypoints : array_like, optional
        An ``(n, 3)`` array of waypoints, world frame [m]; the first is the start.
    n_waypoints : int, optional
        The first ``n`` waypoints of eq. (22), 1..=6 (default 6).
    hover_time : float, optional
        Hover at each waypoint [s]; default 10.
    altitude : float, optional
        The height the eq. (22) waypoints are flown at [m], >= 0; default 1 (the paper's), 10
        for ``montecarlo`` and ``tune`` (the Dryden model's range, out of ground effect).
    estimator : {"none", "ekf"}, optional
        What the controllers see of position and velocity: ``"none"`` the sensors
        directly, ``"ekf"`` a GNSS/IMU/barometer navigation filter (delayed-horizon EKF with
        an output predictor). Default ``"none"`` for ``fly``, ``"ekf"`` for ``montecarlo``
        and ``tune``.
    integral_limit : float, optional
        Anti-windup clamp of the integral of phi [s]; default none.
    derivative_filter : float, optional
        Time constant of the derivative filter [s]; default none (raw difference).
    physics_dt : float, optional
        Physics (and attitude loop) step [s]; default 0.001.
    control_dt : float, optional
        Position-control and log step [s], a multiple of ``physics_dt``; default 0.01.
    vehicle : dict, optional
        Parameters of the Y6 (the keywords of ``Tricopter``); default the paper's vehicle (with
        RotorS rotor drag when the flight is windy).
    velocity_gains : dict, optional
        Gains of the geometric velocity controller (the keywords of ``VelocityController``);
        default scaled to the vehicle.


    Returns
    -------
    TuneResult
        ``controller`` (the tuned setting, a valid ``controllers`` item), ``cost``,
        ``initial_cost`` (of the starting gains), ``evaluations``, ``free_alpha``,
        ``budget``, ``seed``, ``overshoot_weight`` and ``metrics`` (the tuned flight's).

    Raises
    ------
    TypeError
        An argument of the wrong type, an unknown keyword, or ``run``, ``controller``
        given as a flight keyword, ``pid_gains`` (the study sets them).
    ValueError
        A bad value (``budget`` below 10 per chain, a negative ``overshoot_weight``,
        ...), naming it.
    KeyboardInterrupt
        Ctrl-C.

    Examples
    --------
    >>> t = it2fpid.tune("PS-1", budget=40, n_waypoints=2)
    >>> t["cost"] <= t["initial_cost"]
    True
    """

def _tune_phase(
    phase: Literal["chains", "chain", "result"],
    data: Any,
    *,
    free_alpha: bool = False,
    parallel: bool = True,
    controller: str | ControllerSetting | None = None,
    budget: int | None = None,
    seed: int | None = None,
    overshoot_weight: float | None = None,
    chains: int | None = None,
    optimiser: Literal["nelder-mead", "cmaes"] | None = None,
    wind: Literal["calm", "light", "moderate", "severe"] | WindSpec | None = None,
    noise: Literal["off", "consumer"] | NoiseSpec | None = None,
    **kwargs: Any,
) -> Any:
    """One phase of a `tune` call (its keywords), the units of work of a distributed tuning:
    `"chains"` -> the number of chains; `"chain"`, data `j` -> the result of chain `j` as bytes
    ([`study::Minimum::to_bytes`]); `"result"`, data the chains' bytes in order -> the result
    of `tune`.
    """

def calibrate(
    *,
    parallel: bool = True,
    budget: int | None = None,
    seed: int | None = None,
    chains: int | None = None,
    robustness_samples: int | None = None,
    settle_penalty: float | None = None,
    claim_penalty: float | None = None,
    references: list[str] | None = None,
    metrics: list[str] | None = None,
    scales: Literal["searched", "normalised"] | None = None,
    kp: tuple[float, float] | None = None,
    kd: tuple[float, float] | None = None,
    ka: tuple[float, float] | None = None,
    kb: tuple[float, float] | None = None,
    speed: tuple[float, float] | None = None,
    waypoints: ArrayLike | None = None,
    n_waypoints: int | None = None,
    hover_time: float | None = None,
    integral_limit: float | None = None,
    derivative_filter: float | None = None,
    physics_dt: float | None = None,
    control_dt: float | None = None,
    vehicle: dict[str, Any] | None = None,
    velocity_gains: dict[str, Any] | None = None,
) -> Calibration:
    """Search the paper's unknowns for the closest match to Table II.

    The unknowns: kp, kd, ka, kb, the reference (step, or line and its speed) and the metric
    definition (of ``METRIC_CHOICES``, or the names given). Objective: the sum of
    ln(ours / paper)^2 over ``TABLE_ENTRIES``, + ``settle_penalty`` if PS-1 settles,
    + ``claim_penalty`` per failed claim; unstable setups score 1000. Random points (a quarter
    of the budget), then ``chains`` Nelder-Mead chains; deterministic for a seed and budget
    whatever the cores. Then ``robustness_samples`` perturbed gain sets at +-10 % and +-20 %.

    Parameters
    ----------
    budget : int, optional
        Flight triples of the search, ``4 * chains``..=1000000; default 2000.
    seed : int, optional
        Seed of the random points and the chains; default 0.
    chains : int, optional
        Nelder-Mead chains, 1..=64; default 4.
    robustness_samples : int, optional
        Perturbed gain sets per level of the robustness report; default 100.
    settle_penalty : float, optional
        Added when PS-1 settles (the paper's "-"); default 1.
    claim_penalty : float, optional
        Added per claim of Section IV-C that fails; default 0.5.
    references : list of str, optional
        The reference types tried, of ``"step"`` and ``"line"``; default both.
    metrics : list of str, optional
        Names of ``METRIC_CHOICES`` tried; default all of them (``scales="normalised"``: the
        12 ``*/rms/*/*``).
    scales : {"searched", "normalised"}, optional
        ``"searched"`` (default): kp and kd are searched with ka and kb. ``"normalised"``:
        fixed a priori by the paper's normalisation of e and de onto [-1, 1], kp = 1/10 m (the
        course's largest step) and kd = 1/speed (its largest reference velocity), on line
        references, the first row read as the RMS error (``CalibrationSpace::normalised``; the
        ``normalised`` preset is its result at budget 2000, seed 0).
    parallel : bool, default True
        Search on every core (the result is the same).
    kp, kd, ka, kb : tuple of float, optional
        The searched ranges ``(lo, hi)`` of the gains, ``0 < lo < hi`` (log scale) [1/m, s/m,
        m/s, m/s^2].
    speed : tuple of float, optional
        The searched range of a line reference's speed [m/s].
    waypoints, n_waypoints, hover_time, integral_limit, derivative_filter, physics_dt, control_dt, vehicle, velocity_gains : optional
        The parts of the flight that are not searched, as for ``fly``.

    Returns
    -------
    Calibration
        ``setup``, ``objective``, ``table``, ``relative_error``, ``claims``,
        ``evaluations``, ``budget``, ``seed``, ``robustness`` and ``alternatives``.

    Raises
    ------
    TypeError
        A keyword of the wrong type, or an unknown keyword.
    ValueError
        A bad value, naming the parameter.

    Examples
    --------
    >>> c = it2fpid.calibrate(budget=16, chains=1, robustness_samples=0, n_waypoints=2)
    >>> sorted(c["setup"])[:2]
    ['definitions', 'ka']
    """  # noqa: E501

def _calibrate_phase(phase: str, data: Any, **kwargs: Any) -> Any:
    """One phase of a `calibrate` call (its keywords in `kwargs`), the units of work of a
    distributed calibration: `"size"` -> (random points, chains); `"random"`, data (start,
    stop) -> the points' finds (bytes); `"starts"`, data the list of those records -> the
    chains' starts (a list of bytes); `"chain"`, data (j, start) -> (its find as bytes,
    flights); `"finish"`, data (random, chains) -> the result of `calibrate`. The records
    are the core's encoding (`points_to_bytes`): one of another build, cut short or of the
    wrong count of points is a `ValueError` naming it.
    """

@final
class FuzzyPID:
    """The double-input interval type-2 fuzzy PID of Fig. 2, one axis.

    sigma1 = sat(kp e), sigma2 = sat(kd de) (eq. 4), phi = the fuzzy map of the two (eqs. 12
    to 17 with the FOU of eq. 10), I += phi dt, output v = ka phi + kb I (eq. 3).
    ``alpha1 = alpha2 = 1`` is the type-1 baseline.

    Parameters
    ----------
    alpha1, alpha2 : float or None
        The FOU parameters of eq. (10), each in (0, 1]; smaller is more aggressive. None (and
        only None) with ``system``.
    kp : float
        Input scaling of the error, finite and > 0 (1/m for a position error in m).
    kd : float
        Input scaling of the error rate, finite and > 0 (s/m).
    ka : float
        Output scaling of phi (the PD part), finite and >= 0, in the output's unit.
    kb : float
        Output scaling of the integral of phi (the PI part), finite and >= 0, per s.
    integral_limit : float or None, optional, keyword-only
        Anti-windup: the integral of phi (in s) is clamped to +-integral_limit, finite and
        >= 0. Default None, no clamp.
    derivative_filter : float or None, optional, keyword-only
        Time constant in s of a first-order low-pass on de, finite and > 0. Default None,
        unfiltered.
    system : it2fpid.fls.TSK or it2fpid.fls.Mamdani, optional, keyword-only
        A two-input, one-output system whose output is phi in place of Table I's (its first
        input sigma1, its second sigma2; ``fly``'s ``system``). Default None, Table I.

    Raises
    ------
    TypeError
        A value that is not a real number, naming it.
    ValueError
        A value outside its domain, naming the parameter and the value.

    Examples
    --------
    >>> from it2fpid import FuzzyPID
    >>> c = FuzzyPID(0.5, 0.5, kp=1.0, kd=0.5, ka=2.0, kb=1.0)
    >>> round(c.step(0.2, 0.0, 0.01), 6)
    0.561618
    """

    def __new__(
        cls,
        alpha1: float | None,
        alpha2: float | None,
        kp: float,
        kd: float,
        ka: float,
        kb: float,
        *,
        integral_limit: float | None = None,
        derivative_filter: float | None = None,
        system: TSK | Mamdani | None = None,
    ) -> FuzzyPID: ...
    def __copy__(self) -> FuzzyPID: ...
    def __deepcopy__(self, memo: object, /) -> FuzzyPID: ...
    def step(self, e: float, de: float, dt: float) -> float:
        """Advance one sample.

        Parameters
        ----------
        e : float
            The error (reference minus measurement), finite.
        de : float
            Its rate per s, finite.
        dt : float
            The sampling interval in s, finite and > 0.

        Returns
        -------
        float
            The control output v.

        Raises
        ------
        ValueError
            A non-finite input or a bad ``dt``; the state is left untouched.
        RuntimeError
            The call re-enters this controller while another of its methods runs.

        Examples
        --------

        >>> from it2fpid import FuzzyPID
        >>> c = FuzzyPID(1.0, 1.0, 1.0, 1.0, 1.0, 1.0, derivative_filter=0.05)
        >>> v = c.step(0.2, 1.0, 0.01)
        >>> c.rate  # the filter starts at the first rate
        1.0
        """
    def reset(self) -> None:
        """Clear the memory: the integral and the derivative filter."""
    @property
    def integral(self) -> float:
        """The integral state (read and write; writing checks it is finite and within
        ``integral_limit``).
        """
    @integral.setter
    def integral(self, value: float) -> None: ...
    @property
    def rate(self) -> float | None:
        """The low-passed error rate of the derivative filter, per s: None before the first
        sample or without a filter (read and write).
        """
    @rate.setter
    def rate(self, value: float | None) -> None: ...
    def __getnewargs_ex__(self) -> tuple[tuple[float, ...], dict[str, float | None]]:
        """The constructor arguments, for pickling and copying."""
    def __getstate__(self) -> tuple[float, float | None]:
        """The whole memory, ``(integral, rate)``; ``__setstate__`` restores it."""
    def __setstate__(self, state: tuple[float, float | None], /) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> FuzzyPID: ...

@final
class PID:
    """A conventional PID with the interface of ``FuzzyPID``: v = kp e + ki I + kd de, with
    I += e dt.

    Parameters
    ----------
    kp : float
        Proportional gain, finite, in the output's unit per unit of error.
    ki : float
        Integral gain, finite, per s.
    kd : float
        Derivative gain, finite, in s.
    integral_limit : float or None, optional, keyword-only
        Anti-windup: the integral of the error is clamped to +-integral_limit, finite and
        >= 0. Default None, no clamp.
    derivative_filter : float or None, optional, keyword-only
        Time constant in s of a first-order low-pass on de, finite and > 0. Default None,
        unfiltered.

    Raises
    ------
    TypeError
        A value that is not a real number, naming it.
    ValueError
        A value outside its domain, naming the parameter and the value.

    Examples
    --------
    >>> from it2fpid import PID
    >>> c = PID(2.0, 0.5, 0.1)
    >>> round(c.step(0.2, 0.0, 0.01), 6)
    0.401
    """

    def __new__(
        cls,
        kp: float,
        ki: float,
        kd: float,
        *,
        integral_limit: float | None = None,
        derivative_filter: float | None = None,
    ) -> PID: ...
    def step(self, e: float, de: float, dt: float) -> float:
        """Advance one sample.

        Parameters
        ----------
        e : float
            The error (reference minus measurement), finite.
        de : float
            Its rate per s, finite.
        dt : float
            The sampling interval in s, finite and > 0.

        Returns
        -------
        float
            The control output v.

        Raises
        ------
        ValueError
            A non-finite input or a bad ``dt``; the state is left untouched.
        RuntimeError
            The call re-enters this controller while another of its methods runs.

        Examples
        --------

        >>> from it2fpid import PID
        >>> c = PID(2.0, 0.5, 0.1, integral_limit=1.0)
        >>> v = c.step(0.2, 0.0, 0.01)
        >>> c.integral  # the integral of the error, e dt
        0.002
        """
    def reset(self) -> None:
        """Clear the memory: the integral and the derivative filter."""
    @property
    def integral(self) -> float:
        """The integral state (read and write; writing checks it is finite and within
        ``integral_limit``).
        """
    @integral.setter
    def integral(self, value: float) -> None: ...
    @property
    def rate(self) -> float | None:
        """The low-passed error rate of the derivative filter, per s: None before the first
        sample or without a filter (read and write).
        """
    @rate.setter
    def rate(self, value: float | None) -> None: ...
    def __getnewargs_ex__(self) -> tuple[tuple[float, ...], dict[str, float | None]]:
        """The constructor arguments, for pickling and copying."""
    def __getstate__(self) -> tuple[float, float | None]:
        """The whole memory, ``(integral, rate)``; ``__setstate__`` restores it."""
    def __setstate__(self, state: tuple[float, float | None], /) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PID: ...

# --- it2fpid.fls: private, the public API is python/it2fpid/fls.py ----------------------

@final
class _FlsSet:
    @staticmethod
    def scaled(
        kind: str,
        params: list[float],
        height: float,
        scale: float,
        lag_left: float,
        lag_right: float,
    ) -> _FlsSet: ...
    @staticmethod
    def pair(
        upper_kind: str,
        upper_params: list[float],
        upper_height: float,
        lower_kind: str,
        lower_params: list[float],
        lower_height: float,
    ) -> _FlsSet: ...
    @staticmethod
    def gauss_mean(m1: float, m2: float, sigma: float) -> _FlsSet: ...
    @staticmethod
    def gauss_sigma(mean: float, s1: float, s2: float) -> _FlsSet: ...
    def eval(self, x: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
    def describe(self) -> tuple[Any, ...]: ...

@final
class _FlsSystem:
    def __eq__(self, value: object, /) -> bool: ...
    @staticmethod
    def tsk(
        inputs: list[tuple[str, list[tuple[str, _FlsSet]]]],
        rules: list[str],
        t_norm: str,
        reducer_name: str,
        m: float,
        n: float,
    ) -> _FlsSystem: ...
    @staticmethod
    def mamdani(
        inputs: list[tuple[str, list[tuple[str, _FlsSet]]]],
        outputs: list[tuple[str, tuple[float, float], list[tuple[str, _FlsSet]]]],
        rules: list[str],
        t_norm: str,
        reducer_name: str,
        m: float,
        n: float,
        method: str,
        points: int,
    ) -> _FlsSystem: ...
    @property
    def outputs(self) -> list[str]: ...
    @property
    def n_rules(self) -> int: ...
    @property
    def order(self) -> int | None: ...
    @property
    def reducer(self) -> str: ...
    @property
    def bmm(self) -> tuple[float, float] | None: ...
    @property
    def t_norm(self) -> str: ...
    @property
    def method(self) -> str | None: ...
    @property
    def points(self) -> int | None: ...
    def set_summaries(
        self,
    ) -> list[tuple[str, list[tuple[str, tuple[tuple[float, float], float]]]]]: ...
    def evaluate(
        self, x: NDArray[np.float64], reducer_name: str | None, m: float, n: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]: ...
    def evaluate_one(
        self, x: NDArray[np.float64], reducer_name: str | None, m: float, n: float
    ) -> NDArray[np.float64]: ...
    def firing(self, x: NDArray[np.float64]) -> NDArray[np.float64]: ...

def _fls_reduce(
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    left: NDArray[np.float64],
    right: NDArray[np.float64],
    reducer_name: str,
    m: float,
    n: float,
) -> dict[str, Any]: ...
def _fls_names() -> tuple[list[str], list[str], list[str]]: ...
def _fls_read(data: bytes, format: str) -> Any: ...  # an it2fpid.fls.TSK or fls.Mamdani
def _fls_write(system: _FlsSystem, format: str) -> str: ...

# the decisive robustness study's units of work (it2fpid.decisive runs them)
class RobustTuned(TypedDict):
    class_: str
    seed: int
    risk: str
    controller: ControllerSetting
    cost: float  # the in-sample cost by risk [m]
    costs: list[float]  # each in-sample realisation's flight cost [m]
    initial_cost: float
    evaluations: int
    on_bound: list[str]

class Evaluated(TypedDict):
    names: list[str]
    strata: list[int]
    cost: list[float]  # controller-major, n_controllers x n_realisations
    failed: list[bool]
    crashed: list[bool]
    command_rate: list[float]
    saturated_time: list[float]

class Contrast(TypedDict):
    estimate: float
    ci: tuple[float, float]
    se: float
    p: float
    p_tost: float

def _robust_tune(
    class_: Literal["PS-1", "PS-2", "PS-3", "IT2", "T1", "PID"],
    seed: int,
    *,
    per_stratum: int | None = None,
    budget: int | None = None,
    risk: Literal["mean", "cvar90"] = "mean",
    n_waypoints: int | None = None,
    parallel: bool = True,
) -> RobustTuned:
    """Tune `class_` ("PS-1", "PS-2", "PS-3", "IT2", "T1" or "PID") at tuning seed `seed` on
    `per_stratum` in-sample realisations of each stratum of D, by IPOP-CMA-ES with `budget`
    evaluations of the cost by `risk` ("mean" or "cvar90").
    """

def _robust_evaluate(
    controllers: Sequence[str | ControllerSetting],
    *,
    per_stratum: int | None = None,
    first: int | None = None,
    n_waypoints: int | None = None,
    parallel: bool = True,
) -> Evaluated:
    """Fly each of `controllers` (settings, as `montecarlo`'s) through `per_stratum` realisations
    of each stratum of D from index `first` (default: the out-of-sample ones).
    """

def _ratio_contrast(
    a: Sequence[Sequence[float]],
    b: Sequence[Sequence[float]],
    strata: Sequence[int],
    *,
    margin: float | None = None,
    resamples: int | None = None,
    seed: int | None = None,
) -> Contrast:
    """`R = J(a) / J(b) - 1` with its two-stage cluster bootstrap (seeds, then realisations within
    strata): `a`, `b` seeds x realisations costs, `strata` each realisation's stratum.
    """

def _slope_trend(
    x: Sequence[float],
    costs: Sequence[Sequence[float]],
    strata: Sequence[int],
    *,
    resamples: int | None = None,
    seed: int | None = None,
) -> Contrast:
    """The least-squares slope of the mean cost against `x` (one row of realisation costs per
    value), bootstrapped over the realisations within strata.
    """

def _holm(p: Sequence[float]) -> list[float]:
    """Holm-adjusted p-values, in the input's order."""

def _benjamini_hochberg(p: Sequence[float]) -> list[float]:
    """Benjamini-Hochberg adjusted p-values, in the input's order."""

def _linear_null(controller: str | ControllerSetting) -> ControllerSetting:
    """The linear null of a fuzzy PID setting (its small-signal PID), a setting."""

def _at_alpha(
    controller: str | ControllerSetting, alpha: float, *, slope_matched: bool = False
) -> ControllerSetting:
    """A fuzzy PID setting at `alpha1 = alpha2 = alpha`, raw or slope-matched."""
