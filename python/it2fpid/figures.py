"""Write the seed paper's figures to files (needs matplotlib: ``pip install it2fpid[plot]``).

:func:`write_figures` writes the fuzzy-map figures (Figs. 3-5) and, given flights, the flight
figures (Figs. 7-8); :func:`write_flight_figures` writes only the latter. PNGs are exactly
``figsize * dpi`` pixels (no tight bounding box); ``svg=True`` adds an SVG copy of each.
"""

from __future__ import annotations

import pathlib
from collections.abc import Callable, Mapping
from os import PathLike
from typing import Any, Union

from . import plots

__all__ = ["write_figures", "write_flight_figures"]

StrPath = Union[str, "PathLike[str]"]

# Fig. 3 is drawn for the paper's PS-2 (alpha1 = alpha2 = 0.5, Section IV-C)
REGIONS_ALPHA = (0.5, 0.5)


def _save(fig: Any, out: pathlib.Path, stem: str, svg: bool, dpi: float) -> list[pathlib.Path]:
    paths = [out / f"{stem}.png"]
    if svg:
        paths.append(out / f"{stem}.svg")
    for path in paths:
        fig.savefig(path, dpi=dpi)
    return paths


def _write(
    out_dir: StrPath, makers: list[tuple[str, Callable[[], Any]]], svg: bool, dpi: float
) -> list[pathlib.Path]:
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[pathlib.Path] = []
    for stem, make in makers:
        written += _save(make(), out, stem, svg, dpi)
    return written


def _flight_makers(flights: Mapping[str, Mapping[str, Any]]) -> list[tuple[str, Callable]]:
    return [
        ("trajectory_3d", lambda: plots.trajectory_3d(flights)),
        ("axes", lambda: plots.axes(flights)),
    ]


def write_figures(
    out_dir: StrPath,
    *,
    flights: Mapping[str, Mapping[str, Any]] | None = None,
    svg: bool = False,
    dpi: float = 100,
) -> list[pathlib.Path]:
    """Write regions.png (Fig. 3, PS-2), surfaces.png (Fig. 4), sections.png (Fig. 5).

    With ``flights`` (name -> flight dict, see :func:`it2fpid.plots.trajectory_3d`) also
    trajectory_3d.png (Fig. 7) and axes.png (Fig. 8). ``svg=True`` writes an .svg next to each
    .png. ``out_dir`` is created if missing. Returns the paths written, in order.
    """
    makers: list[tuple[str, Callable]] = [
        ("regions", lambda: plots.regions(*REGIONS_ALPHA)),
        ("surfaces", plots.surfaces),
        ("sections", plots.sections),
    ]
    if flights is not None:
        makers += _flight_makers(flights)
    return _write(out_dir, makers, svg, dpi)


def write_flight_figures(
    out_dir: StrPath,
    flights: Mapping[str, Mapping[str, Any]],
    svg: bool = False,
    dpi: float = 100,
) -> list[pathlib.Path]:
    """Write only trajectory_3d.png (Fig. 7) and axes.png (Fig. 8) (+ .svg copies if ``svg``)."""
    return _write(out_dir, _flight_makers(flights), svg, dpi)
