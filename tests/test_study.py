"""The case study of Section IV from Python: flights, Table II, the sweep, the CLI."""

from __future__ import annotations

import inspect
import json

import numpy as np
import pytest

import it2fpid
from it2fpid import _core, cli

KEYS = ["alpha1", "alpha2", "kp", "kd", "ka", "kb", "reference", "speed", "mse", "error"]
KEYS += ["error_kind", "overshoot", "rise_time", "settling_time", "flight_time", "stable"]
KEYS += ["instability", "metric", "definitions", "relative_error"]


@pytest.fixture(scope="module")
def table_and_flights():
    return it2fpid.reproduce(return_flights=True)


def test_fly_returns_the_time_series_and_metrics():
    f = it2fpid.fly(0.5, 0.5, reference="step")
    n = len(f["t"])
    assert n == 6001 and f["t"][-1] == pytest.approx(60.0)
    for key, shape in [("reference", (n, 3)), ("position", (n, 3)), ("velocity", (n, 3))]:
        assert f[key].shape == shape
    assert np.array_equal(f["commands"], f["desired_velocity"])
    # the reference is eq. (22): (0,0,1) then (1,0,1), (1,10,1), (2,10,1), (2,0,1), (3,0,1)
    at = {t: f["reference"][np.searchsorted(f["t"], t)] for t in [5, 15, 25, 35, 45, 55]}
    expect = [(0, 0, 1), (1, 0, 1), (1, 10, 1), (2, 10, 1), (2, 0, 1), (3, 0, 1)]
    for (_, r), e in zip(sorted(at.items()), expect):
        assert tuple(r) == e
    m = f["metrics"]
    # the MSE is recomputed here from the returned arrays: it comes from the simulation
    assert m["mse"] == pytest.approx(np.mean(np.sum((f["reference"] - f["position"]) ** 2, 1)))
    assert len(m["steps"]) == 5 and {s["axis"] for s in m["steps"]} == {"x", "y"}
    assert m["overshoot"] == pytest.approx(np.mean([s["overshoot"] for s in m["steps"]]))


def test_reproduce_has_table2_for_three_settings(table_and_flights):
    table, flights = table_and_flights
    assert list(table) == ["PS-1", "PS-2", "PS-3"]
    for (name, row), alpha in zip(table.items(), [0.3, 0.5, 0.9]):
        assert list(row) == KEYS
        assert row["alpha1"] == row["alpha2"] == alpha
        # 60 s of hovers, plus the travel of a line reference: 23 m of legs
        travel = 0.0 if row["reference"] == "step" else 23.0 / row["speed"]
        assert row["flight_time"] == pytest.approx(60.0 + travel, abs=0.011)
        m = flights[name]["metrics"]
        assert (row["mse"], row["rise_time"]) == (m["mse"], m["rise_time"])
    json.dumps(table)  # plain data


def test_changing_alpha_changes_the_numbers(table_and_flights):
    table, _ = table_and_flights
    assert len({row["mse"] for row in table.values()}) == 3
    assert it2fpid.fly(0.4, 0.4)["metrics"]["mse"] != table["PS-2"]["mse"]
    # only the product alpha1 * alpha2 matters (Remark 1 finding): (0.25, 1) flies like PS-2
    same = it2fpid.fly(0.25, 1.0)
    assert same["metrics"]["mse"] == pytest.approx(table["PS-2"]["mse"], rel=1e-9)


def test_the_saturated_preset_shows_the_claims_of_section_iv_c():
    """With the saturated preset every claim holds."""
    t = it2fpid.reproduce(preset="saturated")
    p1, p2, p3 = t["PS-1"], t["PS-2"], t["PS-3"]
    assert (p1["kp"], p1["kd"], p1["ka"], p1["kb"]) == (1.0, 0.2, 8.0, 1.0)
    assert p1["rise_time"] < p2["rise_time"] < p3["rise_time"]
    assert p1["overshoot"] > p2["overshoot"] > p3["overshoot"]
    assert p1["settling_time"] is None  # the paper's "-": PS-1 keeps oscillating
    assert p2["settling_time"] < p3["settling_time"]
    assert p2["mse"] < min(p1["mse"], p3["mse"])


def test_line_reference_and_custom_waypoints():
    f = it2fpid.fly(0.5, 0.5, reference="line", speed=2.0, waypoints=[[0, 0, 1], [2, 0, 1]])
    assert f["t"][-1] == pytest.approx(21.0)  # 10 s hover, 1 s travel, 10 s hover
    i = np.searchsorted(f["t"], 10.5)
    assert f["reference"][i, 0] == pytest.approx(1.0)


@pytest.mark.slow
def test_sweep_parallel_equals_serial_and_counts_claims():
    grid = {"kp": [0.5, 1.0], "kd": [0.2, 1.0], "ka": [4.0], "kb": [0.0, 1.0]}
    par = it2fpid.sweep(**grid)
    ser = it2fpid.sweep(parallel=False, **grid)
    assert par == ser
    assert par["n_gain_sets"] == 8 and len(par["rows"]) == 8
    # the fractions are over the gain sets whose three flights completed and are stable
    stable = [r for r in par["rows"] if r["error"] is None and r["PS-1"]["stable"]]
    stable = [r for r in stable if r["PS-2"]["stable"] and r["PS-3"]["stable"]]
    assert len(stable) == 8 - par["n_failed"] - par["n_unstable"] > 0
    for i, claim in enumerate(par["claims"]):
        frac = np.mean([r["claims"][i] for r in stable])
        assert par["fractions"][claim] == pytest.approx(frac)


@pytest.mark.parametrize(
    "kwargs,name",
    [
        ({"kp": -1.0}, "kp"),
        ({"kd": float("nan")}, "kd"),
        ({"ka": float("inf")}, "ka"),
        ({"kb": -0.1}, "kb"),
        ({"physics_dt": 0.0}, "physics_dt"),
        ({"control_dt": -0.01}, "control_dt"),
        ({"control_dt": 0.0105}, "control_dt"),
        ({"waypoints": []}, "waypoints"),
        ({"waypoints": [[0, 0]]}, "waypoints"),
        ({"hover_time": 0}, "hover_time"),
        ({"reference": "spline"}, "reference"),
        ({"integral_limit": -1}, "integral_limit"),
    ],
)
def test_bad_input_is_a_value_error_naming_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        it2fpid.fly(0.5, 0.5, **kwargs)
    with pytest.raises(ValueError, match=name):
        it2fpid.reproduce(**kwargs)


@pytest.mark.parametrize("a1,a2,name", [(0.0, 0.5, "alpha1"), (0.5, 1.5, "alpha2")])
def test_bad_alpha_is_a_value_error(a1, a2, name):
    with pytest.raises(ValueError, match=name):
        it2fpid.fly(a1, a2)


@pytest.mark.slow
def test_cli_reproduce_writes_json_and_time_series(tmp_path, capsys):
    path = tmp_path / "new" / "t2.json"  # the folder does not exist yet
    assert cli.main(["reproduce", "--json", str(path), "--out", str(tmp_path / "o")]) == 0
    table = json.loads(path.read_text())
    assert list(table) == ["PS-1", "PS-2", "PS-3"] and list(table["PS-2"]) == KEYS
    out = capsys.readouterr().out
    assert "Settling time" in out and "never" in out
    npz = np.load(tmp_path / "o" / "PS-1.npz")
    assert npz["position"].shape == npz["reference"].shape


def test_cli_sweep_and_bad_gains(tmp_path, capsys):
    path = tmp_path / "s.json"
    argv = ["sweep", "--kp", "1", "--kd", "0.2", "--ka", "8", "--kb", "0", "1", "--json", str(path)]
    assert cli.main(argv) == 0
    assert json.loads(path.read_text())["n_gain_sets"] == 2
    assert cli.main(["reproduce", "--kp", "-1"]) == 2
    assert "kp" in capsys.readouterr().err


def test_fuzzy_pid_steps_like_fig2():
    c = it2fpid.FuzzyPID(0.5, 0.5, kp=2.0, kd=1.5, ka=1.2, kb=0.3)
    assert c.step(0.0, 0.0, 0.01) == 0.0
    phi = it2fpid.fuzzy_map(min(2.0 * 0.2, 1), -0.15, 0.5, 0.5)
    v = c.step(0.2, -0.1, 0.01)
    assert v == pytest.approx(1.2 * phi + 0.3 * phi * 0.01, abs=1e-15)
    assert c.integral == pytest.approx(phi * 0.01)
    c.reset()
    assert c.integral == 0.0
    mirrored = it2fpid.FuzzyPID(0.5, 0.5, 2.0, 1.5, 1.2, 0.3)
    assert mirrored.step(-0.2, 0.1, 0.01) == pytest.approx(-v)
    with pytest.raises(ValueError, match="dt"):
        c.step(0.1, 0.0, 0.0)
    with pytest.raises(ValueError, match="kb"):
        it2fpid.FuzzyPID(0.5, 0.5, 1, 1, 1, -1)
    with pytest.raises(ValueError, match="alpha2"):
        it2fpid.FuzzyPID(0.5, 0.0, 1, 1, 1, 1)
    with pytest.raises(ValueError, match="integral_limit"):
        it2fpid.FuzzyPID(0.5, 0.5, 1, 1, 1, 1, integral_limit=-1.0)
    clamp = it2fpid.FuzzyPID(0.5, 0.5, 1, 1, 1, 1, integral_limit=0.05)
    for _ in range(100):
        clamp.step(10.0, 0.0, 0.01)
    assert clamp.integral == 0.05


def test_pid_baseline_flies_and_steps():
    p = it2fpid.PID(2.0, 0.5, 0.1)
    assert p.step(1.0, -2.0, 0.1) == pytest.approx(2.0 + 0.05 - 0.2)
    f = it2fpid.fly(1.0, 1.0, controller="pid", pid_gains=(1.2, 0.0, 0.0))
    assert all(s["settling_time"] is not None for s in f["metrics"]["steps"])
    with pytest.raises(ValueError, match="ki"):
        it2fpid.fly(1.0, 1.0, controller="pid", pid_gains=(1.0, -1.0, 0.0))


def test_case_study_edges_huge_course_other_rates_and_non_finite_samples():
    with pytest.raises(ValueError, match="n_waypoints"):
        it2fpid.fly(0.5, 0.5, n_waypoints=10**18)
    # other rates: the attitude loop follows physics_dt, the log follows control_dt
    f = it2fpid.fly(0.5, 0.5, physics_dt=2e-3, control_dt=2e-2, n_waypoints=2)
    assert f["t"][1] == pytest.approx(0.02)
    c = it2fpid.FuzzyPID(0.5, 0.5, 1, 1, 1, 1)
    for bad in [{"e": float("nan")}, {"de": float("inf")}]:
        args = {"e": 0.1, "de": 0.0, **bad}
        with pytest.raises(ValueError, match=next(iter(bad))):
            c.step(args["e"], args["de"], 0.01)
    assert c.integral == 0.0  # the rejected samples left no trace


def test_reproduce_in_parallel_equals_serial():
    par = it2fpid.reproduce(return_flights=True)
    ser = it2fpid.reproduce(return_flights=True, parallel=False)
    assert par[0] == ser[0]
    for name in par[1]:
        for key, v in par[1][name].items():
            if isinstance(v, np.ndarray):
                assert np.array_equal(v, ser[1][name][key]), key


FLIGHT_KEYWORDS = [
    "preset",
    "metrics",
    "kp",
    "kd",
    "ka",
    "kb",
    "law",
    "controller",
    "pid_gains",
    "reference",
    "speed",
    "waypoints",
    "n_waypoints",
    "hover_time",
    "altitude",
    "estimator",
    "integral_limit",
    "derivative_filter",
    "physics_dt",
    "control_dt",
    "vehicle",
    "velocity_gains",
    "wind",
    "noise",
    "seed",
    "run",
]


@pytest.mark.parametrize("name", ["fly", "reproduce", "sweep"])
def test_the_signature_lists_every_flight_keyword_with_its_default(name):
    # the core's: `it2fpid.sweep` is the distributed wrapper around it
    params = inspect.signature(getattr(_core, name)).parameters
    for key in FLIGHT_KEYWORDS:
        assert params[key].kind is inspect.Parameter.KEYWORD_ONLY, key
        assert params[key].default is None, key
    doc = getattr(_core, name).__doc__
    for section in ["Parameters", "Returns", "Raises", "Examples"]:
        assert section in doc, section
    documented = {
        name.strip()
        for line in doc.splitlines()
        if " : " in line and not line.startswith(" ")
        for name in line.split(" : ")[0].split(",")
    }
    assert set(FLIGHT_KEYWORDS) <= documented, set(FLIGHT_KEYWORDS) - documented


def test_an_unknown_flight_keyword_lists_the_known_ones():
    msg = f'fly() got an unexpected keyword argument "kq"; expected one of {FLIGHT_KEYWORDS!r}'
    with pytest.raises(TypeError) as e:
        it2fpid.fly(0.5, 0.5, kq=1.0)
    assert str(e.value) == msg.replace("'", '"')


def test_calibrate_names_its_searched_ranges_and_the_flight_it_keeps():
    params = inspect.signature(_core.calibrate).parameters
    for key in ["budget", "seed", "kp", "speed", "n_waypoints", "vehicle", "velocity_gains"]:
        assert params[key].kind is inspect.Parameter.KEYWORD_ONLY, key
    with pytest.raises(
        TypeError, match='calibrate\\(\\) got an unexpected keyword argument "wind"'
    ):
        _core.calibrate(wind="light")


def test_the_authors_law_is_a_flight_keyword_and_changes_only_phi():
    cfg = dict(kp=0.5, kd=0.1, ka=3.0, kb=0.0, reference="step")
    ours = it2fpid.fly(0.5, 0.5, **cfg)
    again = it2fpid.fly(0.5, 0.5, law="paper", **cfg)
    theirs = it2fpid.fly(0.5, 0.5, law="authors", **cfg)
    assert (ours["law"], theirs["law"]) == ("paper", "authors")
    assert np.array_equal(ours["position"], again["position"])
    assert not np.array_equal(ours["position"], theirs["position"])
    # kb = 0: the command is ka phi; the pole of the node's phi2 sends it far past ka
    assert np.abs(ours["commands"]).max() <= 3.0
    assert np.abs(theirs["commands"]).max() > 30.0
    with pytest.raises(ValueError, match="law.*'author'|law.*\"author\""):
        it2fpid.fly(0.5, 0.5, law="author")
    with pytest.raises(TypeError, match="law"):
        it2fpid.fly(0.5, 0.5, law=1)
