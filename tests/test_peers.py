"""it2fpid.fls against peer libraries (docs/peers.md): their results where both are right, and
ours on the exact cases where theirs break.

The peers are in the ``peers`` extra (pinned: PyIT2FLS 0.9.0, MIT; simpful 2.12.0, Academic
Free License 3.0), which ``.ci/run`` installs: these tests run in CI (where a missing peer is
an import error) and skip elsewhere without the extra. PyIT2FLS's optional C
extension ``typereduction`` is never used: every PyIT2FLS reducer here is its pure-Python
function, passed explicitly. Juzzy (Java) and JuzzyPython are not on PyPI and declare no
licence that allows reuse: their centre-of-sets loop is modelled here in numpy from its
published description (``juzzy_left``), not copied.

Every reference value is a brute force over all switch points (``brute``), written here.
"""

from __future__ import annotations

import math
import os
import warnings

import numpy as np
import pytest

from it2fpid import fls

if os.environ.get("CI"):
    # CI installs the peers extra (.ci/run): there a missing peer fails, it never skips
    import pyit2fls
    import simpful
else:
    pyit2fls = pytest.importorskip("pyit2fls")
    simpful = pytest.importorskip("simpful")

KM_FAMILY = ("exact", "km", "ekm", "iasc", "eiasc")


def brute(lower, upper, c):
    """Both ends over every switch point, the firing rules sorted by consequent.

    The convention of rust/fls/reducers.rs and docs/fls.md: ``y_l`` is the minimum over ``k``
    of ``(sum_{i<=k} c_i u_i + sum_{i>k} c_i l_i) / (sum_{i<=k} u_i + sum_{i>k} l_i)`` (the
    first ``k`` rules at their upper degree), ``y_r`` the maximum with ``l`` and ``u``
    swapped, ``k`` from 0 to ``N``; a candidate of zero weight is no candidate.
    """
    lower, upper, c = (np.asarray(v, dtype=float) for v in (lower, upper, c))
    keep = upper > 0
    o = np.argsort(c[keep], kind="stable")
    f, F, c = lower[keep][o], upper[keep][o], c[keep][o]
    lo, hi = math.inf, -math.inf
    for k in range(len(c) + 1):
        wl = np.concatenate([F[:k], f[k:]])
        wr = np.concatenate([f[:k], F[k:]])
        if wl.sum() > 0:
            lo = min(lo, float(wl @ c / wl.sum()))
        if wr.sum() > 0:
            hi = max(hi, float(wr @ c / wr.sum()))
    return lo, hi


def random_cases(n_cases: int, seed: int):
    """Firing intervals of 1 to 12 rules, uniform degrees, consequents uniform on [-1, 1]."""
    rng = np.random.default_rng(seed)
    for _ in range(n_cases):
        n = int(rng.integers(1, 13))
        a, b = rng.uniform(0, 1, (2, n))
        yield np.minimum(a, b), np.maximum(a, b), rng.uniform(-1, 1, n)


def rows(lower, upper, c):
    """PyIT2FLS's reducer input: rows [left, right, lower, upper]."""
    return np.column_stack([c, c, lower, upper]).astype(float)


def peer(fn, lower, upper, c):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yl, yr = fn(rows(lower, upper, c))
    return float(yl), float(yr)


def assert_exact(lower, upper, c, reducers=KM_FAMILY):
    """Ours against the brute force, 1e-12 of the largest consequent (both are exact: the
    difference is the rounding of one weighted mean)."""
    lo, hi = brute(lower, upper, c)
    tol = 1e-12 * max(1.0, float(np.max(np.abs(c))))
    for red in reducers:
        out = fls.reduce(lower, upper, c, red)
        assert abs(out["y_l"] - lo) <= tol and abs(out["y_r"] - hi) <= tol, red
    return lo, hi


# --- where both are right -----------------------------------------------------------------


def pyit2fls_examples():
    """PyIT2FLS's documented IT2 TSK examples (its docs' TSK section and IT2TSK.add_rule's
    docstring), each with the same system in fls."""
    p = pyit2fls
    domain = np.linspace(0.0, 1.0, 100)

    def gauss(mean, std, spread):
        # IT2FS_Gaussian_UncertStd(domain, [mean, std, spread, 1]): sigma in std +- spread / 2
        theirs = p.IT2FS_Gaussian_UncertStd(domain, [mean, std, spread, 1.0])
        return theirs, fls.gauss(mean, (std - spread / 2, std + spread / 2))

    out = []
    s1, s2 = gauss(0.0, 0.2, 0.05), gauss(1.0, 0.2, 0.05)
    consequents = [(1.0, 1.0, 1.0), (0.5, 1.5, 0.5), (-0.2, 2.0, 0.1), (-1.0, 4.0, -0.5)]
    out.append((("X1", "X2"), (s1, s2), {"Y": consequents}))
    s1, s2 = gauss(0.0, 0.15, 0.1), gauss(1.0, 0.15, 0.1)
    y2 = [(1.0, 2.0, -1.0), (0.5, 1.5, -0.5), (0.0, 0.5, 0.1), (-0.5, -0.5, 1.0)]
    out.append((("x1", "x2"), (s1, s2), {"y1": consequents, "y2": y2}))
    return out


def sign(v: float) -> str:
    return "-" if v < 0 else "+"


def build(names, sets, outputs, algorithm):
    """The example in PyIT2FLS (its pure-Python ``algorithm``) and in fls."""
    p = pyit2fls
    (t1, o1), (t2, o2) = sets
    theirs = p.IT2TSK(p.product_t_norm, p.max_s_norm)
    theirs.algorithm = algorithm  # never typereduction's C functions
    for n in names:
        theirs.add_input_variable(n)
    for o in outputs:
        theirs.add_output_variable(o)
    a, b = names
    rules = []
    for i, (ta, tb, sa, sb) in enumerate(
        [(t1, t1, 1, 1), (t1, t2, 1, 2), (t2, t1, 2, 1), (t2, t2, 2, 2)]
    ):
        cons = {o: outputs[o][i] for o in outputs}
        theirs.add_rule(
            [(a, ta), (b, tb)],
            [(o, {"const": k, a: ka, b: kb}) for o, (k, ka, kb) in cons.items()],
        )
        then = ", ".join(
            f"{o} = {k} {sign(ka)} {abs(ka)} {a} {sign(kb)} {abs(kb)} {b}"
            for o, (k, ka, kb) in cons.items()
        )
        rules.append(f"if {a} is {'AB'[sa - 1]} and {b} is {'AB'[sb - 1]} then {then}")
    sets_fls = {"A": o1, "B": o2}
    ours = fls.TSK({a: sets_fls, b: sets_fls}, rules, outputs=list(outputs))
    return theirs, ours


@pytest.mark.parametrize("example", range(2))
def test_pyit2fls_km_and_eiasc_on_its_own_examples(example):
    """Their IT2TSK (KM or EIASC in pure Python) against ours on an 11 x 11 grid of [0, 1]^2.

    Firing: the same Gaussians and product, to rounding: ``exp(-z)`` of an argument rounded
    differently is off by about ``z`` ulps, and ``z`` reaches 50 here (1e-12 relative).
    Reduction: each end of theirs is a weighted mean at one switch point, so it cannot be
    better than the optimum (1e-12: rounding), and it is within their stop tolerance of it:
    KM stops when two iterates agree to 1e-6, EIASC when ``y_l`` is within
    ``math.isclose``'s relative 1e-9 of the next consequent; 1e-6 bounds both, and the
    outputs (midpoints) then agree to 1e-6. Measured: 4.4e-16 but for KM on the second
    example, 7.2e-10 (its 1e-6 stop, one iteration early).
    """
    names, sets, outputs = pyit2fls_examples()[example]
    g = np.linspace(0.0, 1.0, 11)
    X = np.array([(x1, x2) for x1 in g for x2 in g])
    for algorithm, red in ((pyit2fls.KM_algorithm, "km"), (pyit2fls.EIASC_algorithm, "eiasc")):
        theirs, ours = build(names, sets, outputs, algorithm)
        mine = np.asarray(ours.evaluate(X, reducer=red)).reshape(len(X), -1)
        firing = ours.firing(X)
        worst = 0.0
        for i, (x1, x2) in enumerate(X):
            point = {names[0]: float(x1), names[1]: float(x2)}
            got = theirs.evaluate(point)
            # the firing intervals, theirs
            f = []
            for (a, ta), (b, tb) in (r[0] for r in theirs.rules):
                la, ua = ta.lmf(point[a], ta.lmf_params), ta.umf(point[a], ta.umf_params)
                lb, ub = tb.lmf(point[b], tb.lmf_params), tb.umf(point[b], tb.umf_params)
                f.append((la * lb, ua * ub))
            assert np.allclose(firing[i], np.array(f), rtol=1e-12, atol=0)
            for j, o in enumerate(outputs):
                # the ends, from their reducer on their rows
                c = np.array([k + ka * x1 + kb * x2 for k, ka, kb in outputs[o]])
                lo, up = firing[i][:, 0], firing[i][:, 1]
                yl, yr = peer(algorithm, lo, up, c)
                out = fls.reduce(lo, up, c, red)
                assert out["y_l"] <= yl + 1e-12 and yl - out["y_l"] <= 1e-6
                assert out["y_r"] >= yr - 1e-12 and out["y_r"] - yr <= 1e-6
                assert abs(got[o] - mine[i, j]) <= 1e-6
                worst = max(worst, abs(got[o] - mine[i, j]))
        print(f"example {example}, {red}: worst output difference {worst:.3g}")


def test_simpful_type1_tsk_is_ours_with_lower_equal_upper():
    """simpful (type-1 Sugeno, product AND) against an fls TSK whose sets have lower = upper
    (alpha = 1): the interval collapses to the type-1 weighted mean, for every reducer. Both
    evaluate the same memberships, products and one weighted mean: 1e-12 (rounding)."""
    sf = simpful
    S = sf.FuzzySystem(operators=["AND_PRODUCT"], show_banner=False, verbose=False)
    tri = {"N": (-2.0, -1.0, 0.5), "Z": (-1.0, 0.0, 1.0), "P": (-0.5, 1.0, 2.0)}
    S.add_linguistic_variable(
        "e",
        sf.LinguisticVariable(
            [sf.TriangleFuzzySet(*abc, term=t) for t, abc in tri.items()],
            universe_of_discourse=[-2, 2],
        ),
    )
    gs = {"L": (-0.5, 0.6), "H": (0.7, 0.5)}
    S.add_linguistic_variable(
        "d",
        sf.LinguisticVariable(
            [sf.FuzzySet(function=sf.Gaussian_MF(m, s), term=t) for t, (m, s) in gs.items()],
            universe_of_discourse=[-2, 2],
        ),
    )
    S.set_crisp_output_value("neg", -1.0)
    S.set_crisp_output_value("zero", 0.0)
    S.set_output_function("lin", "0.5 + 2*e - d")
    S.set_output_function("lin2", "-0.3 + 0.25*e + 1.5*d")
    S.add_rules(
        [
            "IF (e IS N) AND (d IS L) THEN (u IS neg)",
            "IF (e IS N) AND (d IS H) THEN (u IS lin2)",
            "IF (e IS Z) AND (d IS L) THEN (u IS lin)",
            "IF (e IS Z) AND (d IS H) THEN (u IS zero)",
            "IF (e IS P) AND (d IS L) THEN (u IS lin2)",
            "IF (e IS P) AND (d IS H) THEN (u IS lin)",
        ]
    )
    sets_e = {t: fls.tri(*abc, alpha=1.0) for t, abc in tri.items()}
    sets_d = {t: fls.gauss(m, s) for t, (m, s) in gs.items()}
    lin, lin2 = "0.5 + 2 e - d", "-0.3 + 0.25 e + 1.5 d"
    ours = fls.TSK(
        {"e": sets_e, "d": sets_d},
        [
            "if e is N and d is L then u = -1",
            f"if e is N and d is H then u = {lin2}",
            f"if e is Z and d is L then u = {lin}",
            "if e is Z and d is H then u = 0",
            f"if e is P and d is L then u = {lin2}",
            f"if e is P and d is H then u = {lin}",
        ],
        outputs=["u"],
    )
    rng = np.random.default_rng(0)
    X = np.column_stack([rng.uniform(-1.9, 1.9, 200), rng.uniform(-2, 2, 200)])
    want = []
    for e, d in X:
        S.set_variable("e", float(e))
        S.set_variable("d", float(d))
        want.append(S.Sugeno_inference(["u"])["u"])
    want = np.array(want)
    for red in fls.REDUCERS:
        got = ours.evaluate(X, reducer=red)
        assert np.max(np.abs(got - want)) <= 1e-12, red
        yl, yr = ours.interval(X, reducer=red)
        assert np.max(np.abs(yr - yl)) <= 1e-12, red


def test_simpful_rule_weights_scale_the_output_not_the_firing():
    """simpful 2.12 multiplies a rule's weight into the numerator of the Sugeno mean only:
    two rules of consequent 1 and weight 0.5 give 0.5, outside the consequents' hull. fls
    (and MATLAB) weight the firing degree, so the output stays a weighted mean: 1."""
    sf = simpful
    S = sf.FuzzySystem(show_banner=False, verbose=False)
    S.add_linguistic_variable(
        "x",
        sf.LinguisticVariable(
            [sf.TriangleFuzzySet(-1, 0, 1, term="Z"), sf.TriangleFuzzySet(0, 1, 2, term="P")],
            universe_of_discourse=[-1, 2],
        ),
    )
    S.set_crisp_output_value("one", 1.0)
    S.add_rules(
        ["IF (x IS Z) THEN (y IS one) WEIGHT 0.5", "IF (x IS P) THEN (y IS one) WEIGHT 0.5"]
    )
    S.set_variable("x", 0.3)
    assert S.Sugeno_inference(["y"])["y"] == pytest.approx(0.5, abs=1e-15)
    ours = fls.TSK(
        {"x": {"Z": fls.tri(-1, 0, 1), "P": fls.tri(0, 1, 2)}},
        ["if x is Z then y = 1 with 0.5", "if x is P then y = 1 with 0.5"],
    )
    assert ours.evaluate(np.array([0.3])) == 1.0


# --- where theirs break ---------------------------------------------------------------------


def test_pyit2fls_ekm_is_off_by_one():
    """PyIT2FLS 0.9 ``EKM_algorithm`` compares the 0-based index ``i`` of ``c_i <= y <=
    c_{i+1}`` (the optimum has ``i + 1`` rules at their upper degree) with the count ``k`` it
    holds, and stops one rule short: here y_l = -0.35 where the optimum is -0.5."""
    c, lower, upper = [-1.0, -0.8, 0.2], [0.3, 0.3, 0.6], [0.3, 0.9, 1.0]
    lo, hi = assert_exact(lower, upper, c)
    assert (lo, hi) == pytest.approx((-0.5, -0.2125), abs=1e-15)
    yl, yr = peer(pyit2fls.EKM_algorithm, lower, upper, c)
    assert yl == pytest.approx(-0.35, abs=1e-15) and yr == pytest.approx(hi, abs=1e-15)
    # its KM and EIASC are right on it
    for fn in (pyit2fls.KM_algorithm, pyit2fls.EIASC_algorithm):
        assert peer(fn, lower, upper, c) == pytest.approx((lo, hi), abs=1e-12)


def test_pyit2fls_ekm_on_random_cases():
    """Its EKM is wrong (by more than 1e-6) in over a quarter of random cases, ours in none;
    its KM and EIASC are right on the same cases (within their 1e-6 stop)."""
    wrong, n = 0, 0
    for lower, upper, c in random_cases(600, seed=0):
        lo, hi = assert_exact(lower, upper, c)
        n += 1
        yl, yr = peer(pyit2fls.EKM_algorithm, lower, upper, c)
        wrong += not (abs(yl - lo) <= 1e-6 and abs(yr - hi) <= 1e-6)
        for fn in (pyit2fls.KM_algorithm, pyit2fls.EIASC_algorithm):
            kl, kr = peer(fn, lower, upper, c)
            assert abs(kl - lo) <= 1e-6 and abs(kr - hi) <= 1e-6
    assert wrong > n // 4, (wrong, n)


def test_pyit2fls_nan_where_ours_is_the_consequent():
    """One firing rule of zero lower degree: PyIT2FLS's KM gives y_r = NaN (0/0), its EKM
    NaN at both ends; ties at the consequent where the iteration lands, every lower degree 0
    and a rule that does not fire kept between firing ones: its KM's y_l is NaN. Ours: the
    consequent, as the brute force."""
    one = ([0.0], [0.3], [0.7])
    assert assert_exact(*one) == (0.7, 0.7)
    assert math.isnan(peer(pyit2fls.KM_algorithm, *one)[1])
    assert all(math.isnan(v) for v in peer(pyit2fls.EKM_algorithm, *one))
    lower, upper, c = [0.0] * 5, [0.5, 0.0, 1.0, 0.0, 0.0], [1.0, -1.0, 1.0, 0.0, 0.0]
    assert assert_exact(lower, upper, c) == (1.0, 1.0)
    yl, yr = peer(pyit2fls.KM_algorithm, lower, upper, c)
    assert math.isnan(yl) and yr == 1.0


def test_pyit2fls_wm_inner_bound_of_y_r_is_the_min():
    """Wu-Mendel's inner bound of y_r is max(y^(0), y^(N)); PyIT2FLS 0.9 takes the min, so
    its bounds of y_r are shifted down by |y^(0) - y^(N)|: here [0.011, 0.171] where y_r =
    0.233. Ours bracket y_r, and its y_r is ours less exactly that shift."""
    c, lower, upper = [-0.7, 0.9], [0.5, 0.4], [0.6, 0.7]
    lo, hi = assert_exact(lower, upper, c)
    assert hi == pytest.approx(0.2333333333333333, abs=1e-15)
    ours = fls.reduce(lower, upper, c, "wm")
    (ol, il), (ir, or_) = ours["bounds_l"], ours["bounds_r"]
    assert ol <= lo <= il and ir <= hi <= or_
    f, F, cc = (np.array(v) for v in (lower, upper, c))
    y0, yn = f @ cc / f.sum(), F @ cc / F.sum()
    assert ir == pytest.approx(max(y0, yn), abs=1e-15)
    yl, yr = peer(pyit2fls.WM_algorithm, lower, upper, c)
    assert yl == pytest.approx(ours["y_l"], abs=1e-15)
    shift = abs(y0 - yn)
    assert yr == pytest.approx(ours["y_r"] - shift, abs=1e-15)
    gap = or_ - ir
    assert min(y0, yn) + gap < hi  # their outer bound of y_r misses it


def test_pyit2fls_wm_on_random_cases_and_ours_bracket():
    """On random cases of two or more rules its y_r bounds miss the exact y_r in about a third;
    ours bracket both ends in every case and NT and BMM are their closed formulas (as in
    tests/test_fls.py, there under hypothesis)."""
    miss, n = 0, 0
    for lower, upper, c in random_cases(600, seed=1):
        lo, hi = brute(lower, upper, c)
        tol = 1e-12 * max(1.0, float(np.max(np.abs(c))))
        w = fls.reduce(lower, upper, c, "wm")
        (ol, il), (ir, or_) = w["bounds_l"], w["bounds_r"]
        assert ol - tol <= lo <= il + tol and ir - tol <= hi <= or_ + tol
        s = (lower + upper) @ c / (lower + upper).sum()
        assert abs(fls.reduce(lower, upper, c, "nt")["y"] - s) <= tol
        b = 0.5 * (lower @ c / lower.sum()) + 0.5 * (upper @ c / upper.sum())
        assert abs(fls.reduce(lower, upper, c, "bmm")["y"] - b) <= tol
        if len(c) < 2:
            continue
        n += 1
        yr = peer(pyit2fls.WM_algorithm, lower, upper, c)[1]
        # their bounds of y_r: the midpoint yr of [inner, inner + gap], with our gap
        gap = or_ - ir
        their = (yr - gap / 2, yr + gap / 2)
        miss += not (their[0] - tol <= hi <= their[1] + tol)
    assert n // 5 < miss < n // 2, (miss, n)


def test_pyit2fls_mamdani_cosum_raises_and_height_takes_a_plateau_edge():
    """The two PyIT2FLS 0.9 Mamdani defects of docs/peers.md, kept true for the pinned
    version, and ours on the same system. ``CoSum`` calls ``meet`` with five arguments (it
    takes four): TypeError on any input. ``Height`` takes ``argmax`` of the upper MF, the first
    point of a plateau: 0.21 for a plateau on [0.2, 0.6], where ``fls.Mamdani`` gives its centre
    0.4. Their ``Centroid`` (KM on the same 201 samples) and ours agree."""
    p = pyit2fls
    dom = np.linspace(-1, 1, 201)

    def system(method):
        # its pure-Python KM, passed as a callable: never typereduction's
        m = p.IT2Mamdani(p.product_t_norm, p.max_s_norm, method=method, algorithm=p.KM_algorithm)
        m.add_input_variable("x")
        m.add_output_variable("y")
        a = p.IT2FS(dom, p.tri_mf, [-1, 0, 1, 1.0], p.tri_mf, [-1, 0, 1, 0.5])
        b = p.IT2FS(
            dom,
            p.trapezoid_mf,
            [0.0, 0.2, 0.6, 0.8, 1.0],
            p.trapezoid_mf,
            [0.0, 0.2, 0.6, 0.8, 0.5],
        )
        m.add_rule([("x", a)], [("y", b)])
        return m

    with pytest.raises(TypeError, match="meet"):
        system("CoSum").evaluate({"x": 0.3})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yl, yr = system("Height").evaluate({"x": 0.3})["y"]
    assert yl == yr and 0.2 <= yl < 0.22  # the plateau's centre is 0.4
    ours = fls.Mamdani(
        {"x": {"a": fls.tri(-1, 0, 1, lower=(-1, 0, 1, 0.5))}},
        {"y": {"b": fls.trap(0.0, 0.2, 0.6, 0.8, lower=(0.0, 0.2, 0.6, 0.8, 0.5))}},
        ["if x is a then y is b"],
        domains={"y": (-1, 1)},
        t_norm="product",
        reducer="exact",
        points=201,
    )
    height = ours.set_summaries()["y"]["b"]["height"]
    assert abs(height - 0.4) <= 0.005  # half a sample step
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # Centroid gives (the type-reduced sets, {output: (y_l, y_r)})
        theirs = system("Centroid").evaluate({"x": 0.3})[1]["y"]
    got = ours.interval([0.3])
    # KM ends at the exact switch point, so both are the exact centroid of the sampled set:
    # only the samples' rounding (numpy's linspace against lo + k step) separates them
    assert abs(got[0] - theirs[0]) <= 1e-12 and abs(got[1] - theirs[1]) <= 1e-12, (got, theirs)


def juzzy_left(lower, upper, c):
    """Juzzy's centre-of-sets left end (IT2_Rulebase.doCOSTypeReduction), modelled from its
    description: start from the mean at ``(f + F) / 2``, find the first ``L`` with ``c_L <= y'
    <= c_{L+1}`` (kept from the last step if none), weigh rules ``0..L`` by ``F`` and the
    rest by ``f``, and stop when ``abs(y') - abs(y'') < 1e-9``, where the right end (and KM)
    stops on ``abs(y' - y'') < 1e-9``. A zero total weight gives 0."""
    o = np.argsort(c, kind="stable")
    f, F, c = (np.asarray(v, dtype=float)[o] for v in (lower, upper, c))

    def mean(w):
        return 0.0 if w.sum() == 0 else float(w @ c / w.sum())

    y, L = mean((f + F) / 2), 0
    while True:
        for i in range(len(c) - 1):
            if c[i] <= y <= c[i + 1]:
                L = i
                break
        y2 = mean(np.where(np.arange(len(c)) <= L, F, f))
        if abs(y) - abs(y2) < 1e-9:
            return y2
        y = y2


def test_juzzy_left_end_stops_on_the_difference_of_absolute_values():
    """A negative y' that the next step lowers has abs(y'') > abs(y'): Juzzy stops after one
    step. Here y_l = -0.13 where the optimum is -0.1857; ours is the brute force."""
    c, lower, upper = [-0.4, 0.5, 0.0], [0.3, 0.2, 0.3], [0.9, 1.0, 0.9]
    lo, _ = assert_exact(lower, upper, c)
    assert lo == pytest.approx(-0.18571428571428572, abs=1e-15)
    assert juzzy_left(lower, upper, c) == pytest.approx(-0.13, abs=1e-15)
    wrong, n = 0, 0
    for lower, upper, c in random_cases(600, seed=2):
        lo, _ = assert_exact(lower, upper, c)
        n += 1
        wrong += abs(juzzy_left(lower, upper, c) - lo) > 1e-6
    assert n // 8 < wrong < n // 2, (wrong, n)
