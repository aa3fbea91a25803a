"""Bridges to other simulation frameworks (optional extras, imported only when used).

* :func:`control_system` - a :class:`FuzzyPID` or :class:`PID` as a discrete-time
  ``control.NonlinearIOSystem`` (python-control's ``nlsys``), for its block diagrams,
  ``input_output_response`` and friends. Needs the ``control`` extra.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np

from ._core import PID, FuzzyPID

__all__ = ["control_system"]


def _restore(controller: FuzzyPID | PID, x: np.ndarray) -> FuzzyPID | PID:
    c = copy.copy(controller)
    rate = float(x[1])
    c.__setstate__((float(x[0]), None if math.isnan(rate) else rate))
    return c


def control_system(controller: FuzzyPID | PID, dt: float, *, name: str | None = None) -> Any:
    """``controller`` as a python-control discrete-time nonlinear I/O system.

    The update and output functions step a copy of ``controller`` from the given state, so the
    response equals stepping the controller itself, sample by sample; ``controller`` is not
    modified. Pass ``X0=state_vector(controller)`` to ``control.input_output_response`` to
    start from the controller's current state (zeros and NaN: a fresh controller).

    Parameters
    ----------
    controller : FuzzyPID or PID
        The controller to wrap; its gains, options and current state are copied.
    dt : float
        Sampling period in s, finite and > 0.
    name : str or None, optional, keyword-only
        The system's name in python-control. Default None, python-control's generated name.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``e`` (error) and ``de`` (error rate), output ``v`` (the controller output),
        states ``integral`` and ``rate`` (the derivative filter's state; NaN means "not
        started", the state before the first sample and always without a filter).

    Raises
    ------
    ImportError
        python-control is not installed (the ``control`` extra).
    TypeError
        ``controller`` is not a FuzzyPID or a PID, or ``dt`` is not a real number.
    ValueError
        ``dt`` is not finite and > 0.

    Examples
    --------
    >>> import it2fpid
    >>> c = it2fpid.FuzzyPID(0.5, 0.5, 1.0, 0.5, 2.0, 1.0)
    >>> block = it2fpid.control_system(c, 0.01)
    >>> block.input_labels, block.output_labels
    (['e', 'de'], ['v'])
    """
    try:
        import control
    except ImportError as exc:  # pragma: no cover - exercised only without the extra
        raise ImportError(
            "it2fpid.control_system needs python-control: pip install 'it2fpid[control]'"
        ) from exc
    if not isinstance(controller, (FuzzyPID, PID)):
        raise TypeError(f"controller must be a FuzzyPID or a PID, got {controller!r}")
    try:
        dt = float(dt)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"dt must be a real number, got {dt!r}") from exc
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"invalid dt = {dt!r}: must be finite and > 0")
    template = copy.copy(controller)

    def update(t: float, x: np.ndarray, u: np.ndarray, params: dict) -> np.ndarray:
        c = _restore(template, x)
        c.step(float(u[0]), float(u[1]), dt)
        return state_vector(c)

    def output(t: float, x: np.ndarray, u: np.ndarray, params: dict) -> np.ndarray:
        c = _restore(template, x)
        return np.array([c.step(float(u[0]), float(u[1]), dt)])

    return control.nlsys(
        update,
        output,
        inputs=["e", "de"],
        outputs=["v"],
        states=["integral", "rate"],
        dt=dt,
        name=name,
    )


def state_vector(controller: FuzzyPID | PID) -> np.ndarray:
    """The controller's state as the ``[integral, rate]`` vector of :func:`control_system`.

    Parameters
    ----------
    controller : FuzzyPID or PID
        The controller whose memory is read.

    Returns
    -------
    numpy.ndarray, shape (2,)
        The integral and the derivative filter's state (NaN before the first sample or
        without a filter).

    Examples
    --------
    >>> import it2fpid
    >>> it2fpid.state_vector(it2fpid.PID(1.0, 1.0, 0.0)).tolist()
    [0.0, nan]
    """
    integral, rate = controller.__getstate__()
    return np.array([integral, math.nan if rate is None else rate])


__all__ += ["state_vector"]
