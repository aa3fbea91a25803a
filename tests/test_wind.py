"""Dryden turbulence (MIL-F-8785C / MIL-HDBK-1797, low-altitude form): tables, variance, PSD."""

from __future__ import annotations

import math

import numpy as np
import pytest

import it2fpid

FT, KT = 0.3048, 1852.0 / 3600.0


def tables(h_m, w20_kt):
    """The standard's low-altitude formulas, written out here independently of the core."""
    h = min(max(h_m / FT, 10.0), 1000.0)
    k = 0.177 + 0.000823 * h
    sw = 0.1 * w20_kt * KT
    return (sw / k**0.4, sw / k**0.4, sw), (h / k**1.2 * FT, h / k**1.2 * FT, h * FT)


def psd(i, omega, v, sigma, length):
    """One-sided spectrum per rad/s (MIL-F-8785C, temporal form)."""
    tau = length / v
    x = (tau * omega) ** 2
    if i == 0:
        return sigma**2 * 2 * tau / math.pi / (1 + x)
    return sigma**2 * tau / math.pi * (1 + 3 * x) / (1 + x) ** 2


@pytest.mark.slow
def test_sample_variance_matches_the_tables():
    """4e6 samples at 50 Hz over time scales of 0.5-6 s: the standard error of a variance
    estimate is ~sigma^2 sqrt(2 T_corr / T), under 2 % here."""
    v, h = 10.0, 60.0
    for name, w20 in [("light", 15), ("moderate", 30), ("severe", 45)]:
        g = it2fpid.dryden_gusts(4_000_000, 0.02, airspeed=v, altitude=h, intensity=name, seed=3)
        (su, sv, sw), _ = tables(h, w20)
        var = g.var(axis=0)
        assert var == pytest.approx([su**2, sv**2, sw**2], rel=0.05), name
        assert np.abs(g.mean(axis=0)).max() < 0.05 * su


@pytest.mark.slow
def test_welch_psd_matches_the_analytic_spectra():
    signal = pytest.importorskip("scipy.signal")
    v, dt, n = 8.0, 0.01, 2**21
    sigma, lengths = (1.0, 0.8, 0.5), (30.0, 30.0, 12.0)
    g = it2fpid.dryden_gusts(
        n, dt, airspeed=v, altitude=50.0, sigma=sigma, length_scales=lengths, seed=11
    )
    f, pxx = signal.welch(g, fs=1 / dt, nperseg=2**14, axis=0)  # one-sided, per Hz
    band = (f > 0.02) & (f < 5.0)  # well inside Nyquist (50 Hz): no aliasing to speak of
    for i in range(3):
        expect = np.array(
            [2 * math.pi * psd(i, 2 * math.pi * x, v, sigma[i], lengths[i]) for x in f]
        )
        ratio = pxx[band, i] / expect[band]
        # 256 averaged segments: each bin within ~20 % (log-ratio mean within 3 %)
        assert np.abs(np.log(ratio)).max() < 0.35, (i, ratio.min(), ratio.max())
        assert abs(np.mean(np.log(ratio))) < 0.03, i


def test_seeds_overrides_and_determinism():
    kw = {"airspeed": 5.0, "altitude": 20.0}
    a = it2fpid.dryden_gusts(1000, 0.01, seed=1, **kw)
    assert a.shape == (1000, 3) and a.dtype == np.float64
    assert np.array_equal(a, it2fpid.dryden_gusts(1000, 0.01, seed=1, **kw))
    assert not np.array_equal(a, it2fpid.dryden_gusts(1000, 0.01, seed=2, **kw))
    # each component has its own stream: overriding v's intensity leaves u and w alone
    b = it2fpid.dryden_gusts(1000, 0.01, seed=1, sigma=(1.0, 2.0, 1.0), **kw)
    c = it2fpid.dryden_gusts(1000, 0.01, seed=1, sigma=(1.0, 3.0, 1.0), **kw)
    assert np.array_equal(b[:, [0, 2]], c[:, [0, 2]])
    assert np.allclose(c[:, 1], 1.5 * b[:, 1], rtol=1e-12)
    # the first n samples do not depend on n
    assert np.array_equal(it2fpid.dryden_gusts(500, 0.01, seed=1, **kw), a[:500])
    assert it2fpid.dryden_gusts(0, 0.01, **kw).shape == (0, 3)


@pytest.mark.parametrize(
    "kwargs,exc,name",
    [
        ({"airspeed": 0.0}, ValueError, "airspeed"),
        ({"airspeed": math.nan}, ValueError, "airspeed"),
        ({"altitude": -1.0}, ValueError, "altitude"),
        ({"altitude": 400.0}, ValueError, "altitude"),
        ({"intensity": "hurricane"}, ValueError, "intensity"),
        ({"intensity": 3}, TypeError, "intensity"),
        ({"sigma": (1.0, -1.0, 1.0)}, ValueError, r"sigma\[1\]"),
        ({"sigma": (1.0, 1.0)}, TypeError, "sigma"),
        ({"length_scales": (1.0, 0.0, 1.0)}, ValueError, r"length_scales\[1\]"),
        ({"seed": -1}, ValueError, "seed"),
        ({"dt": 0.0}, ValueError, "dt"),
        ({"n": -1}, ValueError, "n"),
        ({"n": 10**9}, ValueError, "n"),
        ({"n": 2.0}, TypeError, "n"),
    ],
)
def test_bad_arguments_are_named(kwargs, exc, name):
    args = {"n": 10, "dt": 0.01, "airspeed": 5.0, "altitude": 10.0, **kwargs}
    n, dt = args.pop("n"), args.pop("dt")
    with pytest.raises(exc, match=name):
        it2fpid.dryden_gusts(n, dt, **args)
