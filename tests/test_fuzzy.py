"""Property tests of the fuzzy core against its definition and the paper's claims.

The reference is `FuzzySystem` (rule grid + product t-norm + exact Karnik-Mendel); every closed
form is compared with it, never with another closed form. An independent pure-Python oracle
(vertex enumeration of eq. 12) checks `FuzzySystem` itself on random rule grids.

Theorem 1 is tested as a Lipschitz bound. Derivation: write N, Z, P for the upper firing sums of
the rules with consequent -1, 0, 1 (N + Z + P = 1) and a = alpha1 * alpha2. Then
yl = (aP - N) / W with W = N + aP + w Z, w in {a, 1}, so W >= a. Within a piece,
d yl = (d(aP - N) - yl dW) / W, and substituting dZ = -dN - dP gives the numerator
dP (a(1 - yl) + w yl) - dN (1 + yl - w yl), whose coefficients lie in [a, 1]. On every quadrant
|dN/ds_j| + |dP/ds_j| <= 1 (only two sets of each input are active, with slopes +-1), so
|d yl / ds_j| <= 1/a; the same holds for yr, hence |d phi / ds_j| <= 1/a. Saturation is
1-Lipschitz, so |phi(p) - phi(q)| <= (|dx| + |dy|) / (alpha1 alpha2) on the whole plane, provided
phi is continuous across the switching contours (which is what the bound, checked on close pairs
straddling omega12 and omega23, tests).
"""

from __future__ import annotations

import doctest
import inspect
import itertools
import threading

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import it2fpid

EPS = np.finfo(float).eps
unit = st.floats(-1.0, 1.0)
wide = st.floats(-1.5, 1.5)
alpha = st.floats(0.001, 1.0)


def km(s1, s2, a1, a2):
    return it2fpid.FuzzySystem(None, a1, a2).type_reduce(s1, s2)


def round_tol(a1, a2):
    """Rounding of one evaluation: a few ulps of the class sums over a denominator >= a1*a2."""
    return 16 * EPS / (a1 * a2)


# --- closed form == definition -------------------------------------------------------------


@given(wide, wide, alpha, alpha)
def test_closed_form_equals_exact_km_at_random_points(s1, s2, a1, a2):
    # 1e-12, except where rounding alone exceeds it: both computations carry
    # about eps / (alpha1 alpha2) (every denominator is >= alpha1 alpha2), which passes 1e-12
    # for alpha1 alpha2 < 3.5e-3 (e.g. 1.3e-12 seen at alpha1 = alpha2 = 2**-8)
    tol = max(1e-12, round_tol(a1, a2))
    yl, yr = km(s1, s2, a1, a2)
    cl, cr = it2fpid.type_reduce(s1, s2, a1, a2)
    assert abs(yl - cl) <= tol and abs(yr - cr) <= tol
    assert abs(it2fpid.fuzzy_map(s1, s2, a1, a2) - 0.5 * (yl + yr)) <= tol


@pytest.mark.parametrize("a1,a2", [(0.3, 0.3), (0.5, 0.5), (0.9, 0.9), (1.0, 1.0), (0.2, 0.9)])
def test_closed_form_equals_exact_km_on_grid_axes_corners_contours(a1, a2):
    g = np.linspace(-1.25, 1.25, 201)  # includes 0, +-1 and the saturated band
    s1, s2 = np.meshgrid(g, g)
    system = it2fpid.FuzzySystem(None, a1, a2)
    assert np.max(np.abs(system.evaluate(s1, s2) - it2fpid.fuzzy_map(s1, s2, a1, a2))) <= 1e-12
    corners = np.array([-1.0, 0.0, 1.0])
    c1, c2 = np.meshgrid(corners, corners)
    assert np.max(np.abs(system.evaluate(c1, c2) - it2fpid.fuzzy_map(c1, c2, a1, a2))) <= 1e-12
    x = np.linspace(-1, 1, 401)
    for w in it2fpid.contours(x, a1, a2):
        kl, kr = system.type_reduce(x, w)
        cl, cr = it2fpid.type_reduce(x, w, a1, a2)
        assert np.max(np.abs(kl - cl)) <= 1e-12 and np.max(np.abs(kr - cr)) <= 1e-12


@given(unit, unit, alpha)
def test_region_is_defined_by_the_signs_of_yl_and_yr(s1, s2, a):
    yl, yr = km(s1, s2, a, 1.0)
    assume(abs(yl) > 1e-12 and abs(yr) > 1e-12)
    expect = 1 if yr < 0 else (2 if yl < 0 else 3)
    assert it2fpid.region(s1, s2, a, 1.0) == expect


# --- Lemma 1 and Theorem 1 -----------------------------------------------------------------


@given(unit, alpha, st.floats(1e-6, 0.5))
def test_lemma1_zero_crossings_and_signs(x, a, d):
    w12, w23 = it2fpid.contours(x, a, 1.0)
    assert abs(km(x, w12, a, 1.0)[1]) <= round_tol(a, 1.0)  # yr = 0 on omega12
    assert abs(km(x, w23, a, 1.0)[0]) <= round_tol(a, 1.0)  # yl = 0 on omega23
    assume(1e-9 < abs(x) < 1 - 1e-9)
    if w12 - d >= -1:
        assert km(x, w12 - d, a, 1.0)[1] < 0
    if w12 + d <= 1:
        assert km(x, w12 + d, a, 1.0)[1] > 0
    if w23 - d >= -1:
        assert km(x, w23 - d, a, 1.0)[0] < 0
    if w23 + d <= 1:
        assert km(x, w23 + d, a, 1.0)[0] > 0


@given(
    unit,
    unit,
    alpha,
    alpha,
    st.floats(1e-10, 1e-2),
    st.floats(0, 2 * np.pi),
    st.sampled_from(["omega12", "omega23", "anywhere"]),
)
def test_theorem1_continuity_lipschitz(x, t, a1, a2, h, angle, where):
    w12, w23 = it2fpid.contours(x, a1, a2)
    y = {"omega12": w12, "omega23": w23, "anywhere": t}[where]
    x2, y2 = x + h * np.cos(angle), y + h * np.sin(angle)
    lhs = abs(it2fpid.fuzzy_map(x, y, a1, a2) - it2fpid.fuzzy_map(x2, y2, a1, a2))
    rhs = (abs(x - x2) + abs(y - y2)) / (a1 * a2)
    assert lhs <= rhs + 2 * round_tol(a1, a2)


def test_theorem1_pairs_straddle_the_contours_densely():
    """Close pairs across omega12 and omega23 at 2001 abscissae, vectorised, on KM itself."""
    for a in [0.09, 0.25, 0.81, 0.01]:
        system = it2fpid.FuzzySystem(None, a, 1.0)
        x = np.linspace(-1, 1, 2001)
        for w in it2fpid.contours(x, a, 1.0):
            h = 1e-7
            lo, hi = system.evaluate(x, w - h), system.evaluate(x, w + h)
            assert np.all(np.abs(hi - lo) <= 2 * h / a + 2 * round_tol(a, 1.0))


# --- symmetry, monotonicity, bounds, type-1 ------------------------------------------------


@given(wide, wide, alpha, alpha)
def test_odd_symmetry(s1, s2, a1, a2):
    tol = 2 * round_tol(a1, a2)
    assert abs(it2fpid.fuzzy_map(-s1, -s2, a1, a2) + it2fpid.fuzzy_map(s1, s2, a1, a2)) <= tol
    yl, yr = km(s1, s2, a1, a2)
    ml, mr = km(-s1, -s2, a1, a2)
    assert abs(ml + yr) <= tol and abs(mr + yl) <= tol


@given(wide, wide, st.floats(0, 1), alpha, alpha)
def test_monotone_in_each_input_and_bounded_by_one(s1, s2, d, a1, a2):
    phi = it2fpid.fuzzy_map(s1, s2, a1, a2)
    tol = 2 * round_tol(a1, a2)
    assert it2fpid.fuzzy_map(s1 + d, s2, a1, a2) >= phi - tol
    assert it2fpid.fuzzy_map(s1, s2 + d, a1, a2) >= phi - tol
    assert -1.0 <= phi <= 1.0


def test_alpha_one_is_the_type1_map():
    g = np.linspace(-1, 1, 101)
    s1, s2 = np.meshgrid(g, g)
    lower, upper = it2fpid.FuzzySystem(None, 1.0, 1.0).firing(s1, s2)
    assert np.array_equal(lower, upper)
    rules = it2fpid.FuzzySystem().rules
    # type-1 centre of sets: sum(f c) / sum(f), and sum(f) = 1 for these partitions
    t1 = np.tensordot(upper, rules, axes=([-2, -1], [0, 1])) / upper.sum(axis=(-2, -1))
    yl, yr = it2fpid.type_reduce(s1, s2, 1.0, 1.0)
    assert np.max(np.abs(yl - yr)) == 0.0
    assert np.max(np.abs(it2fpid.fuzzy_map(s1, s2, 1, 1) - t1)) <= 1e-15


# --- Remark 1: only the product alpha1 * alpha2 matters ------------------------------------


@given(wide, wide, st.floats(0.05, 1.0), st.floats(0.05, 1.0))
def test_remark1_map_depends_only_on_alpha_product(s1, s2, a1, a2):
    base = km(s1, s2, a1, a2)
    tol = 2 * round_tol(a1, a2)  # the same exact value, rounded along different products
    for b1, b2 in [(a2, a1), (a1 * a2, 1.0), (1.0, a1 * a2), (np.sqrt(a1 * a2),) * 2]:
        other = km(s1, s2, b1, b2)
        assert abs(other[0] - base[0]) <= tol and abs(other[1] - base[1]) <= tol


# --- gradient and aggressiveness -----------------------------------------------------------


@given(wide, wide, st.floats(0.05, 1.0))
def test_gradient_matches_central_differences_off_the_kinks(s1, s2, a):
    w12, w23 = it2fpid.contours(s1, a, 1.0)
    assume(all(abs(s - k) > 1e-3 for s in (s1, s2) for k in (-1.0, 0.0, 1.0)))
    assume(min(abs(np.clip(s2, -1, 1) - w12), abs(np.clip(s2, -1, 1) - w23)) > 1e-3)
    h = 1e-6
    gx, gy = it2fpid.gradient(s1, s2, a, 1.0)
    fx = (it2fpid.fuzzy_map(s1 + h, s2, a, 1.0) - it2fpid.fuzzy_map(s1 - h, s2, a, 1.0)) / (2 * h)
    fy = (it2fpid.fuzzy_map(s1, s2 + h, a, 1.0) - it2fpid.fuzzy_map(s1, s2 - h, a, 1.0)) / (2 * h)
    assert abs(gx - fx) <= 1e-6 and abs(gy - fy) <= 1e-6
    assert abs(gx) <= 1 / a + 1e-12 and abs(gy) <= 1 / a + 1e-12


def test_gradient_is_nan_on_the_kink_set():
    gx, gy = it2fpid.gradient([0.0, 0.3, 1.0, 0.0], [0.2, 0.0, 0.5, 0.0], 0.5, 0.5)
    assert np.all(np.isnan(gx)) and np.all(np.isnan(gy))
    gx, gy = it2fpid.gradient(2.0, 0.3, 0.5, 0.5)  # s1 saturated: no effect
    assert gx == 0.0 and np.isfinite(gy)


@pytest.mark.parametrize("a", [0.05, 0.09, 0.25, 0.81, 1.0])
def test_eq18_is_the_diagonal_slope_at_the_origin_of_the_km_system(a):
    h = 1e-8
    slope = it2fpid.FuzzySystem(None, a, 1.0).evaluate(h, h) / (h * np.sqrt(2))
    eq18 = np.sqrt(2) / 2 * (a + 1 / a)
    assert it2fpid.aggressiveness(a, 1.0) == pytest.approx(eq18, rel=1e-15)
    assert slope == pytest.approx(eq18, rel=1e-6)


@given(st.floats(1e-4, 0.999))
def test_alpha_product_for_aggressiveness_inverts_eq18(a):
    g = it2fpid.aggressiveness(a, 1.0)
    back = it2fpid.alpha_product_for_aggressiveness(g)
    # ill-conditioned near a = 1: |da/dg| = sqrt(2) / (1/a^2 - 1)
    tol = max(4 * EPS * g * np.sqrt(2) / (1 / a**2 - 1), 4 * EPS * a)
    assert abs(back - a) <= tol


# --- the general system against an independent oracle --------------------------------------


def _oracle_type_reduce(lower, upper, c):
    """Eq. (12) by enumerating every vertex of the weight box (the definition, no KM insight).

    Rules with the interval [0, 0] are dropped first: their weight is 0 at every vertex.
    """
    keep = upper > 0
    lower, upper, c = lower[keep], upper[keep], c[keep]
    lo, hi = np.inf, -np.inf
    for choice in itertools.product([0, 1], repeat=len(c)):
        w = np.where(np.array(choice, dtype=bool), upper, lower)
        if w.sum() > 0:
            y = float(w @ c / w.sum())
            lo, hi = min(lo, y), max(hi, y)
    return lo, hi


def _oracle_memberships(cores, s):
    """Eq. (6) with shoulders at the outer cores, after saturation."""
    s = min(max(s, cores[0]), cores[-1])
    mu = np.zeros(len(cores))
    for k in range(len(cores)):
        left = 1.0 if k == 0 else (s - cores[k - 1]) / (cores[k] - cores[k - 1])
        right = 1.0 if k == len(cores) - 1 else (cores[k + 1] - s) / (cores[k + 1] - cores[k])
        mu[k] = max(min(left, right), 0.0)
    return mu


@st.composite
def systems(draw):
    n1, n2 = draw(st.integers(2, 5)), draw(st.integers(2, 5))

    def cores(n):
        gaps = draw(st.lists(st.floats(0.1, 1.0), min_size=n - 1, max_size=n - 1))
        c = np.concatenate([[0.0], np.cumsum(gaps)])
        return -1.0 + 2.0 * c / c[-1]

    values = st.sampled_from([-1.0, -0.5, 0.0, 0.5, 1.0, 2.0])  # ties are common
    rules = np.array(draw(st.lists(values, min_size=n1 * n2, max_size=n1 * n2))).reshape(n2, n1)
    return rules, cores(n1), cores(n2), draw(alpha), draw(alpha)


@given(systems(), wide, wide)
def test_general_system_equals_vertex_enumeration(spec, s1, s2):
    rules, c1, c2, a1, a2 = spec
    system = it2fpid.FuzzySystem(rules, a1, a2, cores1=c1, cores2=c2)
    lower, upper = system.firing(s1, s2)
    m1, m2 = _oracle_memberships(c1, s1), _oracle_memberships(c2, s2)
    assert np.allclose(upper, np.outer(m2, m1), rtol=0, atol=1e-15)
    assert np.allclose(lower, np.outer(a2 * m2, a1 * m1), rtol=0, atol=1e-15)
    lo, hi = _oracle_type_reduce(lower.ravel(), upper.ravel(), rules.ravel())
    yl, yr = system.type_reduce(s1, s2)
    # consequents up to 2 in magnitude; rounding as in round_tol beyond 1e-12 for tiny FOUs
    tol = max(1e-12, 2 * round_tol(a1, a2))
    assert abs(yl - lo) <= tol and abs(yr - hi) <= tol
    assert system.evaluate(s1, s2) == pytest.approx(0.5 * (lo + hi), abs=tol)
    general = it2fpid.karnik_mendel(lower.ravel(), upper.ravel(), rules.ravel())
    assert (yl, yr) == pytest.approx(general, abs=tol)


def test_karnik_mendel_no_rule_fires_is_a_value_error():
    with pytest.raises(ValueError, match="no rule fires"):
        it2fpid.karnik_mendel([0.0, 0.0], [0.0, 0.0], [1.0, -1.0])
    with pytest.raises(ValueError, match="lower <= upper"):
        it2fpid.karnik_mendel([0.5], [0.2], [1.0])
    with pytest.raises(ValueError, match="1-D of one length"):
        it2fpid.karnik_mendel([0.5, 0.1], [0.6], [1.0])


# --- the Python API contract ---------------------------------------------------------------

FUNCS4 = [it2fpid.fuzzy_map, it2fpid.type_reduce, it2fpid.region, it2fpid.gradient]


@pytest.mark.parametrize("f", FUNCS4)
def test_broadcasting_dtypes_and_scalars(f):
    out = f(np.float32(0.25), 1, [0.5], np.array([[0.5], [0.9]]))
    outs = out if isinstance(out, tuple) else (out,)
    for o in outs:
        assert o.shape == (2, 1)
    scalar = f(0.25, True, 0.5, 0.5)
    for o in scalar if isinstance(scalar, tuple) else (scalar,):
        assert np.ndim(o) == 0 and isinstance(o, np.generic)
    big = f(np.linspace(-1, 1, 12).reshape(3, 4), np.arange(4) / 4, 0.3, 0.7)
    for o in big if isinstance(big, tuple) else (big,):
        assert o.shape == (3, 4)


def test_float64_out_and_int8_regions():
    assert it2fpid.fuzzy_map([1, 2], [0, 1], 0.5, 0.5).dtype == np.float64
    assert it2fpid.region([0.1, -0.5], [0.1, 0.2], 0.5, 0.5).dtype == np.int8


def test_broadcast_and_strided_paths_agree_with_contiguous():
    rng = np.random.default_rng(7)
    x = rng.uniform(-1.2, 1.2, (40, 30))
    y = rng.uniform(-1.2, 1.2, (40, 30))
    ref = it2fpid.fuzzy_map(x, y, 0.4, 0.6)
    assert np.array_equal(it2fpid.fuzzy_map(x.T, y.T, 0.4, 0.6), ref.T)  # strided
    assert np.array_equal(it2fpid.fuzzy_map(x, y, np.full((40, 30), 0.4), 0.6), ref)
    column = it2fpid.fuzzy_map(x[:, :1], y, 0.4, 0.6)  # (40, 1) against (40, 30)
    assert column.shape == (40, 30)
    assert np.array_equal(column, it2fpid.fuzzy_map(np.repeat(x[:, :1], 30, axis=1), y, 0.4, 0.6))


def test_nan_inputs_give_nan_outputs():
    assert np.isnan(it2fpid.fuzzy_map(np.nan, 0.2, 0.5, 0.5))
    yl, yr = it2fpid.type_reduce([0.1, np.nan], 0.2, 0.5, 0.5)
    assert np.isfinite(yl[0]) and np.isnan(yl[1]) and np.isnan(yr[1])
    assert it2fpid.region(np.nan, 0.2, 0.5, 0.5) == 0
    assert np.isnan(it2fpid.FuzzySystem(None, 0.5, 0.5).evaluate(0.2, np.nan))
    assert all(np.isnan(it2fpid.contours(np.nan, 0.5, 0.5)))


@pytest.mark.parametrize(
    "kwargs,name",
    [
        ({"alpha1": 0.0}, "alpha1"),
        ({"alpha1": 1.5}, "alpha1"),
        ({"alpha2": -0.2}, "alpha2"),
        ({"alpha2": np.nan}, "alpha2"),
        ({"alpha1": np.inf}, "alpha1"),
        ({"alpha2": [0.5, 2.0]}, "alpha2"),
    ],
)
def test_bad_alpha_is_a_value_error_naming_it(kwargs, name):
    args = {"s1": 0.1, "s2": 0.2, "alpha1": 0.5, "alpha2": 0.5, **kwargs}
    for f in FUNCS4:
        with pytest.raises(ValueError, match=name):
            f(**args)
    with pytest.raises(ValueError, match=name):
        it2fpid.aggressiveness(args["alpha1"], args["alpha2"])
    with pytest.raises(ValueError, match=name):
        it2fpid.contours(0.1, args["alpha1"], args["alpha2"])
    if np.ndim(args["alpha1"]) == 0 and np.ndim(args["alpha2"]) == 0:
        with pytest.raises(ValueError, match=name):
            it2fpid.FuzzySystem(None, args["alpha1"], args["alpha2"])


def test_bad_arrays_are_value_errors_naming_the_parameter():
    with pytest.raises(ValueError, match="do not broadcast"):
        it2fpid.fuzzy_map([0.1, 0.2], [0.1, 0.2, 0.3], 0.5, 0.5)
    with pytest.raises(TypeError, match="s1 must be real"):
        it2fpid.fuzzy_map(1j, 0.2, 0.5, 0.5)
    with pytest.raises(TypeError, match="s2 must be real"):
        it2fpid.fuzzy_map(0.1, "x", 0.5, 0.5)
    with pytest.raises(TypeError, match="s2 must be real"):
        it2fpid.fuzzy_map(0.1, [object()], 0.5, 0.5)
    with pytest.raises(ValueError, match="value"):
        it2fpid.alpha_product_for_aggressiveness(1.0)
    with pytest.raises(ValueError, match="rules"):
        it2fpid.FuzzySystem([1.0, 2.0])
    with pytest.raises(ValueError, match="rules"):
        it2fpid.FuzzySystem([[0.0, np.nan], [1.0, 2.0]])
    with pytest.raises(ValueError, match="cores1"):
        it2fpid.FuzzySystem(np.zeros((3, 3)), cores1=[-1, 1, 0])
    with pytest.raises(ValueError, match="cores2"):
        it2fpid.FuzzySystem(np.zeros((3, 3)), cores2=[-1, 1])


# every element-wise entry point and the kind of each argument: s an input, a an alpha,
# g an aggressiveness (>= sqrt 2)
SYSTEM = it2fpid.FuzzySystem(None, 0.5, 0.75)
ELEMENTWISE = [
    ("fuzzy_map", it2fpid.fuzzy_map, "ssaa"),
    ("type_reduce", it2fpid.type_reduce, "ssaa"),
    ("region", it2fpid.region, "ssaa"),
    ("gradient", it2fpid.gradient, "ssaa"),
    ("contours", it2fpid.contours, "saa"),
    ("aggressiveness", it2fpid.aggressiveness, "aa"),
    ("alpha_product_for_aggressiveness", it2fpid.alpha_product_for_aggressiveness, "g"),
    ("FuzzySystem.evaluate", SYSTEM.evaluate, "ss"),
    ("FuzzySystem.type_reduce", SYSTEM.type_reduce, "ss"),
]
IDS = [e[0] for e in ELEMENTWISE]


def _point(kinds, s=(0.25, -0.5), a=(0.5, 0.75), g=(2.0,)):
    """One valid argument per kind letter, taking the values of each kind in turn."""
    pools = {"s": iter(s), "a": iter(a), "g": iter(g)}
    return tuple(next(pools[k]) for k in kinds)


def _outs(out):
    return out if isinstance(out, tuple) else (out,)


def _same(out, ref):
    """Same values (bit for bit, NaN included), Python types, dtypes and shapes."""
    assert len(_outs(out)) == len(_outs(ref))
    for o, r in zip(_outs(out), _outs(ref)):
        assert type(o) is type(r) and np.shape(o) == np.shape(r)
        assert np.asarray(o).dtype == np.asarray(r).dtype
        assert np.array_equal(o, r, equal_nan=True)


def _first(out):
    """The first element of each output: the numpy scalar a ufunc gives for scalar input."""
    return tuple(o[0] for o in out) if isinstance(out, tuple) else out[0]


@pytest.mark.parametrize("name,f,kinds", ELEMENTWISE, ids=IDS)
@pytest.mark.parametrize(
    "kind",
    [float, np.float64, np.float32, np.array, lambda v: np.array(v, dtype=np.float32)],
    ids=["float", "np.float64", "np.float32", "0-d", "0-d float32"],
)
def test_scalar_inputs_give_the_values_and_types_of_the_array_path(name, f, kinds, kind):
    """Scalars of every kind skip numpy's array machinery; the results must not tell."""
    args = _point(kinds)
    out = f(*(kind(v) for v in args))
    _same(out, _first(f(*(np.array([kind(v)]) for v in args))))
    for o in _outs(out):
        assert type(o) is (np.int8 if name == "region" else np.float64)


@pytest.mark.parametrize("name,f,kinds", ELEMENTWISE, ids=IDS)
def test_int_and_bool_scalars_are_read_like_numpy_reads_them(name, f, kinds):
    points = [_point(kinds, s=(1, 0), a=(1, 1), g=(2,))]
    points.append(tuple(np.int64(v) for v in points[0]))
    if "g" not in kinds:  # True is 1: below sqrt 2
        points.append(_point(kinds, s=(True, False), a=(True, True)))
    if "s" in kinds:  # beyond int64 numpy reads uint64, as for a list of such ints
        points.append(_point(kinds, s=(2**64 - 1, -(2**62)), a=(1, 1)))
    for args in points:
        _same(f(*args), _first(f(*(np.array([v], dtype=np.float64) for v in args))))


@pytest.mark.parametrize("name,f,kinds", ELEMENTWISE, ids=IDS)
def test_other_layouts_and_dtypes_give_the_float64_contiguous_result(name, f, kinds):
    rng = np.random.default_rng(3)
    draw = {"s": (-1.2, 1.2), "a": (0.2, 1.0), "g": (1.5, 9.0)}
    for size in [(7, 3), (60, 50)]:  # small (copied in) and large (borrowed) arrays
        pts = [rng.uniform(*draw[k], size) for k in kinds]
        ref = f(*pts)
        # non-contiguous: strided views and Fortran order
        strided = [np.repeat(p, 2, axis=1)[:, ::2] for p in pts]
        assert not strided[0].flags.c_contiguous
        _same(f(*strided), ref)
        _same(f(*(np.asfortranarray(p) for p in pts)), ref)
        # byte-swapped and misaligned float64
        _same(f(*(p.astype(">f8") for p in pts)), ref)
        raw = [np.frombuffer(b"\0" + p.tobytes(), dtype=np.float64, offset=1) for p in pts]
        assert not raw[0].flags.aligned
        _same(f(*(r.reshape(size) for r in raw)), ref)
        # lists
        _same(f(*(p.tolist() for p in pts)), ref)
    # other real dtypes are cast to float64 first
    values = {"s": [0, 1, 3, -1], "a": [1, 1, 1, 1], "g": [2, 3, 4, 9]}
    pts = [np.array(values[k]) for k in kinds]
    ref = f(*(p.astype(np.float64) for p in pts))
    for dt in [np.int8, np.int32, np.int64, np.float16, np.float32, np.longdouble]:
        _same(f(*(p.astype(dt) for p in pts)), ref)
    nonneg = [np.abs(p) for p in pts]
    for dt in [np.uint8, np.uint64]:
        _same(f(*(p.astype(dt) for p in nonneg)), f(*(p.astype(np.float64) for p in nonneg)))
    if "g" not in kinds:
        bools = [np.array([True, False, True]) if k == "s" else np.ones(3, bool) for k in kinds]
        _same(f(*bools), f(*(b.astype(np.float64) for b in bools)))


def test_wrong_types_are_type_errors_naming_the_parameter_and_showing_the_value():
    params = ["s1", "s2", "alpha1", "alpha2"]
    bad = [
        ("abc", "'abc' of dtype <U3"),
        (object(), "<object object at"),
        (None, "None of dtype object"),
        (np.array([0.5 + 1j, 0.5]), "complex128"),
        (1j, "1j of dtype complex128"),
        ([0.5, "x"], "dtype <U"),
        (np.array(["2020-01-01"], dtype="datetime64[D]"), "datetime64"),
    ]
    for value, shown in bad:
        for i, name in enumerate(params):
            args = [0.1, 0.2, 0.5, 0.5]
            args[i] = value
            for f in FUNCS4:
                with pytest.raises(TypeError, match=f"{name} must be real numbers, got ") as e:
                    f(*args)
                assert shown in str(e.value)
        with pytest.raises(TypeError, match="value must be real numbers"):
            it2fpid.alpha_product_for_aggressiveness(value)
        with pytest.raises(TypeError, match="s2 must be real numbers"):
            SYSTEM.evaluate(0.1, value)
        if value is not None:  # rules=None is Table I
            with pytest.raises(TypeError, match="rules must be real numbers"):
                it2fpid.FuzzySystem(value)
    # a bad value, not a bad type: stays a ValueError, naming the parameter
    with pytest.raises(ValueError, match="s1 must be real numbers"):
        it2fpid.fuzzy_map([[0.1, 0.2], [0.3]], 0.2, 0.5, 0.5)  # ragged: numpy's ValueError


class _ArrayRaising:
    def __init__(self, exc):
        self.exc = exc

    def __array__(self, dtype=None, copy=None):
        raise self.exc


@pytest.mark.parametrize("exc", [KeyboardInterrupt("stop"), MemoryError("oom"), SystemExit(3)])
def test_exceptions_not_about_the_value_propagate_unchanged(exc):
    for args in [(_ArrayRaising(exc), 0.2, 0.5, 0.5), (0.1, 0.2, 0.5, _ArrayRaising(exc))]:
        with pytest.raises(type(exc)) as e:
            it2fpid.fuzzy_map(*args)
        assert e.value is exc and e.value.__cause__ is None


def test_numpy_complaints_are_restated_with_the_parameter_and_chained():
    for cls in [TypeError, ValueError]:
        original = cls("not today")
        match = f"s2 must be real numbers, got .* \\({cls.__name__}: not today\\)"
        with pytest.raises(cls, match=match) as e:
            it2fpid.type_reduce(0.1, _ArrayRaising(original), 0.5, 0.5)
        assert e.value.__cause__ is original


def test_inputs_are_not_mutated():
    x = np.linspace(-1, 1, 5000)
    y = x[::-1].copy()
    x0, y0 = x.copy(), y.copy()
    it2fpid.fuzzy_map(x, y, 0.5, 0.5)
    it2fpid.FuzzySystem(None, 0.5, 0.5).firing(x, y)
    assert np.array_equal(x, x0) and np.array_equal(y, y0)
    assert x.flags.writeable and y.flags.writeable


def test_gil_is_released_on_large_arrays():
    """A Python thread keeps running while the core evaluates a large array."""
    x = np.random.default_rng(1).uniform(-1, 1, 4_000_000)
    system = it2fpid.FuzzySystem(None, 0.5, 0.5)
    count = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    try:
        before = count[0]
        system.evaluate(x, x)  # ~0.1 s of Rust work
        during = count[0] - before
    finally:
        stop.set()
        t.join()
    assert during > 1000


# --- independent cross-check: PyIT2FLS (a test dependency, not a runtime one) ----------------


@pytest.mark.slow
@given(wide, wide, alpha, alpha)
def test_type_reduction_agrees_with_pyit2fls_km_and_eiasc(s1, s2, a1, a2):
    pyit2fls = pytest.importorskip("pyit2fls")
    system = it2fpid.FuzzySystem(None, a1, a2)
    lower, upper = system.firing(s1, s2)
    c = system.rules.ravel()
    # PyIT2FLS interval rows: [consequent left, consequent right, lower firing, upper firing]
    intervals = np.column_stack([c, c, lower.ravel(), upper.ravel()])
    yl, yr = system.type_reduce(s1, s2)
    # PyIT2FLS iterates KM / EIASC until successive iterates agree to abs_tol = 1e-6, and every
    # iterate is the value of some switch point: it can only be on the feasible side of the
    # exact optimum, by at most about its tolerance. Ours is the optimum (vertex-checked above),
    # so it must be at least as good, and within that tolerance.
    slack = round_tol(a1, a2)  # both sides are rounded; ours is good to about eps / (a1 a2)
    for algorithm in (pyit2fls.KM_algorithm, pyit2fls.EIASC_algorithm):
        left, right = algorithm(intervals)
        assert yl <= left + slack and left - yl <= 1e-6
        assert yr >= right - slack and yr - right <= 1e-6


# --- edge cases ---------------------------------------------------------------------------


def test_thin_fous_stay_exact_and_underflowing_ones_are_rejected():
    g = np.linspace(-1, 1, 41)
    s1, s2 = np.meshgrid(g, g)
    for a in [1e-9, 1e-30, 1e-70]:
        km_phi = it2fpid.FuzzySystem(None, a, a).evaluate(s1, s2)
        assert np.all(np.abs(km_phi) <= 1.0)  # a weighted mean of -1, 0, 1
        assert np.max(np.abs(km_phi - it2fpid.fuzzy_map(s1, s2, a, a))) <= 1e-9
    for f in FUNCS4:
        with pytest.raises(ValueError, match="alpha1 \\* alpha2"):
            f(0.0, 0.0, 1e-100, 1e-100)
    with pytest.raises(ValueError, match="alpha1 \\* alpha2"):
        it2fpid.FuzzySystem(None, 1e-80, 1e-80)


def test_aggressiveness_inverse_of_huge_targets_does_not_overflow():
    # the domain ends at eq. (18) of the thinnest accepted FOU (alpha1 alpha2 = 1e-150)
    v = np.array([1e100, 7e149])
    a = it2fpid.alpha_product_for_aggressiveness(v)
    assert np.allclose(a * v * np.sqrt(2), 1.0, rtol=1e-15, atol=0)
    assert np.all(a >= 1e-150)
    for beyond in (7.1e149, 1e200, 1e300, 1.7e308):
        with pytest.raises(ValueError, match="value"):
            it2fpid.alpha_product_for_aggressiveness(beyond)


def test_scalar_alphas_with_extra_axes_broadcast_like_numpy():
    out = it2fpid.fuzzy_map(np.zeros(3), np.zeros(3), np.array([[[0.5]]]), 0.5)
    assert out.shape == (1, 1, 3)


def test_degenerate_core_spacings_are_rejected():
    with pytest.raises(ValueError, match="cores1"):
        it2fpid.FuzzySystem([[0, 1], [1, 2]], cores1=[-1e308, 1e308])
    with pytest.raises(ValueError, match="cores2"):
        it2fpid.FuzzySystem([[0, 1], [1, 2]], cores2=[0, 5e-324])


class _FloatRaising:
    """Not a number numpy reads; its `__float__` raises."""

    def __init__(self, exc):
        self.exc = exc

    def __float__(self):
        raise self.exc


@pytest.mark.parametrize("exc", [KeyboardInterrupt("stop"), MemoryError("oom"), SystemExit(3)])
def test_an_exception_of_an_arguments_float_not_about_the_value_propagates(exc):
    x = _FloatRaising(exc)
    for call in (
        lambda: it2fpid.FuzzySystem(alpha1=x),
        lambda: it2fpid.FuzzySystem(None, 0.5, x),
        lambda: it2fpid.fuzzy_map(x, 0.2, 0.5, 0.5),
        lambda: it2fpid.aggressiveness([0.5, x], 0.5),
    ):
        with pytest.raises(type(exc)) as e:
            call()
        assert e.value is exc


@pytest.mark.parametrize("exc", [TypeError("no"), ValueError("no")])
def test_an_object_with_only_float_is_still_not_real_numbers(exc):
    class FloatLike:
        def __float__(self):
            return 0.5

    for x in (FloatLike(), _FloatRaising(exc)):
        with pytest.raises(TypeError, match="alpha1 must be a real number|alpha1 must be real"):
            it2fpid.FuzzySystem(alpha1=x)
        with pytest.raises(TypeError, match="s1 must be real numbers"):
            it2fpid.fuzzy_map(x, 0.2, 0.5, 0.5)


ELEMENTWISE = [
    ("fuzzy_map", ["s1", "s2", "alpha1", "alpha2"]),
    ("type_reduce", ["s1", "s2", "alpha1", "alpha2"]),
    ("region", ["s1", "s2", "alpha1", "alpha2"]),
    ("contours", ["s1", "alpha1", "alpha2"]),
    ("gradient", ["s1", "s2", "alpha1", "alpha2"]),
    ("aggressiveness", ["alpha1", "alpha2"]),
    ("alpha_product_for_aggressiveness", ["value"]),
    ("karnik_mendel", ["lower", "upper", "consequents"]),
    ("set_num_threads", ["n"]),
    ("get_num_threads", []),
]


@pytest.mark.parametrize("name, params", ELEMENTWISE)
def test_signatures_name_every_parameter_and_take_keywords(name, params):
    f = getattr(it2fpid, name)
    assert list(inspect.signature(f).parameters) == params
    doc = f.__doc__
    for section in ("Returns", "Examples"):
        assert f"\n{section}\n" in doc, (name, section)
    for p in params:
        assert p in doc.split("Returns")[0], (name, p)
    if name.startswith(("fuzzy_map", "type_reduce", "region", "gradient")):
        kw = dict(zip(params, (0.5, 0.2, 0.5, 0.5)))
        assert np.array_equal(f(**kw), f(0.5, 0.2, 0.5, 0.5))


def test_fuzzy_system_signatures():
    fs = it2fpid.FuzzySystem
    assert list(inspect.signature(fs).parameters) == [
        "rules",
        "alpha1",
        "alpha2",
        "cores1",
        "cores2",
    ]
    for method in ("evaluate", "type_reduce", "firing"):
        assert list(inspect.signature(getattr(fs, method)).parameters) == ["self", "s1", "s2"]
    s = fs(None, 0.5, 0.5)
    assert s.evaluate(s1=0.5, s2=0.2) == s.evaluate(0.5, 0.2)


def _docstrings():
    fs = it2fpid.FuzzySystem
    named = [(n, getattr(it2fpid, n)) for n, _ in ELEMENTWISE]
    named += [("FuzzySystem", fs)]
    named += [(f"FuzzySystem.{m}", getattr(fs, m)) for m in ("evaluate", "type_reduce", "firing")]
    return named


@pytest.mark.parametrize("name, obj", _docstrings(), ids=[n for n, _ in _docstrings()])
def test_the_examples_of_the_docstrings_run(name, obj):
    threads = it2fpid.get_num_threads()
    try:
        test = doctest.DocTestParser().get_doctest(obj.__doc__, {}, name, None, 0)
        assert test.examples, name
        runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
        runner.run(test)
        assert runner.failures == 0, name
    finally:
        it2fpid.set_num_threads(threads)


def test_strided_operands_of_three_axes_give_the_contiguous_bits_on_every_thread_count():
    from it2fpid import _core

    rng = np.random.default_rng(5)
    s1 = rng.uniform(-1.2, 1.2, (9, 400, 60))[:, ::2, ::-3]  # (9, 200, 20), negative strides
    s2 = rng.uniform(-1.2, 1.2, (200, 1))  # broadcast along the last axis
    dense = np.ascontiguousarray(s1), np.broadcast_to(s2, s1.shape).copy()
    system = it2fpid.FuzzySystem(None, 0.4, 0.6)
    calls = {
        "fuzzy_map": lambda a, b: it2fpid.fuzzy_map(a, b, 0.4, 0.6),
        "gradient": lambda a, b: it2fpid.gradient(a, b, 0.4, 0.6),
        "evaluate": system.evaluate,
        "firing": lambda a, b: system.firing(a[:2], b[:2] if b.ndim == 3 else b),
    }
    want = {k: f(*dense) for k, f in calls.items()}
    threads = it2fpid.get_num_threads()
    try:
        _core._set_par_min(0)
        for t in (1, 3):
            it2fpid.set_num_threads(t)
            for k, f in calls.items():
                got = f(s1, s2)
                for x, y in zip(got, want[k]) if isinstance(got, tuple) else [(got, want[k])]:
                    assert x.shape == y.shape and x.tobytes() == y.tobytes(), (k, t)
    finally:
        _core._set_par_min(None)
        it2fpid.set_num_threads(threads)
