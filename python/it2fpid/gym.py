"""A gymnasium environment of the Y6 coaxial tricopter: ``it2fpid/Y6-v0``.

Importing this module (it needs the ``gym`` extra, ``gymnasium``) registers the environment,
so that ``gymnasium.make("it2fpid/Y6-v0", **options)`` and ``gymnasium.make_vec(...)`` build
it; ``import it2fpid`` alone never imports gymnasium.

A step is one position-control period of the Rust engine (:class:`it2fpid.Stepper`): the
physics, rotor allocation, geometric velocity controller at 1 kHz, wind and sensors of
:func:`it2fpid.fly`, with the agent's velocity command held for ``control_dt``; no Python runs
inside the period. With ``action="thrust_rates"`` the agent gives a collective thrust and body
rates instead, flown by the rate part of the geometric controller's attitude law
(:meth:`it2fpid.Stepper.step_rates`). :class:`FuzzyPIDPolicy` and :class:`PIDPolicy` are the
package's position controllers as policies on the observations: on the paper's course they
fly ``fly``'s flight bit for bit.

The observation (float64, 21 values; :data:`OBSERVATION_LAYOUT`) is what the position
controller of ``fly`` sees, through the sensors when ``noise=`` is given:

==========  ==================================================================
0:3         position error, reference minus measured position [m]
3:6         measured velocity, world [m/s]
6:15        attitude: the rotation matrix body to world, by rows
15:18       measured angular velocity, body [rad/s]
18:21       reference velocity, world [m/s]
==========  ==================================================================

The action is normalised to [-1, 1]: the world velocity command is ``max_speed * action[:3]``
and, with ``action="velocity_yaw"``, the yaw ``pi * action[3]``; with
``action="thrust_rates"``, the collective thrust ``m g (1 + action[0])`` [N] (0 at -1, the
hover at 0, twice the weight at 1; clipped to the rotors' full thrust) and the body rates
``max_rate * action[1:4]`` [rad/s, body axes]. Actions outside the box are clipped to it; an
action of another shape or with a NaN or infinity raises ``ValueError`` naming ``action`` (the
episode goes on from where it was).
"""

from __future__ import annotations

import math
from typing import Any, SupportsFloat

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector.utils import batch_space

from ._core import PID, PRESETS, FlightDivergedError, FuzzyPID, Stepper, Steppers

__all__ = [
    "ENV_ID",
    "OBSERVATION_LAYOUT",
    "ACTION_MODES",
    "COURSES",
    "Y6Env",
    "Y6VectorEnv",
    "FuzzyPIDPolicy",
    "PIDPolicy",
]

#: The id the environment is registered under.
ENV_ID = "it2fpid/Y6-v0"

#: Where each quantity sits in the observation vector.
OBSERVATION_LAYOUT: dict[str, slice] = {
    "position_error": slice(0, 3),
    "velocity": slice(3, 6),
    "rotation": slice(6, 15),
    "angular_velocity": slice(15, 18),
    "reference_velocity": slice(18, 21),
}

#: The action modes: a world velocity (3), a velocity and the yaw (4), a collective thrust and
#: body rates (4).
ACTION_MODES = ("velocity", "velocity_yaw", "thrust_rates")

#: The courses: the eq. (22) waypoints, a hover at the start, random waypoints.
COURSES = ("paper", "hover", "random")

#: The box random waypoints are drawn in, ``(low, high)`` corners [m].
DEFAULT_COURSE_BOX = ((-5.0, -5.0, 1.0), (5.0, 5.0, 5.0))

# the observation's bounds: the engine's divergence envelope (|p| <= 1e4 m, |v| <= 500 m/s,
# |omega| <= 1000 rad/s) with room for sensor noise; a rotation's entries are within 1 (room
# for rounding). The episode ends long before any of them (``margin``).
_OBS_HIGH = np.array([2e4] * 3 + [1e3] * 3 + [1.5] * 9 + [2e3] * 3 + [1e3] * 3, dtype=np.float64)

_OPTIONS = (
    "course",
    "n_waypoints",
    "hover_time",
    "reference",
    "speed",
    "course_box",
    "duration",
    "control_dt",
    "action",
    "max_speed",
    "yaw",
    "max_rate",
    "wind",
    "noise",
    "estimator",
    "tracking_weight",
    "effort_weight",
    "termination_penalty",
    "margin",
    "floor",
    "render_mode",
)


def _real(name: str, value: Any, *, low: float = -math.inf, positive: bool = False) -> float:
    """`value` as a finite float >= `low` (> 0 if `positive`); TypeError / ValueError naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {value!r}")
    x = float(value)
    if not math.isfinite(x) or x < low or (positive and x <= 0.0):
        bound = "> 0" if positive else f">= {low}"
        raise ValueError(f"{name} must be finite and {bound}, got {value!r}")
    return x


def _distance(r: list[float], p: list[float]) -> float:
    """|r - p|, in the order of operations :class:`Y6VectorEnv` repeats on arrays."""
    dx, dy, dz = r[0] - p[0], r[1] - p[1], r[2] - p[2]
    return math.sqrt(dx * dx + dy * dy + dz * dz)


class Y6Env(gymnasium.Env[np.ndarray, np.ndarray]):
    """The Y6 tracking a course, one position-control period a step.

    ``info`` carries the truth: ``t`` [s], ``position``, ``velocity``, ``reference`` (world,
    3 each), ``tracking_error`` [m], and ``termination`` (why an episode ended early).

    All options are keyword-only; an unknown one is a TypeError, a bad value a ValueError
    naming it.

    Parameters
    ----------
    course : {"paper", "hover", "random"}, optional
        ``"paper"`` (default): the eq. (22) waypoints of ``fly`` (``n_waypoints``, default 6,
        ``hover_time`` 10 s, ``reference`` and ``speed`` as ``fly`` takes them, default the
        ``"calibrated"`` preset's line at 1.75 m/s, not ``fly``'s default, whose 6.3 m/s
        exceeds ``max_speed``); ``"hover"``: hold the eq. (22) start
        (0, 0, 1) m; ``"random"``: ``n_waypoints`` (default 4) waypoints drawn uniformly in
        ``course_box`` from the reset's seed, the first one the start.
    course_box : ((x, y, z), (x, y, z))
        The box random waypoints are drawn in [m]; default ``DEFAULT_COURSE_BOX``.
    duration : float
        Episode length [s] (truncation; rounded up to whole periods); default the course's
        (``hover``: 10 s). ``gymnasium.make(..., max_episode_steps=n)`` truncates earlier.
    control_dt : float
        The step, a multiple of the 1 ms physics step; default 0.01 s.
    action : {"velocity", "velocity_yaw", "thrust_rates"}
        The velocity command (3) with the yaw held at ``yaw``, or with the yaw as a fourth
        action; or ``"thrust_rates"`` (4): the collective thrust ``m g (1 + action[0])`` [N]
        along the body z axis, clipped to ``[0, max_thrust]`` (every rotor at full speed,
        2.08 m g for the Y6), and the desired body rates ``max_rate * action[1:4]``
        [rad/s], held by the body-rate loop ``M = -k_Omega (Omega - Omega_d) + Omega x J
        Omega`` below the geometric controller's attitude law (its gain: time constants of
        31 ms in roll and pitch, 125 ms in yaw). Zeros hover. The geometric controller and
        ``max_speed``, ``yaw`` take no part.
    max_speed : float
        The velocity command at action 1 [m/s]; default 4 (a power of two: a policy's velocity
        divided by it and scaled back is the same float).
    yaw : float
        The yaw held in ``"velocity"`` mode [rad]; default 0 (``fly``'s).
    max_rate : float
        The body rate at action 1 in ``"thrust_rates"`` mode [rad/s], each axis; default 1:
        a power of two, as ``max_speed``; about three times the largest body rate of the
        geometric controller on the paper's course (0.35 rad/s); a full-scale step in roll or
        in pitch alone from the hover keeps the rotors within their limits (a yaw step of
        1 rad/s reaches full speed for a while: the Y6's yaw authority is its smallest).
    wind, noise, estimator : str or dict, optional
        As :func:`it2fpid.fly` takes them; their random streams are seeded from the reset's
        seed (``reset(options={"seed": s, "run": k})`` flies ``fly``'s ``seed=s, run=k``).
    tracking_weight, effort_weight : float
        The reward of a step: ``-tracking_weight * |p_ref - p| - effort_weight * effort``
        with the true position ``p`` at the step's end [m] and the effort ``|v_cmd|^2`` of
        the velocity command [m/s] (``"thrust_rates"``: ``(f / (m g) - 1)^2 + |Omega_d|^2``,
        the thrust's departure from the hover's and the body rates [rad/s]); defaults 1 and
        0.01.
    termination_penalty : float
        Subtracted from the reward of a step that ends the episode early; default 100.
    margin : float
        The flight ends (``terminated``) when the vehicle is farther than ``margin`` [m]
        outside the box of the course's waypoints; default 5.
    floor : float
        The flight ends (``terminated``, a crash) when the vehicle is below this height [m];
        default 0 (the ground).
    n_waypoints, hover_time, reference, speed : optional
        The course's, as above.
    render_mode : None
        No rendering.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        *,
        course: str = "paper",
        n_waypoints: int | None = None,
        hover_time: float | None = None,
        reference: str | None = None,
        speed: float | None = None,
        course_box: Any = DEFAULT_COURSE_BOX,
        duration: float | None = None,
        control_dt: float | None = None,
        action: str = "velocity",
        max_speed: float = 4.0,
        yaw: float = 0.0,
        max_rate: float = 1.0,
        wind: str | dict[str, Any] | None = None,
        noise: str | dict[str, Any] | None = None,
        estimator: str | None = None,
        tracking_weight: float = 1.0,
        effort_weight: float = 0.01,
        termination_penalty: float = 100.0,
        margin: float = 5.0,
        floor: float = 0.0,
        render_mode: str | None = None,
    ) -> None:
        options = {k: v for k, v in locals().items() if k in _OPTIONS}
        self.render_mode = options.get("render_mode")
        if self.render_mode is not None:
            raise ValueError(f"render_mode must be None (no rendering), got {self.render_mode!r}")
        course = options.get("course", "paper")
        if course not in COURSES:
            raise ValueError(f"course must be one of {list(COURSES)}, got {course!r}")
        action = options.get("action", "velocity")
        if action not in ACTION_MODES:
            raise ValueError(f"action must be one of {list(ACTION_MODES)}, got {action!r}")
        self.course: str = course
        self.action_mode: str = action
        self.max_speed = _real("max_speed", options.get("max_speed", 4.0), positive=True)
        self.yaw = _real("yaw", options.get("yaw", 0.0))
        self.max_rate = _real("max_rate", options.get("max_rate", 1.0), positive=True)
        self.tracking_weight = _real("tracking_weight", options.get("tracking_weight", 1.0), low=0)
        self.effort_weight = _real("effort_weight", options.get("effort_weight", 0.01), low=0)
        self.termination_penalty = _real(
            "termination_penalty", options.get("termination_penalty", 100.0), low=0
        )
        self.margin = _real("margin", options.get("margin", 5.0), positive=True)
        self.floor = _real("floor", options.get("floor", 0.0))
        box = options.get("course_box", DEFAULT_COURSE_BOX)
        try:
            box_a = np.array(box, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"course_box must be two corners (x, y, z), got {box!r}") from None
        if box_a.shape != (2, 3) or not np.all(np.isfinite(box_a)) or np.any(box_a[0] > box_a[1]):
            raise ValueError(
                f"course_box must be finite corners low <= high, shape (2, 3), got {box!r}"
            )
        self.course_box = box_a
        # the stepper's keywords, `fly`'s
        flight: dict[str, Any] = {}
        for key in ("wind", "noise", "estimator", "control_dt", "duration"):
            if options.get(key) is not None:
                flight[key] = options[key]
        n = options.get("n_waypoints")
        if course == "hover":
            for key in ("n_waypoints", "reference", "speed", "hover_time"):
                if options.get(key) is not None:
                    raise ValueError(f"{key} does not apply to course='hover'")
            flight["n_waypoints"] = 1
            flight["hover_time"] = flight.get("duration", 10.0)
            flight.setdefault("duration", flight["hover_time"])
        else:
            for key in ("reference", "speed", "hover_time"):
                if options.get(key) is not None:
                    flight[key] = options[key]
            if options.get("reference") in (None, "line") and options.get("speed") is None:
                # the free fit's line: the default preset's (6.3 m/s) exceeds max_speed
                flight["reference"] = "line"
                flight["speed"] = PRESETS["calibrated"]["speed"]
            if course == "paper" and n is not None:
                flight["n_waypoints"] = n
        if course == "random":
            if n is None:
                n = 4
            if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
                raise TypeError(f"n_waypoints must be an int, got {n!r}")
            if not 1 <= n <= 1000:
                raise ValueError(f"n_waypoints must be in 1..=1000, got {n!r}")
            flight.setdefault("hover_time", 5.0)
        self.n_waypoints = n
        self._flight = flight
        # the first stepper validates every option (a random course's: at the box's centre)
        self._stepper = self._make_stepper(self._random_waypoints(np.random.default_rng(0)))
        self.control_dt: float = self._stepper.control_dt
        #: ``m g`` [N] and the rotors' full thrust [N], for ``"thrust_rates"``.
        self.hover_thrust: float = self._stepper.hover_thrust
        self.max_thrust: float = self._stepper.max_thrust
        n_actions = 3 if action == "velocity" else 4
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n_actions,), dtype=np.float64)
        self.observation_space = spaces.Box(-_OBS_HIGH, _OBS_HIGH, dtype=np.float64)
        self._observation: np.ndarray | None = None
        self._done = True

    # -- the course --------------------------------------------------------------------------

    def _random_waypoints(self, rng: np.random.Generator) -> np.ndarray | None:
        if self.course != "random":
            return None
        lo, hi = self.course_box
        return rng.uniform(lo, hi, size=(int(self.n_waypoints), 3))

    def _make_stepper(self, waypoints: np.ndarray | None) -> Stepper:
        kw = dict(self._flight)
        if waypoints is not None:
            kw["waypoints"] = waypoints
        s = Stepper(**kw)
        w = s.waypoints
        self._box = (
            (w.min(axis=0) - self.margin).tolist(),
            (w.max(axis=0) + self.margin).tolist(),
        )
        return s

    # -- gymnasium ---------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode: hover at the course's first point.

        ``options`` may hold ``seed`` and ``run``, the disturbance's random streams as
        ``fly`` takes them; by default they are drawn from the reset's seed. A random course
        draws its waypoints from the reset's seed too.
        """
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = [k for k in options if k not in ("seed", "run")]
        if unknown:
            raise TypeError(f"reset() got unexpected options {unknown}; expected 'seed', 'run'")
        stream = int(self.np_random.integers(0, 2**63))
        if self.course == "random":
            self._stepper = self._make_stepper(self._random_waypoints(self.np_random))
        out = self._stepper.reset(options.get("seed", stream), options.get("run", 0))
        self._observation = out["observation"]
        self._done = False
        return out["observation"], self._info(out)

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """One control period with ``action`` held (clipped to the action space)."""
        if self._done:
            raise RuntimeError("the episode is over: call reset() before step()")
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {a.shape}")
        # Python floats from here: numpy's calls on 3 or 4 numbers cost more than the flight
        values = a.tolist()
        if not all(map(math.isfinite, values)):
            raise ValueError(f"action must be finite, got {a!r}")
        clipped = [min(1.0, max(-1.0, x)) for x in values]
        try:
            if self.action_mode == "thrust_rates":
                thrust = min(self.max_thrust, self.hover_thrust * (1.0 + clipped[0]))
                rates = [x * self.max_rate for x in clipped[1:]]
                df = thrust / self.hover_thrust - 1.0
                p, q, r = rates
                effort = df * df + p * p + q * q + r * r
                out = self._stepper.step_rates(thrust, rates)
            else:
                vx, vy, vz = (x * self.max_speed for x in clipped[:3])
                yaw = clipped[3] * math.pi if len(clipped) == 4 else self.yaw
                effort = vx * vx + vy * vy + vz * vz
                out = self._stepper.step(vx, vy, vz, yaw)
        except FlightDivergedError as e:
            self._done = True
            assert self._observation is not None
            info = {"t": self._stepper.time, "termination": f"diverged: {e}"}
            return self._observation.copy(), -self.termination_penalty, True, False, info
        info = self._info(out)
        reward = -self.tracking_weight * info["tracking_error"] - self.effort_weight * effort
        x, y, z = out["position"].tolist()
        lo, hi = self._box
        terminated = False
        if z < self.floor:
            info["termination"] = f"crashed: below the floor at z = {z:.3f} m"
            terminated = True
        elif not (lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1] and lo[2] <= z <= hi[2]):
            info["termination"] = f"left the envelope at ({x:.3f}, {y:.3f}, {z:.3f}) m"
            terminated = True
        if terminated:
            reward -= self.termination_penalty
        truncated = bool(out["last"]) and not terminated
        self._done = terminated or truncated
        self._observation = out["observation"]
        return out["observation"], float(reward), terminated, truncated, info

    @staticmethod
    def _info(out: dict[str, Any]) -> dict[str, Any]:
        p, r = out["position"], out["reference"]
        return {
            "t": out["t"],
            "position": p,
            "velocity": out["velocity"],
            "reference": r,
            "tracking_error": _distance(r.tolist(), p.tolist()),
        }

    def flight_log(self) -> dict[str, np.ndarray]:
        """The episode so far in ``fly``'s columns (``t``, ``position``, ..., sampled at the
        start of every step)."""
        return self._stepper.log()

    @property
    def duration(self) -> float:
        """Length of an episode [s]."""
        return self._stepper.duration


class Y6VectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` Y6 environments stepped in one call into the core (:class:`Steppers`):
    ``gymnasium.make_vec("it2fpid/Y6-v0", num_envs=n, vectorization_mode="vector_entry_point")``.

    The options are :class:`Y6Env`'s (``course="random"`` excepted: its courses differ from
    one vehicle to the next, which ``vectorization_mode="sync"`` flies). Environment ``i``
    reset with seed ``s + i`` is the :class:`Y6Env` reset with that seed: the same
    observations, rewards, flags and infos bit for bit for the same actions (tested).
    Autoreset: gymnasium's next-step mode (the step after an episode ends resets that
    environment and returns its first observation, with reward 0). ``infos`` hold arrays
    (``t``, ``position``, ``velocity``, ``reference``, ``tracking_error``) and, with a mask
    ``_termination``, the reasons of episodes that ended early.
    """

    metadata: dict[str, Any] = {
        "render_modes": [],
        "autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP,
    }

    def __init__(self, num_envs: int = 1, **options: Any) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            raise TypeError(f"num_envs must be an int, got {num_envs!r}")
        if num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs!r}")
        if options.get("course") == "random":
            raise ValueError(
                "course='random' is not supported by Y6VectorEnv (one course per vehicle): "
                "use gymnasium.make_vec(..., vectorization_mode='sync')"
            )
        # one environment checks the options and holds the settings every vehicle shares
        self._template = Y6Env(**options)
        self.num_envs = int(num_envs)
        self.render_mode = None
        self._steppers = Steppers(self.num_envs, **self._template._flight)
        self.single_action_space = self._template.action_space
        self.single_observation_space = self._template.observation_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._ended = np.zeros(self.num_envs, dtype=bool)
        self._observations = np.zeros((self.num_envs, 21))
        lo, hi = self._template._box
        self._lo, self._hi = np.array(lo), np.array(hi)

    def _reset_one(self, i: int, options: dict[str, Any]) -> None:
        rng = self._rngs[i]
        if rng is None:
            rng, _ = seeding.np_random(None)
            self._rngs[i] = rng
        stream = int(rng.integers(0, 2**63))
        out = self._steppers.reset(i, options.get("seed", stream), options.get("run", 0))
        self._observations[i] = out["observation"]
        self._ended[i] = False

    def reset(
        self,
        *,
        seed: int | list[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every environment; ``seed`` an int (environment ``i`` gets ``seed + i``), a
        list of one seed (or None) per environment, or None. ``options`` as
        :meth:`Y6Env.reset` takes them, for every environment."""
        if seed is None or isinstance(seed, (int, np.integer)):
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must have {self.num_envs} entries, got {len(seeds)}")
        options = dict(options or {})
        unknown = [k for k in options if k not in ("seed", "run")]
        if unknown:
            raise TypeError(f"reset() got unexpected options {unknown}; expected 'seed', 'run'")
        for i, s in enumerate(seeds):
            if s is not None:
                self._rngs[i], _ = seeding.np_random(s)
            self._reset_one(i, options)
        out = self._steppers.step(np.zeros((self.num_envs, 4)), [False] * self.num_envs)
        return out["observation"], self._infos(out)

    def _infos(self, out: dict[str, Any]) -> dict[str, Any]:
        d = out["reference"] - out["position"]
        error = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
        infos: dict[str, Any] = {
            "t": out["t"],
            "position": out["position"],
            "velocity": out["velocity"],
            "reference": out["reference"],
            "tracking_error": error,
        }
        every = np.ones(self.num_envs, dtype=bool)
        for key in list(infos):
            infos["_" + key] = every
        return infos

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One control period of every environment (an environment whose episode ended at
        the last step is reset instead)."""
        t = self._template
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got {a!r}")
        clipped = np.clip(a, -1.0, 1.0)
        if t.action_mode == "thrust_rates":
            # Y6Env's operations, in its order, on arrays: the same floats
            thrust = np.minimum(t.max_thrust, t.hover_thrust * (1.0 + clipped[:, 0]))
            rates = clipped[:, 1:] * t.max_rate
            df = thrust / t.hover_thrust - 1.0
            p, q, r = rates[:, 0], rates[:, 1], rates[:, 2]
            effort = df * df + p * p + q * q + r * r
            commands = np.column_stack([thrust, rates])
        else:
            v = clipped[:, :3] * t.max_speed
            if t.action_mode == "velocity_yaw":
                yaw = clipped[:, 3] * math.pi
            else:
                yaw = np.full(self.num_envs, t.yaw)
            effort = v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2]
            commands = np.column_stack([v, yaw])
        restarted = self._ended.copy()
        for i in np.flatnonzero(restarted):
            self._reset_one(int(i), {})
        active = ~restarted
        if t.action_mode == "thrust_rates":
            out = self._steppers.step_rates(commands, active.tolist())
        else:
            out = self._steppers.step(commands, active.tolist())
        infos = self._infos(out)
        rewards = -t.tracking_weight * infos["tracking_error"] - t.effort_weight * effort
        p = out["position"]
        crashed = p[:, 2] < t.floor
        left = np.any((p < self._lo) | (p > self._hi), axis=1) & ~crashed
        diverged = np.array([e is not None for e in out["error"]])
        terminated = (crashed | left | diverged) & active
        truncated = np.asarray(out["last"]) & active & ~terminated
        rewards = np.where(terminated, rewards - t.termination_penalty, rewards)
        rewards = np.where(diverged, -t.termination_penalty, rewards)
        rewards = np.where(active, rewards, 0.0)
        observations = out["observation"]
        # a diverged vehicle reports its last good observation, as Y6Env does
        observations[diverged] = self._observations[diverged]
        self._observations = observations.copy()
        if np.any(terminated):
            reasons = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(terminated):
                x, y, z = p[i].tolist()
                if diverged[i]:
                    reasons[i] = f"diverged: {out['error'][i]}"
                elif crashed[i]:
                    reasons[i] = f"crashed: below the floor at z = {z:.3f} m"
                else:
                    reasons[i] = f"left the envelope at ({x:.3f}, {y:.3f}, {z:.3f}) m"
            infos["termination"] = reasons
            infos["_termination"] = terminated.copy()
        self._ended = terminated | truncated
        return observations, rewards, terminated, truncated, infos


class _AxesPolicy:
    """Three single-axis controllers (x, y, z) on the observation: ``e`` the position error,
    ``de`` the reference velocity minus the measured one, as the position controller of
    ``fly`` feeds them (eq. 21)."""

    def __init__(self, axes: list[Any], control_dt: float, max_speed: float, yaw: float | None):
        self._axes = axes
        self.control_dt = _real("control_dt", control_dt, positive=True)
        self.max_speed = _real("max_speed", max_speed, positive=True)
        self.yaw = None if yaw is None else _real("yaw", yaw)

    def reset(self) -> None:
        """Clear the controllers' memory (call at every reset of the environment)."""
        for a in self._axes:
            a.reset()

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        """The normalised action: the velocity command over ``max_speed`` (and the yaw over pi
        when ``yaw`` is given)."""
        o = np.asarray(observation, dtype=np.float64)
        e = o[0:3].tolist()
        de = (o[18:21] - o[3:6]).tolist()
        dt = self.control_dt
        v = [a.step(e[i], de[i], dt) / self.max_speed for i, a in enumerate(self._axes)]
        if self.yaw is not None:
            v.append(self.yaw / math.pi)
        return np.array(v, dtype=np.float64)


class FuzzyPIDPolicy(_AxesPolicy):
    """The DI-IT2-FPID position controller of :func:`it2fpid.fly` (three :class:`FuzzyPID`
    axes) as a policy of :class:`Y6Env`: the paper's map of FOU ``(alpha1, alpha2)``, or the
    map of any two-input, one-output ``system`` (an :class:`it2fpid.fls.TSK` or
    :class:`it2fpid.fls.Mamdani`, without the alphas), as ``fly(system=...)`` flies it.

    ``kp``, ``kd``, ``ka``, ``kb`` default to the ``"calibrated"`` preset's, whose course the
    environment flies by default;
    ``integral_limit`` and ``derivative_filter`` as :class:`FuzzyPID` takes them.
    ``control_dt`` and ``max_speed`` must be the environment's; ``yaw`` (radians) for an
    environment of ``action="velocity_yaw"``.
    """

    def __init__(
        self,
        alpha1: float | None = None,
        alpha2: float | None = None,
        *,
        system: Any = None,
        kp: float | None = None,
        kd: float | None = None,
        ka: float | None = None,
        kb: float | None = None,
        integral_limit: float | None = None,
        derivative_filter: float | None = None,
        control_dt: float = 0.01,
        max_speed: float = 4.0,
        yaw: float | None = None,
    ) -> None:
        p = PRESETS["calibrated"]
        gains = [
            p[k] if g is None else g for k, g in zip(("kp", "kd", "ka", "kb"), (kp, kd, ka, kb))
        ]
        axes = [
            FuzzyPID(
                alpha1,
                alpha2,
                *gains,
                integral_limit=integral_limit,
                derivative_filter=derivative_filter,
                system=system,
            )
            for _ in range(3)
        ]
        super().__init__(axes, control_dt, max_speed, yaw)


class PIDPolicy(_AxesPolicy):
    """The PID baseline of ``fly(controller="pid")`` (three :class:`PID` axes) as a policy of
    :class:`Y6Env`; the keywords as :class:`FuzzyPIDPolicy`'s."""

    def __init__(
        self,
        kp: float,
        ki: float,
        kd: float,
        *,
        integral_limit: float | None = None,
        derivative_filter: float | None = None,
        control_dt: float = 0.01,
        max_speed: float = 4.0,
        yaw: float | None = None,
    ) -> None:
        axes = [
            PID(kp, ki, kd, integral_limit=integral_limit, derivative_filter=derivative_filter)
            for _ in range(3)
        ]
        super().__init__(axes, control_dt, max_speed, yaw)


if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="it2fpid.gym:Y6Env",
        vector_entry_point="it2fpid.gym:Y6VectorEnv",
    )
