"""The seed paper's figures, drawn from the library (needs matplotlib: ``it2fpid[plot]``).

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot, so it works
headless (any backend, no display) and leaves no global figure state behind; save it with
``fig.savefig(path, dpi=...)``. Nothing here computes the fuzzy map itself: the surfaces, sections,
regions and contours are exactly what :func:`it2fpid.fuzzy_map`, :func:`it2fpid.region`,
:func:`it2fpid.contours` and :func:`it2fpid.aggressiveness` return.

* :func:`regions` - Omega1, Omega2, Omega3 of eq. (13) and the contours of eq. (17) (Fig. 3).
* :func:`surfaces` - control surfaces phi(sigma1, sigma2) of eqs. (11), (14) (Fig. 4).
* :func:`sections` - phi along a line through the origin, eq. (18) slope marked (Fig. 5).
* :func:`trajectory_3d` - 3D paths of flights against the reference (Fig. 7).
* :func:`axes` - x, y, z against time with the reference (Fig. 8).
* :func:`robustness` - a metric against the disturbance level per controller, with its 95 %
  intervals, and the fraction of bounded flights (the result of ``it2fpid explore``).
* :func:`decisive_figures` - the decisive study's contrasts (a forest plot), its pure FOU
  effect (J against alpha) and each class's cost by tuning seed (``it2fpid robustness``).
* :func:`fls_sets` - the input sets of an :class:`it2fpid.fls.TSK` system, each FOU shaded.
* :func:`fls_surface` - the output surface of an :class:`it2fpid.fls.TSK` system over two inputs.

Each artist that carries plotted data has a ``gid`` (``"regions"``, ``"omega12"``, ``"omega23"``,
``"surface"``, ``"section"``, ``"tangent"``, ``"reference"``, ``"flight"``) and each figure has an
``it2fpid_data`` dict holding the exact arrays handed to matplotlib, so that tests (and users) can
check a figure against the library.

Units: sigma1, sigma2 and phi are normalised and dimensionless (the inputs are the error and its
derivative after the scaling factors of Fig. 2, the output is the normalised control signal);
positions are in metres and times in seconds.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

try:
    from matplotlib.colors import BoundaryNorm, ListedColormap, Normalize
    from matplotlib.figure import Figure
except ImportError as exc:  # pragma: no cover - exercised only without matplotlib
    raise ImportError("it2fpid.plots needs matplotlib >= 3.6: pip install 'it2fpid[plot]'") from exc

from . import _core, fls

__all__ = [
    "axes",
    "fls_sets",
    "fls_surface",
    "regions",
    "robustness",
    "sections",
    "surfaces",
    "trajectory_3d",
]

# the paper's parameter settings PS-1, PS-2, PS-3 (Section IV-C), from the core
PAPER_ALPHAS: tuple[tuple[float, float], ...] = tuple(_core.PAPER_SETTINGS.values())
TYPE1: tuple[float, float] = (1.0, 1.0)

S1_LABEL = r"$\sigma_1$ (normalised error, -)"
S2_LABEL = r"$\sigma_2$ (normalised error derivative, -)"
PHI_LABEL = r"$\varphi$ (normalised output, -)"

VIEW = (30.0, -70.0)  # elevation, azimuth [deg] of the 3D surfaces
REGION_COLOURS = ("#9ecae1", "#fdd49e", "#fc9272")  # Omega1, Omega2, Omega3
REGION_NAMES = (
    r"$\Omega_1$ ($\varphi_R \leq 0$)",
    r"$\Omega_2$",
    r"$\Omega_3$ ($\varphi_L \geq 0$)",
)


# --- helpers -------------------------------------------------------------------------------


def _check_alpha(alpha1: float, alpha2: float) -> tuple[float, float]:
    a1, a2 = float(alpha1), float(alpha2)
    _core.aggressiveness(a1, a2)  # raises ValueError naming the parameter if outside (0, 1]
    return a1, a2


def _settings(alphas: Iterable[tuple[float, float]]) -> list[tuple[float, float]]:
    """The FOU settings to draw: ``alphas`` (validated, in order) plus type-1 if not there."""
    out = [_check_alpha(a1, a2) for a1, a2 in alphas]
    if not any(a1 * a2 == 1.0 for a1, a2 in out):
        out.append(TYPE1)
    return out


def _setting_label(alpha1: float, alpha2: float) -> str:
    a = alpha1 * alpha2
    if a == 1.0:
        return r"type-1 ($\alpha_1 = \alpha_2 = 1$)"
    if alpha1 == alpha2:
        return rf"$\alpha_1 = \alpha_2 = {alpha1:g}$ ($\alpha_1\alpha_2 = {a:.3g}$)"
    return rf"$\alpha_1 = {alpha1:g}$, $\alpha_2 = {alpha2:g}$ ($\alpha_1\alpha_2 = {a:.3g}$)"


def _grid(n: int) -> np.ndarray:
    n = int(n)
    if n < 2:
        raise ValueError(f"n must be >= 2, got {n}")
    return np.linspace(-1.0, 1.0, n)


# --- Fig. 3 --------------------------------------------------------------------------------


def regions(alpha1: float, alpha2: float, n: int = 401) -> Figure:
    """Omega1, Omega2, Omega3 of eq. (13) on [-1, 1]^2 and the contours omega12, omega23 (Fig. 3).

    The plane is sampled on an ``n`` x ``n`` grid (``sigma1``, ``sigma2`` dimensionless);
    each pixel is coloured by :func:`it2fpid.region` at its centre (image row ``i`` is
    ``sigma2[i]``, column ``j`` is ``sigma1[j]``, origin at the bottom) and the curves are
    :func:`it2fpid.contours` (eq. 17, corrected) on the same ``sigma1`` samples. With
    ``alpha1 * alpha2 = 1`` (type-1) Omega2 is empty and the two contours coincide.

    ``fig.it2fpid_data``: ``sigma1``, ``sigma2`` (n,), ``region`` (n, n) int8, ``omega12``,
    ``omega23`` (n,), ``alpha1``, ``alpha2``.
    """
    a1, a2 = _check_alpha(alpha1, alpha2)
    s = _grid(n)
    s1, s2 = np.meshgrid(s, s)
    reg = _core.region(s1, s2, a1, a2)
    w12, w23 = _core.contours(s, a1, a2)

    fig = Figure(figsize=(8.0, 6.5), layout="constrained")
    ax = fig.add_subplot()
    half = 1.0 / (len(s) - 1)  # half a pixel: pixel centres sit on the grid points
    image = ax.imshow(
        reg,
        origin="lower",
        extent=(-1.0 - half, 1.0 + half, -1.0 - half, 1.0 + half),
        cmap=ListedColormap(REGION_COLOURS),
        norm=BoundaryNorm([0.5, 1.5, 2.5, 3.5], 3),
        interpolation="nearest",
        aspect="equal",
    )
    image.set_gid("regions")
    # the printed omega12 has its branches swapped (docs/closed_form_audit.md); this is the fix
    (l12,) = ax.plot(
        s, w12, color="black", lw=2.0, label=r"$\omega_{12}(\sigma_1)$, eq. (17) corrected"
    )
    (l23,) = ax.plot(
        s, w23, color="#7f0000", lw=2.0, ls="--", label=r"$\omega_{23}(\sigma_1)$, eq. (17)"
    )
    l12.set_gid("omega12")
    l23.set_gid("omega23")
    ax.axhline(0.0, color="grey", lw=0.6, zorder=1)
    ax.axvline(0.0, color="grey", lw=0.6, zorder=1)
    ax.set_xlim(-1.0, 1.0)
    ax.set_ylim(-1.0, 1.0)
    ax.set_xlabel(S1_LABEL)
    ax.set_ylabel(S2_LABEL)
    ax.set_title("Control regions of eq. (13), " + _setting_label(a1, a2))
    if a1 * a2 == 1.0:
        ax.plot([], [], " ", label=r"type-1: the contours coincide, $\Omega_2$ is empty")
    ax.legend(loc="lower left", framealpha=0.9)
    cbar = fig.colorbar(image, ax=ax, ticks=[1, 2, 3], shrink=0.8)
    cbar.ax.set_yticklabels(REGION_NAMES)
    cbar.set_label("region (eq. 13)")
    for k, name in ((1, r"$\Omega_1$"), (3, r"$\Omega_3$")):
        x = -0.5 if k == 1 else 0.5
        ax.text(x, x, name, ha="center", va="center", fontsize=16)
    # label the Omega2 strips where they are wide enough to hold the text
    for x in (-0.5, 0.5):
        lo, hi = sorted(float(v) for v in _core.contours(x, a1, a2))
        if hi - lo > 0.12:
            ax.text(x, (lo + hi) / 2, r"$\Omega_2$", ha="center", va="center", fontsize=16)

    fig.it2fpid_data = {
        "sigma1": s,
        "sigma2": s,
        "region": reg,
        "omega12": w12,
        "omega23": w23,
        "alpha1": a1,
        "alpha2": a2,
    }
    return fig


# --- Fig. 4 --------------------------------------------------------------------------------


def surfaces(
    alphas: Iterable[tuple[float, float]] = PAPER_ALPHAS,
    n: int = 101,
) -> Figure:
    """Control surfaces phi(sigma1, sigma2) of eqs. (11), (14) for several FOU settings (Fig. 4).

    One 3D subplot per ``(alpha1, alpha2)`` in ``alphas``, plus the type-1 surface
    (``alpha1 = alpha2 = 1``) for comparison unless a setting with ``alpha1 * alpha2 = 1`` is
    already given. Each surface is :func:`it2fpid.fuzzy_map` on an ``n`` x ``n`` grid of
    [-1, 1]^2, drawn at full resolution (one quad per grid cell), coloured by phi on a common
    scale [-1, 1]. The surface artist's ``get_array()`` is the mean phi over the four corners of
    each quad.

    ``fig.it2fpid_data``: ``sigma1``, ``sigma2`` (n, n) meshgrids, ``alphas`` (the settings drawn,
    in subplot order) and ``phi``, a list of (n, n) arrays, one per setting.
    """
    settings = _settings(alphas)
    s = _grid(n)
    s1, s2 = np.meshgrid(s, s)
    ncols = 2 if len(settings) > 1 else 1
    nrows = -(-len(settings) // ncols)
    fig = Figure(figsize=(9.0, 4.0 * nrows + 0.8), layout="constrained")
    norm = Normalize(-1.0, 1.0)
    phis = []
    surf = None
    for k, (a1, a2) in enumerate(settings):
        phi = _core.fuzzy_map(s1, s2, a1, a2)
        phis.append(phi)
        ax = fig.add_subplot(nrows, ncols, k + 1, projection="3d")
        surf = ax.plot_surface(
            s1,
            s2,
            phi,
            rcount=len(s),
            ccount=len(s),
            cmap="coolwarm",
            norm=norm,
            linewidth=0,
            antialiased=False,
        )
        surf.set_gid("surface")
        ax.set_xlim(-1.0, 1.0)
        ax.set_ylim(-1.0, 1.0)
        ax.set_zlim(-1.0, 1.0)
        ax.set_xlabel(r"$\sigma_1$ (-)")
        ax.set_ylabel(r"$\sigma_2$ (-)")
        ax.set_zlabel(r"$\varphi$ (-)")
        ax.set_xticks([-1, 0, 1])
        ax.set_yticks([-1, 0, 1])
        ax.set_zticks([-1, 0, 1])
        ax.view_init(elev=VIEW[0], azim=VIEW[1])
        ax.set_box_aspect(None, zoom=0.82)  # room for the z label inside the subplot
        ax.set_title(_setting_label(a1, a2))
    cbar = fig.colorbar(surf, ax=fig.axes, shrink=0.6, pad=0.05)
    cbar.set_label(PHI_LABEL)
    fig.suptitle(
        r"Control surfaces $\varphi(\sigma_1, \sigma_2)$, eqs. (11), (14)"
        "\n"
        r"$\sigma_1$: normalised error, $\sigma_2$: normalised error derivative, "
        r"$\varphi$: normalised output (all -)"
    )
    fig.it2fpid_data = {"sigma1": s1, "sigma2": s2, "alphas": settings, "phi": phis}
    return fig


# --- Fig. 5 --------------------------------------------------------------------------------


def sections(
    alphas: Iterable[tuple[float, float]] = PAPER_ALPHAS,
    direction: tuple[float, float] = (1.0, 1.0),
    n: int = 401,
) -> Figure:
    """phi along the line through the origin in ``direction``, for several settings (Fig. 5).

    With ``d = direction`` and ``t`` in [-1, 1] (``n`` samples), the points are
    ``sigma = t d / max|d_j|`` (the longest segment of the line inside [-1, 1]^2) and phi is
    plotted against the signed distance from the origin ``s = t |d| / max|d_j|`` along the unit
    vector ``u = d / |d|`` (dimensionless; for the diagonal ``s`` runs over
    [-sqrt2, sqrt2]). Type-1 (``alpha1 = alpha2 = 1``) is added for comparison as in
    :func:`surfaces`.

    The aggressiveness of eq. (18), ``(sqrt2 / 2)(alpha1 alpha2 + 1 / (alpha1 alpha2))``, is the
    slope ``dphi/ds`` at the origin along ``u = (1, 1)/sqrt2`` (and, phi being odd, minus it along
    ``-(1, 1)/sqrt2``); it is marked as a short dotted tangent through the origin only when
    ``direction`` is parallel to (1, 1). Along other directions eq. (18) is not the slope (phi has a
    kink at the origin) and nothing is marked; the legend says so.

    ``fig.it2fpid_data``: ``direction`` (unit, (2,)), ``t``, ``s``, ``sigma1``, ``sigma2`` (n,),
    ``alphas``, ``phi`` (list of (n,)), ``aggressiveness`` (list of floats, eq. 18, or None when
    not marked).
    """
    settings = _settings(alphas)
    d = np.asarray(direction, dtype=float)
    if d.shape != (2,) or not np.all(np.isfinite(d)) or not np.any(d):
        raise ValueError(f"direction must be a finite non-zero 2-vector, got {direction!r}")
    scale = np.max(np.abs(d))
    norm_d = float(np.hypot(d[0], d[1]))
    u = d / norm_d
    t = _grid(n)
    p1, p2 = t * d[0] / scale, t * d[1] / scale
    s = t * norm_d / scale
    # eq. (18) is the slope along +-(1, 1)/sqrt2 only
    diagonal = bool(np.isclose(u[0], u[1], rtol=0.0, atol=1e-12))
    sign = float(np.sign(u[0])) if diagonal else 0.0

    fig = Figure(figsize=(8.0, 5.5), layout="constrained")
    ax = fig.add_subplot()
    phis, aggrs = [], []
    for a1, a2 in settings:
        phi = _core.fuzzy_map(p1, p2, a1, a2)
        phis.append(phi)
        label = _setting_label(a1, a2)
        if a1 * a2 == 1.0:
            # dashed: the alpha = 0.9 section lies almost on top of it
            (line,) = ax.plot(s, phi, color="black", lw=1.4, ls="--", label=label)
        else:
            (line,) = ax.plot(s, phi, lw=1.8, label=label)
        line.set_gid("section")
        if diagonal:
            aggr = float(_core.aggressiveness(a1, a2))
            aggrs.append(aggr)
            slope = sign * aggr
            half = min(0.3, 0.45 / aggr)  # keeps the segment short and within |phi| <= 0.45
            seg = np.array([-half, half])
            (tan,) = ax.plot(
                seg,
                slope * seg,
                ls=":",
                lw=2.4,
                color=line.get_color(),
                label=f"slope at 0 = eq. (18) = {slope:.3f}",
            )
            tan.set_gid("tangent")
    ax.axhline(0.0, color="grey", lw=0.6, zorder=1)
    ax.axvline(0.0, color="grey", lw=0.6, zorder=1)
    ax.set_xlim(s[0], s[-1])
    ax.set_ylim(-1.05, 1.05)
    ux, uy = (float(v) for v in u)
    ax.set_xlabel(
        rf"$s$, distance from the origin along $u = ({ux:.3g}, {uy:.3g})$ (-): "
        rf"$\sigma = s\,u$"
    )
    ax.set_ylabel(PHI_LABEL)
    ax.set_title(r"Sections of the control surfaces, $\varphi(s\,u)$")
    if not diagonal:
        ax.plot([], [], " ", label="eq. (18) not marked: it is the slope along (1, 1) only")
    ax.legend(loc="upper left", fontsize=9, framealpha=0.9)
    ax.grid(True, alpha=0.3)
    fig.it2fpid_data = {
        "direction": u,
        "t": t,
        "s": s,
        "sigma1": p1,
        "sigma2": p2,
        "alphas": settings,
        "phi": phis,
        "aggressiveness": aggrs if diagonal else None,
    }
    return fig


# --- Figs. 7 and 8 -------------------------------------------------------------------------


def _flight_arrays(name: str, flight: Mapping[str, Any]) -> tuple[np.ndarray, ...]:
    """(t (n,), position (n, 3), reference (n, 3)) of a flight dict, validated."""
    try:
        t = np.asarray(flight["t"], dtype=float)
        pos = np.asarray(flight["position"], dtype=float)
        ref = np.asarray(flight["reference"], dtype=float)
    except KeyError as exc:
        raise ValueError(f"flight {name!r} has no {exc.args[0]!r} array") from None
    if t.ndim != 1 or pos.shape != (len(t), 3) or ref.shape != (len(t), 3):
        raise ValueError(
            f"flight {name!r}: need t (n,), position (n, 3), reference (n, 3); got "
            f"{t.shape}, {pos.shape}, {ref.shape}"
        )
    return t, pos, ref


def _flights(flights: Mapping[str, Mapping[str, Any]]) -> dict[str, tuple[np.ndarray, ...]]:
    if not flights:
        raise ValueError("flights must hold at least one flight")
    return {str(name): _flight_arrays(str(name), f) for name, f in flights.items()}


def trajectory_3d(
    flights: Mapping[str, Mapping[str, Any]],
    reference: Any = None,
) -> Figure:
    """3D paths of several flights against the reference path (Fig. 7).

    ``flights`` maps a name (the legend entry, e.g. ``"PS-1"``) to a flight dict with ``t`` (n,)
    [s], ``position`` (n, 3) [m] and ``reference`` (n, 3) [m] (other keys are ignored). The
    reference drawn is ``reference`` ((m, 3) [m]) if given, else that of the first flight.

    The waypoints (the first reference sample and every sample where it changes) are marked.

    ``fig.it2fpid_data``: ``reference`` (m, 3), ``waypoints`` (k, 3) and ``position``, a dict
    name -> (n, 3).
    """
    arrays = _flights(flights)
    if reference is None:
        ref = next(iter(arrays.values()))[2]
    else:
        ref = np.asarray(reference, dtype=float)
        if ref.ndim != 2 or ref.shape[1] != 3:
            raise ValueError(f"reference must be (m, 3) [m], got shape {ref.shape}")

    fig = Figure(figsize=(8.0, 6.5), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    ax.computed_zorder = False  # draw the reference over the flights that track it
    for name, (_, pos, _) in arrays.items():
        (line,) = ax.plot(pos[:, 0], pos[:, 1], pos[:, 2], lw=1.6, label=name, zorder=2)
        line.set_gid("flight")
    (line,) = ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], "k--", lw=1.2, label="reference", zorder=3)
    line.set_gid("reference")
    # the waypoints: where the reference changes, plus its first sample
    change = np.concatenate(([True], np.any(np.diff(ref, axis=0) != 0.0, axis=1)))
    wp = ref[change]
    ax.scatter(wp[:, 0], wp[:, 1], wp[:, 2], color="black", s=18, zorder=4, label="waypoints")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    # a flat square wave: autoscaling z would blow centimetre excursions up to the full box, so
    # the z axis spans at least 2 m around the data (Fig. 8 shows z in detail)
    z = np.concatenate([ref[:, 2]] + [v[1][:, 2] for v in arrays.values()])
    lo, hi = float(np.min(z)), float(np.max(z))
    mid = 0.5 * (lo + hi)
    ax.set_zlim(min(lo, mid - 1.0), max(hi, mid + 1.0))
    ax.set_title("3D trajectory tracking")
    ax.legend(loc="upper left")
    fig.it2fpid_data = {
        "reference": ref,
        "waypoints": wp,
        "position": {k: v[1] for k, v in arrays.items()},
    }
    return fig


def axes(flights: Mapping[str, Mapping[str, Any]]) -> Figure:
    """x, y and z of several flights against time, with the reference (Fig. 8).

    Three stacked subplots sharing the time axis [s], positions in metres. ``flights`` as in
    :func:`trajectory_3d`; the reference is that of the first flight, against its own ``t``.

    ``fig.it2fpid_data``: ``t_reference`` (n,) and ``reference`` (n, 3) of the first flight, and
    ``t``, ``position``: dicts name -> (n,) and name -> (n, 3).
    """
    arrays = _flights(flights)
    t_ref, _, ref = next(iter(arrays.values()))
    fig = Figure(figsize=(8.0, 8.0), layout="constrained")
    subplots = fig.subplots(3, 1, sharex=True)
    for k, (ax, coord) in enumerate(zip(subplots, "xyz")):
        (line,) = ax.plot(t_ref, ref[:, k], "k--", lw=1.3, label="reference")
        line.set_gid("reference")
        for name, (t, pos, _) in arrays.items():
            (line,) = ax.plot(t, pos[:, k], lw=1.3, label=name)
            line.set_gid("flight")
        ax.set_ylabel(f"{coord} (m)")
        ax.grid(True, alpha=0.3)
    subplots[0].legend(loc="best", ncol=len(arrays) + 1, fontsize=9)
    subplots[0].set_title("Position tracking per axis")
    subplots[-1].set_xlabel("t (s)")
    subplots[-1].set_xlim(
        min(v[0][0] for v in arrays.values()), max(v[0][-1] for v in arrays.values())
    )
    fig.it2fpid_data = {
        "t_reference": t_ref,
        "reference": ref,
        "t": {k: v[0] for k, v in arrays.items()},
        "position": {k: v[1] for k, v in arrays.items()},
    }
    return fig


def robustness(result: Mapping[str, Any], quantity: str = "error") -> Figure:
    """``quantity`` (mean and 95 % bootstrap interval over the runs) against the wind level
    and against the sensor-noise scale, one line per controller, and below each the fraction
    of flights that stayed bounded. ``result`` is :func:`it2fpid.robustness.run`'s."""
    names = [t["controller"]["name"] for t in result["tuned"]]
    axes_present = [
        a for a in ("wind", "noise", "jitter") if any(c["axis"] == a for c in result["conditions"])
    ]
    fig = Figure(figsize=(5.0 * len(axes_present), 7.0), layout="constrained")
    grid = fig.subplots(2, len(axes_present), sharex="col", squeeze=False)
    data: dict[str, Any] = {}
    unit = (result.get("units") or {}).get(quantity, "")
    titles = {
        "wind": "wind level (MIL-F-8785C)",
        "noise": "sensor noise (x consumer)",
        "jitter": "sensor noise without GNSS bias (x consumer)",
    }
    for col, axis in enumerate(axes_present):
        conds = [c for c in result["conditions"] if c["axis"] == axis]
        if axis != "wind":
            # calm air with exact sensors is the first wind condition
            conds = [c for c in result["conditions"] if c["axis"] == "wind"][:1] + conds
        labels = [str(c["level"]) if i or axis == "wind" else "0" for i, c in enumerate(conds)]
        x = np.arange(len(conds), dtype=float)
        top, bottom = grid[0, col], grid[1, col]
        for k, name in enumerate(names):
            shift = (k - (len(names) - 1) / 2) * 0.06
            stats = [c["summary"][name][quantity] for c in conds]
            mean = np.array([np.nan if s["mean"] is None else s["mean"] for s in stats])
            lo = np.array([np.nan if s["ci"][0] is None else s["ci"][0] for s in stats])
            hi = np.array([np.nan if s["ci"][1] is None else s["ci"][1] for s in stats])
            bounded = np.array([c["summary"][name]["bounded"]["mean"] for c in conds])
            top.errorbar(
                x + shift,
                mean,
                yerr=[mean - lo, hi - mean],
                marker="o",
                capsize=3,
                label=name,
                gid="robustness",
            )
            bottom.plot(x + shift, bounded, marker="o", label=name, gid="bounded")
            data[f"{axis}/{name}"] = {"mean": mean, "ci": (lo, hi), "bounded": bounded}
        top.set_title(titles[axis])
        top.set_ylabel(f"{quantity} [{unit}]")
        bottom.set_ylabel("bounded flights")
        bottom.set_ylim(-0.05, 1.05)
        bottom.set_xticks(x, labels)
        top.grid(alpha=0.3)
        bottom.grid(alpha=0.3)
    grid[0, 0].legend(fontsize=8)
    fig.it2fpid_data = data  # type: ignore[attr-defined]
    return fig


def _forest(report: Mapping[str, Any]) -> Figure:
    """The contrasts of the decisive study: each estimate with its 95 % interval, the
    primaries first, the equivalence margin shaded."""
    rows = [(p["contrast"] + " (primary)", p) for p in report["primary"]]
    rows += [(s["contrast"], s) for s in report["secondary"] if s["family"] != "pure FOU"]
    fig = Figure(figsize=(7.5, 0.26 * len(rows) + 1.2), layout="constrained")
    ax = fig.add_subplot()
    y = np.arange(len(rows))[::-1]
    est = np.array([100 * r["estimate"] for _, r in rows])
    lo = np.array([100 * r["ci"][0] for _, r in rows])
    hi = np.array([100 * r["ci"][1] for _, r in rows])
    margin = 100 * report["design"]["margin"]
    ax.axvspan(-margin, margin, color="0.9", label=f"equivalence margin +-{margin:g} %")
    ax.axvline(0, color="0.5", lw=0.8)
    ax.errorbar(est, y, xerr=[est - lo, hi - est], fmt="o", ms=3, color="k", gid="contrast")
    ax.set_yticks(y, [name for name, _ in rows], fontsize=7)
    ax.set_xlabel("R = J(a) / J(b) - 1 [%] (95 % cluster-bootstrap interval)")
    ax.legend(loc="lower right", fontsize=7)
    fig.it2fpid_data = {"estimate": est, "low": lo, "high": hi}
    return fig


def _alpha_trend(report: Mapping[str, Any]) -> Figure:
    """The pure FOU effect: J against alpha at the tuned type-1 gains, raw and slope-matched."""
    f = report["pure_fou"]
    fig = Figure(figsize=(5.5, 3.6), layout="constrained")
    ax = fig.add_subplot()
    for kind, style in (("raw", "o-"), ("matched", "s--")):
        t = f[kind]["trend"]
        label = f"{kind}: slope {t['estimate']:+.3f} m per unit alpha"
        ax.plot(f["alphas"], f[kind]["J"], style, label=label, gid=f"trend_{kind}")
    ax.set_xlabel("alpha1 = alpha2")
    ax.set_ylabel("J: mean out-of-sample cost [m]")
    ax.set_title(f"gains of {f['gains_of']}", fontsize=9)
    ax.legend(fontsize=8)
    fig.it2fpid_data = {k: np.asarray(f[k]["J"]) for k in ("raw", "matched")}
    return fig


def _cost_by_seed(report: Mapping[str, Any]) -> Figure:
    """Each class's tuned cost per tuning seed, in sample and out of sample."""
    classes = report["classes"]
    fig = Figure(figsize=(6.5, 3.6), layout="constrained")
    ax = fig.add_subplot()
    for i, c in enumerate(classes.values()):
        ins = [p["in_sample"] for p in c["per_seed"]]
        oos = [p["out_of_sample"] for p in c["per_seed"]]
        x = i + np.linspace(-0.2, 0.2, len(ins))
        ax.plot(x, ins, "o", color="C0", ms=4, label="in sample (K)" if i == 0 else None)
        ax.plot(x, oos, "x", color="C3", ms=5, label="out of sample (N)" if i == 0 else None)
    ax.set_xticks(range(len(classes)), list(classes))
    ax.set_ylabel("cost per flight [m]")
    ax.legend(fontsize=8)
    return fig


def decisive_figures(report: Mapping[str, Any]) -> dict[str, Figure]:
    """The figures of the decisive study's report (``it2fpid robustness``): ``forest`` (the
    contrasts), ``alpha_trend`` (the pure FOU effect) and ``cost_by_seed``."""
    return {
        "forest": _forest(report),
        "alpha_trend": _alpha_trend(report),
        "cost_by_seed": _cost_by_seed(report),
    }


# --- it2fpid.fls systems -------------------------------------------------------------------


def _fls_system(system: object) -> fls.TSK | fls.Mamdani:
    if not isinstance(system, (fls.TSK, fls.Mamdani)):
        raise TypeError(
            f"system must be an it2fpid.fls.TSK or fls.Mamdani, got {type(system).__name__}"
        )
    return system


def _fls_outputs(system: fls.TSK | fls.Mamdani, outputs: object) -> list[str]:
    """The chosen outputs whose sets are drawn: those of a Mamdani system (all by default)."""
    if not isinstance(system, fls.Mamdani):
        if outputs is not None and _names("outputs", outputs, system.outputs, "output"):
            raise ValueError(
                f"invalid outputs = {outputs!r}: a TSK system's outputs have no sets to draw"
            )
        return []
    if outputs is None:
        return list(system.outputs)
    return _names("outputs", outputs, system.outputs, "output")


def _names(param: str, value: object, known: tuple[str, ...], what: str) -> list[str]:
    """``value`` as a list of distinct names among ``known``, each fault named by ``param``."""
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise TypeError(f"{param} must be a sequence of {what} names, got {value!r}")
    names = list(value)
    for v in names:
        if not isinstance(v, str):
            raise TypeError(f"{param} must be a sequence of {what} names, got {value!r}")
        if v not in known:
            raise ValueError(f"invalid {param} = {value!r}: {v!r} is not one of {known}")
    if len(set(names)) != len(names):
        raise ValueError(f"invalid {param} = {value!r}: an {what} is named twice")
    return names


def _count(name: str, v: object) -> int:
    if isinstance(v, bool) or not isinstance(v, numbers.Integral):
        raise TypeError(f"{name} must be an int, got {v!r}")
    if v < 2:
        raise ValueError(f"invalid {name} = {v!r}: must be >= 2")
    return int(v)


def _fls_inputs(
    system: fls.TSK | fls.Mamdani, inputs: object, count: int | None = None
) -> list[str]:
    """The chosen input names, validated (all of them, or the first ``count``, when None)."""
    if inputs is None:
        names = list(system.inputs)
        return names if count is None else names[:count]
    names = _names("inputs", inputs, system.inputs, "input")
    if count is not None and len(names) != count:
        raise ValueError(f"invalid inputs = {inputs!r}: must name {count} inputs")
    if not names:
        raise ValueError(f"invalid inputs = {inputs!r}: must name at least one input")
    return names


def _mf_extent(kind: str, p: Sequence[float]) -> list[float]:
    """The finite points that bound where a type-1 MF of ``kind`` rises and falls."""
    if kind in ("tri", "trap"):
        return [v for v in p if math.isfinite(v)]
    if kind == "gauss":  # [mean, sigma]: within 3 sigma
        return [p[0] - 3 * p[1], p[0] + 3 * p[1]]
    if kind == "gbell":  # [a, b, c]: within 3 half widths
        return [p[2] - 3 * abs(p[0]), p[2] + 3 * abs(p[0])]
    if kind == "sigmoid":  # [a, c]: from 0.018 to 0.982
        return [p[1] - 4 / abs(p[0]), p[1] + 4 / abs(p[0])]
    return []  # pragma: no cover - every shape of it2fpid.fls is listed above


def _set_extent(s: fls.IT2Set) -> list[float]:
    made = s._inner.describe()
    if made[0] == "pair":
        return _mf_extent(made[1][0], made[1][1]) + _mf_extent(made[2][0], made[2][1])
    if made[0] == "scaled":
        return _mf_extent(made[1][0], made[1][1])
    _, m1, m2, sigma = made  # Mendel's uncertain-mean Gaussian
    return [m1 - 3 * sigma, m2 + 3 * sigma]


def _fls_range(
    system: fls.TSK | fls.Mamdani, name: str, ranges: Mapping[str, Any]
) -> tuple[float, float]:
    """The range drawn of one input: ``ranges[name]``, else the sets' span, 5 % wider; of a
    Mamdani output: ``ranges[name]``, else its domain."""
    if name in ranges:
        v = ranges[name]
        where = f"ranges[{name!r}]"
        if isinstance(v, (str, bytes)) or not isinstance(v, (Sequence, np.ndarray)) or len(v) != 2:
            raise TypeError(f"{where} must be a pair (low, high) of real numbers, got {v!r}")
        if any(isinstance(x, bool) or not isinstance(x, numbers.Real) for x in v):
            raise TypeError(f"{where} must be a pair (low, high) of real numbers, got {v!r}")
        lo, hi = float(v[0]), float(v[1])
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError(f"invalid {where} = {v!r}: must be finite, low < high")
        return lo, hi
    if name not in system.inputs:
        return system.domains[name]  # type: ignore[union-attr]
    points = [x for s in system._sets[name].values() for x in _set_extent(s)]
    lo, hi = (min(points), max(points)) if points else (0.0, 0.0)
    if hi - lo <= 0.0:  # every set a shoulder at one point, or none finite
        return lo - 1.0, hi + 1.0
    pad = 0.05 * (hi - lo)
    return lo - pad, hi + pad


def _fls_ranges(
    system: fls.TSK | fls.Mamdani, ranges: object, outputs: bool = False
) -> Mapping[str, Any]:
    if ranges is None:
        return {}
    if not isinstance(ranges, Mapping):
        raise TypeError(f"ranges must be a dict of input name to (low, high), got {ranges!r}")
    known = system.inputs + (system.outputs if outputs else ())
    what = "the inputs and the outputs" if outputs else "the inputs"
    for k in ranges:
        if k not in known:
            raise ValueError(f"invalid ranges key {k!r}: must be one of {what} {known}")
    return ranges


def fls_sets(
    system: fls.TSK | fls.Mamdani,
    *,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    points: int = 501,
    ranges: Mapping[str, tuple[float, float]] | None = None,
) -> Figure:
    """The sets of an :class:`it2fpid.fls.TSK` or :class:`it2fpid.fls.Mamdani` system, with
    their FOUs: every input's and, of a Mamdani system, every output's.

    One subplot per variable (stacked: the ``inputs``, then the ``outputs``, each in the order
    given); in each, every set's upper MF
    (solid, ``gid="upper"``) and lower MF (dashed, same colour, ``gid="lower"``), the footprint
    of uncertainty between them shaded (``gid="fou"``, one region per set, empty for a type-1
    set), on ``points`` evenly spaced points of the input's range. A system keeps no range of
    its inputs: unless ``ranges`` gives one, it is the span of the input's sets, widened by 5 %
    of it on each side, where a set spans its finite parameters (``tri``, ``trap``: a shoulder's
    infinite foot left out), ``mean +- 3 sigma`` (``gauss``; the outer means of an uncertain
    mean), ``c +- 3 a`` (``gbell``) and ``c +- 4 / |a|`` (``sigmoid``), over both MFs of a
    :func:`it2fpid.fls.pair`. A Mamdani output is drawn on its domain.

    Parameters
    ----------
    system : it2fpid.fls.TSK or it2fpid.fls.Mamdani
        The system.
    inputs : sequence of str, optional
        Keyword only. The inputs to draw, by name; default all, in the system's order.
    outputs : sequence of str, optional
        Keyword only. The outputs of a Mamdani system to draw, by name; default all, in the
        system's order; ``()`` for none. A TSK system's outputs have no sets: None or ``()``.
    points : int, optional
        Keyword only. Samples of each range, >= 2; default 501.
    ranges : dict of str to (float, float), optional
        Keyword only. ``(low, high)`` of some variables, finite, ``low < high``; the others
        take the sets' span above (an input) or the domain (a Mamdani output).

    Returns
    -------
    matplotlib.figure.Figure
        Built without pyplot. ``fig.it2fpid_data``: for each variable drawn, by name, ``x``
        (the ``points`` samples) and ``sets``, a dict of set name to ``(lower, upper)`` (each
        of shape ``(points,)``, exactly what the set returns at ``x``).

    Raises
    ------
    TypeError
        If ``system`` is not an :class:`it2fpid.fls.TSK` or :class:`it2fpid.fls.Mamdani`,
        ``inputs`` or ``outputs`` not a sequence of str, ``points`` not an int or ``ranges``
        not a dict of pairs of real numbers.
    ValueError
        If ``inputs`` or ``outputs`` names an unknown variable or one twice (or outputs of a
        TSK system), ``points < 2``, or a range is not finite with ``low < high``; naming the
        parameter and the value.

    Examples
    --------
    >>> from it2fpid import fls, plots
    >>> inf = float("inf")
    >>> sets = {"N": fls.tri(-inf, -1, 0, alpha=0.5), "Z": fls.tri(-1, 0, 1, alpha=0.5),
    ...         "P": fls.tri(0, 1, inf, alpha=0.5)}
    >>> tsk = fls.TSK({"e": sets, "de": sets}, ["if e is N then u = -1",
    ...               "if e is Z then u = 0.5 de", "if e is P then u = 1"])
    >>> fig = plots.fls_sets(tsk, points=201)
    >>> len(fig.axes), sorted(fig.it2fpid_data["e"]["sets"])
    (2, ['N', 'P', 'Z'])
    >>> [float(v) for v in fig.axes[0].get_xlim()]
    [-1.1, 1.1]
    """
    tsk = _fls_system(system)
    ins = _fls_inputs(tsk, inputs)
    outs = _fls_outputs(tsk, outputs)
    names = ins + outs
    n = _count("points", points)
    given = _fls_ranges(tsk, ranges, outputs=isinstance(tsk, fls.Mamdani))
    spans = {name: _fls_range(tsk, name, given) for name in names}
    out_sets = tsk.output_sets if isinstance(tsk, fls.Mamdani) else {}
    fig = Figure(figsize=(7.0, 2.6 * len(names) + 0.4), layout="constrained")
    grid = fig.subplots(len(names), 1, squeeze=False)[:, 0]
    data: dict[str, Any] = {}
    for ax, name in zip(grid, names):
        lo, hi = spans[name]
        x = np.linspace(lo, hi, n)
        drawn: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        sets = out_sets[name] if name in outs else tsk._sets[name]
        for k, (set_name, s) in enumerate(sets.items()):
            lower, upper = s(x)
            colour = f"C{k % 10}"
            ax.fill_between(x, lower, upper, color=colour, alpha=0.25, lw=0, gid="fou")
            ax.plot(x, upper, color=colour, lw=1.6, label=set_name, gid="upper")
            ax.plot(x, lower, color=colour, lw=1.2, ls="--", gid="lower")
            drawn[set_name] = (lower, upper)
        ax.set_xlim(lo, hi)
        ax.set_ylim(-0.02, 1.05)
        ax.set_xlabel(name)
        ax.set_ylabel(r"membership $\underline{\mu}$, $\overline{\mu}$")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8, title="upper solid, lower dashed", title_fontsize=8)
        data[name] = {"x": x, "sets": drawn}
    fig.suptitle(
        ("Input and output" if outs else "Input") + " sets: upper and lower MFs, the FOU shaded"
    )
    fig.it2fpid_data = data  # type: ignore[attr-defined]
    return fig


def _fls_fixed(
    system: fls.TSK | fls.Mamdani, fixed: object, drawn: Sequence[str]
) -> dict[str, float]:
    others = [name for name in system.inputs if name not in drawn]
    if fixed is None:
        fixed = {}
    if not isinstance(fixed, Mapping):
        raise TypeError(f"fixed must be a dict of input name to a real number, got {fixed!r}")
    for k, v in fixed.items():
        if k not in others:
            raise ValueError(
                f"invalid fixed key {k!r}: must be one of the inputs not drawn {tuple(others)}"
            )
        if isinstance(v, bool) or not isinstance(v, numbers.Real):
            raise TypeError(f"fixed[{k!r}] must be a real number, got {v!r}")
        if not math.isfinite(v):
            raise ValueError(f"invalid fixed[{k!r}] = {v!r}: must be finite")
    missing = [k for k in others if k not in fixed]
    if missing:
        raise ValueError(f"invalid fixed = {fixed!r}: no value for input {missing[0]!r}")
    return {k: float(fixed[k]) for k in others}


def fls_surface(
    system: fls.TSK | fls.Mamdani,
    *,
    output: str | None = None,
    inputs: Sequence[str] | None = None,
    grid: int = 101,
    fixed: Mapping[str, float] | None = None,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    reducer: str | None = None,
) -> Figure:
    """The output surface of an :class:`it2fpid.fls.TSK` or :class:`it2fpid.fls.Mamdani`
    system over two of its inputs.

    The surface is ``system.evaluate`` on a ``grid`` x ``grid`` mesh of the two inputs'
    ranges (one call over every point that fires, the other inputs at their ``fixed`` values),
    drawn in 3D at full resolution (one quad per grid cell, ``gid="surface"``), coloured by the
    output. The ranges are those of :func:`fls_sets` (``ranges``, else the sets' span widened
    by 5 %). At a point where no rule fires the output is undefined (``evaluate`` raises
    there): it is NaN here, left out of the drawing; :meth:`it2fpid.fls.TSK.firing` on the
    same mesh tells them apart.

    Parameters
    ----------
    system : it2fpid.fls.TSK or it2fpid.fls.Mamdani
        The system, two inputs or more.
    output : str, optional
        Keyword only. The output drawn, by name; default the first.
    inputs : (str, str), optional
        Keyword only. The two inputs of the mesh (the x and y axes); default the system's first
        two.
    grid : int, optional
        Keyword only. Samples of each range, >= 2; default 101.
    fixed : dict of str to float, optional
        Keyword only. The value of each input not drawn, finite; needed exactly for those.
    ranges : dict of str to (float, float), optional
        Keyword only. As for :func:`fls_sets`.
    reducer : str, optional
        Keyword only. One of :data:`it2fpid.fls.REDUCERS`; default the system's.

    Returns
    -------
    matplotlib.figure.Figure
        Built without pyplot. ``fig.it2fpid_data``: ``inputs`` (the two names), ``x``, ``y``
        (the ``(grid, grid)`` meshgrids of the first and the second input: row ``i`` is
        ``y[i]``), ``z`` (``(grid, grid)``, the output, NaN where no rule fires), ``output``,
        ``fixed`` (the other inputs' values) and ``fires`` (``(grid, grid)`` bool).

    Raises
    ------
    TypeError
        If ``system`` is not an :class:`it2fpid.fls.TSK` or :class:`it2fpid.fls.Mamdani`,
        ``output`` not a str, ``inputs`` not a sequence of str, ``grid`` not an int, ``fixed``
        not a dict of real numbers or ``ranges`` not a dict of pairs.
    ValueError
        If the system has one input, ``output`` or an input is unknown, ``inputs`` does not
        name two distinct inputs, ``grid < 2``, ``fixed`` misses an input not drawn or names
        another, a range is not finite with ``low < high``, no rule fires anywhere on the mesh,
        or :meth:`it2fpid.fls.TSK.evaluate` refuses (an unknown reducer, zero lower firing for
        ``wm``/``bmm``); naming the parameter and the value.

    Examples
    --------
    >>> import numpy as np
    >>> from it2fpid import fls, plots
    >>> inf = float("inf")
    >>> sets = {"N": fls.tri(-inf, -1, 0, alpha=0.5), "Z": fls.tri(-1, 0, 1, alpha=0.5),
    ...         "P": fls.tri(0, 1, inf, alpha=0.5)}
    >>> tsk = fls.TSK({"e": sets, "de": sets}, ["if e is N then u = -1",
    ...               "if e is Z then u = 0.5 de", "if e is P then u = 1"])
    >>> fig = plots.fls_surface(tsk, grid=21)
    >>> d = fig.it2fpid_data
    >>> bool(np.array_equal(d["z"], tsk.evaluate({"e": d["x"], "de": d["y"]})))
    True
    """
    tsk = _fls_system(system)
    if len(tsk.inputs) < 2:
        raise ValueError(
            f"invalid system = {tsk!r}: has one input, a surface needs two (fls_sets draws it)"
        )
    names = _fls_inputs(tsk, inputs, 2)
    outputs = tsk.outputs
    if output is None:
        k = 0
    elif not isinstance(output, str):
        raise TypeError(f"output must be a str, got {output!r}")
    elif output not in outputs:
        raise ValueError(f"invalid output = {output!r}: must be one of {outputs}")
    else:
        k = outputs.index(output)
    n = _count("grid", grid)
    values = _fls_fixed(tsk, fixed, names)
    given = _fls_ranges(tsk, ranges)
    (lo1, hi1), (lo2, hi2) = (_fls_range(tsk, name, given) for name in names)
    s1, s2 = np.meshgrid(np.linspace(lo1, hi1, n), np.linspace(lo2, hi2, n))
    # the points in the system's column order, the fixed inputs broadcast
    cols = {names[0]: s1.reshape(-1), names[1]: s2.reshape(-1)}
    pts = np.stack(
        [cols[name] if name in cols else np.full(n * n, values[name]) for name in tsk.inputs],
        axis=1,
    )
    on = np.any(tsk.firing(pts)[:, :, 1] > 0.0, axis=1)
    if not on.any():
        raise ValueError(f"invalid ranges = {ranges!r}: no rule fires anywhere on the mesh")
    flat = np.full(n * n, np.nan)
    y = tsk.evaluate(pts[on], reducer)
    flat[on] = y if y.ndim == 1 else y[:, k]
    z, fires = flat.reshape(n, n), on.reshape(n, n)

    fig = Figure(figsize=(7.5, 6.0), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    finite = z[fires]
    norm = Normalize(float(finite.min()), float(finite.max()))
    surf = ax.plot_surface(
        s1, s2, z, rcount=n, ccount=n, cmap="coolwarm", norm=norm, linewidth=0, antialiased=False
    )
    surf.set_gid("surface")
    ax.set_xlim(lo1, hi1)
    ax.set_ylim(lo2, hi2)
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    ax.set_zlabel(outputs[k])
    ax.view_init(elev=VIEW[0], azim=VIEW[1])
    ax.set_box_aspect(None, zoom=0.85)
    title = f"{outputs[k]}({names[0]}, {names[1]})"
    if values:
        title += ", " + ", ".join(f"{name} = {v:g}" for name, v in values.items())
    ax.set_title(title)
    cbar = fig.colorbar(surf, ax=ax, shrink=0.6, pad=0.08)
    cbar.set_label(outputs[k])
    fig.it2fpid_data = {  # type: ignore[attr-defined]
        "inputs": tuple(names),
        "x": s1,
        "y": s2,
        "z": z,
        "output": outputs[k],
        "fixed": values,
        "fires": fires,
    }
    return fig
