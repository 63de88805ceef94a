"""Maps of a test case: obstacle levels or ceilings as colour, start and goal, optionally paths.

Rows grow downwards (row 1 at the top), columns to the right, so a north move goes up.
The figures are made without pyplot, so drawing one selects no backend and opens no window.
"""

from __future__ import annotations

import matplotlib
import numpy as np
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from flyover.instances.model import Instance

LAYERS = ("obstacle", "ceiling")
COLOURMAP = "viridis"


def _grid(instance: Instance, values) -> np.ndarray:
    return np.asarray(values).reshape(instance.shape, order="F")


def _layer_image(instance: Instance, layer: str) -> np.ma.MaskedArray:
    """1-based levels per cell; obstacle-free cells are masked on the obstacle layer."""
    if layer == "obstacle":
        levels = _grid(instance, instance.obstacle + 1)
        return np.ma.masked_where(levels <= 1, levels)
    if layer == "ceiling":
        return np.ma.masked_array(_grid(instance, instance.ceiling + 1))
    raise ValueError(f"layer must be one of {LAYERS}, got {layer!r}")


def _as_paths(path) -> list:
    if path is None:
        return []
    return list(path) if isinstance(path, (list, tuple)) else [path]


def draw_instance(instance: Instance, path=None, ax=None, layer: str = "obstacle", colorbar: bool = True):
    """Draw one layer of ``instance`` on ``ax`` (a new figure if None) and return the axes.

    ``layer="obstacle"``: obstacle top level as colour, free cells white. ``layer="ceiling"``:
    the highest allowed level as colour; a dot marks cells whose ceiling equals their obstacle
    level (passable at that one level only). Unused columns are greyed, the start is a
    triangle, the goal a star. ``path`` (a :class:`~flyover.instances.paths.FlightPath` or a list of
    them) is drawn as a line whose markers are coloured by the level flown, on the same scale as the map."""
    if ax is None:
        ax = Figure(figsize=(6.4, 6.0)).subplots()
    rows, cols = instance.shape
    norm = Normalize(vmin=1, vmax=instance.n_levels)
    cmap = matplotlib.colormaps[COLOURMAP].with_extremes(bad="white")
    image = ax.imshow(
        _layer_image(instance, layer),
        cmap=cmap,
        norm=norm,
        interpolation="nearest",
        origin="upper",
        extent=(0.5, cols + 0.5, rows + 0.5, 0.5),
    )
    _grey_unused(ax, instance)
    if layer == "ceiling":
        _mark_capped(ax, instance)
    for one in _as_paths(path):
        _draw_path(ax, instance, one, cmap, norm)
    _mark_ends(ax, instance)
    ax.set_xlabel("column")
    ax.set_ylabel("row")
    ax.set_title(f"{instance.name}: {'obstacle level' if layer == 'obstacle' else 'ceiling'}")
    if colorbar:
        ax.figure.colorbar(image, ax=ax, shrink=0.8, label="level (1-based)")
    return ax


def figure(instance: Instance, path=None):
    """The two maps side by side (obstacles, ceilings); returns the figure."""
    fig = Figure(figsize=(12.8, 6.0), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, layer in zip(axes, LAYERS):
        draw_instance(instance, path, ax=ax, layer=layer, colorbar=layer == "ceiling")
    return fig


def save_figure(instance: Instance, file, path=None) -> None:
    figure(instance, path).savefig(file, dpi=120)


# -- overlays ---------------------------------------------------------------------------------


def _grey_unused(ax, instance: Instance):
    unused = _grid(instance, instance.unused)
    if unused.any():
        rows, cols = instance.shape
        ax.imshow(
            np.ma.masked_where(~unused, np.ones(unused.shape)),
            cmap="Greys",
            vmin=0,
            vmax=2,
            alpha=0.6,
            interpolation="nearest",
            origin="upper",
            extent=(0.5, cols + 0.5, rows + 0.5, 0.5),
        )


def _mark_capped(ax, instance: Instance):
    rows, cols = instance.row_col(np.flatnonzero(instance.ceiling == instance.obstacle))
    size = max(0.2, 800.0 / max(instance.shape))
    ax.scatter(cols + 1, rows + 1, s=size, c="black", marker=".", linewidths=0, label="ceiling = obstacle")


def _draw_path(ax, instance: Instance, path, cmap, norm):
    rows, cols = instance.row_col(np.asarray(path.cells))
    ax.plot(cols + 1, rows + 1, color="black", linewidth=1.2, zorder=3)
    ax.scatter(
        cols + 1,
        rows + 1,
        c=np.asarray(path.levels) + 1,
        cmap=cmap,
        norm=norm,
        s=14,
        edgecolors="black",
        linewidths=0.4,
        zorder=4,
    )


def _mark_ends(ax, instance: Instance):
    (sr, sc), (gr, gc) = instance.start, instance.goal
    ax.scatter([sc + 1], [sr + 1], marker="^", s=120, c="white", edgecolors="black", zorder=5, label="start")
    ax.scatter([gc + 1], [gr + 1], marker="*", s=200, c="red", edgecolors="black", zorder=5, label="goal")
