"""Mamdani systems in MATLAB's .fis files, and Mamdani rules as index rows: the file read
against MATLAB's type-1 algorithm written out in numpy, written and read back bit for bit,
and what the format cannot hold refused by name."""

from __future__ import annotations

import pathlib
import pickle

import numpy as np
import pytest

from it2fpid import fls

DATA = pathlib.Path(__file__).parent / "data"


def gauss(x, sigma, c):
    return np.exp(-((x - c) ** 2) / (2 * sigma**2))


def trap(x, a, b, c, d):
    up = (x - a) / (b - a) if b > a else np.ones_like(x)
    down = (d - x) / (d - c) if d > c else np.ones_like(x)
    return np.clip(np.minimum(np.minimum(up, 1.0), down), 0.0, None)


def tri(x, a, b, c):
    return trap(x, a, b, b, c)


def gbell(x, a, b, c):
    return 1.0 / (1.0 + np.abs((x - c) / a) ** (2 * b))


def matlab_tipper(service, food):
    """MATLAB's evaluation of tests/data/tipper.fis: min and, max or, 1 - mu for not, firing
    times weight, min implication, max aggregation, centroid on 101 samples of the Range."""
    s = [gauss(service, 1.5, c) for c in (0, 5, 10)]
    f = [trap(food, -2, 0, 1, 3), trap(food, 7, 9, 10, 12)]
    rules = [
        (max(s[0], f[0]), 1, 1),
        (s[1], 2, 0),
        (max(s[2], f[1]), 3, 2),
        (0.5 * (1 - s[0]), 0, 2),
    ]
    tip = {1: (0, 5, 10), 2: (10, 15, 20), 3: (20, 25, 30)}
    yt = np.linspace(0, 30, 101)
    ys = np.linspace(0, 1, 101)
    agg_t = np.zeros(101)
    agg_s = np.zeros(101)
    for w, t, v in rules:
        if t:
            agg_t = np.maximum(agg_t, np.minimum(w, tri(yt, *tip[t])))
        if v:
            mf = trap(ys, -1, 0, 0.3, 0.6) if v == 1 else gbell(ys, 0.2, 2, 1)
            agg_s = np.maximum(agg_s, np.minimum(w, mf))
    return np.array([yt @ agg_t / agg_t.sum(), ys @ agg_s / agg_s.sum()])


def test_a_mamdani_fis_reads_as_matlab_evaluates_it():
    m = fls.read(DATA / "tipper.fis")
    assert isinstance(m, fls.Mamdani)
    assert m.inputs == ("service", "food")
    assert m.outputs == ("tip", "speed")
    assert (m.method, m.points, m.reducer) == ("centroid", 101, "exact")
    assert m.domains == {"tip": (0.0, 30.0), "speed": (0.0, 1.0)}
    assert m.rules[3] == "if service is not poor then speed is fast with 0.5"
    g = np.linspace(0, 10, 21)
    X = np.array([(a, b) for a in g for b in g])
    want = np.array([matlab_tipper(a, b) for a, b in X])
    y = m.evaluate(X)
    assert y.shape == (len(X), 2)
    np.testing.assert_allclose(y, want, rtol=0, atol=1e-12 * 30)
    # type-1 sets: the interval is a point
    lo, hi = m.interval(X)
    np.testing.assert_allclose(lo, hi, rtol=0, atol=1e-12 * 30)


def test_a_mamdani_system_written_and_read_back_keeps_every_bit(tmp_path):
    m = fls.read(DATA / "tipper.fis")
    path = tmp_path / "back.fis"
    fls.write(m, path)
    back = fls.read(path)
    assert back == m
    X = np.random.default_rng(0).uniform(-1, 11, (500, 2))
    assert np.array_equal(back.evaluate(X), m.evaluate(X))
    assert pickle.loads(pickle.dumps(back)) == m
    # one built in Python, with MATLAB's sample count, writes too
    e = {"lo": fls.tri(-1, 0, 1), "hi": fls.tri(0, 1, 2)}
    u = {"neg": fls.trap(-2, -1, -0.5, 0), "pos": fls.gauss(0.5, 0.3)}
    built = fls.Mamdani(
        {"e": e}, {"u": u}, [(1, 1), (2, 2, 0.75)], domains={"u": (-1, 1)}, points=101
    )
    fls.write(built, tmp_path / "built.fis")
    again = fls.read(tmp_path / "built.fis")
    Xe = np.linspace(-0.9, 1.9, 57)[:, None]
    assert np.array_equal(again.evaluate(Xe, "exact"), built.evaluate(Xe, "exact"))
    assert again.rules == ("if e is lo then u is neg", "if e is hi then u is pos with 0.75")


def test_what_a_mamdani_fis_cannot_hold_is_refused_by_name(tmp_path):
    e = {"lo": fls.tri(-1, 0, 1), "hi": fls.tri(0, 1, 2)}
    u = {"neg": fls.tri(-1, -0.5, 0), "pos": fls.tri(0, 0.5, 1)}

    def one(**kw):
        return fls.Mamdani({"e": e}, {"u": u}, [(1, 1), (2, 2)], domains={"u": (-1, 1)}, **kw)

    cases = [
        (one(points=101, method="cos"), "fis", "centroid"),
        (one(points=1001), "fis", "101"),
        (one(points=101), "t2fis", "Sugeno"),
    ]
    for system, fmt, word in cases:
        path = tmp_path / f"out.{fmt}"
        with pytest.raises(ValueError, match=rf"cannot write .*as \.{fmt}: .*{word}"):
            fls.write(system, path)
        assert not path.exists()
    t2 = {"neg": fls.tri(-1, -0.5, 0, alpha=0.5), "pos": fls.tri(0, 0.5, 1)}
    m = fls.Mamdani({"e": e}, {"u": t2}, [(1, 1), (2, 2)], domains={"u": (-1, 1)}, points=101)
    with pytest.raises(ValueError, match="type-2 set"):
        fls.write(m, tmp_path / "t2.fis")


@pytest.mark.parametrize(
    ("find", "replace", "field", "word"),
    [
        ("ImpMethod='min'", "ImpMethod='prod'", r"\[System\] ImpMethod", "t-norm"),
        ("AggMethod='max'", "AggMethod='sum'", r"\[System\] AggMethod", "only 'max'"),
        ("DefuzzMethod='centroid'", "DefuzzMethod='mom'", r"\[System\] DefuzzMethod", "centroid"),
        ("-1 0, 0 2 (0.5) : 1", "-1 0, 0 -2 (0.5) : 1", "rule 4", "negated consequent"),
        ("Range=[0 30]", "Range=[30 30]", r"\[Output1\] Range", "lo < hi"),
    ],
)
def test_a_broken_mamdani_file_names_the_line_and_the_field(tmp_path, find, replace, field, word):
    text = (DATA / "tipper.fis").read_text()
    assert find in text
    broken = text.replace(find, replace, 1)
    line = broken.split("\n").index(replace) + 1
    path = tmp_path / "broken.fis"
    path.write_text(broken)
    with pytest.raises(ValueError, match=rf"broken.fis: line {line}: invalid {field}: .*{word}"):
        fls.read(path)


def test_mamdani_index_rows_are_the_text_rules_they_spell():
    e = {"lo": fls.tri(-1, 0, 1, alpha=0.6), "hi": fls.tri(0, 1, 2, alpha=0.6)}
    d = {"n": fls.tri(-2, -1, 0), "p": fls.tri(0, 1, 2)}
    u = {"neg": fls.tri(-1, -0.5, 0), "pos": fls.tri(0, 0.5, 1)}
    v = {"a": fls.gauss(0, 0.4), "b": fls.gauss(1, 0.4)}
    rows = [(1, 0, 1, 2), (2, -1, 2, 0, 0.5), (0, 2, 0, 1)]
    texts = [
        "if e is lo then u is neg, v is b",
        "if e is hi and d is not n then u is pos with 0.5",
        "if d is p then v is a",
    ]
    doms = {"u": (-1, 1), "v": (-1, 2)}
    a = fls.Mamdani({"e": e, "d": d}, {"u": u, "v": v}, rows, domains=doms)
    b = fls.Mamdani({"e": e, "d": d}, {"u": u, "v": v}, texts, domains=doms)
    assert a == b
    assert a.rules == tuple(texts)
    outs = {"u": u, "v": v}
    ins = {"e": e, "d": d}
    for bad, err, word in [
        ((1, 0, 3, 0), ValueError, r"rules\[0\]\[2\] = 3: output 'u' has sets 1..2"),
        ((1, 0, 0, 0), ValueError, "at least one output set"),
        ((0, 0, 1, 0), ValueError, "at least one set"),
        ((1, 0, 1), ValueError, "2 set indices, 2 output set indices"),
        ((1, 0, 1.0, 0), TypeError, r"rules\[0\]\[2\] must be an int"),
        (b"not a row", TypeError, "index row"),
    ]:
        with pytest.raises(err, match=word):
            fls.Mamdani(ins, outs, [bad], domains=doms)


def test_a_mamdani_pd_from_a_fis_file_flies_as_the_same_system_built_here(tmp_path):
    import it2fpid

    npz = {"N": fls.tri(-2, -1, 0), "Z": fls.tri(-1, 0, 1), "P": fls.tri(0, 1, 2)}
    u = {
        name: fls.tri(c - 0.5, c, c + 0.5)
        for name, c in zip(["NB", "NS", "Z", "PS", "PB"], [-1, -0.5, 0, 0.5, 1])
    }
    rows = [(i, j, i + j - 1) for i in (1, 2, 3) for j in (1, 2, 3)]
    built = fls.Mamdani(
        {"e": npz, "de": npz}, {"u": u}, rows, domains={"u": (-1, 1)}, points=101, reducer="exact"
    )
    path = tmp_path / "pd.fis"
    fls.write(built, path)
    read = fls.read(path)
    assert read == built
    a = it2fpid.fly(system=read, n_waypoints=2)
    b = it2fpid.fly(system=built, n_waypoints=2)
    assert a["position"].tobytes() == b["position"].tobytes()
    assert a["metrics"]["stable"]
