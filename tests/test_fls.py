"""it2fpid.fls: sets, rules, TSK systems and type reducers against their definitions."""

from __future__ import annotations

import math
import pathlib
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import it2fpid
from it2fpid import fls

INF = math.inf
KM_FAMILY = ("exact", "km", "ekm", "iasc", "eiasc")


# --- sets -------------------------------------------------------------------------------


def test_sets_evaluate_vectorised_with_the_shape_of_x():
    s = fls.tri(-1, 0, 1, alpha=0.5)
    lo, up = s(np.zeros((2, 3)))
    assert lo.shape == up.shape == (2, 3)
    assert np.all(lo == 0.5) and np.all(up == 1.0)
    lo, up = s([-0.5, 0.5, 2.0])
    assert lo.tolist() == [0.25, 0.25, 0.0] and up.tolist() == [0.5, 0.5, 0.0]
    assert np.isnan(s(float("nan"))[0])


def test_shapes_follow_matlab():
    x = np.linspace(-3, 3, 61)
    _, up = fls.gauss(0.5, 0.7)(x)
    assert np.allclose(up, np.exp(-((x - 0.5) ** 2) / (2 * 0.7**2)), rtol=0, atol=1e-15)
    _, up = fls.gbell(2, 1.5, 0.2)(x)
    assert np.allclose(up, 1 / (1 + np.abs((x - 0.2) / 2) ** 3), rtol=0, atol=1e-15)
    _, up = fls.sigmoid(3, 0.1)(x)
    assert np.allclose(up, 1 / (1 + np.exp(-3 * (x - 0.1))), rtol=0, atol=1e-15)
    _, up = fls.trap(-1, 0, 1, 2)(x)
    assert np.allclose(up, np.clip(np.minimum(x + 1, 2 - x), 0, 1), rtol=0, atol=1e-15)
    # shoulders
    _, up = fls.trap(-INF, -INF, -1, 0)(x)
    assert np.allclose(up, np.clip(-x, 0, 1), rtol=0, atol=1e-15)


def test_lower_scale_and_lag_are_matlabs():
    # the lower MF starts to rise where the upper one reaches the lag and peaks at the scale
    s = fls.tri(0, 1, 2, lower_scale=0.8, lower_lag=(0.2, 0.5))
    x = np.linspace(0, 2, 201)
    lo, up = s(x)
    lag = np.where(x < 1, 0.2, 0.5)
    want = 0.8 * np.maximum(0, (up - lag) / (1 - lag))
    assert np.allclose(lo, want, rtol=0, atol=1e-15)
    # MATLAB's defaults: scale 1, lag 0.2
    lo, up = fls.tri(0, 1, 2, lower_scale=1.0)(0.6)
    assert math.isclose(float(lo), (0.6 - 0.2) / 0.8, abs_tol=1e-15)


def test_uncertain_gaussians_are_mendels():
    x = np.linspace(-4, 4, 81)
    g = lambda m, s: np.exp(-((x - m) ** 2) / (2 * s**2))  # noqa: E731
    lo, up = fls.gauss((-0.5, 0.5), 1.0)(x)
    assert np.allclose(up, np.where(x < -0.5, g(-0.5, 1), np.where(x > 0.5, g(0.5, 1), 1)))
    assert np.allclose(lo, np.where(x <= 0, g(0.5, 1), g(-0.5, 1)))
    lo, up = fls.gauss(0.2, (0.5, 1.0))(x)
    assert np.allclose(lo, g(0.2, 0.5)) and np.allclose(up, g(0.2, 1.0))


def test_a_lower_mf_above_the_upper_one_is_a_value_error_naming_it():
    with pytest.raises(ValueError, match=r"invalid lower = .*must not exceed the upper MF"):
        fls.tri(-1, 0, 1, lower=(-1.5, 0, 1, 0.5))
    with pytest.raises(ValueError, match="invalid lower"):
        fls.pair(fls.tri(-1, 0, 1), fls.gauss(0, 0.2))  # the tails stick out
    with pytest.raises(ValueError, match="invalid lower"):
        fls.gauss(0, 1, lower=(0, 1.5, 0.5))
    assert fls.pair(fls.gauss(0, 1), fls.tri(-0.5, 0, 0.5)).is_type1 is False
    with pytest.raises(ValueError, match="invalid sigma"):
        fls.gauss(0, (1.0, 0.5))


def test_bad_set_parameters_are_named():
    with pytest.raises(ValueError, match="invalid upper"):
        fls.tri(1, 0, 2)
    with pytest.raises(ValueError, match="invalid lower_scale"):
        fls.tri(0, 1, 2, lower_scale=0)
    with pytest.raises(ValueError, match="invalid lower_lag"):
        fls.tri(0, 1, 2, lower_lag=1.0)
    with pytest.raises(ValueError, match="invalid lower_scale"):
        fls.tri(0, 1, 2, alpha=1.5)
    with pytest.raises(TypeError, match="a must be a real number"):
        fls.tri("0", 1, 2)
    with pytest.raises(TypeError, match="one of lower="):
        fls.tri(0, 1, 2, alpha=0.5, lower_scale=0.5)
    with pytest.raises(TypeError):
        fls.tri(0, 1, 2, beta=0.5)  # type: ignore[call-arg]
    with pytest.raises(ValueError, match="type-1"):
        fls.pair(fls.tri(0, 1, 2, alpha=0.5), fls.tri(0, 1, 2))


# --- systems ----------------------------------------------------------------------------


def npz(alpha: float) -> dict[str, fls.IT2Set]:
    return {
        "N": fls.tri(-INF, -1, 0, alpha=alpha),
        "Z": fls.tri(-1, 0, 1, alpha=alpha),
        "P": fls.tri(0, 1, INF, alpha=alpha),
    }


def table1(a1: float, a2: float, reducer: str = "exact") -> fls.TSK:
    """Table I (rust/fuzzy/rules.rs) as index rows: consequent clamp(i1 + i2) of -1/0/1."""
    rows = [(i1, i2, max(-1, min(1, i1 + i2 - 4))) for i2 in (1, 2, 3) for i1 in (1, 2, 3)]
    return fls.TSK({"s1": npz(a1), "s2": npz(a2)}, rows, outputs=["phi"], reducer=reducer)


@pytest.mark.parametrize(("a1", "a2"), [(1.0, 1.0), (0.5, 0.5), (0.2, 0.9), (1e-3, 0.7)])
def test_table1_built_with_fls_is_the_fuzzy_core_to_the_bit(a1, a2):
    g = np.linspace(-1.3, 1.3, 53)
    s1, s2 = (v.ravel() for v in np.meshgrid(g, g))
    sys = table1(a1, a2)
    core = it2fpid.FuzzySystem(None, a1, a2)
    X = np.stack([s1, s2], axis=1)
    y = sys.evaluate(X)
    assert np.array_equal(y, core.evaluate(s1, s2))  # the same bits
    yl, yr = sys.interval(X)
    cl, cr = core.type_reduce(s1, s2)
    assert np.array_equal(yl, cl) and np.array_equal(yr, cr)
    assert np.max(np.abs(y - it2fpid.fuzzy_map(s1, s2, a1, a2))) <= 1e-15
    for red in ("km", "ekm", "iasc", "eiasc"):
        assert np.max(np.abs(sys.evaluate(X, red) - y)) <= 1e-15, red
    lower, upper = core.firing(s1, s2)
    f = sys.firing(X)
    assert np.array_equal(f[..., 0], lower.reshape(len(s1), 9))
    assert np.array_equal(f[..., 1], upper.reshape(len(s1), 9))


def test_text_rules_index_rows_and_dict_inputs_agree():
    sets = npz(0.6)
    text = fls.TSK(
        {"e": sets, "de": sets},
        [
            "if e is N and de is not P then u = -1",
            "if e is Z or de is Z then u = [-0.2, 0.1] with 0.5",
            "if e is P then u = 1",
        ],
    )
    rows = fls.TSK(
        {"e": sets, "de": sets},
        [(1, -3, -1), (2, 0, (-0.2, 0.1)), (3, 0, 1)],
        outputs=["u"],
    )
    # "or" has no index-row form: compare the rows without it
    assert rows.rules[0] == "if e is N and de is not P then u = -1.0"
    rng = np.random.default_rng(1)
    X = rng.uniform(-1.2, 1.2, (200, 2))
    d = {"e": X[:, 0], "de": X[:, 1]}
    assert np.array_equal(text.evaluate(X), text.evaluate(d))
    assert text.evaluate(X[0]).shape == ()
    assert text.firing(X).shape == (200, 3, 2)
    f = text.firing(X)
    assert np.all((0 <= f[..., 0]) & (f[..., 0] <= f[..., 1]) & (f[..., 1] <= 1))
    # rule 2 is "or" with weight 0.5: probabilistic sum of the clauses, halved
    lo_e, up_e = sets["Z"](X[:, 0])
    lo_d, up_d = sets["Z"](X[:, 1])
    assert np.allclose(f[:, 1, 1], 0.5 * (up_e + up_d - up_e * up_d), rtol=0, atol=1e-15)
    assert np.allclose(f[:, 1, 0], 0.5 * (lo_e + lo_d - lo_e * lo_d), rtol=0, atol=1e-15)


def test_order1_several_outputs_and_interval_consequents():
    s = {"lo": fls.tri(-INF, 0, 1, alpha=0.6), "hi": fls.tri(0, 1, INF, alpha=0.6)}
    tsk = fls.TSK(
        {"x": s},
        ["if x is lo then u = 1 - x, v = [-1, 0]", "if x is hi then u = 2*x, v = [0, 1]"],
        t_norm="min",
    )
    assert tsk.outputs == ("u", "v") and tsk.order == 1
    y = tsk.evaluate([[0.0], [0.5]])
    assert y.shape == (2, 2)
    assert y[0].tolist() == [1.0, -0.5]
    yl, yr = tsk.interval([[0.5]])
    assert np.allclose(yl[0], [0.6875, -0.625]) and np.allclose(yr[0], [0.8125, 0.625])


def test_rule_errors_name_the_rule_and_the_place():
    sets = npz(0.5)
    with pytest.raises(ValueError, match=r'invalid rules\[1\] = .*unknown set "Q"'):
        fls.TSK({"e": sets}, ["if e is N then u = 1", "if e is Q then u = 1"])
    with pytest.raises(ValueError, match="mixed"):
        fls.TSK({"e": sets, "d": sets}, ["if e is N and d is N or e is P then u = 1"])
    with pytest.raises(ValueError, match="invalid reducer"):
        fls.TSK({"e": sets}, ["if e is N then u = 1"], reducer="nope")
    with pytest.raises(ValueError, match="invalid t_norm"):
        fls.TSK({"e": sets}, ["if e is N then u = 1"], t_norm="max")
    with pytest.raises(TypeError, match="reducer must be a str"):
        fls.TSK({"e": sets}, ["if e is N then u = 1"], reducer=3)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"invalid rules\[0\]\[0\] = 4"):
        fls.TSK({"e": sets}, [(4, 1.0)])
    tsk = fls.TSK({"e": sets}, ["if e is N then u = 1"])
    with pytest.raises(ValueError, match="invalid X"):
        tsk.evaluate(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="invalid X key 'x'"):
        tsk.evaluate({"x": [0.0]})
    with pytest.raises(TypeError, match="X must be real numbers"):
        tsk.evaluate([["a"]])


def test_no_rule_firing_is_a_value_error_naming_the_point_never_nan():
    tsk = fls.TSK({"x": {"z": fls.tri(-1, 0, 1)}}, ["if x is z then y = 1"])
    with pytest.raises(ValueError, match="no rule fires at point 1"):
        tsk.evaluate([[0.5], [3.0]])
    # NaN in, NaN out (a missing value, not a degenerate reduction)
    assert np.isnan(tsk.evaluate([[float("nan")]])[0])


@pytest.mark.parametrize("reducer", fls.REDUCERS)
def test_a_consequent_not_finite_at_a_point_is_a_value_error_naming_it(reducer):
    z = {"z": fls.tri(-1, 0, 1, alpha=0.5)}
    inf = float("inf")
    # 0 * inf is NaN; the rule on `z` does not fire at inf and does not count
    for rules, rule in (
        (["if x is not z then u = 0 x"], 0),
        (["if x is not z then u = 1", "if x is not z then u = [-1, 1] x"], 1),
    ):
        tsk = fls.TSK({"x": z}, rules, reducer=reducer)
        with pytest.raises(ValueError, match=f"the consequent of rule {rule} is .* at point 1"):
            tsk.evaluate([[2.0], [inf], [3.0]])
        with pytest.raises(ValueError, match=f"the consequent of rule {rule} is .* at point 0"):
            tsk.evaluate([inf])
    tsk = fls.TSK(
        {"x": z}, ["if x is z then u = 0.5 x", "if x is not z then u = 1"], reducer=reducer
    )
    assert tsk.evaluate([[inf], [-inf]]).tolist() == [1.0, 1.0]


def test_a_large_call_runs_and_matches_the_small_one():
    sys = table1(0.5, 0.5, reducer="ekm")
    rng = np.random.default_rng(2)
    X = rng.uniform(-1.5, 1.5, (50_000, 2))
    y = sys.evaluate(X)
    assert np.array_equal(y[:100], sys.evaluate(X[:100]))
    assert np.max(np.abs(y - it2fpid.fuzzy_map(X[:, 0], X[:, 1], 0.5, 0.5))) <= 1e-14


def test_sets_and_systems_pickle_and_copy():
    import copy
    import pickle

    sets = {
        "N": fls.tri(-INF, -1, 0, lower_scale=0.7, lower_lag=(0.1, 0.2)),
        "Z": fls.pair(fls.gauss(0, 0.5), fls.tri(-0.5, 0, 0.5)),
        "P": fls.gauss((0.8, 1.2), 0.4),
    }
    tsk = fls.TSK({"e": sets}, [(1, -1), (2, (0, 0.5)), (3, 1)], reducer="bmm", bmm=(0.3, 0.7))
    x = np.linspace(-2, 2, 41)[:, None]
    for clone in (pickle.loads(pickle.dumps(tsk)), copy.deepcopy(tsk)):
        assert np.array_equal(clone.evaluate(x), tsk.evaluate(x))
        assert clone.rules == tsk.rules and clone.reducer == "bmm"
    for s in sets.values():
        assert [v.tolist() for v in pickle.loads(pickle.dumps(s))(x)] == [v.tolist() for v in s(x)]


# --- reducers ---------------------------------------------------------------------------


def brute(lower, upper, c):
    """Every switch point of each end over the firing rules sorted by consequent."""
    keep = upper > 0
    lower, upper, c = lower[keep], upper[keep], c[keep]
    o = np.argsort(c, kind="stable")
    f, F, c = lower[o], upper[o], c[o]
    lo, hi = math.inf, -math.inf
    for k in range(len(c) + 1):
        # each candidate's weights relative to its largest: tiny degrees do not underflow
        wl = np.concatenate([F[:k], f[k:]])
        wr = np.concatenate([f[:k], F[k:]])
        wl = wl / wl.max() if wl.max() > 0 else wl
        wr = wr / wr.max() if wr.max() > 0 else wr
        if wl.sum() > 0:
            lo = min(lo, float(wl @ c / wl.sum()))
        if wr.sum() > 0:
            hi = max(hi, float(wr @ c / wr.sum()))
    return lo, hi


# degrees 0 or within 1e6 of each other: a degree below the rounding of the others' sums
# (1e-17 beside 1) can be lost to the iterations, which compare rounded means (exact keeps it)
degree = st.one_of(st.just(0.0), st.just(1.0), st.floats(1e-6, 1))
consequent = st.one_of(st.sampled_from([-1.0, -0.5, 0.0, 0.5, 1.0]), st.floats(-10, 10))
rules = st.lists(st.tuples(degree, degree, consequent), min_size=1, max_size=10)


@settings(max_examples=400, deadline=None)
@given(rules, st.booleans(), st.one_of(st.just(0), st.integers(-1070, 0)))
def test_km_family_equals_the_brute_force(spec, zero_lower, k):
    a, b, c = (np.array(v, dtype=float) for v in zip(*spec))
    # every degree times one power of two, down to the subnormals
    a, b = np.ldexp(a, k), np.ldexp(b, k)
    lower = np.zeros_like(a) if zero_lower else np.minimum(a, b)
    upper = np.maximum(a, b)
    if not np.any(upper > 0):
        for red in fls.REDUCERS:
            with pytest.raises(ValueError, match="no rule fires"):
                fls.reduce(lower, upper, c, red)
        return
    lo, hi = brute(lower, upper, c)
    scale = max(1.0, float(np.max(np.abs(c))))
    for red in KM_FAMILY:
        out = fls.reduce(lower, upper, c, red)
        assert abs(out["y_l"] - lo) <= 1e-12 * scale, red
        assert abs(out["y_r"] - hi) <= 1e-12 * scale, red
        assert out["y"] == 0.5 * (out["y_l"] + out["y_r"])


@settings(max_examples=300, deadline=None)
@given(rules, st.floats(0, 1))
def test_wm_brackets_and_nt_bmm_match_their_formulas(spec, m):
    a, b, c = (np.array(v, dtype=float) for v in zip(*spec))
    lower, upper = np.minimum(a, b), np.maximum(a, b)
    keep = upper > 0
    if not np.any(keep):
        return
    lo, hi = brute(lower, upper, c)
    f, F, ck = lower[keep], upper[keep], c[keep]
    one = bool(np.all(ck == ck[0]))
    tol = 1e-12 * max(1.0, float(np.max(np.abs(c))))
    if f.sum() > 0 or one:
        w = fls.reduce(lower, upper, c, "wm")
        (ol, il), (ir, or_) = w["bounds_l"], w["bounds_r"]
        assert ol - tol <= lo <= il + tol and ir - tol <= hi <= or_ + tol
    else:
        with pytest.raises(ValueError, match="positive sum of lower"):
            fls.reduce(lower, upper, c, "wm")
    nt = fls.reduce(lower, upper, c, "nt")
    assert abs(nt["y"] - ((f + F) @ ck) / (f + F).sum()) <= tol
    if f.sum() > 0 and not one:
        bmm = fls.reduce(lower, upper, c, "bmm", bmm=(m, 1 - m))
        want = m * (f @ ck) / f.sum() + (1 - m) * (F @ ck) / F.sum()
        assert abs(bmm["y"] - want) <= tol


def test_the_degenerate_cases_follow_one_contract():
    for red in fls.REDUCERS:
        out = fls.reduce([0.0], [0.3], [0.7], red)
        assert (out["y_l"], out["y_r"], out["y"]) == (0.7, 0.7, 0.7), red
    for red in KM_FAMILY:
        out = fls.reduce([0, 0, 0], [1, 0.5, 1], [-1, 0, 1], red)
        assert (out["y_l"], out["y_r"]) == (-1.0, 1.0), red
    out = fls.reduce([0.1, 0.2], [0.5, 0.6], [[-1, -0.5], [0.5, 1]], "km")
    assert out["y_l"] < out["y_r"] and out["switch_l"] == 1
    with pytest.raises(ValueError, match="firing interval of rule 0"):
        fls.reduce([0.6], [0.5], [1.0])
    with pytest.raises(ValueError, match="consequent of rule 0"):
        fls.reduce([0.1], [0.5], [[1.0, 0.0]])
    with pytest.raises(ValueError, match="invalid m"):
        fls.reduce([0.1], [0.5], [1.0], "bmm", bmm=(-1, 0.5))


def test_the_km_family_agrees_with_pyit2fls():
    pyit2fls = pytest.importorskip("pyit2fls")
    rng = np.random.default_rng(3)
    for _ in range(50):
        n = int(rng.integers(2, 9))
        c = rng.uniform(-1, 1, n)
        a, b = rng.uniform(0, 1, (2, n))
        lower, upper = np.minimum(a, b), np.maximum(a, b)
        # PyIT2FLS rows: [consequent left, consequent right, lower firing, upper firing]; it
        # iterates until successive iterates agree to 1e-6, on the feasible side of the optimum
        intervals = np.column_stack([c, c, lower, upper])
        for ours, theirs in (("km", pyit2fls.KM_algorithm), ("eiasc", pyit2fls.EIASC_algorithm)):
            left, right = theirs(intervals)
            out = fls.reduce(lower, upper, c, ours)
            assert out["y_l"] <= left + 1e-12 and left - out["y_l"] <= 1e-6
            assert out["y_r"] >= right - 1e-12 and out["y_r"] - right <= 1e-6


# --- files --------------------------------------------------------------------------------

DATA = pathlib.Path(__file__).parent / "data"


def tri_mf(x: float, a: float, b: float, c: float) -> float:
    if x <= a or x >= c:
        return 0.0
    return (x - a) / (b - a) if x <= b else (c - x) / (c - b)


def test_the_toolbox_style_t2fis_gives_the_interval_computed_by_hand():
    """tests/data/it2_pd.t2fis, in the IT2-FLS toolbox's format: the interval at one point
    from the file's triangles (upper, lower of height h), the product of the memberships and
    the definition of the type-reduced interval (the extremes over every choice of degrees)."""
    sys = fls.read(DATA / "it2_pd.t2fis")
    assert sys.inputs == ("e", "de") and sys.outputs == ("u",) and sys.reducer == "km"
    e, de = 0.3, -0.2
    me = [
        (tri_mf(e, -2, -1, 0.2), 0.6 * tri_mf(e, -1.5, -1, -0.2)),
        (tri_mf(e, -0.8, 0, 0.8), 0.8 * tri_mf(e, -0.4, 0, 0.4)),
        (tri_mf(e, -0.2, 1, 2), 0.6 * tri_mf(e, 0.2, 1, 1.5)),
    ]
    md = [
        (tri_mf(de, -2, -1, 0.1), 0.5 * tri_mf(de, -1.8, -1, -0.3)),
        (tri_mf(de, -1, 0, 1), 0.9 * tri_mf(de, -0.5, 0, 0.5)),
        (tri_mf(de, -0.1, 1, 2), 0.5 * tri_mf(de, 0.3, 1, 1.8)),
    ]
    cons = [(-1, -0.9), (-0.6, -0.4), (-0.05, 0.05), (0.4, 0.6), (0.9, 1)]
    f = [(mi[1] * mj[1], mi[0] * mj[0]) for mi in me for mj in md]
    c = [cons[i + j] for i in range(3) for j in range(3)]
    lo, hi = math.inf, -math.inf
    for mask in range(1 << 9):
        w = [f[k][(mask >> k) & 1] for k in range(9)]
        if sum(w) > 0:
            lo = min(lo, sum(wk * ck[0] for wk, ck in zip(w, c)) / sum(w))
            hi = max(hi, sum(wk * ck[1] for wk, ck in zip(w, c)) / sum(w))
    yl, yr = sys.interval([e, de], reducer="exact")
    assert abs(yl - lo) < 1e-12 and abs(yr - hi) < 1e-12
    assert abs(sys.evaluate([e, de]) - (lo + hi) / 2) < 1e-12


def test_the_fis_example_gives_the_output_computed_by_hand():
    sys = fls.read(DATA / "tsk1.fis")
    assert sys.reducer == "exact"
    s, food = 5.0, 5.0
    p = math.exp(-(s**2) / (2 * 1.5**2))
    # rule 1: poor or rancid (0 at 5); rule 2: not poor, weight 0.5; rule 3 does not fire
    w1, w2 = p, 0.5 * (1 - p)
    want = (w1 * 5 + w2 * (s + 0.5 * food + 10)) / (w1 + w2)
    assert abs(sys.evaluate([s, food]) - want) < 1e-12


@pytest.mark.parametrize(
    ("fmt", "a1", "a2"), [("t2fis", 0.5, 0.5), ("t2fis", 0.2, 0.9), ("fis", 1, 1)]
)
def test_the_papers_system_written_and_read_is_the_fuzzy_core_to_the_bit(tmp_path, fmt, a1, a2):
    path = tmp_path / f"di_it2_fpid.{fmt}"
    fls.write(table1(a1, a2), path)
    back = fls.read(path)
    g = np.linspace(-1.3, 1.3, 53)
    s1, s2 = (v.ravel() for v in np.meshgrid(g, g))
    core = it2fpid.FuzzySystem(None, a1, a2)
    assert np.array_equal(back.evaluate(np.stack([s1, s2], axis=1)), core.evaluate(s1, s2))


def outcome(sys: fls.TSK, X: np.ndarray, reducer: str | None = None) -> object:
    """The outputs' bits, or the error's message."""
    try:
        yl, yr = sys.interval(X, reducer)
    except ValueError as e:
        return str(e)
    return np.concatenate([np.ravel(yl), np.ravel(yr)]).view(np.uint64).tolist()


finite = st.floats(-4, 4, allow_nan=False, allow_infinity=False)


@st.composite
def a_set(draw: st.DrawFn, type1: bool) -> fls.IT2Set:
    kind = draw(st.sampled_from(["tri", "trap", "gauss", "gbell", "sigmoid", "shoulder"]))
    fou: dict[str, object] = {}
    if not type1 and draw(st.booleans()):
        fou = {"alpha": draw(st.floats(0.01, 1))}
    if kind in ("tri", "shoulder"):
        a, b, c = sorted(draw(st.lists(finite, min_size=3, max_size=3, unique=True)))
        if kind == "shoulder":
            a, c = draw(st.sampled_from([(-INF, c), (a, INF)]))
        elif not type1 and not fou and draw(st.booleans()):
            h = draw(st.floats(0.01, 1))
            fou = {"lower": (a + (b - a) * draw(st.floats(0, 0.9)), b, c, h)}
        return fls.tri(a, b, c, **fou)  # type: ignore[arg-type]
    if kind == "trap":
        a, b, c, d = sorted(draw(st.lists(finite, min_size=4, max_size=4, unique=True)))
        return fls.trap(a, b, c, d, **fou)  # type: ignore[arg-type]
    if kind == "gauss":
        mean, sigma = draw(finite), draw(st.floats(0.05, 3))
        if not type1 and not fou and draw(st.booleans()):
            return fls.gauss(mean, (sigma * draw(st.floats(0.1, 1)), sigma))
        return fls.gauss(mean, sigma, **fou)  # type: ignore[arg-type]
    if kind == "gbell":
        return fls.gbell(draw(st.floats(0.1, 3)), draw(st.floats(0.3, 3)), draw(finite), **fou)  # type: ignore[arg-type]
    return fls.sigmoid(
        draw(st.sampled_from([-1, 1])) * draw(st.floats(0.2, 5)), draw(finite), **fou
    )  # type: ignore[arg-type]


@st.composite
def a_system(draw: st.DrawFn, type1: bool) -> fls.TSK:
    n_in = draw(st.integers(1, 3))
    inputs = {
        f"x{j}": {f"s{k}": draw(a_set(type1)) for k in range(draw(st.integers(1, 3)))}
        for j in range(n_in)
    }
    names = list(inputs)
    outputs = [f"y{o}" for o in range(draw(st.integers(1, 2)))]
    crisp = st.floats(-5, 5, allow_nan=False)
    interval = st.tuples(crisp, crisp).map(lambda t: (min(t), max(t)))
    rules: list[object] = []
    for _ in range(draw(st.integers(1, 6))):
        if draw(st.booleans()):
            # a text rule: and/or, not, a weight, an order-1 consequent of crisp coefficients
            j = draw(st.integers(0, n_in - 1))
            k = draw(st.integers(0, len(inputs[names[j]]) - 1))
            clauses = [f"{names[j]} is {'not ' if draw(st.booleans()) else ''}s{k}"]
            if n_in > 1:
                j2 = (j + 1) % n_in
                clauses.append(f"{names[j2]} is s0")
            joint = draw(st.sampled_from([" and ", " or "]))
            then = []
            for o in outputs:
                c = draw(interval) if not type1 and draw(st.booleans()) else None
                const = f"[{c[0]!r}, {c[1]!r}]" if c else repr(draw(crisp))
                coefs = [(x, draw(crisp)) for x in names if draw(st.booleans())]
                terms = "".join(f" + [{v!r}, {v!r}] {x}" for x, v in coefs)
                then.append(f"{o} = {const}{terms}")
            weight = f" with {draw(st.floats(0, 1))!r}" if draw(st.booleans()) else ""
            rules.append(f"if {joint.join(clauses)} then {', '.join(then)}{weight}")
        else:
            row: list[object] = [draw(st.integers(-len(inputs[x]), len(inputs[x]))) for x in names]
            if all(i == 0 for i in row):
                row[0] = 1
            row += [draw(crisp if type1 else st.one_of(crisp, interval)) for _ in outputs]
            rules.append(tuple(row))
    return fls.TSK(
        inputs,
        rules,  # type: ignore[arg-type]
        outputs=outputs,
        t_norm=draw(st.sampled_from(fls.T_NORMS)),
        reducer=draw(st.sampled_from([r for r in fls.REDUCERS if r != "bmm"])),
    )


@settings(deadline=None, max_examples=60)
@given(data=st.data())
def test_a_system_written_and_read_gives_every_output_bit_for_bit(tmp_path_factory, data):
    import pickle

    fmt = data.draw(st.sampled_from(["t2fis", "fis"]))
    sys = data.draw(a_system(type1=fmt == "fis"))
    X = np.array(
        data.draw(st.lists(st.lists(finite, min_size=3, max_size=3), min_size=1, max_size=20))
    )
    X = X[:, : len(sys.inputs)]
    path = tmp_path_factory.mktemp("files") / f"system.{fmt}"
    fls.write(sys, path)
    back = fls.read(path)
    # .fis holds no reducer: compare under the system's own
    red = sys.reducer if fmt == "fis" else None
    assert outcome(back, X, red) == outcome(sys, X, red)
    if fmt == "t2fis":
        assert back.reducer == sys.reducer
    # read -> write -> read, and the text is a fixed point
    fls.write(back, path)
    again = fls.read(path)
    assert outcome(again, X, red) == outcome(sys, X, red)
    text = path.read_text()
    fls.write(again, path)
    assert path.read_text() == text
    # a system read from a file pickles, its sets and rules as they were read
    assert outcome(pickle.loads(pickle.dumps(back)), X, red) == outcome(back, X, red)


def test_every_toolbox_reducer_name_reads():
    text = (DATA / "it2_pd.t2fis").read_text()
    for name, ours in [
        ("KM", "km"),
        ("EKM", "ekm"),
        ("IASC", "iasc"),
        ("EIASC", "eiasc"),
        ("WM", "wm"),
        ("NT", "nt"),
        ("BMM(0.9,0.3)", "bmm"),
        ("exact", "exact"),
    ]:
        data = text.replace("'Karnik-Mendel'", f"'{name}'").encode()
        assert it2fpid._core._fls_read(data, "t2fis").reducer == ours
    assert it2fpid._core._fls_read(
        text.replace("'Karnik-Mendel'", "'BMM(0.9,0.3)'").encode(), "t2fis"
    )._inner.bmm == (0.9, 0.3)


BROKEN = [
    # (what, find, replace with, the line's text, the field)
    ("a wrong count", "NumMFs=3\nMF1U='N'", "NumMFs=4\nMF1U='N'", "[Input1]", r"\[Input1\] MF4U"),
    (
        "an unknown MF",
        "'trimf',[-0.8 0 0.8 1]",
        "'spline',[-0.8 0 0.8 1]",
        "'spline'",
        r"\[Input1\] MF2U",
    ),
    (
        "a non-number",
        "'trimf',[-0.8 0 0.8 1]",
        "'trimf',[-0.8 O 0.8 1]",
        "[-0.8 O",
        r"\[Input1\] MF2U",
    ),
    (
        "an LMF above its UMF",
        "[-0.4 0 0.4 0.8]",
        "[-0.9 0 0.4 0.8]",
        "[-0.9 0 0.4",
        r"\[Input1\] MF2L",
    ),
    ("a rule naming a missing set", "2 2, 3 (1) : 1", "2 7, 3 (1) : 1", "2 7, 3", "rule 5"),
    ("a rule naming a missing output MF", "2 2, 3 (1) : 1", "2 2, 9 (1) : 1", "2 2, 9", "rule 5"),
    ("a duplicate section", "[Input2]", "[Input1]", "[Input1]", r"\[Input1\]"),
    (
        "a duplicate field",
        "NumOutputs=1",
        "NumOutputs=1\nNumOutputs=2",
        "NumOutputs=2",
        r"\[System\] NumOutputs",
    ),
    ("a Mamdani system", "Type='sugeno'", "Type='mamdani'", "Type='mamdani'", r"\[System\] Type"),
    (
        "a Mamdani output",
        "'constant',[-1 -0.9]",
        "'trimf',[-1 -0.9 0]",
        "'trimf',[-1 -0.9 0]",
        r"\[Output1\] MF1",
    ),
    ("fewer rules than NumRules", "3 3, 5 (1) : 1\n", "", None, r"\[Rules\]"),
    ("an unknown field", "Version=2.0", "Colour='red'", "Colour", r"\[System\] Colour"),
]


@pytest.mark.parametrize(
    ("what", "find", "replace", "at", "field"), BROKEN, ids=[b[0] for b in BROKEN]
)
def test_a_broken_file_is_a_value_error_naming_the_line_and_the_field(
    tmp_path, what, find, replace, at, field
):
    text = (DATA / "it2_pd.t2fis").read_text()
    assert find in text
    broken = text.replace(find, replace, 1)
    lines = broken.split("\n")
    line = (
        next(i + 1 for i, t in enumerate(lines) if at in t) if at else len(broken.splitlines()) + 1
    )
    if what == "a duplicate section":
        line = [i + 1 for i, t in enumerate(lines) if t == "[Input1]"][1]
    if what == "a wrong count":
        line = lines.index("[Input1]") + 1
    path = tmp_path / "broken.t2fis"
    path.write_text(broken)
    with pytest.raises(ValueError, match=rf"broken.t2fis: line {line}: invalid {field}: "):
        fls.read(path)
    if "Mamdani" in what:
        with pytest.raises(ValueError, match="Mamdani systems are not supported"):
            fls.read(path)


def test_every_truncation_of_a_file_is_a_value_error_or_a_system(tmp_path):
    text = (DATA / "it2_pd.t2fis").read_bytes()
    path = tmp_path / "cut.t2fis"
    for n in range(0, len(text), 7):
        path.write_bytes(text[:n])
        with pytest.raises(ValueError, match=r"cut.t2fis: line \d+: invalid "):
            fls.read(path)


def test_what_a_format_cannot_hold_is_refused_by_name(tmp_path):
    def one(s: fls.IT2Set, rule: str = "if x is a then y = 0") -> fls.TSK:
        return fls.TSK({"x": {"a": s, "b": fls.tri(0, 1, 2)}}, [rule, "if x is b then y = 1"])

    t1 = fls.tri(-1, 0, 1)
    cases = [
        (one(fls.tri(-1, 0, 1, lower_lag=0.3)), "t2fis", "LowerLag"),
        (one(fls.gauss((-0.5, 0.5), 1.0)), "t2fis", "uncertain-mean"),
        (one(fls.tri(-1, 0, 1, alpha=0.5)), "fis", "type-2 set"),
        (one(t1, "if x is a then y = [0, 1]"), "fis", "interval consequent"),
        (one(t1, "if x is a then y = [0, 1] x"), "t2fis", "interval coefficient"),
    ]
    for sys, fmt, word in cases:
        path = tmp_path / f"out.{fmt}"
        with pytest.raises(ValueError, match=rf"cannot write .*as \.{fmt}: .*{word}"):
            fls.write(sys, path)
        assert not path.exists()
    with pytest.raises(ValueError, match="extension"):
        fls.write(one(t1), tmp_path / "out.txt")
    with pytest.raises(ValueError, match="format"):
        fls.read(DATA / "tsk1.fis", format="json")
    with pytest.raises(TypeError, match="TSK"):
        fls.write("not a system", tmp_path / "out.fis")  # type: ignore[arg-type]
    # the format by keyword, whatever the extension; a .fis read as .t2fis names its fault
    fls.write(one(t1), tmp_path / "out.txt", format="fis")
    X = np.linspace(-0.9, 1.9, 11)[:, None]
    assert np.array_equal(
        fls.read(tmp_path / "out.txt", format="fis").evaluate(X, "km"), one(t1).evaluate(X)
    )
    with pytest.raises(ValueError, match=r"line \d+: invalid \[Input1\] MF1: .* MF1U, MF1L"):
        fls.read(DATA / "tsk1.fis", format="t2fis")


def test_names_of_a_file_become_names_of_the_rule_grammar(tmp_path):
    text = (DATA / "it2_pd.t2fis").read_text()
    text = text.replace("Name='e'", "Name='error (deg)'", 1).replace("MF1U='N'", "MF1U='x1-N'", 1)
    path = tmp_path / "names.t2fis"
    path.write_text(text)
    sys = fls.read(path)
    assert sys.inputs == ("error__deg_", "de")
    assert sys.rules[0] == "if error__deg_ is x1_N and de is N then u = [-1.0, -0.9]"


@pytest.mark.parametrize("obj", [fls.read, fls.write], ids=["read", "write"])
def test_the_examples_of_the_file_functions_run(obj):
    import doctest

    test = doctest.DocTestParser().get_doctest(obj.__doc__, {}, obj.__name__, None, 0)
    assert test.examples
    runner = doctest.DocTestRunner()
    runner.run(test)
    assert runner.failures == 0


@settings(deadline=None, max_examples=300)
@given(
    which=st.sampled_from(["it2_pd.t2fis", "tsk1.fis"]),
    cuts=st.lists(st.tuples(st.integers(0, 10**6), st.binary(max_size=3)), min_size=1, max_size=4),
)
def test_a_mutated_file_is_a_system_or_a_value_error_naming_a_line(tmp_path_factory, which, cuts):
    """Bytes replaced and the file cut, through the binding: never another exception."""
    data = bytearray((DATA / which).read_bytes())
    for at, new in cuts:
        at %= len(data) + 1
        data[at : at + len(new)] = new
    data = data[: max(cuts)[0] % (len(data) + 1)] if len(cuts) > 2 else data
    path = tmp_path_factory.mktemp("mutated") / which
    path.write_bytes(bytes(data))
    try:
        sys = fls.read(path)
    except ValueError as e:
        assert re.search(r": line \d+: invalid ", str(e)), e
    else:
        assert isinstance(sys, fls.TSK)


# --- one point: the short path of evaluate and interval is the general one ---------------------


def one_point(sys: fls.TSK, x: object, reducer: object = None) -> object:
    """evaluate and interval at one point: their values' bits, types and shapes, or the error."""
    out = []
    for f in (sys.evaluate, sys.interval):
        try:
            v = f(x, reducer)  # type: ignore[arg-type]
        except (TypeError, ValueError) as e:
            out.append((type(e), str(e)))
            continue
        for a in v if isinstance(v, tuple) else (v,):
            out.append((type(a), a.dtype, a.shape, np.ravel(a).view(np.uint64).tolist()))
    return out


def general(sys: fls.TSK, x: object, reducer: object = None) -> object:
    """The same through a (1, n_inputs) array, reshaped as one point gives it."""
    out = []
    for f in (sys.evaluate, sys.interval):
        try:
            v = f(np.asarray(x, dtype=np.float64).reshape(1, -1), reducer)  # type: ignore[arg-type]
        except (TypeError, ValueError) as e:
            out.append((type(e), str(e)))
            continue
        for a in v if isinstance(v, tuple) else (v,):
            a = a[0]
            a = np.asarray(a)  # a point of one output is a 0-d array, not a numpy scalar
            out.append((np.ndarray, a.dtype, a.shape, np.ravel(a).view(np.uint64).tolist()))
    return out


@settings(deadline=None, max_examples=100)
@given(data=st.data())
def test_one_point_gives_the_bits_of_the_general_path(data):
    sys = data.draw(a_system(type1=False))
    d = len(sys.inputs)
    special = st.sampled_from([float("nan"), float("inf"), float("-inf")])
    x = data.draw(st.lists(st.one_of(finite, special), min_size=d, max_size=d))
    reducer = data.draw(st.sampled_from([None, *fls.REDUCERS]))
    want = general(sys, x, reducer)
    a = np.array(x)
    strided = np.repeat(a, 2)[::2]  # not contiguous: the general path
    for form in (a, x, tuple(x), strided, [np.float64(v) for v in x], a.astype(">f8")):
        assert one_point(sys, form, reducer) == want


def test_one_point_refuses_as_before():
    sys = table1(0.5, 0.5)
    # no rule fires, as through the general path
    far = fls.TSK({"x": {"z": fls.tri(-1, 0, 1)}}, ["if x is z then y = 1"])
    for x in ([3.0], (3.0,), np.array([3.0])):
        with pytest.raises(ValueError, match="no rule fires at point 0"):
            far.evaluate(x)
    for x in ([0.1, 0.2, 0.3], np.zeros(3), [0.1]):
        with pytest.raises(ValueError, match=r"invalid X = <array of shape \(\d,\)>"):
            sys.evaluate(x)
    with pytest.raises(TypeError, match="X must be real numbers"):
        sys.evaluate([0.1, "a"])
    with pytest.raises(TypeError, match="reducer must be a str"):
        sys.evaluate([0.1, 0.2], 3)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="invalid reducer"):
        sys.interval(np.array([0.1, 0.2]), "nope")
    # a list of ints and a float32 array take the general path: the same value
    assert sys.evaluate([0, 1]) == sys.evaluate([0.0, 1.0])
    assert sys.evaluate(np.array([0.5, 0.25], np.float32)) == sys.evaluate([0.5, 0.25])
    # a system read from a file takes the short path too
    back = fls.read(DATA / "it2_pd.t2fis")
    x = [0.3] * len(back.inputs)
    assert one_point(back, x) == general(back, x)
