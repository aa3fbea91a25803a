"""A general interval type-2 fuzzy-systems toolkit: sets, rules, TSK systems, type reducers.

The sets, the rule grammar, the systems and the reducers are the Rust core's
(``rust/fls/``); this module gives them a Pythonic face. Evaluation runs in Rust over all the
points at once, without the GIL.

* Sets: :func:`tri`, :func:`trap`, :func:`gauss` (uncertain mean or standard deviation with a
  pair), :func:`gbell`, :func:`sigmoid`, each with a lower MF given as ``lower=`` (its own
  parameters and height), ``lower_scale=`` / ``lower_lag=`` (MATLAB's ``fismftype2``) or
  ``alpha=`` (the seed paper's ``lower = alpha * upper``); without any, a type-1 set.
  :func:`pair` pairs any two type-1 MFs. Each set is callable: ``s(x) -> (lower, upper)``.
* Systems: :class:`TSK`, any number of inputs and outputs, order-0 or order-1, crisp or
  interval consequents, rules as text or index rows; :class:`Mamdani`, IT2 output sets
  (centroid on stated samples, centre of sets, height).
* Reducers: :func:`reduce` on firing intervals; the names in :data:`REDUCERS`.
* JSON: ``it2fpid.save`` / ``it2fpid.load`` of any system (:func:`to_plain`,
  :func:`from_plain`).
* Files: :func:`read` and :func:`write` of MATLAB's ``.fis`` (type-1 Sugeno) and the
  ``.t2fis`` of the IT2-FLS toolbox for MATLAB (Taskin and Kumbasar), parsed and written in
  Rust; a system written and read gives the same outputs, bit for bit.

A two-input, one-output :class:`TSK` or :class:`Mamdani` flies as the fuzzy PID's map in place
of Table I: ``it2fpid.fly(system=...)``, ``it2fpid.FuzzyPID(None, None, kp, kd, ka, kb,
system=...)``, and a ``"system"`` in a controller of ``montecarlo`` and ``tune``.
Plots of a system's sets and output surface are
:func:`it2fpid.plots.fls_sets` and :func:`it2fpid.plots.fls_surface`.
"""

from __future__ import annotations

import math
import numbers
import os
import pathlib
from collections.abc import Mapping, Sequence
from typing import Any, Union

import numpy as np
import numpy.typing as npt

from . import _core

__all__ = [
    "FORMATS",
    "METHODS",
    "REDUCERS",
    "T_NORMS",
    "IT2Set",
    "Mamdani",
    "TSK",
    "from_plain",
    "gauss",
    "gbell",
    "pair",
    "read",
    "reduce",
    "sigmoid",
    "trap",
    "to_plain",
    "tri",
    "write",
]

_REDUCERS, _T_NORMS, _METHODS = _core._fls_names()
#: The type reducers' names: ``exact``, ``km``, ``ekm``, ``iasc``, ``eiasc``, ``wm``, ``nt``,
#: ``bmm``.
REDUCERS: tuple[str, ...] = tuple(_REDUCERS)
#: The t-norms' names: ``product`` (``or`` is the probabilistic sum) and ``min`` (``or`` is
#: ``max``).
T_NORMS: tuple[str, ...] = tuple(_T_NORMS)
#: The methods of a :class:`Mamdani` system: ``centroid``, ``cos`` (centre of sets), ``height``.
METHODS: tuple[str, ...] = tuple(_METHODS)

#: The file formats of :func:`read` and :func:`write`, by extension: ``fis`` (MATLAB's Fuzzy
#: Logic Toolbox, type-1 Sugeno) and ``t2fis`` (the IT2-FLS toolbox, interval type-2 Sugeno).
FORMATS: tuple[str, ...] = ("fis", "t2fis")

#: MATLAB's defaults of ``LowerScale`` and ``LowerLag`` (``fismftype2``).
_MATLAB_SCALE, _MATLAB_LAG = 1.0, 0.2

Number = Union[float, int]
Consequent = Union[Number, Sequence[Number]]


def _real(name: str, v: object) -> float:
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {v!r}")
    return float(v)


def _reals(name: str, v: object, n: int | None = None) -> list[float]:
    if isinstance(v, (str, bytes)) or not isinstance(v, (Sequence, np.ndarray)):
        raise TypeError(f"{name} must be a sequence of real numbers, got {v!r}")
    out = [_real(f"{name}[{i}]", x) for i, x in enumerate(v)]
    if n is not None and len(out) != n:
        raise ValueError(f"invalid {name} = {tuple(out)!r}: must hold {n} numbers")
    return out


class IT2Set:
    """An interval type-2 fuzzy set: an upper and a lower membership function.

    Built by :func:`tri`, :func:`trap`, :func:`gauss`, :func:`gbell`, :func:`sigmoid` and
    :func:`pair`, not directly. Calling it gives ``(lower, upper)``.

    Examples
    --------
    >>> from it2fpid import fls
    >>> s = fls.tri(-1, 0, 1, alpha=0.5)
    >>> [v.tolist() for v in s([-0.5, 0.0])]
    [[0.25, 0.5], [0.5, 1.0]]
    """

    __slots__ = ("_inner", "_type1", "_made")

    def __init__(self, inner: Any, type1: tuple[str, list[float], float] | None) -> None:
        self._inner = inner
        # the upper MF when the set is type-1 (no lower MF given): what pair() takes
        self._type1 = type1
        # the constructor call that made it, for pickling (set by _made_by)
        self._made: tuple[str, tuple[Any, ...], dict[str, Any]] | None = None

    def __reduce__(self) -> tuple[Any, ...]:
        if self._made is None:
            raise TypeError("this IT2Set was not made by an it2fpid.fls constructor")
        name, args, kwargs = self._made
        return (_remake, (name, args, kwargs))

    def __call__(self, x: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """The lower and upper memberships at ``x`` (any shape; NaN gives NaN).

        Parameters
        ----------
        x : array_like
            Real numbers.

        Returns
        -------
        lower, upper : numpy.ndarray of float64
            Each of the shape of ``x``, ``0 <= lower <= upper <= 1``.

        Raises
        ------
        TypeError
            If ``x`` is not real numbers.
        """
        a = np.asarray(x)
        if a.dtype.kind not in "biuf":
            raise TypeError(f"x must be real numbers, got an array of dtype {a.dtype}")
        lower, upper = self._inner.eval(np.asarray(a, dtype=np.float64, order="C"))
        return lower, upper

    @property
    def is_type1(self) -> bool:
        """Whether the lower MF is the upper one (a set built without a lower MF)."""
        return self._type1 is not None

    def __repr__(self) -> str:
        return f"IT2Set({self._inner!r})"


def _file_set(made: tuple[Any, ...]) -> IT2Set:
    """The set that ``_FlsSet.describe()`` describes (a set read from a file, unpickled)."""
    if made[0] == "pair":
        (ku, pu, hu), (kl, pl, hl) = made[1], made[2]
        inner = _core._FlsSet.pair(ku, list(pu), hu, kl, list(pl), hl)
    elif made[0] == "scaled":
        (k, p, h), scale, lag_left, lag_right = made[1:]
        inner = _core._FlsSet.scaled(k, list(p), h, scale, lag_left, lag_right)
    else:
        inner = _core._FlsSet.gauss_mean(*made[1:])
    return _wrap_set(inner)


def _wrap_set(inner: Any) -> IT2Set:
    """An :class:`IT2Set` of a core set, type-1 when its lower MF is its upper one."""
    made = inner.describe()
    upper = made[1] if made[0] in ("pair", "scaled") else None
    type1 = upper is not None and (
        (made[0] == "pair" and made[2] == upper) or (made[0] == "scaled" and made[2:] == (1, 0, 0))
    )
    spec = (upper[0], list(upper[1]), upper[2]) if type1 and upper is not None else None
    s = IT2Set(inner, spec)
    s._made = ("_file_set", (made,), {})
    return s


def _remake(name: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> IT2Set:
    made: IT2Set = globals()[name](*args, **kwargs)
    return made


def _made_by(s: IT2Set, name: str, *args: Any, **kwargs: Any) -> IT2Set:
    s._made = (name, args, kwargs)
    return s


def _build(
    kind: str,
    params: list[float],
    lower: Sequence[Number] | None,
    lower_scale: Number | None,
    lower_lag: Number | Sequence[Number] | None,
    alpha: Number | None,
) -> IT2Set:
    given = [lower is not None, lower_scale is not None or lower_lag is not None, alpha is not None]
    if sum(given) > 1:
        raise TypeError(f"{kind}() takes one of lower=, lower_scale=/lower_lag= and alpha=")
    if lower is not None:
        low = _reals("lower", lower, len(params) + 1)
        inner = _core._FlsSet.pair(kind, params, 1.0, kind, low[:-1], low[-1])
        return IT2Set(inner, None)
    if alpha is not None:
        inner = _core._FlsSet.scaled(kind, params, 1.0, _real("alpha", alpha), 0.0, 0.0)
        return IT2Set(inner, None)
    if lower_scale is None and lower_lag is None:
        return IT2Set(_core._FlsSet.scaled(kind, params, 1.0, 1.0, 0.0, 0.0), (kind, params, 1.0))
    scale = _MATLAB_SCALE if lower_scale is None else _real("lower_scale", lower_scale)
    if lower_lag is None:
        lag = (_MATLAB_LAG, _MATLAB_LAG)
    elif isinstance(lower_lag, numbers.Real) and not isinstance(lower_lag, bool):
        lag = (float(lower_lag), float(lower_lag))
    else:
        left, right = _reals("lower_lag", lower_lag, 2)
        lag = (left, right)
    return IT2Set(_core._FlsSet.scaled(kind, params, 1.0, scale, lag[0], lag[1]), None)


def tri(
    a: Number,
    b: Number,
    c: Number,
    *,
    lower: Sequence[Number] | None = None,
    lower_scale: Number | None = None,
    lower_lag: Number | Sequence[Number] | None = None,
    alpha: Number | None = None,
) -> IT2Set:
    """A triangular IT2 set: upper MF ``trimf([a b c])``, 0 at ``a`` and ``c``, 1 at ``b``.

    ``a = -inf`` (``c = inf``) makes a left (right) shoulder.

    Parameters
    ----------
    a, b, c : float
        ``a <= b <= c``, ``a < c``, ``b`` finite.
    lower : (a2, b2, c2, h), optional
        Keyword only. The lower MF: a triangle of its own, of height ``h`` in (0, 1], checked
        below the upper one everywhere (exactly, at every corner).
    lower_scale, lower_lag : float, optional
        Keyword only. MATLAB's ``LowerScale`` (the lower MF's height, in (0, 1], default 1)
        and ``LowerLag`` (in [0, 1), default 0.2; a pair gives the left and right lags): the
        lower MF is ``scale * max(0, (upper - lag) / (1 - lag))``.
    alpha : float, optional
        Keyword only. The seed paper's FOU: ``lower = alpha * upper``, ``alpha`` in (0, 1].

    Returns
    -------
    IT2Set
        Type-1 (lower = upper) when no lower MF is given.

    Raises
    ------
    TypeError
        If a parameter is not a real number, or more than one lower MF is given.
    ValueError
        If a parameter is out of its domain, or the lower MF exceeds the upper one; naming
        it and showing the value.

    Examples
    --------
    >>> from it2fpid import fls
    >>> lo, up = fls.tri(0, 1, 2, lower=(0.5, 1, 1.5, 0.8))(0.75)
    >>> float(lo), float(up)
    (0.4, 0.75)
    """
    params = [_real("a", a), _real("b", b), _real("c", c)]
    s = _build("tri", params, lower, lower_scale, lower_lag, alpha)
    kw = {"lower": lower, "lower_scale": lower_scale, "lower_lag": lower_lag, "alpha": alpha}
    return _made_by(s, "tri", a, b, c, **kw)


def trap(
    a: Number,
    b: Number,
    c: Number,
    d: Number,
    *,
    lower: Sequence[Number] | None = None,
    lower_scale: Number | None = None,
    lower_lag: Number | Sequence[Number] | None = None,
    alpha: Number | None = None,
) -> IT2Set:
    """A trapezoidal IT2 set: upper MF ``trapmf([a b c d])``, 1 on ``[b, c]``.

    ``a = b = -inf`` (``c = d = inf``) makes a left (right) shoulder.

    Parameters
    ----------
    a, b, c, d : float
        ``a <= b <= c <= d``, ``a < d``.
    lower : (a2, b2, c2, d2, h), optional
        Keyword only. A trapezoid of its own, of height ``h``, checked below the upper one.
    lower_scale, lower_lag, alpha : float, optional
        Keyword only. As for :func:`tri`.

    Returns
    -------
    IT2Set

    Raises
    ------
    TypeError
        If a parameter is not a real number, or more than one lower MF is given.
    ValueError
        If a parameter is out of its domain, or the lower MF exceeds the upper one.

    Examples
    --------
    >>> from it2fpid import fls
    >>> [float(v) for v in fls.trap(0, 1, 2, 3, alpha=0.5)(2.5)]
    [0.25, 0.5]
    """
    params = [_real("a", a), _real("b", b), _real("c", c), _real("d", d)]
    s = _build("trap", params, lower, lower_scale, lower_lag, alpha)
    kw = {"lower": lower, "lower_scale": lower_scale, "lower_lag": lower_lag, "alpha": alpha}
    return _made_by(s, "trap", a, b, c, d, **kw)


def gauss(
    mean: Number | Sequence[Number],
    sigma: Number | Sequence[Number],
    *,
    lower: Sequence[Number] | None = None,
    lower_scale: Number | None = None,
    lower_lag: Number | None = None,
    alpha: Number | None = None,
) -> IT2Set:
    """A Gaussian IT2 set, ``exp(-(x - mean)^2 / (2 sigma^2))``.

    A pair ``(lo, hi)`` for ``mean`` or ``sigma`` gives Mendel's standard FOUs (Mendel 2001,
    Sec. 3.3.4): an uncertain mean (upper MF 1 on ``[lo, hi]`` and the nearer Gaussian
    outside, lower MF the smaller of the two Gaussians) or an uncertain standard deviation
    (the Gaussian of ``hi`` over that of ``lo``); then no other lower MF may be given.

    Parameters
    ----------
    mean : float or (float, float)
        The centre, or the interval of an uncertain centre.
    sigma : float or (float, float)
        The standard deviation (> 0), or the interval of an uncertain one.
    lower : (mean2, sigma2, h), optional
        Keyword only. A Gaussian of its own, of height ``h``, checked below the upper one.
    lower_scale, lower_lag, alpha : float, optional
        Keyword only. As for :func:`tri` (one lag: the MF is symmetric).

    Returns
    -------
    IT2Set

    Raises
    ------
    TypeError
        If a parameter is not a real number or a pair of them, or two lower MFs are given.
    ValueError
        If a parameter is out of its domain, or the lower MF exceeds the upper one.

    Examples
    --------
    >>> from it2fpid import fls
    >>> [float(v) for v in fls.gauss((-0.5, 0.5), 1.0)(0.0)]
    [0.8824969025845955, 1.0]
    """
    pairs = [not isinstance(v, numbers.Real) for v in (mean, sigma)]
    if any(pairs):
        if pairs[0] and pairs[1]:
            raise TypeError("gauss() takes an uncertain mean or an uncertain sigma, not both")
        if any(v is not None for v in (lower, lower_scale, lower_lag, alpha)):
            raise TypeError("gauss() with an uncertain mean or sigma takes no other lower MF")
        if pairs[0]:
            m1, m2 = _reals("mean", mean, 2)
            s = IT2Set(_core._FlsSet.gauss_mean(m1, m2, _real("sigma", sigma)), None)
            return _made_by(s, "gauss", (m1, m2), sigma)
        s1, s2 = _reals("sigma", sigma, 2)
        s = IT2Set(_core._FlsSet.gauss_sigma(_real("mean", mean), s1, s2), None)
        return _made_by(s, "gauss", mean, (s1, s2))
    params = [_real("mean", mean), _real("sigma", sigma)]
    s = _build("gauss", params, lower, lower_scale, lower_lag, alpha)
    kw = {"lower": lower, "lower_scale": lower_scale, "lower_lag": lower_lag, "alpha": alpha}
    return _made_by(s, "gauss", mean, sigma, **kw)


def gbell(
    a: Number,
    b: Number,
    c: Number,
    *,
    lower: Sequence[Number] | None = None,
    lower_scale: Number | None = None,
    lower_lag: Number | None = None,
    alpha: Number | None = None,
) -> IT2Set:
    """A generalised bell IT2 set: upper MF ``gbellmf([a b c])``, ``1 / (1 + |(x - c)/a|^(2b))``.

    Parameters
    ----------
    a, b, c : float
        Half width ``a > 0``, slope ``b > 0``, centre ``c``.
    lower : (a2, b2, c2, h), optional
        Keyword only. A bell of its own, of height ``h``, checked below the upper one (on a
        grid of 20001 points over both MFs' extents).
    lower_scale, lower_lag, alpha : float, optional
        Keyword only. As for :func:`tri`.

    Returns
    -------
    IT2Set

    Raises
    ------
    TypeError
        If a parameter is not a real number, or more than one lower MF is given.
    ValueError
        If a parameter is out of its domain, or the lower MF exceeds the upper one.

    Examples
    --------
    >>> from it2fpid import fls
    >>> [float(v) for v in fls.gbell(2, 1.5, 0, alpha=0.5)(2.0)]
    [0.25, 0.5]
    """
    params = [_real("a", a), _real("b", b), _real("c", c)]
    s = _build("gbell", params, lower, lower_scale, lower_lag, alpha)
    kw = {"lower": lower, "lower_scale": lower_scale, "lower_lag": lower_lag, "alpha": alpha}
    return _made_by(s, "gbell", a, b, c, **kw)


def sigmoid(
    a: Number,
    c: Number,
    *,
    lower: Sequence[Number] | None = None,
    lower_scale: Number | None = None,
    lower_lag: Number | None = None,
    alpha: Number | None = None,
) -> IT2Set:
    """A sigmoidal IT2 set: upper MF ``sigmf([a c])``, ``1 / (1 + exp(-a (x - c)))``.

    Parameters
    ----------
    a, c : float
        Slope ``a != 0`` (its sign the side that is 1), crossing point ``c``.
    lower : (a2, c2, h), optional
        Keyword only. A sigmoid of its own, of height ``h``, checked below the upper one.
    lower_scale, lower_lag, alpha : float, optional
        Keyword only. As for :func:`tri`.

    Returns
    -------
    IT2Set

    Raises
    ------
    TypeError
        If a parameter is not a real number, or more than one lower MF is given.
    ValueError
        If a parameter is out of its domain, or the lower MF exceeds the upper one.

    Examples
    --------
    >>> from it2fpid import fls
    >>> [float(v) for v in fls.sigmoid(4, 0, alpha=0.5)(0.0)]
    [0.25, 0.5]
    """
    params = [_real("a", a), _real("c", c)]
    s = _build("sigmoid", params, lower, lower_scale, lower_lag, alpha)
    kw = {"lower": lower, "lower_scale": lower_scale, "lower_lag": lower_lag, "alpha": alpha}
    return _made_by(s, "sigmoid", a, c, **kw)


def pair(upper: IT2Set, lower: IT2Set) -> IT2Set:
    """An IT2 set from any two type-1 MFs: the upper MF of each of two type-1 sets.

    Parameters
    ----------
    upper, lower : IT2Set
        Type-1 sets (built without a lower MF, e.g. ``fls.tri(-1, 0, 1)``).

    Returns
    -------
    IT2Set

    Raises
    ------
    TypeError
        If an argument is not an :class:`IT2Set`.
    ValueError
        If an argument has an FOU of its own, or ``lower`` exceeds ``upper`` somewhere
        (checked exactly for two piecewise-linear MFs and two Gaussians of one mean, else on
        a grid of 20001 points over both MFs' extents plus their corners).

    Examples
    --------
    >>> from it2fpid import fls
    >>> s = fls.pair(fls.gauss(0, 1), fls.tri(-0.5, 0, 0.5))
    >>> [float(v) for v in s(0.0)]
    [1.0, 1.0]
    """
    specs = []
    for name, s in (("upper", upper), ("lower", lower)):
        if not isinstance(s, IT2Set):
            raise TypeError(f"{name} must be an IT2Set, got {s!r}")
        if s._type1 is None:
            raise ValueError(f"invalid {name} = {s!r}: must be a type-1 set (no lower MF)")
        specs.append(s._type1)
    (ku, pu, hu), (kl, pl, hl) = specs
    return _made_by(IT2Set(_core._FlsSet.pair(ku, pu, hu, kl, pl, hl), None), "pair", upper, lower)


def _reducer(reducer: object, bmm: Sequence[Number]) -> tuple[str, float, float]:
    if not isinstance(reducer, str):
        raise TypeError(f"reducer must be a str, got {reducer!r}")
    m, n = _reals("bmm", bmm, 2)
    return reducer, m, n


def _format(v: float) -> str:
    return repr(float(v))


def _consequent(where: str, c: object) -> str:
    if isinstance(c, numbers.Real) and not isinstance(c, bool):
        v = float(c)
        if not math.isfinite(v):
            raise ValueError(f"invalid {where} = {c!r}: must be finite")
        return _format(v)
    lo, hi = _reals(where, c, 2)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"invalid {where} = {(lo, hi)!r}: must be finite")
    return f"[{_format(lo)}, {_format(hi)}]"


class _System:
    """What :class:`TSK` and :class:`Mamdani` share: the points, the evaluation, the firing."""

    __slots__ = ("_inner", "_inputs", "_rules", "_bmm", "_sets", "_t_norm", "_reducer", "_shapes")

    @property
    def inputs(self) -> tuple[str, ...]:
        """The input names, in order (the columns of ``X``)."""
        return self._inputs

    @property
    def outputs(self) -> tuple[str, ...]:
        """The output names, in order."""
        return tuple(self._inner.outputs)

    @property
    def sets(self) -> dict[str, dict[str, IT2Set]]:
        """Each input's named sets, in order (a new dict; the sets themselves are immutable)."""
        return {name: dict(sets) for name, sets in self._sets.items()}

    @property
    def rules(self) -> tuple[str, ...]:
        """The rules as text (index rows written out)."""
        return self._rules

    @property
    def reducer(self) -> str:
        """The default reducer."""
        return str(self._inner.reducer)

    def _points(self, X: object) -> tuple[np.ndarray, tuple[int, ...]]:
        d = len(self._inputs)
        if isinstance(X, Mapping):
            unknown = [k for k in X if k not in self._inputs]
            if unknown:
                raise ValueError(
                    f"invalid X key {unknown[0]!r}: must be one of the inputs {self._inputs}"
                )
            missing = [k for k in self._inputs if k not in X]
            if missing:
                raise ValueError(f"invalid X: no values for input {missing[0]!r}")
            cols = [self._column(f"X[{k!r}]", X[k]) for k in self._inputs]
            b = np.broadcast_arrays(*cols)
            shape = b[0].shape
            return np.stack([c.reshape(-1) for c in b], axis=1), shape
        a = self._column("X", X)
        if a.ndim == 1 and a.shape[0] == d:
            return a.reshape(1, d), ()
        if a.ndim != 2 or a.shape[1] != d:
            raise ValueError(
                f"invalid X = <array of shape {a.shape}>: must be (n, {d}) (one column per "
                f"input {self._inputs}), ({d},) for one point, or a dict of arrays"
            )
        return np.ascontiguousarray(a), (a.shape[0],)

    @staticmethod
    def _column(name: str, v: object) -> np.ndarray:
        a = np.asarray(v)
        if a.dtype.kind not in "biuf":
            raise TypeError(f"{name} must be real numbers, got an array of dtype {a.dtype}")
        return np.asarray(a, dtype=np.float64, order="C")

    def _run(self, X: object, reducer: str | None) -> tuple[np.ndarray, ...]:
        pts, shape = self._points(X)
        red = None if reducer is None else _reducer(reducer, self._bmm)[0]
        yl, yr, y = self._inner.evaluate(pts, red, *self._bmm)
        m = len(self.outputs)
        tail = () if m == 1 else (m,)
        return tuple(v.reshape(shape + tail) for v in (yl, yr, y))

    def evaluate(self, X: object, reducer: str | None = None) -> Any:
        """The crisp outputs: the midpoints of the type-reduced intervals.

        Parameters
        ----------
        X : array_like or dict of str to array_like
            Points of shape (n, n_inputs), one point of shape (n_inputs,), or a dict of input
            name to arrays that broadcast together.
        reducer : str, optional
            One of :data:`REDUCERS`; default None, the system's.

        Returns
        -------
        numpy.ndarray of float64
            Shape (n,) (or the broadcast shape of a dict), with a last axis of n_outputs when
            there are several outputs; a point gives shape () or (n_outputs,). NaN inputs give
            NaN.

        Raises
        ------
        TypeError
            If ``X`` is not real numbers.
        ValueError
            If ``X`` has the wrong shape or keys, the reducer is unknown, no rule fires at a
            point, or ``wm``/``bmm`` meets zero lower firing (the point named).

        Examples
        --------
        >>> from it2fpid import fls
        >>> s = {"lo": fls.tri(float("-inf"), 0, 1), "hi": fls.tri(0, 1, float("inf"))}
        >>> tsk = fls.TSK({"x": s}, ["if x is lo then y = 0", "if x is hi then y = 2"])
        >>> tsk.evaluate([[0.25], [1.5]]).tolist()
        [0.5, 2.0]
        """
        shapes = self._shapes
        if reducer is None or type(reducer) is str:
            pts = _one(X, shapes)
            if pts is not None:
                # one point: what _run gives, without its checks (the core makes them again)
                m, n = self._bmm
                return self._inner.evaluate_one(pts, reducer, m, n)
        return self._run(X, reducer)[2]

    def interval(self, X: object, reducer: str | None = None) -> tuple[Any, Any]:
        """The type-reduced intervals ``(y_l, y_r)``.

        Parameters
        ----------
        X : array_like or dict of str to array_like
            As for :meth:`evaluate`.
        reducer : str, optional
            One of :data:`REDUCERS`; default None, the system's.

        Returns
        -------
        y_l, y_r : numpy.ndarray of float64
            Each of the shape :meth:`evaluate` returns. ``nt`` and ``bmm`` give a point per
            end of the consequents (equal ends for crisp ones); ``wm`` the midpoints of its
            bounds.

        Raises
        ------
        TypeError
            If ``X`` is not real numbers.
        ValueError
            As for :meth:`evaluate`.

        Examples
        --------
        >>> from it2fpid import fls
        >>> s = {"lo": fls.tri(-2, 0, 2, alpha=0.5), "hi": fls.tri(0, 2, 4, alpha=0.5)}
        >>> tsk = fls.TSK({"x": s}, ["if x is lo then y = 0", "if x is hi then y = 1"])
        >>> [round(float(v), 6) for v in tsk.interval([1.0])]
        [0.333333, 0.666667]
        """
        shapes = self._shapes
        if reducer is None or type(reducer) is str:
            pts = _one(X, shapes)
            if pts is not None:
                m, n = self._bmm
                yl, yr, _ = self._inner.evaluate(pts.reshape(shapes[1]), reducer, m, n)
                return yl.reshape(shapes[2]), yr.reshape(shapes[2])
        yl, yr, _ = self._run(X, reducer)
        return yl, yr

    def firing(self, X: object) -> np.ndarray:
        """The firing interval of every rule.

        Parameters
        ----------
        X : array_like or dict of str to array_like
            As for :meth:`evaluate`.

        Returns
        -------
        numpy.ndarray of float64
            Shape (n, n_rules, 2) (the points' shape, then rules, then lower/upper).

        Raises
        ------
        TypeError
            If ``X`` is not real numbers.
        ValueError
            If ``X`` has the wrong shape or keys.

        Examples
        --------
        >>> from it2fpid import fls
        >>> s = {"lo": fls.tri(-2, 0, 2, alpha=0.5), "hi": fls.tri(0, 2, 4, alpha=0.5)}
        >>> tsk = fls.TSK({"x": s}, ["if x is lo then y = 0", "if x is hi then y = 1"])
        >>> tsk.firing([1.0]).tolist()
        [[0.25, 0.5], [0.25, 0.5]]
        """
        pts, shape = self._points(X)
        f = self._inner.firing(pts)
        return np.asarray(f).reshape(shape + f.shape[1:])

    def __eq__(self, other: object) -> bool:
        # the same system (inputs, sets, rules, t-norm, reducer): a study's report that
        # carries one compares equal to the same study's
        return type(other) is type(self) and self._inner == other._inner

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return repr(self._inner)


def _row_clauses(where: str, row: object, spec: list[Any], m: int, what: str) -> str:
    """The condition of an index row ``(i_1, ..., i_n, c_1, ..., c_m[, weight])``: its ``i_j``
    (1-based sets of input ``j``, 0 a don't-care, negative for ``not``) joined by ``and``."""
    if isinstance(row, (str, bytes)) or not isinstance(row, (Sequence, np.ndarray)):
        raise TypeError(f"{where} must be a str or an index row, got {row!r}")
    d = len(spec)
    if len(row) not in (d + m, d + m + 1):
        raise ValueError(
            f"invalid {where} = {row!r}: must hold {d} set indices, {m} {what} and "
            "optionally a weight"
        )
    clauses = []
    for j, (name, sets) in enumerate(spec):
        k = _index(f"{where}[{j}]", row[j])
        if k == 0:
            continue
        if abs(k) > len(sets):
            raise ValueError(f"invalid {where}[{j}] = {k}: input {name!r} has sets 1..{len(sets)}")
        clauses.append(f"{name} is {'not ' if k < 0 else ''}{sets[abs(k) - 1][0]}")
    if not clauses:
        raise ValueError(f"invalid {where} = {row!r}: must name at least one set")
    return " and ".join(clauses)


def _index(where: str, k: object) -> int:
    if isinstance(k, bool) or not isinstance(k, numbers.Integral):
        raise TypeError(f"{where} must be an int set index, got {k!r}")
    return int(k)


def _row_text(where: str, row: Any, clauses: str, then: str, n: int) -> str:
    """An index row's rule as text: its condition, its consequents and its weight, if any
    (after the first ``n`` entries)."""
    text = f"if {clauses} then {then}"
    if len(row) == n + 1:
        text += f" with {_format(_real(f'{where}[{n}]', row[-1]))}"
    return text


class TSK(_System):
    """An interval type-2 Takagi-Sugeno-Kang fuzzy system.

    Firing intervals by the t-norm (eq. 5 of the seed paper for the product), a type-reduced
    interval per output by the reducer, the output its midpoint (eq. 11). Order-0 and order-1
    consequents, crisp or interval, any number of inputs and outputs (:class:`Mamdani` for set
    consequents).

    Parameters
    ----------
    inputs : dict of str to dict of str to IT2Set
        Each input's name and its named sets, in order (index rows count the sets from 1 in
        this order).
    rules : sequence of str or of index rows
        Text rules in the grammar of ``docs/fls.md`` (``"if e is N and de is not P then u = -1
        with 0.5"``), or index rows ``(i_1, ..., i_n, c_1, ..., c_m[, weight])``: ``i_j`` the
        1-based set of input ``j``, 0 a don't-care, negative for ``not``; ``c_k`` a number or a
        ``(left, right)`` pair for each output of ``outputs``; the clauses joined by ``and``.
    t_norm : {"product", "min"}, optional
        Keyword only; default "product". ``or`` is its dual (probabilistic sum, max).
    reducer : str, optional
        Keyword only; one of :data:`REDUCERS`, default "km".
    outputs : sequence of str, optional
        Keyword only. The output names of index rows; default ``("y",)``. Text rules name
        their outputs themselves.
    bmm : (float, float), optional
        Keyword only. ``m`` and ``n`` of the ``bmm`` reducer; default (0.5, 0.5).

    Raises
    ------
    TypeError
        If an argument is of the wrong type.
    ValueError
        If a rule does not parse or names an unknown input, set or output (naming the rule and
        the place), or a name is unknown.

    Examples
    --------
    >>> from it2fpid import fls
    >>> sets = {"N": fls.tri(-2, -1, 0, alpha=0.5), "P": fls.tri(0, 1, 2, alpha=0.5),
    ...         "Z": fls.tri(-1, 0, 1, alpha=0.5)}
    >>> tsk = fls.TSK({"e": sets}, ["if e is N then u = -1", "if e is Z then u = 0",
    ...                             "if e is P then u = 1"])
    >>> round(float(tsk.evaluate([[0.5]])[0]), 6)
    0.5
    """

    __slots__ = ()

    def __init__(
        self,
        inputs: Mapping[str, Mapping[str, IT2Set]],
        rules: Sequence[str | Sequence[Any]],
        *,
        t_norm: str = "product",
        reducer: str = "km",
        outputs: Sequence[str] = ("y",),
        bmm: Sequence[Number] = (0.5, 0.5),
    ) -> None:
        spec = _set_spec("inputs", inputs)
        if isinstance(rules, str) or not isinstance(rules, Sequence):
            raise TypeError(f"rules must be a sequence of rules, got {rules!r}")
        if isinstance(outputs, str) or not all(isinstance(o, str) for o in outputs):
            raise TypeError(f"outputs must be a sequence of str, got {outputs!r}")
        texts = [
            r if isinstance(r, str) else self._row(i, r, spec, list(outputs))
            for i, r in enumerate(rules)
        ]
        red, m, n = _reducer(reducer, bmm)
        self._inner = _core._FlsSystem.tsk(spec, texts, t_norm, red, m, n)
        self._sets = {name: dict(sets) for name, sets in inputs.items()}
        self._t_norm = t_norm
        self._reducer = red
        self._inputs = tuple(name for name, _ in spec)
        self._rules = tuple(texts)
        self._bmm = (m, n)
        self._shapes = _shapes(len(spec), self._inner)

    @staticmethod
    def _row(i: int, row: object, spec: list[Any], outputs: list[str]) -> str:
        where = f"rules[{i}]"
        d, m = len(spec), len(outputs)
        clauses = _row_clauses(where, row, spec, m, "consequents")
        then = ", ".join(
            f"{o} = {_consequent(f'{where}[{d + k}]', row[d + k])}"  # type: ignore[index]
            for k, o in enumerate(outputs)
        )
        return _row_text(where, row, clauses, then, d + m)

    @property
    def order(self) -> int:
        """0 if every consequent is a constant, else 1."""
        return int(self._inner.order)

    def __reduce__(self) -> tuple[Any, ...]:
        # the rules as text: index rows are written out when the system is built
        kwargs = {"t_norm": self._t_norm, "reducer": self._reducer, "bmm": self._bmm}
        return (_remake_tsk, (self._sets, list(self._rules), kwargs))


class Mamdani(_System):
    """An interval type-2 Mamdani fuzzy system: rules whose consequents are IT2 sets.

    Firing intervals as for :class:`TSK`. Each output is sampled at ``points`` equally spaced
    values of its domain; ``method`` makes its type-reduced interval, reduced by ``reducer``:
    ``"centroid"`` the centroid of the aggregated output set (rule ``r`` implies
    ``[t(f_l, lower_B), t(f_u, upper_B)]`` with the t-norm ``t``, the rules aggregate by the
    maximum), ``"cos"`` centre of sets (each consequent set replaced by its centroid interval
    on the samples), ``"height"`` (each consequent set replaced by the point of its largest
    upper membership on the samples, a plateau's centre). The output is the midpoint.

    Parameters
    ----------
    inputs : dict of str to dict of str to IT2Set
        Each input's name and its named sets, in order.
    outputs : dict of str to dict of str to IT2Set
        Each output's name and its named sets.
    rules : sequence of str or of index rows
        Text rules: ``"if e is N and de is not P then u is NEG, v is POS with 0.5"`` (the
        grammar of :class:`TSK` with ``output is set`` consequents); a rule may leave an
        output out. Or index rows ``(i_1, ..., i_n, c_1, ..., c_m[, weight])`` as MATLAB's:
        ``i_j`` as for :class:`TSK`, ``c_k`` the 1-based set of output ``k`` (in the order of
        ``outputs``), 0 for none.
    domains : dict of str to (float, float)
        Keyword only, required: each output's ``(lo, hi)``, finite with ``lo < hi``.
    t_norm : {"min", "product"}, optional
        Keyword only; of ``and`` and of the implication; default "min".
    reducer : str, optional
        Keyword only; one of :data:`REDUCERS`, default "km".
    method : {"centroid", "cos", "height"}, optional
        Keyword only; default "centroid" (:data:`METHODS`).
    points : int, optional
        Keyword only; samples of each output's domain, 2 to 1,000,000; default 1001.
    bmm : (float, float), optional
        Keyword only. ``m`` and ``n`` of the ``bmm`` reducer; default (0.5, 0.5).

    Raises
    ------
    TypeError
        If an argument is of the wrong type.
    ValueError
        If a rule does not parse or names an unknown input, output or set (naming the rule
        and the place), a domain is not finite with ``lo < hi``, an output set has no upper
        membership above 0 on its domain's samples, or a name is unknown.

    Examples
    --------
    >>> from it2fpid import fls
    >>> inf = float("inf")
    >>> e = {"lo": fls.tri(-inf, 0, 1, alpha=0.5), "hi": fls.tri(0, 1, inf, alpha=0.5)}
    >>> u = {"neg": fls.tri(-1, -0.5, 0, alpha=0.5), "pos": fls.tri(0, 0.5, 1, alpha=0.5)}
    >>> rules = ["if e is lo then u is neg", "if e is hi then u is pos"]
    >>> m = fls.Mamdani({"e": e}, {"u": u}, rules, domains={"u": (-1, 1)})
    >>> round(float(m.evaluate([0.5])), 12)
    0.0
    """

    __slots__ = ("_outputs_sets", "_domains", "_method", "_n_points")

    def __init__(
        self,
        inputs: Mapping[str, Mapping[str, IT2Set]],
        outputs: Mapping[str, Mapping[str, IT2Set]],
        rules: Sequence[str | Sequence[Any]],
        *,
        domains: Mapping[str, Sequence[Number]],
        t_norm: str = "min",
        reducer: str = "km",
        method: str = "centroid",
        points: int = 1001,
        bmm: Sequence[Number] = (0.5, 0.5),
    ) -> None:
        spec = _set_spec("inputs", inputs)
        out = _set_spec("outputs", outputs)
        if not isinstance(domains, Mapping):
            raise TypeError(f"domains must be a dict of output name to (lo, hi), got {domains!r}")
        unknown = [k for k in domains if k not in outputs]
        if unknown:
            raise ValueError(f"invalid domains key {unknown[0]!r}: must be an output's name")
        outs = []
        for name, row in out:
            if name not in domains:
                raise ValueError(f"invalid domains: no (lo, hi) for output {name!r}")
            lo, hi = _reals(f"domains[{name!r}]", domains[name], 2)
            outs.append((name, (lo, hi), row))
        if isinstance(rules, str) or not isinstance(rules, Sequence):
            raise TypeError(f"rules must be a sequence of rules, got {rules!r}")
        texts = [
            r if isinstance(r, str) else self._row(i, r, spec, out) for i, r in enumerate(rules)
        ]
        if isinstance(points, bool) or not isinstance(points, numbers.Integral):
            raise TypeError(f"points must be an int, got {points!r}")
        if not 2 <= points <= 1_000_000:
            raise ValueError(f"invalid points = {points!r}: must be an integer in 2..=1000000")
        red, m, n = _reducer(reducer, bmm)
        self._inner = _core._FlsSystem.mamdani(
            spec, outs, texts, t_norm, red, m, n, method, int(points)
        )
        self._sets = {name: dict(sets) for name, sets in inputs.items()}
        self._outputs_sets = {name: dict(sets) for name, sets in outputs.items()}
        self._domains = {name: d for name, d, _ in outs}
        self._t_norm = t_norm
        self._reducer = red
        self._method = method
        self._n_points = int(points)
        self._inputs = tuple(name for name, _ in spec)
        self._rules = tuple(texts)
        self._bmm = (m, n)
        self._shapes = _shapes(len(spec), self._inner)

    @staticmethod
    def _row(i: int, row: object, spec: list[Any], outputs: list[Any]) -> str:
        where = f"rules[{i}]"
        d = len(spec)
        clauses = _row_clauses(where, row, spec, len(outputs), "output set indices")
        then = []
        for k, (name, sets) in enumerate(outputs):
            c = _index(f"{where}[{d + k}]", row[d + k])  # type: ignore[index]
            if not 0 <= c <= len(sets):
                raise ValueError(
                    f"invalid {where}[{d + k}] = {c}: output {name!r} has sets 1..{len(sets)} "
                    "(0: none)"
                )
            if c:
                then.append(f"{name} is {sets[c - 1][0]}")
        if not then:
            raise ValueError(f"invalid {where} = {row!r}: must name at least one output set")
        return _row_text(where, row, clauses, ", ".join(then), d + len(outputs))

    @property
    def method(self) -> str:
        """The method: ``"centroid"``, ``"cos"`` or ``"height"``."""
        return self._method

    @property
    def points(self) -> int:
        """Samples of each output's domain."""
        return self._n_points

    @property
    def output_sets(self) -> dict[str, dict[str, IT2Set]]:
        """Each output's named sets, in order (a new dict)."""
        return {name: dict(sets) for name, sets in self._outputs_sets.items()}

    @property
    def domains(self) -> dict[str, tuple[float, float]]:
        """Each output's ``(lo, hi)``."""
        return dict(self._domains)

    def set_summaries(self) -> dict[str, dict[str, dict[str, Any]]]:
        """Each output set's ``centroid`` interval ``(c_l, c_r)`` and ``height`` point on the
        samples: what ``"cos"`` and ``"height"`` reduce."""
        return {
            o: {s: {"centroid": c, "height": h} for s, (c, h) in sets}
            for o, sets in self._inner.set_summaries()
        }

    def __reduce__(self) -> tuple[Any, ...]:
        kwargs = {
            "domains": self._domains,
            "t_norm": self._t_norm,
            "reducer": self._reducer,
            "method": self._method,
            "points": self._n_points,
            "bmm": self._bmm,
        }
        return (_remake_mamdani, (self._sets, self._outputs_sets, list(self._rules), kwargs))


def _remake_mamdani(inputs: Any, outputs: Any, rules: list[str], kwargs: dict[str, Any]) -> Mamdani:
    return Mamdani(inputs, outputs, rules, **kwargs)


def _set_spec(what: str, sets_of: object) -> list[tuple[str, list[tuple[str, Any]]]]:
    """``inputs`` / ``outputs`` as the core takes them: ``[(name, [(set, core set), ...])]``."""
    if not isinstance(sets_of, Mapping):
        raise TypeError(f"{what} must be a dict of name to dict of sets, got {sets_of!r}")
    spec = []
    for name, sets in sets_of.items():
        if not isinstance(name, str) or not isinstance(sets, Mapping):
            raise TypeError(f"{what}[{name!r}] must be a dict of set name to IT2Set")
        row = []
        for s, v in sets.items():
            if not isinstance(s, str) or not isinstance(v, IT2Set):
                raise TypeError(f"{what}[{name!r}][{s!r}] must be an IT2Set, got {v!r}")
            row.append((s, v._inner))
        spec.append((name, row))
    return spec


def _plain(v: Any, where: str) -> Any:
    """``v`` (a set's constructor argument) as JSON values: a set as ``{"set", "args",
    "kwargs"}``, tuples as lists, an infinite float as ``"inf"`` / ``"-inf"``."""
    if isinstance(v, IT2Set):
        if v._made is None:
            raise TypeError(f"{where}: this IT2Set was not made by an it2fpid.fls constructor")
        name, args, kwargs = v._made
        return {
            "set": name,
            "args": [_plain(a, f"{where}.args[{i}]") for i, a in enumerate(args)],
            "kwargs": {k: _plain(a, f"{where}.kwargs.{k}") for k, a in kwargs.items()},
        }
    if isinstance(v, (list, tuple, np.ndarray)):
        return [_plain(a, f"{where}[{i}]") for i, a in enumerate(v)]
    if isinstance(v, dict):
        return {k: _plain(a, f"{where}.{k}" if where else k) for k, a in v.items()}
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return v
    if isinstance(v, numbers.Integral):
        return int(v)
    if isinstance(v, numbers.Real):
        f = float(v)
        if math.isnan(f):
            raise ValueError(f"invalid {where} = nan: cannot be written as JSON")
        return f if math.isfinite(f) else ("inf" if f > 0 else "-inf")
    raise TypeError(f"{where}: cannot be written as JSON: {v!r}")


_SET_MAKERS = ("tri", "trap", "gauss", "gbell", "sigmoid", "pair", "_file_set")


def _unplain(v: Any, where: str) -> Any:
    """The inverse of :func:`_plain`; an unknown constructor or a malformed set is a
    ``ValueError`` naming ``where``."""
    if isinstance(v, dict):
        if set(v) != {"set", "args", "kwargs"} or v["set"] not in _SET_MAKERS:
            raise ValueError(
                f"invalid {where}: a set must be {{'set': one of {list(_SET_MAKERS)}, 'args': "
                f"[...], 'kwargs': {{...}}}}, got {v!r}"
            )
        args, kwargs = v["args"], v["kwargs"]
        if not isinstance(args, list) or not isinstance(kwargs, dict):
            raise ValueError(f"invalid {where}: 'args' must be a list and 'kwargs' an object")
        args = [_unplain(a, f"{where}.args[{i}]") for i, a in enumerate(args)]
        kwargs = {k: _unplain(a, f"{where}.kwargs.{k}") for k, a in kwargs.items()}
        try:
            if v["set"] == "_file_set":
                return _file_set(tuple(args[0]))
            made: IT2Set = globals()[v["set"]](*args, **kwargs)
        except (TypeError, ValueError, IndexError) as e:
            raise ValueError(f"invalid {where}: {e}") from e
        return made
    if isinstance(v, list):
        return [_unplain(a, f"{where}[{i}]") for i, a in enumerate(v)]
    if v in ("inf", "-inf"):
        return float(v)
    return v


def _sets_plain(what: str, sets_of: Mapping[str, Mapping[str, IT2Set]]) -> dict[str, Any]:
    return {
        n: {k: _plain(s, f"{what}.{n}.{k}") for k, s in sets.items()} for n, sets in sets_of.items()
    }


def _sets_unplain(what: str, d: Any) -> dict[str, dict[str, IT2Set]]:
    if not isinstance(d, dict) or not all(isinstance(v, dict) for v in d.values()):
        raise ValueError(f"invalid {what}: expected an object of name to object of sets")
    return {
        n: {k: _unplain(s, f"{what}.{n}.{k}") for k, s in sets.items()} for n, sets in d.items()
    }


def to_plain(system: TSK | Mamdani) -> dict[str, Any]:
    """``system`` as JSON values (what ``it2fpid.save`` writes): its sets by their
    constructors and arguments, its rules as text, its options."""
    if isinstance(system, TSK):
        _, (sets, rules, kwargs) = system.__reduce__()
        return {"inputs": _sets_plain("inputs", sets), "rules": list(rules), **_plain(kwargs, "")}
    if isinstance(system, Mamdani):
        _, (sets, outs, rules, kwargs) = system.__reduce__()
        return {
            "inputs": _sets_plain("inputs", sets),
            "outputs": _sets_plain("outputs", outs),
            "rules": list(rules),
            **_plain(kwargs, ""),
        }
    raise TypeError(f"system must be an fls.TSK or fls.Mamdani, got {type(system).__name__}")


_PLAIN_KEYS = {
    "TSK": ("inputs", "rules", "t_norm", "reducer", "bmm"),
    "Mamdani": (
        "inputs",
        "outputs",
        "rules",
        "domains",
        "t_norm",
        "reducer",
        "method",
        "points",
        "bmm",
    ),
}


def from_plain(kind: str, data: Any) -> TSK | Mamdani:
    """The system :func:`to_plain` wrote, ``kind`` ``"TSK"`` or ``"Mamdani"``; a missing or
    unknown field or an invalid value is a ``ValueError`` naming it."""
    if kind not in _PLAIN_KEYS:
        raise ValueError(f"invalid kind = {kind!r}: expected one of {list(_PLAIN_KEYS)}")
    keys = _PLAIN_KEYS[kind]
    if not isinstance(data, dict):
        raise ValueError(f"invalid {kind} data: expected an object, got {type(data).__name__}")
    for k in data:
        if k not in keys:
            raise ValueError(f"invalid {kind} data: unknown field {k!r}; expected {list(keys)}")
    for k in keys:
        if k not in data:
            raise ValueError(f"invalid {kind} data: missing field {k!r}")
    inputs = _sets_unplain("inputs", data["inputs"])
    rest = {
        k: _unplain(data[k], k) for k in keys if k not in ("inputs", "outputs", "rules", "domains")
    }
    if kind == "Mamdani":
        d = data["domains"]
        if not isinstance(d, dict):
            raise ValueError(f"invalid domains = {d!r}: expected an object of output to [lo, hi]")
        rest["domains"] = {k: _unplain(v, f"domains.{k}") for k, v in d.items()}
    try:
        if kind == "TSK":
            return TSK(inputs, data["rules"], **rest)
        return Mamdani(inputs, _sets_unplain("outputs", data["outputs"]), data["rules"], **rest)
    except (TypeError, ValueError) as e:
        raise ValueError(f"invalid {kind} data: {e}") from e


_F64 = np.dtype(np.float64)
_STRIDE1 = (8,)  # a contiguous 1-D float64 array (one point of more than one input)


def _shapes(d: int, inner: Any) -> tuple[tuple[int], tuple[int, int], tuple[int, ...]]:
    """The shapes of :func:`_one` for ``d`` inputs: one point, as the core takes it, and an
    output at one point."""
    m = len(inner.outputs)
    return (d,), (1, d), (() if m == 1 else (m,))


def _one(X: object, shapes: tuple[tuple[int], tuple[int, int], tuple[int, ...]]) -> Any:
    """``X`` as a contiguous (n_inputs,) float64 array when it is one point given as a
    contiguous 1-D float64 ndarray or a list or tuple of floats, of the right length; None
    otherwise, and for anything to check or convert (:meth:`TSK._points` does it)."""
    t = type(X)
    if t is np.ndarray:
        a: np.ndarray = X  # type: ignore[assignment]
        if a.dtype is _F64 and a.shape == shapes[0] and a.strides == _STRIDE1:
            return a
    elif t is list or t is tuple:
        seq: Sequence[Any] = X  # type: ignore[assignment]
        if len(seq) == shapes[0][0] and all(type(v) is float for v in seq):
            return np.array(seq, dtype=np.float64)
    return None


def _remake_tsk(sets: Any, rules: list[str], kwargs: dict[str, Any]) -> TSK:
    return TSK(sets, rules, **kwargs)


def _from_core(inner: Any, inputs: list[Any], rules: list[str]) -> TSK:
    """A :class:`TSK` of a core system (a file read, a study's controller): its sets and its
    rules as text, which the constructor reads back into the same system, for pickling."""
    tsk: TSK = object.__new__(TSK)
    sets = {name: {s: _wrap_set(v) for s, v in row} for name, row in inputs}
    bmm = inner.bmm
    tsk._inner = inner
    tsk._sets = sets
    tsk._t_norm = inner.t_norm
    tsk._reducer = inner.reducer
    tsk._inputs = tuple(name for name, _ in inputs)
    tsk._rules = tuple(rules)
    tsk._bmm = (0.5, 0.5) if bmm is None else (float(bmm[0]), float(bmm[1]))
    tsk._shapes = _shapes(len(inputs), inner)
    return tsk


def _mamdani_from_core(
    inner: Any, inputs: list[Any], outputs: list[Any], rules: list[str]
) -> Mamdani:
    """A :class:`Mamdani` of a core system (a study's report giving back a controller's
    system): its sets, its outputs with their domains, its rules as text."""
    m: Mamdani = object.__new__(Mamdani)
    bmm = inner.bmm
    m._inner = inner
    m._sets = {name: {s: _wrap_set(v) for s, v in row} for name, row in inputs}
    m._outputs_sets = {name: {s: _wrap_set(v) for s, v in row} for name, _, row in outputs}
    m._domains = {name: (float(d[0]), float(d[1])) for name, d, _ in outputs}
    m._t_norm = inner.t_norm
    m._reducer = inner.reducer
    m._method = inner.method
    m._n_points = int(inner.points)
    m._inputs = tuple(name for name, _ in inputs)
    m._rules = tuple(rules)
    m._bmm = (0.5, 0.5) if bmm is None else (float(bmm[0]), float(bmm[1]))
    m._shapes = _shapes(len(inputs), inner)
    return m


PathLike = Union[str, "os.PathLike[str]"]


def _file_format(path: PathLike, format: str | None) -> str:
    if format is not None:
        if not isinstance(format, str):
            raise TypeError(f"format must be a str, got {format!r}")
        if format not in FORMATS:
            raise ValueError(f"invalid format = {format!r}: must be one of {FORMATS}")
        return format
    suffix = pathlib.Path(os.fspath(path)).suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise ValueError(
            f"invalid path = {os.fspath(path)!r}: the extension is not one of {FORMATS}; "
            "give format="
        )
    return suffix


def read(path: PathLike, *, format: str | None = None) -> TSK | Mamdani:
    """A TSK or Mamdani system from a ``.fis`` or ``.t2fis`` file.

    ``.fis`` is MATLAB's Fuzzy Logic Toolbox format, type-1: a Sugeno file gives a
    :class:`TSK`, a Mamdani file (``Type='mamdani'``, MATLAB's default) a :class:`Mamdani`
    with ``method="centroid"`` and ``points=101`` (MATLAB's samples of each output's
    ``Range``), its implication the t-norm of ``AndMethod`` and its aggregation ``max``, as
    MATLAB evaluates it; the reducer is then ``exact`` (every reducer gives the weighted
    average of type-1 sets). ``.t2fis`` is the
    format of the IT2-FLS toolbox for MATLAB (Taskin and Kumbasar): each set an upper and a
    lower MF whose last parameter is its height, interval constant consequents, the reducer
    named by ``TypeRedMethod``. The parser is the Rust core's; ``docs/fls.md`` ("Files") lists
    what each field means and which are ignored or refused. Names that the rule grammar cannot
    spell are made into names (``'x1-N'`` becomes ``x1_N``); :attr:`TSK.rules` shows them.

    Parameters
    ----------
    path : str or os.PathLike
        The file; its extension (``.fis``, ``.t2fis``) gives the format unless ``format`` is
        given.
    format : {"fis", "t2fis"}, optional
        Keyword only. The format, whatever the extension.

    Returns
    -------
    TSK or Mamdani
        The system; it pickles, and :func:`write` writes it back.

    Raises
    ------
    OSError
        If the file cannot be read.
    TypeError
        If ``format`` is not a str.
    ValueError
        If the format is unknown or cannot be told from the extension, or the file does not
        read: an unknown MF or field, a count that does not match, a non-number, a lower MF
        above its upper MF, a rule naming a missing set, a section given twice, a Mamdani
        method not implemented here (another implication than the t-norm, ``sum``
        aggregation, a defuzzification other than the centroid, a negated consequent), ...;
        the message names the file, the line and the field.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from it2fpid import fls
    >>> sets = {"lo": fls.tri(-2, 0, 2, alpha=0.5), "hi": fls.tri(0, 2, 4, alpha=0.5)}
    >>> tsk = fls.TSK({"x": sets}, ["if x is lo then y = 0", "if x is hi then y = [0.9, 1]"])
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "small.t2fis"
    >>> fls.write(tsk, path)
    >>> back = fls.read(path)
    >>> back.rules
    ('if x is lo then y = 0.0', 'if x is hi then y = [0.9, 1.0]')
    >>> bool(back.evaluate([1.0]) == tsk.evaluate([1.0]))
    True
    """
    fmt = _file_format(path, format)
    data = pathlib.Path(path).read_bytes()
    try:
        system: TSK | Mamdani = _core._fls_read(data, fmt)
    except ValueError as e:
        raise ValueError(f"{os.fspath(path)}: {e}") from None
    return system


def write(system: TSK | Mamdani, path: PathLike, *, format: str | None = None) -> None:
    """Write a TSK system as a ``.fis`` or ``.t2fis`` file, a Mamdani one as ``.fis``, every
    number exactly.

    Numbers are written in their shortest form that reads back to the same float, so that
    :func:`read` gives a system of the same outputs, bit for bit. The file is written
    atomically (a temporary file beside it, then a rename). What each format cannot hold is
    refused, naming the part: ``.fis`` holds type-1 sets and crisp consequents; ``.t2fis``
    holds a set as two MFs, so a ``lower_lag`` set or an uncertain-mean Gaussian has no
    exact form; neither holds interval coefficients of inputs, nor two clauses on one input.
    Shoulders (an infinite foot) are written as MATLAB's ``trapmf`` shoulders; the exact
    reducer as ``TypeRedMethod='exact'``, not a toolbox name. A :class:`Mamdani` system is
    written as MATLAB's type-1 Mamdani ``.fis``: type-1 sets, ``method="centroid"`` and
    ``points=101`` (a ``.fis`` holds no sample count; MATLAB samples 101), each output's
    domain as its ``Range``; its reducer is not written.

    Parameters
    ----------
    system : TSK or Mamdani
        The system.
    path : str or os.PathLike
        The file; its extension gives the format unless ``format`` is given.
    format : {"fis", "t2fis"}, optional
        Keyword only. The format, whatever the extension.

    Raises
    ------
    OSError
        If the file cannot be written.
    TypeError
        If ``system`` is not a :class:`TSK` or :class:`Mamdani`, or ``format`` not a str.
    ValueError
        If the format is unknown or cannot be told from the extension, or the system has a
        part the format cannot hold exactly (named).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from it2fpid import fls
    >>> s = {"lo": fls.tri(float("-inf"), 0, 1), "hi": fls.tri(0, 1, float("inf"))}
    >>> tsk = fls.TSK({"x": s}, ["if x is lo then y = 0", "if x is hi then y = 2"])
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "small.fis"
    >>> fls.write(tsk, path)
    >>> print(path.read_text().split("[Rules]")[1].strip())
    1, 1 (1) : 1
    2, 2 (1) : 1
    """
    from .io import atomic_write

    if not isinstance(system, (TSK, Mamdani)):
        raise TypeError(
            f"system must be an it2fpid.fls.TSK or fls.Mamdani, got {type(system).__name__}"
        )
    fmt = _file_format(path, format)
    text = _core._fls_write(system._inner, fmt)

    def put(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)

    atomic_write(path, put)


def reduce(
    lower: npt.ArrayLike,
    upper: npt.ArrayLike,
    consequents: npt.ArrayLike,
    reducer: str = "exact",
    *,
    bmm: Sequence[Number] = (0.5, 0.5),
) -> dict[str, Any]:
    """Type-reduce firing intervals: the interval, the output and each end's details.

    Degenerate cases, the same for every reducer: no rule fires is a ValueError; a single
    firing rule, or firing rules of one consequent, give that consequent exactly; ties and
    zero lower firing are well defined for ``exact`` and the KM family; ``wm`` (and ``bmm``
    with ``m != 0``) need a positive sum of lower degrees, else ValueError. Never NaN for
    valid input.

    Parameters
    ----------
    lower, upper : array_like
        1-D, one firing interval per rule, ``0 <= lower <= upper < inf``.
    consequents : array_like
        Shape (N,) crisp, or (N, 2) intervals ``[left, right]``, finite.
    reducer : str, optional
        One of :data:`REDUCERS`; default "exact".
    bmm : (float, float), optional
        Keyword only. ``m`` and ``n`` of ``bmm``; default (0.5, 0.5).

    Returns
    -------
    dict
        ``y_l``, ``y_r``, ``y`` (their midpoint); ``switch_l``, ``switch_r``: for ``exact``
        and the KM family, the number of firing rules (sorted by consequent) at their upper
        degree in ``y_l`` and at their lower degree in ``y_r``, the first ones, else None;
        ``bounds_l``, ``bounds_r``: for ``wm``, ``(outer, inner)`` and ``(inner, outer)``,
        else None.

    Raises
    ------
    TypeError
        If an argument is not real numbers or the reducer not a str.
    ValueError
        If the shapes disagree, an interval or a consequent is invalid (naming the rule), the
        reducer is unknown, or a degenerate case of the contract above is an error.

    Examples
    --------
    >>> from it2fpid import fls
    >>> out = fls.reduce([0.2, 0.5], [0.6, 1.0], [-1.0, 1.0], "eiasc")
    >>> round(out["y_l"], 6), round(out["y_r"], 6), out["switch_l"]
    (-0.090909, 0.666667, 1)
    """
    red, m, n = _reducer(reducer, bmm)
    lo = TSK._column("lower", lower).reshape(-1) if np.ndim(lower) <= 1 else None
    up = TSK._column("upper", upper).reshape(-1) if np.ndim(upper) <= 1 else None
    c = TSK._column("consequents", consequents)
    if lo is None or up is None:
        raise ValueError("invalid lower, upper: must be 1-D")
    if c.ndim == 1:
        left = right = c
    elif c.ndim == 2 and c.shape[1] == 2:
        left, right = np.ascontiguousarray(c[:, 0]), np.ascontiguousarray(c[:, 1])
    else:
        raise ValueError(
            f"invalid consequents = <array of shape {c.shape}>: must be (N,) or (N, 2)"
        )
    out: dict[str, Any] = _core._fls_reduce(lo, up, left, right, red, m, n)
    return out
