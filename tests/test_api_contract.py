"""The public API's contract, checked over every public name (python-control's kwargs_test
style): the stubs match the built module (mypy.stubtest), unknown keywords are TypeErrors,
bad values are ValueErrors that name the parameter, and every class pickles and deep-copies
with its full state and continues bit-identically."""

from __future__ import annotations

import copy
import pathlib
import pickle
import subprocess
import sys

import numpy as np
import pytest

import it2fpid
from it2fpid import _core

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_stubs_match_the_built_module_by_stubtest():
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy.stubtest",
            "it2fpid._core",
            "--ignore-missing-stub",
            "--allowlist",
            "python/it2fpid/stubtest_allowlist.txt",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stdout + out.stderr


def test_all_exports_every_public_name_of_the_core():
    public = {n for n in dir(_core) if not n.startswith("_")} | {"__version__"}
    assert public <= set(it2fpid.__all__), public - set(it2fpid.__all__)


# one call per public callable that takes arbitrary keywords (or keyword-only options),
# each with an unknown keyword added: all must raise TypeError naming it
UNKNOWN_KEYWORD_CALLS = {
    "fly": lambda **kw: it2fpid.fly(0.5, 0.5, **kw),
    "reproduce": lambda **kw: it2fpid.reproduce(**kw),
    "sweep": lambda **kw: it2fpid.sweep(kp=[1.0], **kw),
    "simulate": lambda **kw: it2fpid.simulate([0, 0, 0], 0.1, **kw),
    "Tricopter": lambda **kw: it2fpid.Tricopter(**kw),
    "Tricopter.reset": lambda **kw: it2fpid.Tricopter().reset(**kw),
    "VelocityController": lambda **kw: it2fpid.VelocityController(**kw),
    "FuzzyPID": lambda **kw: it2fpid.FuzzyPID(0.5, 0.5, 1, 1, 1, 1, **kw),
    "PID": lambda **kw: it2fpid.PID(1, 0, 0, **kw),
    "FuzzySystem": lambda **kw: it2fpid.FuzzySystem(**kw),
    "Waypoint": lambda **kw: it2fpid.Waypoint([0, 0, 0], **kw),
    "VelocitySteps": lambda **kw: it2fpid.VelocitySteps([0.0], [[0, 0, 0]], **kw),
    "fuzzy_map": lambda **kw: it2fpid.fuzzy_map(0.1, 0.2, 0.5, 0.5, **kw),
    "karnik_mendel": lambda **kw: it2fpid.karnik_mendel([0.1], [0.2], [0.0], **kw),
}


@pytest.mark.parametrize("name", sorted(UNKNOWN_KEYWORD_CALLS))
def test_unknown_keyword_is_a_type_error_naming_it(name):
    with pytest.raises(TypeError, match="unknown_option_xyz"):
        UNKNOWN_KEYWORD_CALLS[name](unknown_option_xyz=1)


# (call, parameter name it must name): a bad *value* is a ValueError naming the parameter
BAD_VALUES = [
    (lambda: it2fpid.fuzzy_map(0.1, 0.2, 0.0, 0.5), "alpha1"),
    (lambda: it2fpid.type_reduce(0.1, 0.2, 0.5, 1.5), "alpha2"),
    (lambda: it2fpid.alpha_product_for_aggressiveness(1.0), "value"),
    (lambda: it2fpid.FuzzySystem(None, 0.5, np.nan), "alpha2"),
    (lambda: it2fpid.FuzzySystem(None, 0.5, 0.5, cores1=[0, 0, 1]), "cores1"),
    (lambda: it2fpid.FuzzyPID(0.5, 0.5, -1, 1, 1, 1), "kp"),
    (lambda: it2fpid.FuzzyPID(0.5, 0.5, 1, 1, 1, 1, integral_limit=-1), "integral_limit"),
    (lambda: it2fpid.FuzzyPID(0.5, 0.5, 1, 1, 1, 1).step(np.nan, 0, 0.01), "e"),
    (lambda: it2fpid.FuzzyPID(0.5, 0.5, 1, 1, 1, 1).step(0, 0, 0), "dt"),
    (lambda: it2fpid.PID(1, -1, 0), "ki"),
    (lambda: it2fpid.Tricopter(mass=-1), "mass"),
    (lambda: it2fpid.Tricopter(thrust_coefficients=[1e-5] * 5), "thrust_coefficients"),
    (lambda: it2fpid.VelocityController(max_tilt=2.0), "max_tilt"),
    (lambda: it2fpid.Waypoint([0, 0, 0], gain=0), "gain"),
    (lambda: it2fpid.simulate([0, 0, 0], -1.0), "duration"),
    (lambda: it2fpid.fly(0.5, 0.5, kp=-1), "kp"),
    (lambda: it2fpid.fly(0.5, 0.5, n_waypoints=0), "n_waypoints"),
    (lambda: it2fpid.fly(0.5, 0.5, n_waypoints=10**9), "n_waypoints"),
    # a bad waypoints= is an error even where n_waypoints= decides the course
    (lambda: it2fpid.fly(0.5, 0.5, waypoints=[[0, 0]], n_waypoints=2), "waypoints"),
    (lambda: it2fpid.fly(0.5, 0.5, controller="lqr"), "controller"),
    (lambda: it2fpid.sweep(kp=[1.0] * 400, kd=[1.0] * 400), "gains"),
    (lambda: it2fpid.set_num_threads(0), "invalid n = 0"),
]


@pytest.mark.parametrize("k", range(len(BAD_VALUES)))
def test_bad_value_is_a_value_error_naming_the_parameter(k):
    call, name = BAD_VALUES[k]
    with pytest.raises(ValueError, match=name):
        call()


WRONG_TYPES = [
    (lambda: it2fpid.FuzzyPID("a", 0.5, 1, 1, 1, 1), "alpha1"),
    (lambda: it2fpid.simulate([0, 0, 0], "1s"), "duration"),
    (lambda: it2fpid.Tricopter(mass="heavy"), "mass"),
    (lambda: it2fpid.fly(0.5, 0.5, reference=3), "reference"),
    (lambda: it2fpid.fly(0.5, 0.5, vehicle=[1, 2]), "vehicle"),
    (lambda: it2fpid.fly(0.5, 0.5, n_waypoints=True), "n_waypoints"),
    (lambda: it2fpid.fly(0.5, 0.5, velocity_gains=(1, 2)), "velocity_gains"),
    (lambda: it2fpid.Tricopter().step("fast", 1e-3), "rotor_speed_commands"),
    (lambda: it2fpid.set_num_threads(2.5), "n must be an int"),
]


@pytest.mark.parametrize("k", range(len(WRONG_TYPES)))
def test_wrong_type_is_a_type_error_naming_the_parameter(k):
    call, name = WRONG_TYPES[k]
    with pytest.raises(TypeError, match=name):
        call()


# --- pickling and copying: full state, bit-identical continuation ------------------------


def _roundtrips(obj):
    return [pickle.loads(pickle.dumps(obj)), copy.deepcopy(obj), copy.copy(obj)]


@pytest.mark.parametrize("cls", ["FuzzyPID", "PID"])
def test_axis_controllers_continue_bit_identically_after_a_round_trip(cls):
    make = {
        "FuzzyPID": lambda: it2fpid.FuzzyPID(
            0.3, 0.7, 1.0, 0.2, 8.0, 1.0, integral_limit=2.0, derivative_filter=0.05
        ),
        "PID": lambda: it2fpid.PID(1.2, 0.3, 0.1, integral_limit=2.0, derivative_filter=0.05),
    }[cls]
    rng = np.random.default_rng(3)
    a = make()
    for e, de in rng.normal(size=(40, 2)):
        a.step(e, de, 0.01)
    copies = _roundtrips(a)
    for b in copies:
        assert (b.integral, b.rate) == (a.integral, a.rate)
        assert repr(b) == repr(a)
    # the reference is the original itself, stepped after the copies were taken
    inputs = rng.normal(size=(40, 2))
    expected = [a.step(e, de, 0.01) for e, de in inputs]
    for b in copies:
        assert [b.step(e, de, 0.01) for e, de in inputs] == expected


def test_axis_controller_state_is_readable_and_writable():
    a = it2fpid.FuzzyPID(0.5, 0.5, 1, 0.2, 8, 1, derivative_filter=0.05)
    assert (a.integral, a.rate) == (0.0, None)
    a.integral, a.rate = 0.25, -0.5
    b = it2fpid.FuzzyPID(0.5, 0.5, 1, 0.2, 8, 1, derivative_filter=0.05)
    b.__setstate__((0.25, -0.5))
    assert a.step(0.1, 0.2, 0.01) == b.step(0.1, 0.2, 0.01)
    with pytest.raises(ValueError, match="integral"):
        a.integral = float("nan")
    with pytest.raises(ValueError, match="rate"):
        a.rate = float("inf")


def test_tricopter_continues_bit_identically_after_a_round_trip():
    t = it2fpid.Tricopter(mass=1.7)
    w = t.hover_rotor_speeds() * 1.01
    for _ in range(50):
        t.step(w, 1e-3)
    copies = _roundtrips(t)
    for _ in range(50):  # the reference is the original itself, stepped after the copies
        t.step(w, 1e-3)
    for u in copies:
        assert u.params["mass"] == 1.7
        for _ in range(50):
            u.step(w, 1e-3)
        assert u.time == t.time
        for k, x in t.state.items():
            np.testing.assert_array_equal(u.state[k], x)


def test_stateless_classes_round_trip():
    system = it2fpid.FuzzySystem(
        [[-1, -0.5, 0, 0.5], [0, 0.2, 0.4, 1.0]], 0.4, 0.8, cores1=[-1, -0.2, 0.3, 1]
    )
    s = np.linspace(-1, 1, 7)
    for other in _roundtrips(system):
        np.testing.assert_array_equal(other.evaluate(s, s[::-1]), system.evaluate(s, s[::-1]))
    ctl = it2fpid.VelocityController(vehicle={"mass": 2.0}, k_v=[1.0, 2.0, 3.0])
    for other in _roundtrips(ctl):
        np.testing.assert_array_equal(other.command({}, [1, 0, 0]), ctl.command({}, [1, 0, 0]))
    steps = it2fpid.VelocitySteps([0.0, 1.0], [[1, 0, 0], [0, 1, 0]], [0.0, 0.5])
    wp = it2fpid.Waypoint([1, 2, 3], gain=0.5, max_speed=1.5, yaw=0.1)
    for src in (steps, wp):
        ref = it2fpid.simulate(src, 1.5)
        for other in _roundtrips(src):
            np.testing.assert_array_equal(it2fpid.simulate(other, 1.5)["position"], ref["position"])


def test_flight_diverged_error_pickles_and_reports_module_it2fpid():
    assert it2fpid.FlightDivergedError.__module__ == "it2fpid"
    with pytest.raises(it2fpid.FlightDivergedError) as e:
        it2fpid.simulate([600.0, 0, 0], 5.0, initial_state={"velocity": [499.9, 0, 0]})
    again = pickle.loads(pickle.dumps(e.value))
    assert type(again) is it2fpid.FlightDivergedError and str(again) == str(e.value)


# --- python-control: the FuzzyPID as an nlsys block ---------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("filtered", [False, True])
def test_control_system_response_equals_stepping_the_controller(filtered):
    control = pytest.importorskip("control")
    kw = {"integral_limit": 0.5, "derivative_filter": 0.03} if filtered else {}
    fpid = it2fpid.FuzzyPID(0.4, 0.6, 1.0, 0.2, 8.0, 1.0, **kw)
    dt, n = 0.01, 300
    sys_ = it2fpid.control_system(fpid, dt)
    assert isinstance(sys_, control.NonlinearIOSystem) and sys_.dt == dt
    t = np.arange(n) * dt
    u = np.vstack([np.sin(3 * t) * 1.5, np.cos(2 * t)])
    resp = control.input_output_response(sys_, t, u, X0=it2fpid.state_vector(fpid))
    direct = [fpid.step(e, de, dt) for e, de in u.T]
    np.testing.assert_array_equal(np.ravel(resp.outputs), direct)
