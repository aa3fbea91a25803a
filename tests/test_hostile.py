"""Hostile input: what a careless or malicious caller can throw at the package, one test per
class of abuse (sizes, hangs, Ctrl-C, extremes, blame, re-entrance, the command line).
Anything that could abort the interpreter runs in a subprocess."""

from __future__ import annotations

import math
import os
import pickle
import signal
import subprocess
import sys
import threading
import time
from fractions import Fraction

import numpy as np
import pytest

import it2fpid
from it2fpid import cli


def _python(code: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout
    )


# --- sizes: refused before anything is allocated --------------------------------------------


@pytest.mark.parametrize(
    "kwargs",
    [
        {"kp": [1.0] * 1000, "kd": [1.0] * 1000},
        {"kp": [1.0] * 100_000},
        {"kp": [1.0] * 10_000, "kd": [1.0] * 1_000},
    ],
)
def test_huge_sweep_grids_are_refused_at_once(kwargs):
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="gains"):
        it2fpid.sweep(**kwargs)
    assert time.perf_counter() - t0 < 1.0


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"n_waypoints": 10**12}, "n_waypoints"),
        ({"n_waypoints": -3}, "n_waypoints"),
        ({"n_waypoints": 10**30}, "n_waypoints"),
        ({"hover_time": 1e6}, "hover_time"),
        ({"reference": "line", "speed": 1e-300}, "speed"),
    ],
)
def test_courses_too_long_to_log_blame_their_own_parameter(kwargs, name):
    with pytest.raises(ValueError) as e:
        it2fpid.fly(0.5, 0.5, **kwargs)
    msg = str(e.value)
    assert msg.startswith(f"invalid {name} ="), msg
    if name == "n_waypoints":  # the value as given, not a converted one
        assert msg.startswith(f"invalid n_waypoints = {kwargs[name]}:"), msg
    assert "log_dt" not in msg and "duration" not in msg and len(msg) < 250, msg


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS and /proc: Linux")
def test_karnik_mendel_without_memory_for_its_working_copies_is_a_memory_error():
    # the rules (24 bytes each) are gathered, then the sort needs two working copies of them:
    # with the address space capped just above the inputs and the rules, the first copy
    # cannot be had, which must be a MemoryError naming the call, not an abort
    code = """
import resource, numpy as np, it2fpid
n = 2**24
u = np.random.default_rng(0).random(n); l, c = u / 2, u - 0.5
vsz = int(open('/proc/self/statm').read().split()[0]) * resource.getpagesize()
resource.setrlimit(resource.RLIMIT_AS, (vsz + 24 * n + 2**28, resource.RLIM_INFINITY))
try:
    it2fpid.karnik_mendel(l, u, c)
except MemoryError as e:
    print('MemoryError: ' + str(e))
else:
    print('no exception')
"""
    out = _python(code)
    assert out.returncode == 0, out.stderr[-2000:]
    msg = out.stdout.strip()
    assert msg.startswith("MemoryError: karnik_mendel: "), msg
    assert "working copy of 16777216 rules" in msg and "lower" in msg, msg


def test_simulate_duration_beyond_the_log_limit_is_a_value_error():
    with pytest.raises(ValueError, match="duration"):
        it2fpid.simulate([0, 0, 0], 1e8)


# --- Ctrl-C: every long loop answers within 0.5 s ---------------------------------------------

LONG_CALLS = {
    "fly": "it2fpid.fly(0.5, 0.5, reference='step', n_waypoints=9999)",
    "sweep": "it2fpid.sweep(kp=[0.5, 1, 2, 4], kd=[0.1, 0.2, 0.5], ka=[2, 4, 8], kb=[0, 1])",
    "calibrate": "it2fpid.calibrate(budget=2000)",
    "dryden_gusts": "it2fpid.dryden_gusts(3 * 10**7, 0.01, airspeed=5.0, altitude=10.0)",
    "simulate": "it2fpid.simulate([0, 0, 0], 1e5, log_dt=1.0)",
    "montecarlo": "it2fpid.montecarlo(None, 1000, wind='light', noise='consumer')",
    "tune": "it2fpid.tune('PS-1', budget=5000)",
    "callable": "it2fpid.simulate(lambda t, s: [0, 0, 0], 1e5, log_dt=1.0)",
    # 2**25 rules: seconds of gathering, validation, copy, sort and walks, each polled (and no
    # panic: rust-numpy's lazy C-API load once panicked on a Ctrl-C here)
    "karnik_mendel": (
        "import numpy as np; u = np.random.default_rng(0).random(2**25); l, c = u / 2, u - 0.5",
        "it2fpid.karnik_mendel(l, u, c)",
    ),
    "karnik_mendel, strided": (
        "import numpy as np; u = np.random.default_rng(0).random(2**26)[::2]; "
        "l, c = u / 2, u - 0.5",
        "it2fpid.karnik_mendel(l, u, c)",
    ),
    "callable, 1000 s between calls": (
        "it2fpid.simulate(lambda t, s: [0, 0, 0], 1e5, control_dt=1000.0, log_dt=1000.0)"
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(LONG_CALLS))
def test_ctrl_c_stops_a_long_call_within_half_a_second(name):
    call = LONG_CALLS[name]
    setup, call = call if isinstance(call, tuple) else ("pass", call)
    p = subprocess.Popen(
        [sys.executable, "-c", f"import it2fpid; {setup}; print('ready', flush=True); {call}"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(0.5)  # well inside the call (each runs for seconds)
        assert p.poll() is None, "the call ended before the signal"
        t0 = time.perf_counter()
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=10)
        elapsed = time.perf_counter() - t0
    finally:
        p.kill()
    assert err.strip().splitlines()[-1] == "KeyboardInterrupt", err
    assert "panicked" not in err, err
    assert elapsed < 0.5, f"{elapsed:.3f} s"


STEPPERS_INTERRUPTED = """
import os, signal, sys, time
import numpy as np
import it2fpid

class Mine(Exception):
    pass

def handler(signum, frame):
    raise Mine("from the handler")

n = 20000
s = it2fpid.Steppers(n, physics_dt=1e-4, control_dt=0.04)
for i in range(n):
    s.reset(i, 0)
signal.signal(signal.SIGINT, handler)
print("ready", flush=True)
t0 = time.perf_counter()
try:
    s.step(np.zeros((n, 4)), [True] * n)
    print("not interrupted", flush=True)
except Mine as e:
    print(type(e).__name__, e, round(time.perf_counter() - t0, 3), flush=True)
# the interpreter's teardown of 20,000 vehicles is not the call's
os._exit(0)
"""


@pytest.mark.slow
def test_an_interrupted_steppers_step_raises_what_the_signal_handler_raised():
    """A vectorised step holds the GIL and runs the signal handlers between vehicles (every
    1024, tens of ms apart here): the handler's own exception ends the call, not the core's
    report that the vehicles stopped, and soon after the signal."""
    p = subprocess.Popen(
        [sys.executable, "-c", STEPPERS_INTERRUPTED],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(0.5)  # well inside the step (about a second and a half)
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=30)
    finally:
        p.kill()
    assert out.startswith("Mine from the handler "), (out, err)
    # from the start of the step: the signal at 0.5 s, then at most half a second
    assert float(out.split()[-1]) < 1.0, out


@pytest.mark.slow
def test_karnik_mendel_of_millions_of_rules_releases_the_gil():
    n = 2**22  # about a second: validation, sort and search run without the GIL
    rng = np.random.default_rng(0)
    u = rng.random(n)
    lower, c = u * rng.random(n), rng.normal(size=n)
    ticks, done = [], threading.Event()

    def ticker():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.005)

    th = threading.Thread(target=ticker)
    th.start()
    try:
        t0 = time.perf_counter()
        yl, yr = it2fpid.karnik_mendel(lower, u, c)
        t1 = time.perf_counter()
    finally:
        done.set()
        th.join()
    assert yl < yr
    inside = [t for t in ticks if t0 < t < t1]
    assert len(inside) >= 0.25 * (t1 - t0) / 0.005, (len(inside), t1 - t0)


def test_keyboard_interrupt_during_argument_conversion_propagates():
    class Interrupting:
        def __float__(self):
            raise KeyboardInterrupt

        def __array__(self, *a, **k):
            raise KeyboardInterrupt

    for call in (
        lambda: it2fpid.FuzzyPID(0.5, 0.5, 1, 1, 1, 1).step(Interrupting(), 0.0, 0.01),
        lambda: it2fpid.Tricopter().step(Interrupting(), 1e-3),
        lambda: it2fpid.simulate([0, 0, 0], Interrupting()),
    ):
        with pytest.raises(KeyboardInterrupt):
            call()


# --- ints beyond float64: a ValueError naming the parameter, whatever the parameter ------------

HUGE = 10**400  # an int with no float64 value (|x| >= 2**1024)


def _every_float_parameter(x):
    """(parameter name, call with x in that parameter) for every float parameter."""
    pid, fpid = it2fpid.PID(1, 0.1, 0.1), it2fpid.FuzzyPID(0.5, 0.5, 1, 0.2, 8, 1)
    ctl, tri = it2fpid.VelocityController(), it2fpid.Tricopter()
    fpid_args = dict(alpha1=0.5, alpha2=0.5, kp=1, kd=0.2, ka=8, kb=1)
    pid_args = dict(kp=1, ki=0.1, kd=0.1)
    calls = []
    for name in fpid_args:
        calls.append((name, lambda n=name: it2fpid.FuzzyPID(**{**fpid_args, n: x})))
    for name in pid_args:
        calls.append((name, lambda n=name: it2fpid.PID(**{**pid_args, n: x})))
    for cls, args in ((it2fpid.FuzzyPID, fpid_args), (it2fpid.PID, pid_args)):
        for name in ("integral_limit", "derivative_filter"):
            calls.append((name, lambda c=cls, a=args, n=name: c(**a, **{n: x})))
    for obj in (pid, fpid):
        calls += [
            ("e", lambda o=obj: o.step(x, 0.0, 0.01)),
            ("de", lambda o=obj: o.step(0.0, x, 0.01)),
            ("dt", lambda o=obj: o.step(0.0, 0.0, x)),
            ("integral", lambda o=obj: setattr(o, "integral", x)),
            ("rate", lambda o=obj: setattr(o, "rate", x)),
            ("integral", lambda o=obj: o.__setstate__((x, None))),
            ("rate", lambda o=obj: o.__setstate__((0.0, x))),
        ]
    calls += [
        ("dt", lambda: tri.step(tri.hover_rotor_speeds(), x)),
        ("time", lambda: tri.__setstate__((tri.state, x))),
        ("desired_yaw", lambda: ctl.command({}, [0, 0, 0], x)),
        ("gain", lambda: it2fpid.Waypoint([0, 0, 0], gain=x)),
        ("max_speed", lambda: it2fpid.Waypoint([0, 0, 0], max_speed=x)),
        ("yaw", lambda: it2fpid.Waypoint([0, 0, 0], yaw=x)),
        ("yaws", lambda: it2fpid.VelocitySteps([0.0], [[0, 0, 0]], [x])),
        ("duration", lambda: it2fpid.simulate([0, 0, 0], x)),
        ("alpha1", lambda: it2fpid.fly(x, 0.5)),
        ("alpha2", lambda: it2fpid.fly(0.5, x)),
        ("mass", lambda: it2fpid.Tricopter(mass=x)),
        ("motor_time_constant", lambda: it2fpid.Tricopter(motor_time_constant=x)),
        ("max_rotor_speed", lambda: it2fpid.Tricopter(max_rotor_speed=x)),
        ("k_v", lambda: it2fpid.VelocityController(k_v=x)),
        ("max_tilt", lambda: it2fpid.VelocityController(max_tilt=x)),
        ("mass", lambda: it2fpid.fly(0.5, 0.5, vehicle={"mass": x})),
        ("speed", lambda: it2fpid.fly(0.5, 0.5, reference="line", speed=x)),
        ("kp", lambda: it2fpid.sweep(kp=x)),
        ("kd", lambda: it2fpid.sweep(kd=[1.0, x])),
    ]
    for name in ("physics_dt", "control_dt", "attitude_dt", "log_dt"):
        calls.append((name, lambda n=name: it2fpid.simulate([0, 0, 0], 1.0, **{n: x})))
    for name in ("kp", "hover_time", "integral_limit", "physics_dt"):
        calls.append((name, lambda n=name: it2fpid.fly(0.5, 0.5, **{n: x})))
    return calls


@pytest.mark.parametrize("k", range(len(_every_float_parameter(HUGE))))
@pytest.mark.parametrize("x", [HUGE, -(2**1024), 2**1100 + 1], ids=["1e400", "-2^1024", "2^1100+1"])
def test_an_int_too_large_for_float64_is_a_value_error_naming_the_parameter(k, x):
    name, call = _every_float_parameter(x)[k]
    with pytest.raises(ValueError) as e:
        call()
    msg = str(e.value)
    assert msg.startswith(f"invalid {name} = "), msg
    assert "too large for float64" in msg, msg
    assert isinstance(e.value.__cause__, OverflowError)  # the original, for the curious


class Planted(Exception):
    """Raised by an argument's own `__float__`: must come out unchanged."""


@pytest.mark.parametrize("k", range(len(_every_float_parameter(HUGE))))
@pytest.mark.parametrize("exc", [KeyboardInterrupt, SystemExit, MemoryError, Planted])
def test_exceptions_not_about_the_value_pass_every_float_parameter_unchanged(k, exc):
    class Raising:
        def __float__(self):
            raise exc

        def __array__(self, *a, **k):
            raise exc

    _, call = _every_float_parameter(Raising())[k]
    with pytest.raises(exc):
        call()


def test_ints_within_float64_still_convert_correctly_rounded():
    big = 2**1024 - 2**970 - 1  # is rounded down to the largest finite float64
    assert it2fpid.PID(big, 0, 0).__getnewargs_ex__()[0][0] == np.finfo(float).max
    assert it2fpid.PID(10**30, 0, 0).__getnewargs_ex__()[0][0] == 1e30
    assert it2fpid.PID(np.int64(3), np.float32(0.5), True).__getnewargs_ex__()[0] == (3, 0.5, 1)
    with pytest.raises(ValueError, match="too large for float64"):
        it2fpid.PID(2**1024 - 2**970, 0, 0)  # is rounded up to 2**1024: no float64


# --- extremes: never NaN or inf from finite input ---------------------------------------------


def test_allocation_of_huge_wrenches_is_finite_and_within_limits():
    t = it2fpid.Tricopter()
    for w in ([1e308, 0, 0, 0], [0, 1e308, -1e308, 0], [-1e308, 1e308, 1e308, -1e308]):
        r = t.allocate(w)
        assert np.all(np.isfinite(r)) and np.all((r >= 0) & (r <= t.params["max_rotor_speed"]))


@pytest.mark.parametrize("speed", [-1.0, -1e-300, 838.0 * (1 + 2**-52), 1e154, 1e300])
def test_wrench_refuses_speeds_outside_zero_and_the_maximum_naming_them(speed):
    t = it2fpid.Tricopter()
    w = np.full(6, 500.0)
    w[3] = speed
    with pytest.raises(ValueError, match=r"rotor_speeds\[3\]") as e:
        t.wrench(w)
    assert "max_rotor_speed" in str(e.value)
    # the domain's ends are fine, and finite
    for w in (np.zeros(6), np.full(6, t.params["max_rotor_speed"]), np.full(6, -0.0)):
        assert np.all(np.isfinite(t.wrench(w)))


@pytest.mark.parametrize(
    "params",
    [
        {"max_rotor_speed": 1e155},
        {"max_rotor_speed": 1e300},
        {"max_rotor_speed": 1e101},
        {"max_rotor_speed": 1e100, "thrust_coefficients": [1e10] * 6},
        {"max_rotor_speed": 1e90, "mass": 1e-300, "gravity": 1e-100},
    ],
)
def test_a_max_rotor_speed_that_would_overflow_is_refused_naming_it(params):
    with pytest.raises(ValueError, match="invalid max_rotor_speed =") as e:
        it2fpid.Tricopter(**params)
    assert "thrust_to_weight" in str(e.value)


@pytest.mark.parametrize("scale", [1e-20, 1e-6, 1.0, 1e10])
def test_the_largest_accepted_max_rotor_speed_keeps_everything_finite(scale):
    kf = np.asarray(it2fpid.Tricopter().params["thrust_coefficients"]) * scale
    top = 1e100 if scale <= 1.0 else 1e94
    t = it2fpid.Tricopter(thrust_coefficients=kf, max_rotor_speed=top)
    assert np.isfinite(t.thrust_to_weight)
    assert np.all(np.isfinite(t.wrench(np.full(6, top))))
    for w in ([1e308, 0, 0, 0], [0, 1e308, -1e308, 0], [-1e308, 1e308, 1e308, -1e308]):
        r = t.allocate(w)
        assert np.all(np.isfinite(r)) and np.all((r >= 0) & (r <= top))


def test_thrust_to_weight_of_a_weightless_vehicle_is_inf_as_documented():
    assert it2fpid.Tricopter(gravity=0.0).thrust_to_weight == math.inf
    assert np.isfinite(it2fpid.Tricopter(gravity=1e-300).thrust_to_weight)


@pytest.mark.parametrize("w", [1e155, 1e200, 1e308, np.finfo(float).max])
@pytest.mark.parametrize("gains", [{}, {"k_v": 1e300, "k_r": 1e300, "k_omega": 1e300}])
def test_velocity_controller_commands_are_finite_for_any_finite_state(w, gains):
    ctl = it2fpid.VelocityController(**gains)
    top = ctl.params["max_rotor_speed"]
    rot = np.array([[0.36, 0.48, -0.8], [-0.8, 0.6, 0.0], [0.48, 0.64, 0.6]])
    for omega in ([w, 0, 0], [w, -w, 0.5 * w], [0.3 * w, 0.5 * w, -0.8 * w]):
        for v, vd in (([0, 0, 0], [0, 0, 0]), ([1e308] * 3, [-1e308] * 3), ([w, 0, 0], [0, 0, 1])):
            state = {"angular_velocity": omega, "velocity": v, "rotation": rot}
            r = ctl.command(state, vd, 0.5)
            assert np.all(np.isfinite(r)) and np.all((r >= 0) & (r <= top)), (omega, v, r)


def test_a_flight_from_a_wildly_spinning_start_logs_finite_commands():
    # (before: NaN rotor commands in the log of the first sample)
    log = it2fpid.simulate([0, 0, 0], 0.0, initial_state={"angular_velocity": [1e308, 0, 1e308]})
    assert np.all(np.isfinite(log["rotor_commands"]))
    with pytest.raises(it2fpid.FlightDivergedError):
        it2fpid.simulate([0, 0, 0], 0.01, initial_state={"angular_velocity": [1e155, 0, 0]})


def test_absurd_but_consistent_vehicles_are_accepted_and_errors_name_the_culprit():
    it2fpid.Tricopter(thrust_coefficients=[1e10] * 6)  # hover at tiny speeds: a valid model
    with pytest.raises(ValueError, match="moment_coefficients"):
        it2fpid.Tricopter(moment_coefficients=[0.0] * 6)
    with pytest.raises(TypeError, match="key"):
        it2fpid.fly(0.5, 0.5, vehicle={1: 2.0})


def _contours_exact(s1: float, alpha1: float, alpha2: float) -> tuple[Fraction, Fraction]:
    """Eq. (17), corrected (as `rust/fuzzy/closed_form.rs`), in exact rational arithmetic."""
    a = Fraction(alpha1) * Fraction(alpha2)
    x = Fraction(min(max(s1, -1.0), 1.0))
    if x < 0:
        return -a * x / (1 + (1 - a) * x), -x / (a - (1 - a) * x)
    return -x / (a + (1 - a) * x), -a * x / (1 - (1 - a) * x)


NEAR_1 = 1.0 - 2.0**-53


@pytest.mark.parametrize(
    ("alpha1", "alpha2"),
    [(1.0, 1.0), (0.3, 0.7), (1e-4, 1e-4), (1e-8, 1.1e-8), (1e-10, 1e-10), (1e-50, 1e-50)]
    + [(1e-150, 1.0), (1e-75, 1.1e-75)],
)
def test_contours_are_close_to_the_exact_value_down_to_the_thinnest_fou(alpha1, alpha2):
    s = [1.0, NEAR_1, 1 - 1e-9, 0.75, 0.5, 0.3, 1e-3, 1e-300, 0.0, 1.5]
    s1 = np.array(s + [-x for x in s])
    w12, w23 = it2fpid.contours(s1, alpha1, alpha2)
    assert np.all(np.isfinite(w12)) and np.all(np.isfinite(w23))
    for x, got in zip(s1, zip(w12, w23)):
        for g, exact in zip(got, _contours_exact(float(x), alpha1, alpha2)):
            # 5 roundings in the core, one more for alpha1 * alpha2; one subnormal ulp for
            # results below the normal range
            bound = Fraction(6, 2**53) * abs(exact) + Fraction(2) ** -1074
            assert abs(Fraction(float(g)) - exact) <= bound, (x, g)
    # the corners are exact: omega12(-1) = 1 and omega23(1) = -1 (inf before, for a < 1.1e-16)
    assert it2fpid.contours(-1.0, alpha1, alpha2)[0] == 1.0
    assert it2fpid.contours(1.0, alpha1, alpha2)[1] == -1.0
    assert it2fpid.region(-1.0, 1.0, alpha1, alpha2) == 1
    assert it2fpid.region(1.0, 1.0, alpha1, alpha2) == 3


@pytest.mark.parametrize(("alpha1", "alpha2"), [(1e-150, 1e-150), (1e-300, 1.0), (5e-324, 1.0)])
def test_contours_of_fous_thinner_than_accepted_are_refused(alpha1, alpha2):
    # products below 1e-150 (1e-300, subnormal) are refused by every FOU function; the core's
    # contours_product covers them too (rust/fuzzy/closed_form/tests.rs)
    with pytest.raises(ValueError, match=r"alpha1 \* alpha2"):
        it2fpid.contours(1.0, alpha1, alpha2)


# --- the command line: one line, the option named, 2 for usage and 1 for failures -------------


@pytest.mark.parametrize(
    ("argv", "status", "needle"),
    [
        (["reproduce", "--json", "{tmp}"], 2, "--json"),
        (["reproduce", "--json", "{tmp}/afile/x.json"], 2, "--json"),
        (["reproduce", "--out", "{tmp}/afile"], 2, "--out"),
        (["sweep", "--json", "{tmp}", "--kp", "1"], 2, "--json"),
        (["figures", "--out", "{tmp}/afile"], 2, "--out"),
        (["reproduce", "--json", "/dev/full"], 1, "--json"),
        (["reproduce", "--kp", "-1"], 2, "kp"),
    ],
)
def test_cli_mistakes_give_one_line_and_a_status(tmp_path, capsys, argv, status, needle):
    (tmp_path / "afile").write_text("x")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert cli.main(argv) == status
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0] and "Traceback" not in err[0], err


@pytest.mark.parametrize("grid", ["0", "-5", "abc"])
def test_cli_demo_grid_is_checked_by_argparse(grid, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["demo", "--grid", grid])
    assert e.value.code == 2
    assert "--grid" in capsys.readouterr().err


def test_cli_debug_shows_the_traceback(tmp_path):
    with pytest.raises(ValueError):
        cli.main(["--debug", "reproduce", "--kp", "-1"])


def test_errors_pickle():
    for e in (ValueError("x"), it2fpid.FlightDivergedError("y")):
        assert str(pickle.loads(pickle.dumps(e))) == str(e)


@pytest.mark.parametrize("x", [HUGE, -(2**1024)], ids=["1e400", "-2^1024"])
def test_an_int_too_large_for_float64_inside_an_array_is_a_value_error_naming_it(x):
    with pytest.raises(ValueError, match=r"^invalid s1 = .*too large for float64") as e:
        it2fpid.fuzzy_map([0.1, x], 0.2, 0.5, 0.5)
    assert isinstance(e.value.__cause__, OverflowError)
    with pytest.raises(ValueError, match=r"^invalid upper = "):
        it2fpid.karnik_mendel([0.1], [x], [0.0])


def test_ints_beyond_64_bits_inside_an_array_round_like_float():
    big = [2**70, -(2**65) + 1, 2**1024 - 2**970 - 1]
    got = it2fpid.type_reduce(big, 0.0, 0.5, 0.5)
    want = it2fpid.type_reduce(np.array([float(v) for v in big]), 0.0, 0.5, 0.5)
    np.testing.assert_array_equal(got, want)
    # an object array with something else than numbers is still a type error
    with pytest.raises(TypeError, match="s1 must be real numbers"):
        it2fpid.fuzzy_map(np.array([0.1, None], dtype=object), 0.2, 0.5, 0.5)


# --- re-entrant use: a clear RuntimeError naming the object ---------------------------------


def _reentering(use):
    """A float (1e-3) whose conversion first calls `use()`, recording what it raised."""

    class Reentrant:
        raised: list[BaseException] = []

        def __float__(self):
            try:
                use()
            except Exception as e:
                Reentrant.raised.append(e)
            return 1e-3

    return Reentrant()


@pytest.mark.parametrize(
    "use",
    [
        lambda t: t.state,
        lambda t: t.time,
        lambda t: t.params,
        lambda t: t.hover_rotor_speeds(),
        lambda t: repr(t),
        lambda t: t.step(np.zeros(6), 1e-3),
        lambda t: t.reset(),
    ],
)
def test_a_tricopter_entered_during_its_own_step_names_itself(use):
    tri = it2fpid.Tricopter()
    arg = _reentering(lambda: use(tri))
    tri.step(tri.hover_rotor_speeds(), arg)
    (e,) = type(arg).raised
    assert type(e) is RuntimeError
    assert "Tricopter is in use (re-entered from an argument's conversion" in str(e)
    assert tri.time == pytest.approx(1e-3)


@pytest.mark.parametrize(
    "make", [lambda: it2fpid.FuzzyPID(0.5, 0.5, 1.0, 1.0, 1.0, 1.0), lambda: it2fpid.PID(1, 1, 1)]
)
@pytest.mark.parametrize(
    "use",
    [
        lambda c: c.integral,
        lambda c: c.rate,
        lambda c: c.step(0.1, 0.0, 0.01),
        lambda c: c.reset(),
        lambda c: repr(c),
        lambda c: c.__getstate__(),
        lambda c: setattr(c, "integral", 0.0),
    ],
)
def test_a_controller_entered_during_its_own_step_names_itself(make, use):
    c = make()
    name = type(c).__name__
    arg = _reentering(lambda: use(c))
    c.step(0.1, 0.0, arg)
    (e,) = type(arg).raised
    assert type(e) is RuntimeError
    assert f"{name} is in use (re-entered from an argument's conversion" in str(e)
    # the interrupted step's own result is intact: one sample of dt = 1e-3 from rest
    fresh = make()
    fresh.step(0.1, 0.0, 1e-3)
    assert c.__getstate__() == fresh.__getstate__()


def test_a_velocity_controller_is_never_busy_it_has_no_memory():
    ctl = it2fpid.VelocityController()
    seen = []
    arg = _reentering(lambda: seen.append((ctl.gains["k_v"], ctl.command({}, [0, 0, 0]))))
    w = ctl.command({}, [1.0, 0.0, 0.0], arg)
    assert not type(arg).raised and len(seen) == 1
    np.testing.assert_array_equal(w, ctl.command({}, [1.0, 0.0, 0.0], 1e-3))


# --- a dict with a key that is not a str names the parameter it was passed as ---------------


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: it2fpid.VelocityController(vehicle={1: 2.0}), "vehicle"),
        (lambda: it2fpid.VelocityController().command({1: 2.0}, [0, 0, 0]), "state"),
        (lambda: it2fpid.simulate([0, 0, 0], 0.01, vehicle={1: 2.0}), "vehicle"),
        (lambda: it2fpid.simulate([0, 0, 0], 0.01, gains={1: 2.0}), "gains"),
        (lambda: it2fpid.simulate([0, 0, 0], 0.01, initial_state={1: 2.0}), "initial_state"),
        (lambda: it2fpid.fly(0.5, 0.5, vehicle={1: 2.0}), "vehicle"),
        (lambda: it2fpid.fly(0.5, 0.5, velocity_gains={(1,): 2.0}), "velocity_gains"),
        (lambda: it2fpid.Tricopter().__setstate__(({1: 2.0}, 0.0)), "state"),
    ],
)
def test_a_dict_with_a_key_that_is_not_a_str_names_its_parameter(call, name):
    with pytest.raises(TypeError, match=rf"^{name} key must be a str, got "):
        call()


def test_thrust_coefficients_too_large_at_the_default_top_speed_are_named():
    # 1e198: in range at 1 rad/s, beyond it at the default motor's 838 rad/s
    for kf in (1e300, 1e201, 1.7e308, 1e198):
        with pytest.raises(ValueError, match=r"^invalid thrust_coefficients = ") as e:
            it2fpid.Tricopter(thrust_coefficients=[kf] * 6)
        assert "sum(k_f) w_max^2" in str(e.value)


def test_control_system_names_a_bad_dt():
    pytest.importorskip("control")
    c = it2fpid.PID(1.0, 1.0, 0.0)
    for bad in ("abc", None, [0.01]):
        with pytest.raises(TypeError, match=r"^dt must be a real number, got "):
            it2fpid.control_system(c, bad)
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match=r"^invalid dt = "):
            it2fpid.control_system(c, bad)


def test_a_numpy_that_cannot_be_imported_is_an_import_error_not_a_panic(tmp_path):
    broken = tmp_path / "numpy"
    broken.mkdir()
    (broken / "__init__.py").write_text('raise ImportError("numpy cannot be imported")\n')
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    p = subprocess.run(
        [sys.executable, "-c", "import it2fpid"], env=env, capture_output=True, text=True
    )
    assert p.returncode == 1
    assert "Panic" not in p.stderr, p.stderr
    assert p.stderr.strip().splitlines()[-1] == "ImportError: numpy cannot be imported", p.stderr
