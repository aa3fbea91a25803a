"""Python-side tests of the Y6 model, the geometric velocity controller and `simulate`."""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest

from it2fpid._core import (
    FlightDivergedError,
    Tricopter,
    VelocityController,
    VelocitySteps,
    Waypoint,
    simulate,
)

G = 9.81
HOVER_W = math.sqrt(1.5 * G / (3 * 1.7 * 8.54858e-6))  # equal speeds, see Y6Params docs


def test_defaults_and_thrust_to_weight():
    t = Tricopter()
    p = t.params
    assert p["mass"] == 1.5
    np.testing.assert_allclose(np.diag(p["inertia"]), [0.0347563, 0.0458929, 0.0977])
    assert p["rotor_positions"].shape == (6, 3)
    np.testing.assert_array_equal(p["rotor_directions"], [1, -1, 1, -1, 1, -1])
    np.testing.assert_allclose(p["thrust_coefficients"][1::2], 0.7 * 8.54858e-6)
    assert t.thrust_to_weight == pytest.approx(3 * 1.7 * 8.54858e-6 * 838**2 / (1.5 * G))
    assert t.thrust_to_weight > 2.0
    np.testing.assert_allclose(t.hover_rotor_speeds(), HOVER_W, rtol=1e-12)


def test_params_round_trip_and_partial_override():
    t = Tricopter(mass=2.0, motor_time_constant=0.02)
    p = t.params
    assert p["mass"] == 2.0
    assert p["motor_time_constant_up"] == p["motor_time_constant_down"] == 0.02
    t2 = Tricopter(**p)
    for k, v in p.items():
        np.testing.assert_array_equal(t2.params[k], v)


def test_state_dict_shapes():
    s = Tricopter().state
    assert set(s) == {"position", "velocity", "rotation", "angular_velocity", "rotor_speeds"}
    assert s["rotation"].shape == (3, 3)
    assert s["rotor_speeds"].shape == (6,)
    np.testing.assert_array_equal(s["rotation"], np.eye(3))


def test_hover_holds_position():
    t = Tricopter()
    t.reset(position=[1.0, 2.0, 3.0])
    w = t.hover_rotor_speeds()
    for _ in range(10_000):
        t.step(w, 1e-3)
    assert t.time == pytest.approx(10.0)
    assert np.linalg.norm(t.state["position"] - [1, 2, 3]) < 1e-9


def test_free_fall_matches_parabola():
    t = Tricopter()
    t.reset(position=[0, 0, 50.0], velocity=[1.0, 0, 2.0], rotor_speeds=np.zeros(6))
    for _ in range(2000):
        t.step(np.zeros(6), 1e-3)
    tt = 2.0
    np.testing.assert_allclose(
        t.state["position"], [tt, 0.0, 50 + 2 * tt - 0.5 * G * tt**2], atol=1e-11
    )


def test_allocation_round_trip_and_matrix():
    t = Tricopter()
    a = t.allocation_matrix
    assert a.shape == (4, 6)
    u = np.array([15.0, 0.2, -0.1, 0.03])
    w = t.allocate(u)
    np.testing.assert_allclose(t.wrench(w), u, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(a @ w**2, u, rtol=1e-12, atol=1e-13)


def test_yaw_sign_convention():
    # Upper rotors spin CCW seen from above (direction +1): speeding them up yaws the
    # airframe clockwise (negative body-z rate).
    t = Tricopter()
    w = t.hover_rotor_speeds()
    w[0::2] += 20.0
    t.reset(rotor_speeds=w)
    for _ in range(100):
        t.step(w, 1e-3)
    assert t.state["angular_velocity"][2] < 0


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"mass": -1.0}, "mass"),
        ({"mass": float("nan")}, "mass"),
        ({"inertia": [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]}, "symmetric"),
        ({"inertia": np.diag([0.03, -0.04, 0.1])}, "positive definite"),
        ({"inertia": np.eye(2)}, "inertia"),
        ({"rotor_positions": np.zeros((4, 3))}, "rotor_positions"),
        ({"rotor_positions": np.zeros((6, 3))}, "rotor_positions"),
        ({"rotor_directions": [1, 1, 1, 1, 1, 0]}, "rotor_directions[5]"),
        ({"thrust_coefficients": [1e-5] * 5}, "thrust_coefficients"),
        ({"max_rotor_speed": -3.0}, "max_rotor_speed"),
        ({"motor_time_constant": 0.0}, "motor_time_constant"),
        ({"gravity": float("inf")}, "gravity"),
    ],
)
def test_bad_vehicle_parameters_raise_value_error(kwargs, needle):
    with pytest.raises(ValueError, match=None) as e:
        Tricopter(**kwargs)
    assert needle in str(e.value)


@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan"), float("inf")])
def test_bad_dt(dt):
    t = Tricopter()
    with pytest.raises(ValueError, match="dt"):
        t.step(t.hover_rotor_speeds(), dt)


def test_bad_commands_and_reset():
    t = Tricopter()
    w = t.hover_rotor_speeds()
    w[2] = np.nan
    with pytest.raises(ValueError, match="rotor_speed_commands"):
        t.step(w, 1e-3)
    with pytest.raises(ValueError, match="rotor_speed_commands"):
        t.step(np.zeros(4), 1e-3)
    with pytest.raises(ValueError, match="rotation"):
        t.reset(rotation=2 * np.eye(3))
    with pytest.raises(ValueError, match="rotor_speeds"):
        t.reset(rotor_speeds=np.full(6, 1000.0))
    with pytest.raises(ValueError, match="position"):
        t.reset(position=[0, np.inf, 0])


def test_step_divergence_raises_and_keeps_state():
    t = Tricopter()
    before = t.state
    with pytest.raises(FlightDivergedError, match=r"t = 1000"):
        t.step(np.full(6, 838.0), 1000.0)
    assert issubclass(FlightDivergedError, ValueError)
    np.testing.assert_array_equal(t.state["position"], before["position"])


def test_controller_at_hover_commands_hover_speeds():
    c = VelocityController()
    w = c.command(Tricopter().state, [0, 0, 0])
    assert w.shape == (6,)
    np.testing.assert_allclose(w, HOVER_W, rtol=1e-12)
    heavy = VelocityController(vehicle=Tricopter(mass=2.0))
    assert np.all(heavy.command({}, [0, 0, 0]) > w)
    assert VelocityController(vehicle={"mass": 2.0}).params["mass"] == 2.0


def test_controller_gains():
    c = VelocityController(k_v=3.0, k_r=[1, 2, 3], max_tilt=0.3)
    g = c.gains
    np.testing.assert_array_equal(g["k_v"], [3, 3, 3])
    np.testing.assert_array_equal(g["k_r"], [1, 2, 3])
    assert g["max_tilt"] == 0.3
    for bad, needle in [({"k_v": -1.0}, "k_v"), ({"max_tilt": 2.0}, "max_tilt")]:
        with pytest.raises(ValueError) as e:
            VelocityController(**bad)
        assert needle in str(e.value)
    with pytest.raises(TypeError, match="kv"):  # an unknown keyword: Python's convention
        VelocityController(kv=1)
    with pytest.raises(ValueError, match="desired_velocity"):
        c.command({}, [np.nan, 0, 0])
    with pytest.raises(TypeError, match="pos"):
        c.command({"pos": [0, 0, 0]}, [0, 0, 0])


def _check_log(log, n):
    shapes = {
        "t": (n,),
        "position": (n, 3),
        "velocity": (n, 3),
        "rotation": (n, 3, 3),
        "angular_velocity": (n, 3),
        "rotor_speeds": (n, 6),
        "rotor_commands": (n, 6),
        "desired_velocity": (n, 3),
        "desired_yaw": (n,),
    }
    for k, s in shapes.items():
        assert log[k].shape == s, k
        assert np.all(np.isfinite(log[k])), k


@pytest.mark.parametrize("axis", range(3))
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_velocity_step_tracking(axis, sign):
    vd = np.zeros(3)
    vd[axis] = sign
    log = simulate(VelocitySteps([0.5], [vd]), 6.0)
    _check_log(log, 601)
    along = log["velocity"] @ vd
    assert along.max() < 1.02  # no overshoot beyond 2 %
    assert np.all(np.abs(along[log["t"] >= 4.5] - 1.0) < 0.01)
    np.testing.assert_allclose(log["desired_velocity"][-1], vd)


def test_constant_velocity_array_like_and_callables():
    log = simulate([1.0, 0.0, 0.0], 5.0)
    assert abs(log["velocity"][-1, 0] - 1.0) < 1e-2

    calls = []

    def f(t, state):
        calls.append(t)
        assert set(state) >= {"position", "velocity"}
        return np.array([0.0, 0.5, 0.0])

    log = simulate(f, 5.0)
    assert len(calls) == 501
    assert abs(log["velocity"][-1, 1] - 0.5) < 1e-2

    log = simulate(lambda t, s: ([0.0, 0.0, 0.0], 0.5), 6.0)
    r = log["rotation"][-1]
    assert math.atan2(r[1, 0], r[0, 0]) == pytest.approx(0.5, abs=1e-3)
    np.testing.assert_array_equal(log["desired_yaw"][-1], 0.5)


def test_hover_from_tilted_start():
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    roll30 = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    log = simulate([0, 0, 0], 5.0, initial_state={"rotation": roll30})
    assert log["rotation"][-1, 2, 2] > math.cos(math.radians(0.01))
    assert np.linalg.norm(log["velocity"][-1]) < 1e-3


def test_waypoint_and_rates():
    log = simulate(Waypoint([1.0, -1.0, 2.0]), 12.0, log_dt=0.1)
    _check_log(log, 121)
    np.testing.assert_allclose(log["position"][-1], [1, -1, 2], atol=1e-3)
    log = simulate([0, 0, 0], 1.0, physics_dt=0.002, control_dt=0.02, log_dt=0.002)
    _check_log(log, 501)
    np.testing.assert_allclose(np.diff(log["t"]), 0.002)


def test_simulate_gains_and_vehicle_kwargs():
    slow = simulate(VelocitySteps([0.0], [[1.0, 0, 0]]), 1.0, gains={"k_v": 0.5})
    fast = simulate(VelocitySteps([0.0], [[1.0, 0, 0]]), 1.0, gains={"k_v": 4.0})
    assert slow["velocity"][-1, 0] < fast["velocity"][-1, 0]
    vc = VelocityController(k_v=4.0)
    same = simulate(VelocitySteps([0.0], [[1.0, 0, 0]]), 1.0, gains=vc)
    np.testing.assert_array_equal(same["velocity"], fast["velocity"])
    heavy = simulate([0, 0, 0], 1.0, vehicle={"mass": 2.0})
    assert np.all(heavy["rotor_speeds"][-1] > HOVER_W)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"physics_dt": 0.0}, "physics_dt"),
        ({"physics_dt": float("nan")}, "physics_dt"),
        ({"physics_dt": -0.001}, "physics_dt"),
        ({"control_dt": 0.0105}, "control_dt"),
        ({"log_dt": 0.0}, "log_dt"),
        ({"initial_state": {"velocity": [0, 0]}}, "velocity"),
        ({"initial_state": {"rotation": np.ones((3, 3))}}, "rotation"),
        ({"vehicle": {"mass": 0.0}}, "mass"),
        ({"gains": {"k_omega": [1, 2]}}, "k_omega"),
    ],
)
def test_simulate_bad_input(kwargs, needle):
    with pytest.raises(ValueError) as e:
        simulate([0, 0, 0], 1.0, **kwargs)
    assert needle in str(e.value)


def test_simulate_bad_controller_and_duration():
    with pytest.raises(ValueError, match="controller"):
        simulate([0, 0], 1.0)
    with pytest.raises(ValueError, match="controller"):
        simulate([0, np.nan, 0], 1.0)
    with pytest.raises(ValueError, match="duration"):
        simulate([0, 0, 0], -1.0)
    with pytest.raises(ValueError, match="duration"):
        simulate([0, 0, 0], 1e9)
    with pytest.raises(ValueError, match="duration"):
        simulate([0, 0, 0], float("nan"))
    with pytest.raises(ValueError, match="controller return value at t = 0.5"):
        simulate(lambda t, s: [np.nan, 0, 0] if t >= 0.5 else [0, 0, 0], 1.0)
    with pytest.raises(ValueError, match="velocities"):
        VelocitySteps([0.0, 1.0], [[0, 0, 0]])
    with pytest.raises(ValueError, match="times"):
        VelocitySteps([1.0, 0.0], [[0, 0, 0], [0, 0, 0]])


def test_callable_exception_propagates():
    class Boom(RuntimeError):
        pass

    def f(t, s):
        if t > 0.2:
            raise Boom("stop")
        return [0, 0, 0]

    with pytest.raises(Boom, match="stop"):
        simulate(f, 1.0)


def test_divergence_names_time_and_state():
    with pytest.raises(FlightDivergedError) as e:
        simulate([600.0, 0, 0], 5.0, initial_state={"velocity": [499.9, 0, 0]})
    msg = str(e.value)
    assert "t = " in msg and "velocity" in msg and "position" in msg


@pytest.mark.slow
def test_builtin_sources_release_the_gil():
    # Time a long built-in flight, then run it in a thread while the main thread keeps
    # ticking: with the GIL released the main thread never stalls for the whole flight.
    t0 = time.perf_counter()
    simulate([0, 0, 0], 600.0)
    wall = time.perf_counter() - t0
    th = threading.Thread(target=simulate, args=([0, 0, 0], 600.0))
    last = time.perf_counter()
    worst = 0.0
    th.start()
    while th.is_alive():
        now = time.perf_counter()
        worst = max(worst, now - last)
        last = now
    assert worst < 0.5 * wall, (worst, wall)


def test_reentrant_use_of_a_busy_tricopter_raises_value_error_not_panic():
    # Tricopter.step holds the vehicle mutably while it converts dt; a __float__ that uses
    # the same vehicle must not reach a Rust panic ("Already mutably borrowed").
    tri = Tricopter()
    w = tri.hover_rotor_speeds()
    errors = []

    class Reentrant:
        def __float__(self):
            for use in (
                lambda: VelocityController(vehicle=tri),
                lambda: simulate([0, 0, 0], 0.01, vehicle=tri),
            ):
                try:
                    use()
                except ValueError as e:
                    errors.append(str(e))
            return 1e-3

    tri.step(w, Reentrant())
    assert len(errors) == 2
    assert all("vehicle" in e and "in use" in e for e in errors), errors
    assert tri.time == pytest.approx(1e-3)

    class Raising:
        def __float__(self):
            VelocityController(vehicle=tri)  # raises ValueError, surfaces as bad dt
            return 1e-3

    with pytest.raises(ValueError, match="dt"):
        tri.step(w, Raising())
    VelocityController(vehicle=tri)  # usable again once the call returned
    tri.step(w, 1e-3)


@pytest.mark.parametrize("name", ["physics_dt", "control_dt", "attitude_dt", "log_dt"])
def test_simulate_non_numeric_rates_name_the_parameter(name):
    # a wrong type is a TypeError naming the argument (Python's convention)
    with pytest.raises(TypeError, match=f"'{name}'"):
        simulate([0, 0, 0], 1.0, **{name: "fast"})


def test_non_numeric_scalars_name_the_parameter():
    with pytest.raises(TypeError, match="'duration'"):
        simulate([0, 0, 0], "1s")
    with pytest.raises(TypeError, match="'desired_yaw'"):
        VelocityController().command({}, [0, 0, 0], "north")
    for name in ("gain", "max_speed", "yaw"):
        with pytest.raises(TypeError, match=f"'{name}'"):
            Waypoint([0, 0, 0], **{name: [1.0]})
    # None (and numpy scalars / ints) keep working
    log = simulate([0, 0, 0], np.float64(0.1), physics_dt=None, control_dt=1 / 100)
    assert log["t"][-1] == pytest.approx(0.1)
    w = VelocityController().command({}, [0, 0, 0], None)
    np.testing.assert_allclose(w, HOVER_W, rtol=1e-9)
    Waypoint([0, 0, 0], gain=2, max_speed=np.float32(1.5), yaw=None)


def test_recovers_from_inverted_start_and_tracks_a_180_deg_yaw():
    # see rust/sim/tests.rs recovers_from_inverted_start / yaw_command_of_pi_is_tracked
    log = simulate([0, 0, 0], 6.0, initial_state={"rotation": np.diag([1.0, -1.0, -1.0])})
    assert log["rotation"][-1, 2, 2] > math.cos(math.radians(0.01))
    assert -6.0 < log["position"][:, 2].min() < -0.5 * G * 0.2**2
    log = simulate(lambda t, s: ([0.0, 0.0, 0.0], math.pi), 6.0)
    r = log["rotation"][-1]
    assert abs(abs(math.atan2(r[1, 0], r[0, 0])) - math.pi) < 1e-2


@pytest.mark.parametrize("cls", ["Tricopter", "VelocityController", "FuzzyPID", "PID"])
def test_the_examples_of_the_vehicle_and_controller_docstrings_run(cls):
    import doctest

    import it2fpid

    obj = getattr(it2fpid, cls)
    tests = doctest.DocTestFinder(exclude_empty=True).find(obj, cls, module=False, globs={})
    names = {t.name.rsplit(".", 1)[-1] for t in tests if t.examples}
    assert cls in names and "step" in names or cls == "VelocityController", names
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for t in tests:
        runner.run(t)
    assert runner.failures == 0 and runner.tries > 0, (runner.failures, runner.tries)


def test_the_signatures_list_every_key_the_tables_accept():
    import inspect

    def keywords(f):
        ps = inspect.signature(f).parameters.values()
        return [p.name for p in ps if p.kind is p.KEYWORD_ONLY]

    t = Tricopter()
    expected = list(t.params)
    expected.insert(expected.index("motor_time_constant_up"), "motor_time_constant")
    assert keywords(Tricopter) == expected
    assert keywords(Tricopter.reset) == list(t.state)
    assert keywords(VelocityController) == list(VelocityController().gains)
    assert list(inspect.signature(VelocityController).parameters)[0] == "vehicle"


def test_the_examples_of_the_python_control_bridge_run():
    import doctest

    pytest.importorskip("control")
    import it2fpid.interop

    result = doctest.testmod(it2fpid.interop)
    assert result.failed == 0 and result.attempted >= 4, result
