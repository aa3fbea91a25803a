"""``fls.Mamdani``: the centroid against a numpy oracle of the aggregated set and a brute force
over every switch point; centre of sets and height against the TSK system they define; the
degenerate cases and bad arguments named."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from it2fpid import fls

INF = float("inf")
E = {
    "N": fls.tri(-INF, -1, 0, alpha=0.6),
    "Z": fls.tri(-1, 0, 1, alpha=0.6),
    "P": fls.tri(0, 1, INF, alpha=0.6),
}
U = {
    "neg": fls.gauss(-0.6, (0.15, 0.3)),
    "zero": fls.trap(-0.3, -0.1, 0.1, 0.3, lower=(-0.2, -0.05, 0.05, 0.2, 0.7)),
    "pos": fls.tri(0.1, 0.6, 1.0, alpha=0.4),
}
RULES = [
    "if e is N and de is N then u is neg",
    "if e is N and de is not N then u is zero with 0.7",
    "if e is Z then u is zero",
    "if e is P or de is P then u is pos",
]


def system(**kw) -> fls.Mamdani:
    kw.setdefault("domains", {"u": (-1.0, 1.0)})
    return fls.Mamdani({"e": E, "de": E}, {"u": U}, RULES, **kw)


def oracle_centroid(x, t_norm="min", points=1001):
    """The aggregated output set on the samples (numpy) and its exact centroid by brute force
    over every switch point."""
    f = system(t_norm=t_norm, points=points).firing(x)  # (n_rules, 2)
    y = np.linspace(-1.0, 1.0, points)
    y[-1] = 1.0
    imply = np.minimum if t_norm == "min" else np.multiply
    lo = np.zeros(points)
    up = np.zeros(points)
    for (fl, fu), set_name in zip(f, ["neg", "zero", "zero", "pos"]):
        ml, mu = U[set_name](y)
        lo = np.maximum(lo, imply(fl, ml))
        up = np.maximum(up, imply(fu, mu))
    keep = up > 0
    y, lo, up = y[keep], lo[keep], up[keep]
    best_l, best_r = INF, -INF
    for k in range(len(y) + 1):
        wl = np.concatenate([up[:k], lo[k:]])  # y_l: upper degrees on the left
        wr = np.concatenate([lo[:k], up[k:]])  # y_r: upper degrees on the right
        if wl.sum() > 0:
            best_l = min(best_l, float((y * wl).sum() / wl.sum()))
        if wr.sum() > 0:
            best_r = max(best_r, float((y * wr).sum() / wr.sum()))
    return best_l, best_r


@pytest.mark.parametrize("t_norm", ["min", "product"])
@pytest.mark.parametrize("x", [(-0.7, -0.9), (-0.3, 0.4), (0.2, -0.1), (0.9, 0.95)])
def test_the_centroid_is_the_exact_centroid_of_the_aggregated_set(t_norm, x):
    m = system(t_norm=t_norm, points=401, reducer="exact")
    yl, yr = m.interval(list(x))
    want_l, want_r = oracle_centroid(list(x), t_norm, 401)
    assert abs(yl - want_l) <= 1e-12 and abs(yr - want_r) <= 1e-12, (yl, yr, want_l, want_r)
    assert m.evaluate(list(x)) == pytest.approx(0.5 * (want_l + want_r), abs=1e-12)


@settings(max_examples=40, deadline=None)
@given(
    st.floats(-1.5, 1.5, allow_nan=False),
    st.floats(-1.5, 1.5, allow_nan=False),
    st.sampled_from(["km", "ekm", "iasc", "eiasc"]),
)
def test_the_km_family_gives_the_exact_centroid(e, de, reducer):
    exact = system(reducer="exact", points=301).interval([e, de])
    got = system(reducer=reducer, points=301).interval([e, de])
    assert abs(got[0] - exact[0]) <= 1e-12 and abs(got[1] - exact[1]) <= 1e-12


def test_centre_of_sets_and_height_are_the_tsk_systems_they_define():
    X = np.array([[-0.7, -0.9], [-0.3, 0.4], [0.2, -0.1], [0.9, 0.95]])
    for method in ("cos", "height"):
        m = system(method=method, reducer="exact")
        summary = m.set_summaries()["u"]
        rules = []
        for r in RULES:
            head, s = r.split(" then u is ")
            s, *weight = s.split(" with ")
            c = summary[s]["centroid"] if method == "cos" else (summary[s]["height"],) * 2
            rule = f"{head} then u = [{c[0]!r}, {c[1]!r}]"
            rules.append(rule + (f" with {weight[0]}" if weight else ""))
        tsk = fls.TSK({"e": E, "de": E}, rules, reducer="exact", t_norm="min")
        assert np.array_equal(m.evaluate(X), tsk.evaluate(X))
    # a plateau's height point is its centre (to the samples: within half a step, 1e-3 on
    # 1001 samples of [-1, 1], where the samples' rounding cuts an end of the plateau), not an
    # edge (+-0.1)
    h = system(method="height").set_summaries()["u"]["zero"]["height"]
    assert abs(h) <= 1e-3 + 1e-12


def test_no_rule_firing_is_an_error_naming_the_point():
    e = {"a": fls.tri(-1, 0, 1)}
    m = fls.Mamdani(
        {"x": e}, {"u": {"b": fls.tri(-1, 0, 1)}}, ["if x is a then u is b"], domains={"u": (-1, 1)}
    )
    assert m.evaluate([[0.5]])[0] == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ValueError, match="no rule fires at point 1"):
        m.evaluate([[0.5], [3.0]])
    assert np.isnan(m.evaluate([[np.nan]])[0])


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="no \\(lo, hi\\) for output 'u'"):
        system(domains={})
    with pytest.raises(ValueError, match="domains key 'v'"):
        system(domains={"u": (-1, 1), "v": (0, 1)})
    with pytest.raises(ValueError, match='domains\\["u"\\]'):
        system(domains={"u": (1, -1)})
    with pytest.raises(ValueError, match='outputs\\["u"\\]\\["far"\\]'):
        fls.Mamdani(
            {"e": E},
            {"u": {"far": fls.tri(5, 6, 7)}},
            ["if e is N then u is far"],
            domains={"u": (-1, 1)},
        )
    with pytest.raises(ValueError, match='rules\\[0\\].*unknown set "big"'):
        fls.Mamdani({"e": E}, {"u": U}, ["if e is N then u is big"], domains={"u": (-1, 1)})
    with pytest.raises(ValueError, match="points"):
        system(points=1)
    with pytest.raises(TypeError, match="points"):
        system(points=True)
    with pytest.raises(ValueError, match="points"):
        system(points=10**30)
    with pytest.raises(ValueError, match="points.*output sets"):
        fls.Mamdani(
            {"e": E},
            {"u": {f"s{k}": fls.tri(-1, 0, 1) for k in range(20)}},
            ["if e is N then u is s0"],
            domains={"u": (-1, 1)},
            points=1_000_000,
        )
    with pytest.raises(ValueError, match="method"):
        system(method="mom")
    # a .fis holds MATLAB's 101 samples only (tests/test_fls_mamdani_files.py)
    with pytest.raises(ValueError, match="points as .fis: 1001"):
        fls.write(system(), "x.fis")


def test_pickles_and_compares_by_content():
    m = system(method="cos")
    again = pickle.loads(pickle.dumps(m))
    assert again == m and again != system(method="height")
    X = np.random.default_rng(1).uniform(-1, 1, (50, 2))
    assert np.array_equal(again.evaluate(X), m.evaluate(X))
    assert m.method == "cos" and m.points == 1001 and m.domains == {"u": (-1.0, 1.0)}
    assert fls.METHODS == ("centroid", "cos", "height")
    assert m.firing(X).shape == (50, 4, 2)
    assert m.sets == {"e": E, "de": E} and m.output_sets == {"u": U}
    m.sets["e"].clear()  # a new dict: the system keeps its sets
    assert list(m.sets["e"]) == ["N", "Z", "P"]


def test_a_domain_too_wide_and_an_output_no_rule_names_are_refused():
    with pytest.raises(ValueError, match='domains\\["u"\\].*finite width'):
        system(domains={"u": (-1e308, 1e308)})
    with pytest.raises(ValueError, match='outputs\\["v"\\].*at least one rule'):
        fls.Mamdani(
            {"e": E},
            {"u": U, "v": U},
            ["if e is N then u is neg"],
            domains={"u": (-1, 1), "v": (-1, 1)},
        )


@pytest.mark.parametrize("make", ["tsk", "centroid", "cos"])
def test_many_points_over_two_threads_are_the_bits_of_one(make):
    import it2fpid

    m = (
        fls.TSK(
            {"e": E, "de": E},
            [
                r.replace("u is neg", "u = -1")
                .replace("u is zero", "u = 0")
                .replace("u is pos", "u = 0.5 e")
                for r in RULES
            ],
        )
        if make == "tsk"
        else system(method=make, points=201)
    )
    X = np.random.default_rng(5).uniform(-1.5, 1.5, (30_000, 2))
    X[23_456] = [50.0, 50.0]  # only "e is P or de is P" fires
    threads = it2fpid.get_num_threads()
    try:
        it2fpid.set_num_threads(1)
        one = m.interval(X)
        it2fpid.set_num_threads(2)
        two = m.interval(X)
    finally:
        it2fpid.set_num_threads(threads)
    assert np.array_equal(one[0], two[0]) and np.array_equal(one[1], two[1])
