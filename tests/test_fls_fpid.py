"""A fuzzy PID on any two-input ``it2fpid.fls`` system: ``fly(system=)``, a ``"system"`` in a
controller of ``montecarlo`` and ``tune``, and what cannot be one refused by name."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import it2fpid
from it2fpid import fls

INF = float("inf")


def table1(alpha: float) -> fls.TSK:
    """Table I through ``fls``: N, Z, P triangles (shoulders outside), lower = alpha * upper."""
    npz = {
        "N": fls.tri(-INF, -1, 0, alpha=alpha),
        "Z": fls.tri(-1, 0, 1, alpha=alpha),
        "P": fls.tri(0, 1, INF, alpha=alpha),
    }
    rules = [
        f"if s1 is {a} and s2 is {b} then phi = {max(-1, min(1, i + j - 2))}"
        for j, b in enumerate("NZP")
        for i, a in enumerate("NZP")
    ]
    return fls.TSK({"s1": npz, "s2": npz}, rules)


def gaussian() -> fls.TSK:
    """Table I's rules on Gaussian sets of uncertain standard deviation."""
    npz = {k: fls.gauss(m, (0.3, 0.5)) for k, m in (("N", -1), ("Z", 0), ("P", 1))}
    rules = [
        f"if s1 is {a} and s2 is {b} then phi = {max(-1, min(1, i + j - 2))}"
        for j, b in enumerate("NZP")
        for i, a in enumerate("NZP")
    ]
    return fls.TSK({"s1": npz, "s2": npz}, rules)


def test_table1_through_fls_flies_the_papers_controller() -> None:
    # PS-2 and PS-3: the default preset's PS-1 is sensitive to rounding (rust/tests/fls_fpid.rs)
    for alpha in (0.5, 0.9):
        a = it2fpid.fly(alpha, alpha, n_waypoints=3)
        b = it2fpid.fly(system=table1(alpha), n_waypoints=3)
        assert b["alpha1"] is None and b["alpha2"] is None
        ea, eb = a["metrics"]["error"], b["metrics"]["error"]
        assert abs(ea - eb) <= 1e-9 * ea, (alpha, ea, eb)


def test_a_gaussian_system_flies_and_flies_otherwise() -> None:
    a = it2fpid.fly(0.5, 0.5, n_waypoints=3)
    g = it2fpid.fly(system=gaussian(), n_waypoints=3)
    assert g["metrics"]["stable"]
    assert abs(g["metrics"]["error"] - a["metrics"]["error"]) > 1e-3 * a["metrics"]["error"]


def test_fly_refuses_what_is_not_a_fuzzy_pid_naming_the_parameter() -> None:
    with pytest.raises(TypeError, match="alpha1 and alpha2, or system="):
        it2fpid.fly()
    with pytest.raises(ValueError, match="alpha1"):
        it2fpid.fly(0.5, None, system=table1(0.5))
    with pytest.raises(TypeError, match="system must be an it2fpid.fls.TSK"):
        it2fpid.fly(system="table1")
    npz = {"N": fls.tri(-INF, -1, 0), "P": fls.tri(0, 1, INF)}
    three = fls.TSK({"a": npz, "b": npz, "c": npz}, ["if a is N then phi = -1"])
    with pytest.raises(ValueError, match="system.*3 inputs"):
        it2fpid.fly(system=three)
    gap = fls.TSK({"s1": npz, "s2": npz}, ["if s1 is N then phi = -1"])
    with pytest.raises(ValueError, match=r"system.*\(0, -1\)"):
        it2fpid.fly(system=gap)
    with pytest.raises(ValueError, match="system.*not by the PID"):
        it2fpid.fly(system=table1(0.5), controller="pid")


def test_a_montecarlo_contender_flies_its_system_and_its_setting_reads_back() -> None:
    kw = dict(wind="light", n_waypoints=2, seed=3, parallel=False)
    g = {"name": "gauss", "system": gaussian()}
    r = it2fpid.montecarlo(["PS-2", g], 2, **kw)
    setting = r["controllers"][1]
    assert setting["name"] == "gauss" and isinstance(setting["system"], fls.TSK)
    assert "alpha" not in setting
    again = it2fpid.montecarlo([setting], 2, **kw)
    assert [x["error"] for x in again["runs"]] == [x["error"] for x in r["runs"][2:]]
    # the same system as Table I at PS-2's FOU is PS-2, to rounding
    t = it2fpid.montecarlo(["PS-2", {"name": "t", "system": table1(0.5)}], 2, **kw)
    for a, b in zip(t["runs"][:2], t["runs"][2:]):
        assert abs(a["error"] - b["error"]) <= 1e-9 * a["error"]
    with pytest.raises(ValueError, match=r"controllers\[0\]\.system.*not by the PID"):
        it2fpid.montecarlo([{"controller": "pid", "system": gaussian()}], 1, **kw)
    with pytest.raises(ValueError, match=r"controllers\[0\]\.alpha"):
        it2fpid.montecarlo([{"alpha": 0.5, "system": gaussian()}], 1, **kw)
    with pytest.raises(TypeError, match=r"controllers\[0\]\.system"):
        it2fpid.montecarlo([{"system": 1.0}], 1, **kw)


def test_tune_keeps_the_system_and_refuses_a_free_alpha() -> None:
    start = {"name": "gauss", "system": gaussian()}
    with pytest.raises(ValueError, match="free_alpha"):
        it2fpid.tune(start, free_alpha=True, budget=40, n_waypoints=2)
    r = it2fpid.tune(start, budget=12, chains=1, n_waypoints=2, parallel=False)
    c = r["controller"]
    assert isinstance(c["system"], fls.TSK) and c["name"] == "gauss"
    # the tuned setting is a controllers= item that flies its system
    m = it2fpid.montecarlo([c], 1, n_waypoints=2, parallel=False)
    assert m["runs"][0]["error"] is not None


def test_a_system_setting_pickles() -> None:
    r = it2fpid.montecarlo([{"name": "g", "system": gaussian()}], 1, n_waypoints=2)
    s = pickle.loads(pickle.dumps(r["controllers"][0]))
    x = [[0.3, -0.2], [0.9, 0.1]]
    assert list(s["system"].evaluate(x)) == list(gaussian().evaluate(x))


def test_the_table_i_only_transforms_refuse_a_system() -> None:
    from it2fpid import _core

    c = {"name": "gauss", "system": gaussian()}
    with pytest.raises(ValueError, match="small-signal gains are not derived"):
        _core._linear_null(c)
    with pytest.raises(ValueError, match="alpha.*has no meaning"):
        _core._at_alpha(c, 0.5)


def mamdani() -> fls.Mamdani:
    """Table I's shape as a Mamdani system: output sets NB, Z, PB at -1, 0, 1."""
    npz = {
        "N": fls.tri(-INF, -1, 0, alpha=0.5),
        "Z": fls.tri(-1, 0, 1, alpha=0.5),
        "P": fls.tri(0, 1, INF, alpha=0.5),
    }
    out = {
        "NB": fls.tri(-2, -1, 0, alpha=0.5),
        "Z": fls.tri(-1, 0, 1, alpha=0.5),
        "PB": fls.tri(0, 1, 2, alpha=0.5),
    }
    names = {-1: "NB", 0: "Z", 1: "PB"}
    rules = [
        f"if s1 is {a} and s2 is {b} then phi is {names[max(-1, min(1, i + j - 2))]}"
        for j, b in enumerate("NZP")
        for i, a in enumerate("NZP")
    ]
    return fls.Mamdani(
        {"s1": npz, "s2": npz}, {"phi": out}, rules, domains={"phi": (-1.5, 1.5)}, method="cos"
    )


def test_the_fuzzy_pid_class_takes_a_system() -> None:
    import copy

    a = it2fpid.FuzzyPID(0.5, 0.5, 1.0, 0.5, 2.0, 1.0)
    b = it2fpid.FuzzyPID(None, None, 1.0, 0.5, 2.0, 1.0, system=table1(0.5))
    for k in range(200):
        e, de = 1.5 * np.sin(0.05 * k), np.cos(0.11 * k)
        assert abs(a.step(e, de, 0.01) - b.step(e, de, 0.01)) <= 1e-14
    c = pickle.loads(pickle.dumps(b))
    d = copy.deepcopy(b)
    assert c.step(0.3, -0.2, 0.01) == d.step(0.3, -0.2, 0.01) == b.step(0.3, -0.2, 0.01)
    assert "system=" in repr(b) and "alpha1=None" in repr(b)
    with pytest.raises(ValueError, match="alpha1"):
        it2fpid.FuzzyPID(0.5, None, 1.0, 0.5, 2.0, 1.0, system=table1(0.5))
    with pytest.raises(TypeError, match="alpha1"):
        it2fpid.FuzzyPID(None, None, 1.0, 0.5, 2.0, 1.0)
    # JSON: the system by its sets and rules, the memory kept
    j = it2fpid.FuzzyPID.from_dict(json.loads(json.dumps(b.to_dict(), allow_nan=False)))
    assert j.step(0.1, 0.2, 0.01) == b.step(0.1, 0.2, 0.01)
    assert it2fpid.FuzzyPID(0.5, 0.5, 1.0, 0.5, 2.0, 1.0).to_dict()["system"] is None
    m = it2fpid.FuzzyPID(None, None, 1.0, 0.5, 2.0, 1.0, system=mamdani())
    assert np.isfinite(m.step(0.4, 0.1, 0.01))


def test_a_mamdani_system_flies_and_comes_back_from_a_study() -> None:
    f = it2fpid.fly(system=mamdani(), n_waypoints=3)
    assert f["metrics"]["stable"]
    r = it2fpid.montecarlo([{"name": "m", "system": mamdani()}], 1, n_waypoints=2)
    back = r["controllers"][0]["system"]
    assert isinstance(back, fls.Mamdani) and back == mamdani()
    x = [[0.3, -0.2], [-0.9, 0.4]]
    assert np.array_equal(back.evaluate(x), mamdani().evaluate(x))


def test_a_system_with_the_authors_law_is_refused_and_a_copy_keeps_the_memory() -> None:
    import copy

    with pytest.raises(ValueError, match="law"):
        it2fpid.fly(system=table1(0.5), law="authors", n_waypoints=2)
    c = it2fpid.FuzzyPID(None, None, 1.0, 0.5, 2.0, 1.0, system=mamdani())
    c.step(0.3, 0.1, 0.01)
    for d in (copy.copy(c), copy.deepcopy(c)):
        assert d.integral == c.integral != 0.0
        assert d.step(0.1, 0.0, 0.01) == copy.copy(c).step(0.1, 0.0, 0.01)


def test_a_fuzzy_pid_file_with_a_system_in_constructor_form_loads(tmp_path) -> None:
    c = it2fpid.FuzzyPID(None, None, 1.0, 0.5, 2.0, 1.0, system=gaussian())
    d = c.to_dict()
    d["system"] = {"type": "fls.TSK", "data": fls.to_plain(gaussian())}
    back = it2fpid.FuzzyPID.from_dict(json.loads(json.dumps(d)))
    assert back.step(0.2, -0.1, 0.01) == c.step(0.2, -0.1, 0.01)
    with pytest.raises(ValueError, match="kind"):
        fls.from_plain("Spline", {})
    with pytest.raises(ValueError, match="nan"):
        fls._plain(float("nan"), "x")
