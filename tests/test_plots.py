"""The figures of the seed paper (Figs. 3, 4, 5, 7, 8) plot exactly what the library computes.

Each test reads the data back from the matplotlib artists (image arrays, line data, the per-quad
values of the 3D surfaces) and compares it with an independent call of the library on the same
points, or with the flight dicts the figure was given. Flights are synthetic: a first-order
response to the step waypoints of eq. (22), in the dict format of the simulator.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

from matplotlib.image import imread  # noqa: E402

import it2fpid  # noqa: E402
from it2fpid import figures, fls, plots  # noqa: E402

ALPHAS = [(0.3, 0.3), (0.5, 0.5), (0.9, 0.9), (0.2, 0.7), (1.0, 1.0)]


# --- synthetic flights ------------------------------------------------------------------------


def waypoint(k: int) -> np.ndarray:
    """Eq. (22): x_k = floor(k/2), y_k = 10 floor(((k-1) mod 4)/2), z_k = 1 [m]."""
    return np.array([k // 2, 10 * (((k - 1) % 4) // 2), 1.0])


def synthetic_flight(tau: float, hold: float = 10.0, count: int = 5, dt: float = 0.05) -> dict:
    """First-order response (time constant tau [s]) to waypoints held `hold` s each."""
    t = np.arange(0.0, hold * count + dt / 2, dt)
    k = np.minimum((t // hold).astype(int) + 1, count)
    reference = np.array([waypoint(int(j)) for j in k])
    position = np.zeros_like(reference)
    decay = np.exp(-dt / tau)
    for i in range(1, len(t)):  # exact discretisation of p' = (r - p) / tau, r held over a step
        position[i] = reference[i - 1] + (position[i - 1] - reference[i - 1]) * decay
    velocity = np.gradient(position, t, axis=0)
    return {
        "t": t,
        "reference": reference,
        "position": position,
        "velocity": velocity,
        "commands": velocity.copy(),
        "metrics": {"mse": float(np.mean((reference - position) ** 2))},
    }


@pytest.fixture(scope="module")
def flights() -> dict:
    return {
        "PS-1": synthetic_flight(0.5),
        "PS-2": synthetic_flight(1.0),
        "PS-3": synthetic_flight(2.0),
    }


def by_gid(artists, gid: str) -> list:
    return [a for a in artists if a.get_gid() == gid]


# --- Fig. 3: regions and contours -------------------------------------------------------------


@pytest.mark.parametrize("a1, a2", ALPHAS)
def test_regions_image_is_region_and_lines_are_contours(a1, a2):
    n = 81
    fig = plots.regions(a1, a2, n=n)
    ax = fig.axes[0]
    s = np.linspace(-1.0, 1.0, n)
    s1, s2 = np.meshgrid(s, s)  # row i: sigma2 = s[i]; column j: sigma1 = s[j]
    (image,) = by_gid(ax.images, "regions")
    shown = np.asarray(image.get_array())
    np.testing.assert_array_equal(shown, it2fpid.region(s1, s2, a1, a2))
    assert image.origin == "lower"
    # pixel centres sit on the grid points
    half = 1.0 / (n - 1)
    np.testing.assert_allclose(image.get_extent(), [-1 - half, 1 + half, -1 - half, 1 + half])
    assert set(np.unique(shown)) <= {1, 2, 3}
    assert (2 in shown) == (a1 * a2 < 1.0)  # Omega2 empty exactly for type-1
    w12, w23 = it2fpid.contours(s, a1, a2)
    for gid, expected in (("omega12", w12), ("omega23", w23)):
        (line,) = by_gid(ax.lines, gid)
        np.testing.assert_array_equal(line.get_xdata(), s)
        np.testing.assert_array_equal(line.get_ydata(), expected)
    data = fig.it2fpid_data
    np.testing.assert_array_equal(data["region"], shown)
    np.testing.assert_array_equal(data["omega12"], w12)


def test_regions_labels_and_legend():
    fig = plots.regions(0.5, 0.5)
    ax = fig.axes[0]
    assert "sigma_1" in ax.get_xlabel() and "normalised error" in ax.get_xlabel()
    assert "sigma_2" in ax.get_ylabel() and "derivative" in ax.get_ylabel()
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("omega_{12}" in t for t in legend) and any("omega_{23}" in t for t in legend)
    colorbar = fig.axes[1]
    names = [t.get_text() for t in colorbar.get_yticklabels()]
    assert all(f"Omega_{k}" in name for k, name in zip((1, 2, 3), names))


def test_regions_rejects_bad_alpha():
    with pytest.raises(ValueError):
        plots.regions(0.0, 0.5)
    with pytest.raises(ValueError):
        plots.regions(0.5, 1.5)


# --- Fig. 4: control surfaces -----------------------------------------------------------------


def quad_means(z: np.ndarray) -> np.ndarray:
    return ((z[:-1, :-1] + z[1:, :-1] + z[:-1, 1:] + z[1:, 1:]) / 4).ravel()


@pytest.mark.parametrize(
    "alphas, expected",
    [
        (plots.PAPER_ALPHAS, [*plots.PAPER_ALPHAS, (1.0, 1.0)]),
        ([(0.2, 0.7), (1.0, 1.0)], [(0.2, 0.7), (1.0, 1.0)]),  # type-1 not added twice
    ],
)
def test_surfaces_are_fuzzy_map(alphas, expected):
    n = 21
    fig = plots.surfaces(alphas, n=n)
    axes3d = [ax for ax in fig.axes if ax.name == "3d"]
    assert len(axes3d) == len(expected)
    assert fig.it2fpid_data["alphas"] == expected
    s = np.linspace(-1.0, 1.0, n)
    s1, s2 = np.meshgrid(s, s)
    for ax, (a1, a2), phi in zip(axes3d, expected, fig.it2fpid_data["phi"]):
        z = it2fpid.fuzzy_map(s1, s2, a1, a2)
        np.testing.assert_array_equal(phi, z)
        (surf,) = by_gid(ax.collections, "surface")
        # full resolution: one quad per grid cell, coloured by its mean phi
        np.testing.assert_allclose(np.asarray(surf.get_array()), quad_means(z), atol=1e-15)
        assert ax.get_zlim() == (-1.0, 1.0)
        assert "sigma_1" in ax.get_xlabel() and "varphi" in ax.get_zlabel()
    assert "type-1" in axes3d[-1].get_title()


# --- Fig. 5: sections and eq. (18) ------------------------------------------------------------


@pytest.mark.parametrize("direction", [(1, 1), (2, 2), (-1, -1), (1, -0.5), (0, 1)])
def test_sections_are_fuzzy_map_along_the_line(direction):
    n = 201
    fig = plots.sections(plots.PAPER_ALPHAS, direction=direction, n=n)
    ax = fig.axes[0]
    d = np.asarray(direction, dtype=float)
    t = np.linspace(-1.0, 1.0, n)
    p = t[:, None] * d / np.max(np.abs(d))
    s = t * np.hypot(*d) / np.max(np.abs(d))
    lines = by_gid(ax.lines, "section")
    settings = [*plots.PAPER_ALPHAS, (1.0, 1.0)]
    assert len(lines) == len(settings)
    for line, (a1, a2) in zip(lines, settings):
        np.testing.assert_allclose(line.get_xdata(), s, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(line.get_ydata(), it2fpid.fuzzy_map(p[:, 0], p[:, 1], a1, a2))
    assert np.all(np.abs(p) <= 1.0) and np.max(np.abs(p)) == 1.0  # the line fills the square
    tangents = by_gid(ax.lines, "tangent")
    diagonal = d[0] == d[1]
    assert len(tangents) == (len(settings) if diagonal else 0)
    if not diagonal:
        assert fig.it2fpid_data["aggressiveness"] is None
        legend = " ".join(x.get_text() for x in ax.get_legend().get_texts())
        assert "not marked" in legend
    for tangent, (a1, a2) in zip(tangents, settings):
        x, y = np.asarray(tangent.get_xdata()), np.asarray(tangent.get_ydata())
        slope = (y[-1] - y[0]) / (x[-1] - x[0])
        aggr = float(it2fpid.aggressiveness(a1, a2))
        np.testing.assert_allclose(slope, np.sign(d[0]) * aggr, rtol=1e-12)
        np.testing.assert_allclose(x[0] * slope, y[0], rtol=1e-12)  # through the origin
        # independent check: the one-sided slope of phi at 0 along u on both sides is eq. (18)
        h = 1e-7
        u = d / np.hypot(*d)
        right = it2fpid.fuzzy_map(h * u[0], h * u[1], a1, a2) / h
        left = -it2fpid.fuzzy_map(-h * u[0], -h * u[1], a1, a2) / h
        np.testing.assert_allclose([right, left], slope, rtol=1e-5)


def test_sections_rejects_bad_direction():
    for bad in [(0, 0), (1, np.nan), (1, 2, 3)]:
        with pytest.raises(ValueError, match="direction"):
            plots.sections(direction=bad)


# --- Figs. 7 and 8: flights -------------------------------------------------------------------


def test_trajectory_3d_plots_the_flights_and_the_reference(flights):
    fig = plots.trajectory_3d(flights)
    (ax,) = fig.axes
    assert ax.name == "3d"
    lines = by_gid(ax.lines, "flight")
    assert [line.get_label() for line in lines] == list(flights)
    for line, flight in zip(lines, flights.values()):
        np.testing.assert_array_equal(np.column_stack(line.get_data_3d()), flight["position"])
    (ref,) = by_gid(ax.lines, "reference")
    first = next(iter(flights.values()))
    np.testing.assert_array_equal(np.column_stack(ref.get_data_3d()), first["reference"])
    expected_wp = np.array([[0, 0, 1], [1, 0, 1], [1, 10, 1], [2, 10, 1], [2, 0, 1]], float)
    np.testing.assert_array_equal(fig.it2fpid_data["waypoints"], expected_wp)
    assert [ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()] == ["x (m)", "y (m)", "z (m)"]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "reference" in labels and set(flights) <= set(labels)


def test_trajectory_3d_takes_an_explicit_reference(flights):
    reference = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 10.0, 1.0]])
    fig = plots.trajectory_3d(flights, reference=reference.tolist())
    (ref,) = by_gid(fig.axes[0].lines, "reference")
    np.testing.assert_array_equal(np.column_stack(ref.get_data_3d()), reference)
    with pytest.raises(ValueError, match="reference"):
        plots.trajectory_3d(flights, reference=np.zeros((4, 2)))


def test_axes_plots_x_y_z_against_time(flights):
    fig = plots.axes(flights)
    assert len(fig.axes) == 3
    first = next(iter(flights.values()))
    for k, (ax, coord) in enumerate(zip(fig.axes, "xyz")):
        assert ax.get_ylabel() == f"{coord} (m)"
        assert ax.get_shared_x_axes().joined(ax, fig.axes[0])
        (ref,) = by_gid(ax.lines, "reference")
        np.testing.assert_array_equal(ref.get_xdata(), first["t"])
        np.testing.assert_array_equal(ref.get_ydata(), first["reference"][:, k])
        lines = by_gid(ax.lines, "flight")
        assert [line.get_label() for line in lines] == list(flights)
        for line, flight in zip(lines, flights.values()):
            np.testing.assert_array_equal(line.get_xdata(), flight["t"])
            np.testing.assert_array_equal(line.get_ydata(), flight["position"][:, k])
    assert fig.axes[-1].get_xlabel() == "t (s)"
    assert fig.axes[-1].get_xlim() == (0.0, first["t"][-1])


@pytest.mark.parametrize("plot", [plots.trajectory_3d, plots.axes])
def test_flight_figures_reject_bad_flights(plot, flights):
    with pytest.raises(ValueError, match="at least one"):
        plot({})
    bad = dict(flights["PS-1"])
    del bad["position"]
    with pytest.raises(ValueError, match="position"):
        plot({"bad": bad})
    bad = dict(flights["PS-1"], reference=flights["PS-1"]["reference"][:-1])
    with pytest.raises(ValueError, match="reference"):
        plot({"bad": bad})


# --- files ------------------------------------------------------------------------------------


def expected_pixels(fig, dpi: float) -> tuple[int, int]:
    w, h = fig.get_size_inches() * dpi
    return int(np.rint(h)), int(np.rint(w))


MAKERS = {
    "regions": lambda f: plots.regions(0.5, 0.5),
    "surfaces": lambda f: plots.surfaces(),
    "sections": lambda f: plots.sections(),
    "trajectory_3d": plots.trajectory_3d,
    "axes": plots.axes,
}


@pytest.mark.slow
@pytest.mark.parametrize("svg", [False, True])
def test_write_figures_writes_every_file_at_the_stated_size(tmp_path, flights, svg):
    dpi = 40
    out = tmp_path / "new" / "dir"
    paths = figures.write_figures(out, flights=flights, svg=svg, dpi=dpi)
    stems = ["regions", "surfaces", "sections", "trajectory_3d", "axes"]
    exts = [".png", ".svg"] if svg else [".png"]
    assert paths == [out / f"{stem}{ext}" for stem in stems for ext in exts]
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in paths)
    for stem in stems:
        image = imread(out / f"{stem}.png")
        assert image.shape[:2] == expected_pixels(MAKERS[stem](flights), dpi), stem
        assert image.shape[2] in (3, 4) and np.ptp(image) > 0  # not blank
        if svg:
            text = (out / f"{stem}.svg").read_text()
            assert text.lstrip().startswith("<?xml") and "<svg" in text


@pytest.mark.slow
def test_write_figures_without_flights_and_flight_figures_only(tmp_path, flights):
    paths = figures.write_figures(tmp_path / "a", dpi=30)
    assert [p.name for p in paths] == ["regions.png", "surfaces.png", "sections.png"]
    assert all(p.is_file() for p in paths)
    paths = figures.write_flight_figures(tmp_path / "b", flights)
    assert [p.name for p in paths] == ["trajectory_3d.png", "axes.png"]
    assert sorted(p.name for p in (tmp_path / "b").iterdir()) == ["axes.png", "trajectory_3d.png"]
    image = imread(paths[1])
    assert image.shape[:2] == expected_pixels(plots.axes(flights), 100)
    paths = figures.write_flight_figures(tmp_path / "c", flights, svg=True)
    assert [p.suffix for p in paths] == [".png", ".svg", ".png", ".svg"]


# --- headless, and no plotting dependency for the core ----------------------------------------

HEADLESS = """
import sys, pathlib
import numpy as np
from it2fpid import figures
t = np.linspace(0.0, 5.0, 51)
ref = np.tile([1.0, 0.0, 1.0], (51, 1))
flight = {"t": t, "reference": ref, "position": ref * (1 - np.exp(-t))[:, None]}
paths = figures.write_figures(sys.argv[1], flights={"f": flight}, dpi=20)
assert all(p.stat().st_size > 0 for p in paths), paths
assert "matplotlib.pyplot" not in sys.modules, "pyplot was imported"
print(len(paths))
"""


@pytest.mark.slow
def test_plotting_works_headless_without_pyplot(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.pop("MPLBACKEND", None)
    result = subprocess.run(
        [sys.executable, "-c", HEADLESS, str(tmp_path)],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "5"


def test_importing_it2fpid_does_not_import_matplotlib():
    code = "import sys, it2fpid; print('matplotlib' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "False"


# --- it2fpid.fls systems: sets and surfaces ---------------------------------------------------

INF = float("inf")


def fls_two() -> fls.TSK:
    """Two inputs: shoulders and triangles on e, Gaussians (one of uncertain mean) on de."""
    e = {
        "N": fls.tri(-INF, -1, 0, alpha=0.5),
        "Z": fls.tri(-1, 0, 1, lower=(-0.5, 0, 0.5, 0.8)),
        "P": fls.tri(0, 1, INF, alpha=0.5),
    }
    de = {
        "lo": fls.gauss(-1, (0.3, 0.5)),
        "hi": fls.gauss((0.5, 1.0), 0.4),
        "t1": fls.gauss(0, 0.5),
    }
    rules = [
        "if e is N then u = -1, v = 0",
        "if e is Z and de is lo then u = 0.5 de, v = 1",
        "if e is Z and de is not lo then u = [0, 0.2], v = e",
        "if e is P or de is hi then u = 1, v = -1",
    ]
    return fls.TSK({"e": e, "de": de}, rules, reducer="ekm")


def fls_three() -> fls.TSK:
    """Three inputs; no shoulders, so that no rule fires near the ends of the ranges."""
    s = {"N": fls.tri(-2, -1, 0, alpha=0.6), "Z": fls.tri(-1, 0, 1, alpha=0.6)}
    w = {"lo": fls.gbell(1, 2, 0, alpha=0.7), "hi": fls.sigmoid(3, 1, lower_scale=0.8)}
    rules = [
        "if a is N and b is N then y = -1 + 0.5 c",
        "if a is Z and b is Z then y = 1",
        "if a is Z and c is hi then y = 0.3 a - b",
        "if b is N and c is lo then y = [0.1, 0.4]",
    ]
    return fls.TSK({"a": s, "b": s, "c": w}, rules, reducer="exact")


@pytest.mark.parametrize(
    "build, inputs, expected",
    [
        (fls_two, None, ["e", "de"]),
        (fls_three, None, ["a", "b", "c"]),
        (fls_three, ["c", "a"], ["c", "a"]),
    ],
)
def test_fls_sets_draws_every_set_of_every_input(build, inputs, expected):
    tsk = build()
    fig = plots.fls_sets(tsk, inputs=inputs, points=101)
    assert len(fig.axes) == len(expected)
    assert list(fig.it2fpid_data) == expected
    for ax, name in zip(fig.axes, expected):
        sets = tsk._sets[name]
        fou = by_gid(ax.collections, "fou")
        upper, lower = by_gid(ax.lines, "upper"), by_gid(ax.lines, "lower")
        assert len(fou) == len(upper) == len(lower) == len(sets)
        assert ax.get_xlabel() == name
        assert [t.get_text() for t in ax.get_legend().get_texts()] == list(sets)
        x = fig.it2fpid_data[name]["x"]
        assert len(x) == 101 and ax.get_xlim() == (x[0], x[-1])
        for (set_name, s), up, lo, region in zip(sets.items(), upper, lower, fou):
            want_lo, want_up = s(x)
            np.testing.assert_array_equal(up.get_xdata(), x)
            np.testing.assert_array_equal(up.get_ydata(), want_up)
            np.testing.assert_array_equal(lo.get_ydata(), want_lo)
            got_lo, got_up = fig.it2fpid_data[name]["sets"][set_name]
            np.testing.assert_array_equal(got_up, want_up)
            # the shaded region runs along the upper MF and back along the lower one
            (path,) = region.get_paths()
            ys = path.vertices[:, 1]
            assert ys.max() == pytest.approx(want_up.max()) and ys.min() >= 0.0


def test_fls_sets_range_is_the_sets_span_or_the_given_one():
    tsk = fls_two()
    fig = plots.fls_sets(tsk, points=11)
    # e: finite parameters -1..1, shoulders' infinite feet left out; 5 % on each side
    np.testing.assert_allclose(fig.axes[0].get_xlim(), (-1.1, 1.1), rtol=0, atol=1e-15)
    # de: -1 - 3 * 0.5 (the widest sigma) .. 1.0 + 3 * 0.4 (the uncertain mean's outer end)
    lo, hi = -2.5, 2.2
    pad = 0.05 * (hi - lo)
    np.testing.assert_allclose(fig.axes[1].get_xlim(), (lo - pad, hi + pad), rtol=0, atol=1e-15)
    fig = plots.fls_sets(tsk, ranges={"de": (-3, 3)}, points=11)
    assert fig.axes[1].get_xlim() == (-3.0, 3.0)
    np.testing.assert_array_equal(fig.it2fpid_data["de"]["x"], np.linspace(-3, 3, 11))


def test_fls_surface_is_evaluate_on_the_grid():
    tsk = fls_two()
    n = 17
    for output, k in ((None, 0), ("u", 0), ("v", 1)):
        fig = plots.fls_surface(tsk, output=output, grid=n)
        d = fig.it2fpid_data
        axes3d = [ax for ax in fig.axes if ax.name == "3d"]
        assert len(axes3d) == 1
        e, de = np.meshgrid(np.linspace(-1.1, 1.1, n), np.linspace(*fig.axes[0].get_ylim(), n))
        np.testing.assert_allclose(d["x"], e, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(d["y"], de)
        assert d["fires"].all()  # the shoulders of e fire everywhere
        np.testing.assert_array_equal(d["z"], tsk.evaluate({"e": d["x"], "de": d["y"]})[..., k])
        (surf,) = by_gid(axes3d[0].collections, "surface")
        np.testing.assert_allclose(np.asarray(surf.get_array()), quad_means(d["z"]), atol=1e-15)
        assert d["output"] == ("u", "v")[k] and axes3d[0].get_zlabel() == d["output"]


def test_fls_surface_of_two_of_three_inputs_fixes_the_third():
    tsk = fls_three()
    n = 15
    fig = plots.fls_surface(tsk, inputs=["c", "a"], fixed={"b": 0.5}, grid=n, reducer="km")
    d = fig.it2fpid_data
    assert d["inputs"] == ("c", "a") and d["fixed"] == {"b": 0.5}
    assert fig.axes[0].get_xlabel() == "c" and fig.axes[0].get_ylabel() == "a"
    X = {"c": d["x"], "a": d["y"], "b": 0.5}
    fires = np.any(tsk.firing(X)[..., 1] > 0, axis=-1)
    np.testing.assert_array_equal(d["fires"], fires)
    # b = 0.5 is not N: only the rules on "a is Z" fire, for a in (-1, 1)
    assert fires.any() and not fires.all()
    at = {"c": d["x"][fires], "a": d["y"][fires], "b": 0.5}
    np.testing.assert_array_equal(d["z"][fires], tsk.evaluate(at, "km"))
    assert np.isnan(d["z"][~fires]).all()
    # the first two inputs by default
    fig = plots.fls_surface(tsk, fixed={"c": 0.5}, grid=n)
    assert fig.it2fpid_data["inputs"] == ("a", "b")


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"system": "tsk"}, TypeError, "system"),
        ({"inputs": "e"}, TypeError, "inputs"),
        ({"inputs": ["e", 2]}, TypeError, "inputs"),
        ({"inputs": ["x"]}, ValueError, "inputs.*'x'"),
        ({"inputs": ["e", "e"]}, ValueError, "inputs"),
        ({"inputs": []}, ValueError, "inputs"),
        ({"points": 1.5}, TypeError, "points"),
        ({"points": True}, TypeError, "points"),
        ({"points": 1}, ValueError, "points = 1"),
        ({"ranges": [(0, 1)]}, TypeError, "ranges"),
        ({"ranges": {"x": (0, 1)}}, ValueError, "ranges key 'x'"),
        ({"ranges": {"e": 1.0}}, TypeError, r"ranges\['e'\]"),
        ({"ranges": {"e": (0, "1")}}, TypeError, r"ranges\['e'\]"),
        ({"ranges": {"e": (1, 0)}}, ValueError, r"ranges\['e'\] = \(1, 0\)"),
        ({"ranges": {"e": (0, INF)}}, ValueError, r"ranges\['e'\]"),
    ],
)
def test_fls_sets_rejects_bad_arguments(kwargs, error, match):
    kwargs = {"system": fls_two(), **kwargs}
    with pytest.raises(error, match=match):
        plots.fls_sets(kwargs.pop("system"), **kwargs)


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"system": 1.0}, TypeError, "system"),
        ({"output": 0}, TypeError, "output"),
        ({"output": "w"}, ValueError, "output = 'w'"),
        ({"inputs": ["a"]}, ValueError, "inputs.*2 inputs"),
        ({"inputs": ["a", "b", "c"]}, ValueError, "inputs"),
        ({"inputs": ["a", "z"]}, ValueError, "inputs.*'z'"),
        ({"grid": 2.0}, TypeError, "grid"),
        ({"grid": 0}, ValueError, "grid = 0"),
        ({"fixed": None}, ValueError, "fixed.*'c'"),
        ({"fixed": [0.5]}, TypeError, "fixed"),
        ({"fixed": {"c": 0.5, "a": 0.0}}, ValueError, "fixed key 'a'"),
        ({"fixed": {"c": "0.5"}}, TypeError, r"fixed\['c'\]"),
        ({"fixed": {"c": float("nan")}}, ValueError, r"fixed\['c'\]"),
        ({"ranges": {"a": (5, 6), "b": (5, 6)}}, ValueError, "no rule fires"),
        ({"ranges": {"a": (0, 0)}}, ValueError, r"ranges\['a'\]"),
        ({"reducer": "nope"}, ValueError, "nope"),
    ],
)
def test_fls_surface_rejects_bad_arguments(kwargs, error, match):
    kwargs = {"system": fls_three(), "fixed": {"c": 0.5}, "grid": 5, **kwargs}
    with pytest.raises(error, match=match):
        plots.fls_surface(kwargs.pop("system"), **kwargs)


def test_fls_surface_needs_two_inputs():
    one = fls.TSK({"x": {"a": fls.tri(-1, 0, 1)}}, ["if x is a then y = 1"])
    with pytest.raises(ValueError, match="system.*one input"):
        plots.fls_surface(one)


@pytest.mark.parametrize("obj", ["fls_sets", "fls_surface"])
def test_the_examples_of_the_fls_plots_run(obj):
    import doctest

    f = getattr(plots, obj)
    test = doctest.DocTestParser().get_doctest(f.__doc__, {}, obj, None, 0)
    assert test.examples
    runner = doctest.DocTestRunner()
    runner.run(test)
    assert runner.failures == 0


def fls_mamdani() -> fls.Mamdani:
    e = {"lo": fls.tri(-1.5, -0.5, 0.5, alpha=0.6), "hi": fls.tri(-0.5, 0.5, 1.5, alpha=0.6)}
    de = {"n": fls.gauss(-0.5, (0.3, 0.5)), "p": fls.gauss(0.5, (0.3, 0.5))}
    u = {"neg": fls.tri(-1, -0.5, 0, alpha=0.5), "pos": fls.tri(0, 0.5, 1, alpha=0.5)}
    rules = [(1, 1, 1), (2, 0, 2), (0, 2, 2, 0.5)]
    return fls.Mamdani({"e": e, "de": de}, {"u": u}, rules, domains={"u": (-1, 1)}, points=201)


def test_fls_sets_of_a_mamdani_system_draws_its_output_sets_on_the_domain():
    m = fls_mamdani()
    fig = plots.fls_sets(m, points=51)
    assert list(fig.it2fpid_data) == ["e", "de", "u"]
    ax = fig.axes[2]
    x = fig.it2fpid_data["u"]["x"]
    np.testing.assert_array_equal(x, np.linspace(-1, 1, 51))
    assert ax.get_xlabel() == "u" and ax.get_xlim() == (-1.0, 1.0)
    for s, up, lo in zip(
        m.output_sets["u"].values(), by_gid(ax.lines, "upper"), by_gid(ax.lines, "lower")
    ):
        want_lo, want_up = s(x)
        np.testing.assert_array_equal(up.get_ydata(), want_up)
        np.testing.assert_array_equal(lo.get_ydata(), want_lo)
        assert (want_up - want_lo).max() > 0  # a type-2 set: a FOU to shade
    # the outputs left out, a range given to one, and what a TSK system has not
    assert list(plots.fls_sets(m, outputs=(), points=11).it2fpid_data) == ["e", "de"]
    fig = plots.fls_sets(m, inputs=["de"], ranges={"u": (-2, 2)}, points=11)
    assert list(fig.it2fpid_data) == ["de", "u"] and fig.axes[1].get_xlim() == (-2.0, 2.0)
    with pytest.raises(ValueError, match="outputs.*'v' is not one of"):
        plots.fls_sets(m, outputs=["v"])
    with pytest.raises(ValueError, match="TSK system's outputs have no sets"):
        plots.fls_sets(fls_two(), outputs=["u"])
    with pytest.raises(ValueError, match="ranges key 'u'"):
        plots.fls_sets(fls_two(), ranges={"u": (0, 1)})


def test_fls_surface_of_a_mamdani_system_is_evaluate_on_the_grid():
    m = fls_mamdani()
    fig = plots.fls_surface(m, grid=13)
    d = fig.it2fpid_data
    on = d["fires"]
    assert on.any()
    np.testing.assert_array_equal(d["z"][on], m.evaluate({"e": d["x"][on], "de": d["y"][on]}))
    assert d["output"] == "u"
