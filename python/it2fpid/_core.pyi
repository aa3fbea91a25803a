"""Type stubs of the compiled core, ``it2fpid._core`` (checked against the module by tests)."""

from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt
from numpy.typing import ArrayLike, NDArray

# a numpy scalar for scalar inputs, an ndarray otherwise (ufunc convention)
FloatOut = np.float64 | npt.NDArray[np.float64]
IntOut = np.int8 | npt.NDArray[np.int8]

__version__: str

def fuzzy_map(s1: ArrayLike, s2: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike) -> FloatOut: ...
def type_reduce(
    s1: ArrayLike, s2: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike
) -> tuple[FloatOut, FloatOut]: ...
def region(s1: ArrayLike, s2: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike) -> IntOut: ...
def contours(s1: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike) -> tuple[FloatOut, FloatOut]: ...
def gradient(
    s1: ArrayLike, s2: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike
) -> tuple[FloatOut, FloatOut]: ...
def aggressiveness(alpha1: ArrayLike, alpha2: ArrayLike) -> FloatOut: ...
def alpha_product_for_aggressiveness(value: ArrayLike) -> FloatOut: ...
def karnik_mendel(
    lower: ArrayLike, upper: ArrayLike, consequents: ArrayLike
) -> tuple[float, float]: ...

class FuzzySystem:
    def __init__(
        self,
        rules: ArrayLike | None = None,
        alpha1: float = 1.0,
        alpha2: float = 1.0,
        *,
        cores1: ArrayLike | None = None,
        cores2: ArrayLike | None = None,
    ) -> None: ...
    @property
    def alpha1(self) -> float: ...
    @property
    def alpha2(self) -> float: ...
    @property
    def rules(self) -> npt.NDArray[np.float64]: ...
    @property
    def cores1(self) -> npt.NDArray[np.float64]: ...
    @property
    def cores2(self) -> npt.NDArray[np.float64]: ...
    def evaluate(self, s1: ArrayLike, s2: ArrayLike) -> FloatOut: ...
    def type_reduce(self, s1: ArrayLike, s2: ArrayLike) -> tuple[FloatOut, FloatOut]: ...
    def firing(
        self, s1: ArrayLike, s2: ArrayLike
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

# --- Y6 tricopter simulator (rust/python/sim.rs) ---------------------------------------
# Conventions: SI units, world ENU (z up), body FLU, `rotation` maps body -> world,
# `angular_velocity` in body axes, rotor speeds in rad/s (non-negative).

_F = NDArray[np.float64]
_VelocityReturn = ArrayLike | tuple[ArrayLike, float]

class FlightDivergedError(ValueError):
    """The state became non-finite or left the envelope (|position| > 1e4 m,
    |velocity| > 500 m/s or |angular_velocity| > 1000 rad/s); the message names the
    time and the state."""

class Tricopter:
    """Y6 coaxial tricopter: rigid body on SO(3), first-order motors, RK4. Rotor
    gyroscopic torques and the reaction torques of rotor spin-up/spin-down are not modelled.

    Keyword parameters (missing ones take the RotorS-Firefly-based defaults):
    mass [kg], inertia (3, 3) [kg m^2], rotor_positions (6, 3) body [m],
    rotor_directions (6,) (+1 = CCW seen from above), thrust_coefficients (6,)
    [N/(rad/s)^2] (lower-rotor loss included), moment_coefficients (6,)
    [N m/(rad/s)^2], motor_time_constant [s] (sets both of) motor_time_constant_up /
    motor_time_constant_down [s], min_rotor_speed / max_rotor_speed [rad/s],
    gravity [m/s^2], linear_drag [N s/m]. Invalid values raise ValueError.
    """

    def __init__(self, **params: Any) -> None: ...
    def reset(
        self,
        position: ArrayLike | None = None,
        velocity: ArrayLike | None = None,
        rotation: ArrayLike | None = None,
        angular_velocity: ArrayLike | None = None,
        rotor_speeds: ArrayLike | None = None,
    ) -> None:
        """Reset state and time; missing parts: origin, at rest, level, hover rotor speeds."""
    def step(self, rotor_speed_commands: ArrayLike, dt: float) -> None:
        """One RK4 step of dt [s] with the (6,) commands [rad/s] held (clamped to limits).
        Raises FlightDivergedError (state left unchanged) on divergence."""
    @property
    def state(self) -> dict[str, _F]:
        """position (3,), velocity (3,), rotation (3, 3), angular_velocity (3,),
        rotor_speeds (6,) (copies)."""
    @property
    def time(self) -> float: ...
    @property
    def params(self) -> dict[str, Any]:
        """All parameters; `Tricopter(**t.params)` rebuilds the same vehicle."""
    def hover_rotor_speeds(self) -> _F:
        """(6,) rotor speeds giving thrust m g and zero moment."""
    @property
    def allocation_matrix(self) -> _F:
        """(4, 6) A with [thrust, Mx, My, Mz] = A @ rotor_speeds**2."""
    @property
    def thrust_to_weight(self) -> float: ...
    def wrench(self, rotor_speeds: ArrayLike) -> _F:
        """(4,) [thrust N, Mx, My, Mz N m] produced by (6,) rotor speeds."""
    def allocate(self, wrench: ArrayLike) -> _F:
        """(6,) rotor speeds for a (4,) wrench, within motor limits. Priority on
        saturation: roll/pitch first (scaled, direction kept, only if no admissible thrust
        makes room for them), then thrust (moved to the nearest edge of the band leaving
        room for roll/pitch: lowered freely, raised above the request at most to m g), and
        yaw is sacrificed first (scaled to what is left)."""

class VelocityController:
    """Geometric SE(3) velocity controller (Lee, Leok, McClamroch 2010), Omega_d = 0.

    `vehicle`: Tricopter, parameter dict or None (default Y6) - the internal model.
    Gains: k_v [1/s], k_r [N m/rad], k_omega [N m s/rad] (scalar or (3,)),
    max_tilt [rad] in (0, pi/2), min_vertical_acceleration [m/s^2] > 0. Defaults:
    k_v = 2, attitude natural frequency 16 rad/s (yaw 4 rad/s), damping 1, 35 deg tilt.
    Attitude error sin(theta) n up to 90 deg, sqrt(2) sin(theta / 2) n beyond (Lee et al.'s
    improved error: a 180 deg yaw command or an inverted start is recovered); thrust command
    floored at 10 % of the weight.
    """

    def __init__(self, vehicle: Tricopter | dict[str, Any] | None = None, **gains: Any) -> None: ...
    def command(
        self, state: dict[str, ArrayLike], desired_velocity: ArrayLike, desired_yaw: float = 0.0
    ) -> _F:
        """(6,) rotor-speed commands [rad/s]; `state` like Tricopter.state (missing keys:
        hover at the origin)."""
    @property
    def gains(self) -> dict[str, Any]: ...
    @property
    def params(self) -> dict[str, Any]: ...

class VelocitySteps:
    """Built-in piecewise-constant schedule: velocities[k] (k, 3) [m/s] and yaws[k] [rad]
    apply from times[k] [s] on (strictly increasing); hover before times[0]."""

    def __init__(
        self, times: ArrayLike, velocities: ArrayLike, yaws: ArrayLike | None = None
    ) -> None: ...

class Waypoint:
    """Built-in proportional waypoint law: v_d = gain * (position - p), |v_d| <= max_speed."""

    def __init__(
        self, position: ArrayLike, gain: float = 1.0, max_speed: float = 2.0, yaw: float = 0.0
    ) -> None: ...

def simulate(
    controller: Callable[[float, dict[str, _F]], _VelocityReturn]
    | VelocitySteps
    | Waypoint
    | ArrayLike,
    duration: float,
    *,
    physics_dt: float = 0.001,
    control_dt: float = 0.01,
    attitude_dt: float | None = None,
    log_dt: float | None = None,
    initial_state: dict[str, ArrayLike] | None = None,
    vehicle: Tricopter | dict[str, Any] | None = None,
    gains: VelocityController | dict[str, Any] | None = None,
) -> dict[str, _F]:
    """Closed-loop flight of `duration` [s].

    `controller`: a callable f(t, state) -> desired velocity (3,) or (velocity, yaw),
    called every control_dt; or a built-in VelocitySteps / Waypoint / constant (3,)
    velocity (these run with the GIL released). attitude_dt defaults to physics_dt,
    log_dt to control_dt; all must be integer multiples of physics_dt. The initial state
    defaults to hover at the origin. `gains` as a dict builds the controller for
    `vehicle`; a VelocityController instance is used as is (its own model).

    Returns t (n,), position (n, 3), velocity (n, 3), rotation (n, 3, 3),
    angular_velocity (n, 3), rotor_speeds (n, 6), rotor_commands (n, 6),
    desired_velocity (n, 3), desired_yaw (n,), sampled every log_dt from t = 0; the flight
    lasts ceil(duration / physics_dt) physics steps and the last sample is at the last
    multiple of log_dt within it, i.e. at the end only when duration is a multiple of
    log_dt. Raises ValueError on bad input (naming the parameter, also for non-numeric
    scalars such as duration or physics_dt), FlightDivergedError on divergence;
    exceptions raised by the callable propagate. A Tricopter / VelocityController /
    VelocitySteps / Waypoint that is in use by a call in progress (re-entrant use from a
    callback or __float__) raises ValueError.
    """

# --- case study (rust/python/study.rs) ---------------------------------------------------
# Keyword arguments shared by fly / reproduce / sweep (all optional):
#   kp, kd, ka, kb: FPID gains (finite, >= 0); defaults kp=1, kd=0.2, ka=8, kb=1
#   reference: "step" (default) or "line"; speed [m/s] for "line" (default 1)
#   waypoints: (n, 3) array [m], or n_waypoints (default 6) of eq. (22); hover_time [s] (10)
#   integral_limit [s] (anti-windup clamp of the integral of phi), derivative_filter [s]
#   physics_dt [s] (0.001), control_dt [s] (0.01; also the log period)
#   controller: "fpid" (default) or "pid" with pid_gains = (kp, ki, kd) (the baseline)
#   vehicle: Tricopter parameter dict; velocity_gains: VelocityController gain dict

def fly(alpha1: float, alpha2: float, **kwargs: Any) -> dict[str, Any]:
    """One flight: t, reference, position, velocity, commands (desired velocity, n x 3),
    rotation, angular_velocity, rotor_speeds, rotor_commands, desired_velocity,
    desired_yaw, alpha1, alpha2, kp, kd, ka, kb and metrics (mse [m^2], overshoot [m],
    rise_time [s] | None, settling_time [s] | None, flight_time [s], steps)."""

def reproduce(*, return_flights: bool = False, **kwargs: Any) -> Any:
    """Table II: {"PS-1": {...}, "PS-2": {...}, "PS-3": {...}}, each with alpha1, alpha2,
    kp, kd, ka, kb, mse, overshoot, rise_time, settling_time (None: never settles) and
    flight_time. With return_flights=True: (table, {name: fly(...) dict})."""

def sweep(*, parallel: bool = True, **kwargs: Any) -> dict[str, Any]:
    """Every combination of the gain values given (each kp/kd/ka/kb a number or a list),
    PS-1..3 each: {"claims", "fractions", "all_claims", "n_gain_sets", "rows"}."""

class FuzzyPID:
    """The DI-IT2-FPID of Fig. 2: sigma1 = sat(kp e), sigma2 = sat(kd de), phi = fuzzy map,
    I += phi dt (clamped to +-integral_limit if given), v = ka phi + kb I. An optional
    first-order low-pass of time constant derivative_filter [s] acts on de.
    alpha1 = alpha2 = 1 is the type-1 baseline."""

    def __init__(
        self,
        alpha1: float,
        alpha2: float,
        kp: float,
        kd: float,
        ka: float,
        kb: float,
        *,
        integral_limit: float | None = None,
        derivative_filter: float | None = None,
    ) -> None: ...
    def step(self, e: float, de: float, dt: float) -> float: ...
    def reset(self) -> None: ...
    @property
    def integral(self) -> float: ...

class PID:
    """Conventional PID baseline with the FuzzyPID interface: kp e + ki int(e) dt + kd de."""

    def __init__(
        self,
        kp: float,
        ki: float,
        kd: float,
        *,
        integral_limit: float | None = None,
        derivative_filter: float | None = None,
    ) -> None: ...
    def step(self, e: float, de: float, dt: float) -> float: ...
    def reset(self) -> None: ...
