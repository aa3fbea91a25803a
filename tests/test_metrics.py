"""Metric definitions as options, stability, and calibration to Table II (the FOU study)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import it2fpid

SAT = {"preset": "saturated"}


@pytest.fixture(scope="module")
def flights():
    return it2fpid.reproduce(return_flights=True)[1]


def _events(f):
    """(t - t0, y - start, delta, event) of every step event of a flight (step reference)."""
    t, p = f["t"], f["position"]
    for e in f["metrics"]["steps"]:
        axis = "xyz".index(e["axis"])
        lo = np.searchsorted(t, e["t0"])
        hi = np.searchsorted(t, e["t0"] + 10.0)  # the next step: 10 s hovers
        target = f["reference"][lo, axis]
        yield t[lo:hi] - e["t0"], p[lo:hi, axis] - (target - e["delta"]), e["delta"], e


@pytest.mark.slow
@pytest.mark.parametrize(
    "definitions", [{}, {"rise": "0-100", "band": 0.02}, {"rise": (0.2, 0.8), "band": 0.1}]
)
def test_rise_settling_and_overshoot_agree_with_python_control_step_info(definitions):
    """control.step_info on the same samples: it takes the first sample past each level (we
    interpolate between samples), so times agree within one log period (10 ms); the
    overshoot is the same maximum over the same samples."""
    control = pytest.importorskip("control")
    _, flights = it2fpid.reproduce(return_flights=True, metrics=definitions)
    d = flights["PS-1"]["metrics"]["definitions"]
    dt = 0.01
    checked = 0
    for f in flights.values():
        for t, y, delta, e in _events(f):
            info = control.step_info(
                y, T=t, yfinal=delta, SettlingTimeThreshold=d["band"], RiseTimeLimits=d["rise"]
            )
            assert e["overshoot"] == pytest.approx(info["Overshoot"] / 100 * abs(delta), abs=1e-12)
            if e["rise_time"] is None:
                assert math.isnan(info["RiseTime"]) or t[-1] - info["RiseTime"] < dt
            else:
                assert abs(e["rise_time"] - info["RiseTime"]) < dt + 1e-12
            if e["settling_time"] is None:
                assert math.isnan(info["SettlingTime"])
            else:
                assert 0 <= info["SettlingTime"] - e["settling_time"] < dt + 1e-12
            checked += 1
    assert checked == 15  # five events per flight, three flights


def test_error_kinds_and_axes_are_computed_as_documented(flights):
    f = flights["PS-2"]
    err = f["reference"] - f["position"]
    for kind, axes in [("mse", "xyz"), ("rms", "xyz"), ("mae", "xyz"), ("rms", "x"), ("mae", "y")]:
        m = it2fpid.fly(0.5, 0.5, metrics={"error": kind, "axes": axes})["metrics"]
        e = err[:, ["xyz".index(a) for a in axes]]
        sq = np.sum(e**2, axis=1)
        expect = {"mse": np.mean(sq), "rms": np.sqrt(np.mean(sq)), "mae": np.mean(np.sqrt(sq))}
        assert m["error"] == pytest.approx(expect[kind], rel=1e-12)
        assert m["error_kind"] == kind
        # the mse row is always every axis in m^2, and only the chosen axes' events count
        assert m["mse"] == pytest.approx(np.mean(np.sum(err**2, axis=1)), rel=1e-12)
        assert {s["axis"] for s in m["steps"]} == set(axes) & {"x", "y"}


def test_step_size_filter_selects_the_1_m_steps_or_the_10_m_legs():
    small = it2fpid.fly(0.5, 0.5, metrics={"max_step": 2.0})["metrics"]
    legs = it2fpid.fly(0.5, 0.5, metrics={"min_step": 5.0})["metrics"]
    assert [abs(s["delta"]) for s in small["steps"]] == [1.0, 1.0, 1.0]
    assert [abs(s["delta"]) for s in legs["steps"]] == [10.0, 10.0]
    assert small["definitions"]["max_step"] == 2.0 and legs["definitions"]["max_step"] is None


def test_arrival_origin_starts_each_event_when_a_line_reference_arrives():
    kw = {"reference": "line", "speed": 2.0}
    step = it2fpid.fly(0.5, 0.5, metrics={"origin": "step"}, **kw)["metrics"]["steps"]
    arrival = it2fpid.fly(0.5, 0.5, metrics={"origin": "arrival"}, **kw)["metrics"]["steps"]
    for a, b in zip(step, arrival):
        # 1 m at 2 m/s takes 0.5 s, 10 m takes 5 s
        assert b["t0"] - a["t0"] == pytest.approx(abs(a["delta"]) / 2.0)
        # the settling time counts from the arrival: shorter by the travel (or it was inside)
        if a["settling_time"] is not None and a["settling_time"] > b["t0"] - a["t0"]:
            assert b["settling_time"] == pytest.approx(a["settling_time"] - (b["t0"] - a["t0"]))


def test_a_named_definition_equals_its_dict_and_definitions_round_trip():
    assert len(it2fpid.METRIC_CHOICES) == 36
    name = "x/rms/0-100/arrival"
    by_name = it2fpid.fly(0.5, 0.5, metrics=name)["metrics"]
    d = {"axes": "x", "error": "rms", "rise": "0-100", "origin": "arrival"}
    by_dict = it2fpid.fly(0.5, 0.5, metrics=d)["metrics"]
    assert by_name == by_dict and by_name["definitions"]["name"] == name
    # the output definitions are accepted back and give the same metrics
    back = {k: v for k, v in by_name["definitions"].items() if k != "name"}
    assert it2fpid.fly(0.5, 0.5, metrics=back)["metrics"] == by_name
    custom = it2fpid.fly(0.5, 0.5, metrics={"band": 0.03})["metrics"]["definitions"]
    assert custom["name"] == "custom"


@pytest.mark.parametrize(
    "metrics,name",
    [
        ({"band": 0.0}, "metrics.band"),
        ({"band": 1.5}, "metrics.band"),
        ({"rise": (0.9, 0.1)}, r"metrics.rise\[0\]"),
        ({"rise": (0.1, 1.2)}, r"metrics.rise\[1\]"),
        ({"rise": "5-95"}, "metrics.rise"),
        ({"axes": "w"}, "metrics.axes"),
        ({"axes": ""}, "metrics.axes"),
        ({"origin": "start"}, "metrics.origin"),
        ({"error": "max"}, "metrics.error"),
        ({"min_step": 3.0, "max_step": 1.0}, "metrics.max_step"),
        ({"tail": 0.0}, "metrics.tail"),
        ({"divergence_factor": 0.5}, "metrics.divergence_factor"),
        ("all/mse", "metrics"),
    ],
)
def test_bad_definitions_are_value_errors_naming_the_field(metrics, name):
    with pytest.raises(ValueError, match=name):
        it2fpid.fly(0.5, 0.5, metrics=metrics)


def test_wrong_types_and_unknown_keys_of_metrics_are_type_errors():
    with pytest.raises(TypeError, match="unknown_key"):
        it2fpid.fly(0.5, 0.5, metrics={"unknown_key": 1})
    with pytest.raises(TypeError, match="metrics"):
        it2fpid.fly(0.5, 0.5, metrics=3)
    with pytest.raises(TypeError, match="metrics.rise"):
        it2fpid.reproduce(metrics={"rise": 1})
    with pytest.raises(ValueError, match="preset"):
        it2fpid.fly(0.5, 0.5, preset="paper")


def test_oscillation_measures_tell_the_saturated_ps1_limit_cycle_from_settling():
    """Saturated preset: PS-1 keeps a limit cycle of ~5 cm about every waypoint (a residual
    of centimetres that does not grow: not unstable; on the 1 m steps, whose 5 % band is 5 cm,
    it crosses the target from band edge to band edge again and again); PS-3 settles to
    millimetres."""
    _, f = it2fpid.reproduce(return_flights=True, **SAT)
    ps1 = f["PS-1"]["metrics"]["steps"]
    ps3 = f["PS-3"]["metrics"]["steps"]
    assert all(s["residual"] > 0.04 and s["growth"] < 1.0 for s in ps1)
    assert all(s["crossings"] > 10 for s in ps1 if abs(s["delta"]) == 1.0)
    assert all(s["residual"] < 0.01 and s["crossings"] <= 2 for s in ps3)
    assert f["PS-1"]["metrics"]["stable"] and f["PS-1"]["metrics"]["instability"] is None


def test_the_authors_ros_gains_are_reported_unstable():
    """kp 1.0, kd 0.004, ka 0.077, kb 7.336 (the authors' ROS node): the oscillation grows on
    this plant; the flight is marked unstable with its reason, and a sweep counts it."""
    ros = {"kp": 1.0, "kd": 0.004, "ka": 0.077, "kb": 7.336}
    m = it2fpid.fly(0.5, 0.5, **ros)["metrics"]
    assert not m["stable"] and m["max_error"] > 100.0
    assert "exceeds" in m["instability"]
    s = it2fpid.sweep(**ros)
    assert s["n_unstable"] + s["n_failed"] == 1 and s["rows"][0]["claims"] == [False] * 7


def test_relative_errors_are_ours_over_the_papers_minus_one():
    t = it2fpid.reproduce()
    for name, row in t.items():
        paper = it2fpid.PAPER_TABLE_II[name]
        rel = row["relative_error"]
        assert rel["error"] == pytest.approx(row["error"] / paper["mse"] - 1)
        assert rel["overshoot"] == pytest.approx(row["overshoot"] / paper["overshoot"] - 1)
        if row["rise_time"] is not None:
            assert rel["rise_time"] == pytest.approx(row["rise_time"] / paper["rise_time"] - 1)
        if name == "PS-1" or row["settling_time"] is None:
            assert rel["settling_time"] is None
    json.dumps(t)


# --- calibration --------------------------------------------------------------------------

SMALL = {"budget": 16, "chains": 2, "robustness_samples": 3, "hover_time": 4.0}


@pytest.fixture(scope="module")
def small_calibration():
    return it2fpid.calibrate(seed=3, **SMALL)


@pytest.mark.slow
def test_calibration_is_deterministic_and_parallel_equals_serial(small_calibration):
    assert it2fpid.calibrate(seed=3, parallel=False, **SMALL) == small_calibration
    other = it2fpid.calibrate(seed=4, **SMALL)
    assert other["setup"] != small_calibration["setup"]
    json.dumps(small_calibration)


@pytest.mark.slow
def test_calibration_reports_a_real_flight_and_its_objective(small_calibration):
    c = small_calibration
    s = c["setup"]
    assert c["evaluations"] <= SMALL["budget"]
    # the reported table is what reproduce flies with the setup found
    kw = {k: s[k] for k in ("kp", "kd", "ka", "kb", "reference")}
    if s["reference"] == "line":
        kw["speed"] = s["speed"]
    t = it2fpid.reproduce(metrics=s["metric"], hover_time=SMALL["hover_time"], **kw)
    for name in ("PS-1", "PS-2", "PS-3"):
        for key in ("error", "overshoot", "rise_time", "settling_time", "stable"):
            assert c["table"][name][key] == t[name][key]
    # the objective: squared log-ratios + penalties, recomputed here
    paper = it2fpid.PAPER_TABLE_II
    total = 0.0
    for entry in it2fpid.TABLE_ENTRIES:
        name, key = entry.split(" ")
        ours = c["table"][name][key]
        ours = SMALL["hover_time"] if ours is None else ours
        ours = max(ours, 1e-3 if key == "overshoot" else 1e-9)
        total += math.log(ours / paper[name]["mse" if key == "error" else key]) ** 2
    total += 1.0 if c["table"]["PS-1"]["settling_time"] is not None else 0.0
    total += 0.5 * sum(not v for v in c["claims"].values())
    if not all(c["table"][n]["stable"] for n in c["table"]):
        total = 1000.0
    assert c["objective"] == pytest.approx(total, rel=1e-12)
    assert [r["level"] for r in c["robustness"]] == [0.1, 0.2]
    assert all(r["samples"] == 3 for r in c["robustness"])


@pytest.mark.parametrize(
    "kwargs,exc,name",
    [
        ({"budget": 3, "chains": 1}, ValueError, "budget"),
        ({"budget": 0}, ValueError, "budget"),
        ({"budget": -1}, ValueError, "budget"),
        ({"budget": 2.5}, TypeError, "budget"),
        ({"chains": 0}, ValueError, "chains"),
        ({"seed": -1}, ValueError, "seed"),
        ({"kp": (1.0, 0.5)}, ValueError, "kp"),
        ({"kd": (0.0, 1.0)}, ValueError, "kd"),
        ({"speed": 3.0}, TypeError, "speed"),
        ({"references": ["spline"]}, ValueError, "references"),
        ({"references": []}, ValueError, "references"),
        ({"metrics": ["all/mse"]}, ValueError, "metrics"),
        ({"settle_penalty": -1.0}, ValueError, "settle_penalty"),
        ({"controller": "pid"}, TypeError, "controller"),
        ({"hover_time": 0.0}, ValueError, "hover_time"),
    ],
)
def test_bad_calibration_arguments_are_named(kwargs, exc, name):
    with pytest.raises(exc, match=name):
        it2fpid.calibrate(**{"budget": 8, "chains": 1, "robustness_samples": 0, **kwargs})


def test_fig8_behaviours_hold_on_the_reproduction(flights):
    """The paper's description of Fig. 8 as measurable criteria, stated before calibrating:
    PS-1 is oscillatory (the most target crossings outside the band, the most overshoot);
    PS-3 is slow (the longest rise, at least 1.5x PS-1's, the least overshoot); PS-2 is fast
    without oscillation (rises before PS-3, fewer crossings than PS-1, settles, at most half
    PS-1's overshoot)."""
    m = {n: f["metrics"] for n, f in flights.items()}
    crossings = {n: sum(s["crossings"] for s in v["steps"]) for n, v in m.items()}
    os_ = {n: v["overshoot"] for n, v in m.items()}
    rise = {n: v["rise_time"] for n, v in m.items()}
    assert all(v["stable"] for v in m.values())
    assert crossings["PS-1"] > max(crossings["PS-2"], crossings["PS-3"]), crossings
    assert os_["PS-1"] > max(os_["PS-2"], os_["PS-3"]), os_
    assert None not in rise.values()
    assert rise["PS-3"] > max(rise["PS-1"], rise["PS-2"]) and rise["PS-3"] >= 1.5 * rise["PS-1"]
    assert os_["PS-3"] < min(os_["PS-1"], os_["PS-2"]), os_
    assert rise["PS-2"] < rise["PS-3"] and crossings["PS-2"] < crossings["PS-1"]
    assert m["PS-2"]["settling_time"] is not None and os_["PS-2"] <= 0.5 * os_["PS-1"]


@pytest.mark.slow
def test_calibration_alternatives_satisfy_their_constraint(small_calibration):
    alt = small_calibration["alternatives"]
    assert list(alt) == ["all claims hold", "PS-1 never settles"]
    if alt["all claims hold"] is not None:
        assert all(alt["all claims hold"]["claims"].values())
    if alt["PS-1 never settles"] is not None:
        assert alt["PS-1 never settles"]["table"]["PS-1"]["settling_time"] is None
    for a in alt.values():  # never better than the best: the best is over every point
        assert a is None or a["objective"] >= small_calibration["objective"]


@pytest.mark.slow
def test_cli_calibrate_prints_the_match_and_writes_json(tmp_path, capsys):
    from it2fpid import cli

    path = tmp_path / "cal.json"
    args = ["calibrate", "--budget", "8", "--chains", "1", "--samples", "1", "--json", str(path)]
    assert cli.main(args) == 0
    out = capsys.readouterr().out
    assert "best setup" in out and "claims of Section IV-C" in out and "PS-3 rise_time" in out
    assert json.loads(path.read_text())["budget"] == 8
    assert cli.main(["calibrate", "--budget", "2", "--chains", "1"]) == 2
    assert "budget" in capsys.readouterr().err
