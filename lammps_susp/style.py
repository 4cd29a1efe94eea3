"""One style for every figure of lammps-susp (matplotlib): sizes for a journal's column,
colour-blind-safe colours, units on every axis, PNG and vector files from one helper.

* widths: one column of a two-column journal page (85 mm, 3.35 in) or the whole page
  (178 mm, 7 in); fonts 8 pt (labels) and 7 pt (ticks, legends), as printed;
* colours: Okabe & Ito's palette for lines (told apart with the common colour-vision
  deficiencies and in grey), viridis for magnitudes, RdBu for signed values (both
  perceptually ordered and colour-blind safe);
* files: ``save`` writes each of ``formats`` (png at 300 dpi, pdf, svg: vector, text kept as
  text in svg and as TrueType in pdf, so that it stays editable) and refuses a figure with an
  axis whose label gives no unit in brackets ("t [s]", "z/H [-]").
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from .errors import SuspError

COLUMN_WIDTH = 85.0 / 25.4  #: in: one column of a two-column journal page
PAGE_WIDTH = 178.0 / 25.4  #: in: the whole width of the page
DPI = 300  #: of PNG files: print resolution
FORMATS = ("png", "pdf", "svg")
#: Okabe & Ito (2008): blue, vermillion, bluish green, reddish purple, orange, sky blue,
#: yellow, black
PALETTE = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000"]
SEQUENTIAL = "viridis"  #: magnitudes (speed); also the colours of successive times
DIVERGING = "RdBu_r"  #: signed values (v_x): blue negative, red positive, white zero

RC: dict[str, Any] = {
    "font.size": 8,
    "axes.labelsize": 8,
    "axes.titlesize": 8,
    "legend.fontsize": 7,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "lines.linewidth": 1.0,
    "lines.markersize": 3.0,
    "axes.linewidth": 0.6,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "legend.frameon": False,
    "savefig.dpi": DPI,
    "pdf.fonttype": 42,
    "ps.fonttype": 42,
    "svg.fonttype": "none",
    "mathtext.default": "regular",
    "image.cmap": SEQUENTIAL,
    "figure.constrained_layout.use": True,
}

_UNIT = re.compile(r"\[[^\]]+\]")


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


@contextmanager
def applied() -> Iterator[None]:
    """The style's rc parameters while figures are drawn and saved."""
    import matplotlib
    from cycler import cycler

    pyplot()
    rc: dict[Any, Any] = {**RC, "axes.prop_cycle": cycler(color=PALETTE)}  # matplotlib's keys
    with matplotlib.rc_context(rc):
        yield


def figure(width: str = "column", aspect: float = 0.72, **subplots: Any) -> tuple[Any, Any]:
    """(fig, ax) of a figure one column (``width="column"``) or the page wide, ``aspect``
    times as high; call inside ``applied()``."""
    inches = {"column": COLUMN_WIDTH, "page": PAGE_WIDTH}[width]
    return pyplot().subplots(figsize=(inches, inches * aspect), **subplots)


def parse_formats(text: str | Sequence[str]) -> tuple[str, ...]:
    """'png,pdf' -> ('png', 'pdf'); SuspError for a format not in FORMATS."""
    items = [
        f.strip().lower().lstrip(".")
        for f in (text.split(",") if isinstance(text, str) else text)
        if f.strip()
    ]
    bad = [f for f in items if f not in FORMATS]
    if bad or not items:
        raise SuspError(
            f"figure format {', '.join(bad) or repr(text)} is not one of {', '.join(FORMATS)}"
        )
    return tuple(dict.fromkeys(items))


def unitless_axes(fig: Any) -> list[str]:
    """The labels (or 'no label') of the figure's axes that show values (tick labels) but
    give no unit in brackets; colour bars count as axes. Lays the figure out (without
    rendering it) to know its tick labels."""
    fig.draw_without_rendering()
    missing = []
    for ax in fig.axes:
        if not ax.get_visible() or not ax.axison:
            continue
        for axis in (ax.xaxis, ax.yaxis):
            shown = axis.get_visible() and any(
                t.get_visible() and t.get_text().strip() for t in axis.get_ticklabels()
            )
            if shown and not _UNIT.search(axis.get_label_text()):
                missing.append(axis.get_label_text() or "no label")
    return missing


def save(fig: Any, folder: Path, name: str, formats: Sequence[str] = ("png",)) -> list[Path]:
    """``folder/name.FORMAT`` for each format; the figure is closed. SuspError (nothing
    written) when an axis lacks a unit."""
    plt = pyplot()
    missing = unitless_axes(fig)
    if missing:
        plt.close(fig)
        raise SuspError(
            f"figure {name}: axis label(s) without a unit in brackets: "
            f"{', '.join(repr(m) for m in missing)}"
        )
    paths = []
    for fmt in formats:
        path = Path(folder) / f"{name}.{fmt}"
        fig.savefig(path, dpi=DPI, metadata=_metadata(fmt))
        paths.append(path)
    plt.close(fig)
    return paths


def _metadata(fmt: str) -> dict:
    from . import __version__

    creator = f"lammps-susp {__version__}"
    if fmt == "png":
        return {"Software": creator}
    if fmt == "pdf":
        return {"Creator": creator}
    if fmt == "svg":
        return {"Creator": creator}
    return {}


def length_unit(extent: float) -> tuple[float, str]:
    """(factor, name) to show lengths of about ``extent`` metres in: um, mm or m."""
    if extent < 1e-3:
        return 1e6, "\u00b5m"
    if extent < 1.0:
        return 1e3, "mm"
    return 1.0, "m"


def velocity_unit(vmax: float) -> tuple[float, str]:
    """(factor, name) to show speeds up to ``vmax`` m/s in: um/s, mm/s or m/s."""
    if vmax < 1e-4:
        return 1e6, "\u00b5m/s"
    if vmax < 0.1:
        return 1e3, "mm/s"
    return 1.0, "m/s"
