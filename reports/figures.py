"""The report's figures (seaborn/matplotlib), each saved as PNG and PDF.

Every function takes plain arrays or a tidy DataFrame, so it can be drawn from stored fronts
without rerunning anything. Colours follow the paper: tuned blue, default red (the flyover
operators: tuned green, default orange). Importing this
module selects no matplotlib backend; the report stage, which only writes files, selects Agg.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns

from flyover.core.io import atomic_path
from flyover.reports.tables import ALGORITHM_LABELS, VARIANT_LABELS
from flyover.tuning.configurators import TABLE as CONFIGURATOR_TABLE

PALETTE = {
    "tuned": "tab:blue",
    "default": "tab:red",
    "flyover_tuned": "tab:green",
    "flyover_default": "tab:orange",
    "random": CONFIGURATOR_TABLE["random"].colour,  # the random configurator's (the baseline)
    "flyover_random": "tab:brown",
}
SIZES = {"default": 30, "tuned": 10, "flyover_default": 22, "flyover_tuned": 8, "random": 10, "flyover_random": 8}
FORMATS = ("png", "pdf")


def save(fig, out_dir, stem: str) -> list[Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    files = []
    for fmt in FORMATS:
        file = out_dir / f"{stem}.{fmt}"
        with atomic_path(file) as partial:  # a killed report leaves no half-written figure
            fig.savefig(partial, dpi=150, bbox_inches="tight", format=fmt)
        files.append(file)
    plt.close(fig)
    return files


# ---- Pareto fronts: tuned vs default per algorithm, with the reference front --------------------


def fronts_figure(algorithms, points: dict, reference, title: str):
    """``points[(algorithm, variant)]``: (n, 2) in the study box's (combined, risk) space, the
    non-dominated union over seeds; ``reference``: (m, 2) in the same space."""
    sns.set_theme(style="whitegrid", context="paper")
    fig, axes = plt.subplots(
        1, len(algorithms), figsize=(4.2 * len(algorithms), 3.8), sharex=True, sharey=True, squeeze=False
    )
    reference = _sorted(np.asarray(reference, dtype=float).reshape(-1, 2))
    for ax, algorithm in zip(axes[0], algorithms):
        if len(reference):
            ax.plot(
                reference[:, 0],
                reference[:, 1],
                "-",
                color="0.25",
                lw=1,
                drawstyle="steps-post",
                label="reference front",
                zorder=1,
            )
            ax.scatter(reference[:, 0], reference[:, 1], s=6, color="0.25", zorder=1)
        drawn = sorted({v for a, v in points if a == algorithm}, key=lambda v: -SIZES.get(v, 10))
        for variant in drawn:  # larger markers first, smaller on top
            F = np.asarray(points[(algorithm, variant)], dtype=float).reshape(-1, 2)
            ax.scatter(
                F[:, 0],
                F[:, 1],
                s=SIZES.get(variant, 10),
                color=PALETTE.get(variant),
                alpha=0.85,
                label=VARIANT_LABELS.get(variant, variant),
                zorder=2,
            )
        ax.set_title(ALGORITHM_LABELS.get(algorithm, algorithm))
        ax.set_xlabel("combined length/energy (study box)")
    axes[0, 0].set_ylabel("risk (study box)")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    # one row below the panels (saved with bbox_inches="tight"), clear of the axis labels
    fig.legend(handles, labels, loc="upper center", ncol=len(handles), fontsize=8, bbox_to_anchor=(0.5, 0.0))
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _sorted(F: np.ndarray) -> np.ndarray:
    return F[np.lexsort(F.T[::-1])] if len(F) else F


# ---- HV convergence -----------------------------------------------------------------------------

X_LABELS = {"evaluations": "function evaluations", "cpu_seconds": "CPU seconds of the run"}


def convergence_figure(curves: pd.DataFrame, algorithms, x: str = "evaluations"):
    """``curves``: columns test_case, algorithm, variant, evaluations, cpu_seconds, hv (one row per
    run and grid point). Median over runs with the interquartile band, against ``x``
    (``evaluations``, or ``cpu_seconds``: the median CPU time at each grid point)."""
    sns.set_theme(style="whitegrid", context="paper")
    data = curves.assign(algorithm=curves["algorithm"].map(lambda a: ALGORITHM_LABELS.get(a, a)))
    if x != "evaluations":  # runs reach a grid point at different times: the median time of each point
        keys = ["test_case", "algorithm", "variant", "evaluations"]
        data = data.assign(**{x: data.groupby(keys)[x].transform("median")})
    grid = sns.relplot(
        data=data,
        x=x,
        y="hv",
        hue="variant",
        palette=PALETTE,
        row="test_case",
        col="algorithm",
        col_order=[ALGORITHM_LABELS.get(a, a) for a in algorithms],
        kind="line",
        estimator=np.median,
        errorbar=("pi", 50),
        height=2.8,
        aspect=1.25,
        facet_kws={"sharey": "row"},
    )
    grid.set_axis_labels(X_LABELS.get(x, x), "HV (study box, 2-D)")
    grid.set_titles("{row_name} · {col_name}")
    return grid.figure


# ---- tuning curves ------------------------------------------------------------------------------

CONFIGURATOR_COLOURS = {name: entry.colour for name, entry in CONFIGURATOR_TABLE.items()}


def tuning_curve_figure(curves: pd.DataFrame, algorithms):
    """``curves``: columns algorithm, operators, group, configurator, trials, cost (one row per
    finished trial of a tuning: the incumbent's mean training cost 1 - HV ratio, tuning box, after
    that many target runs). One panel per (operator set, training set) and algorithm, MAC and
    random on one plot as step lines."""
    sns.set_theme(style="whitegrid", context="paper")
    panels = sorted({(o, g) for o, g in zip(curves["operators"], curves["group"])})
    fig, axes = plt.subplots(
        len(panels), len(algorithms), figsize=(3.2 * len(algorithms), 2.5 * len(panels)), squeeze=False
    )
    for i, (operators, group) in enumerate(panels):
        for j, algorithm in enumerate(algorithms):
            ax = axes[i, j]
            here = curves[
                (curves["algorithm"] == algorithm) & (curves["operators"] == operators) & (curves["group"] == group)
            ]
            for configurator, line in here.groupby("configurator"):
                line = line.sort_values("trials")
                ax.step(
                    line["trials"],
                    line["cost"],
                    where="post",
                    color=CONFIGURATOR_COLOURS.get(configurator),
                    label=configurator,
                )
            ax.set_title(f"{ALGORITHM_LABELS.get(algorithm, algorithm)} · {operators} · {group}", fontsize=8)
            ax.set_xlabel("target runs used")
            if j == 0:
                ax.set_ylabel("incumbent's 1 − HV ratio\n(training, tuning box)")
            if len(here):
                ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


# ---- length vs energy (the paper's Fig. 2) ------------------------------------------------------


def correlation_figure(F, title: str):
    """``F``: (n, 3) length, energy, risk of every solution found on one instance."""
    sns.set_theme(style="whitegrid", context="paper")
    F = np.asarray(F, dtype=float).reshape(-1, 3)
    fig = plt.figure(figsize=(10, 4.2))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax3.scatter(F[:, 0], F[:, 1], F[:, 2], s=8, c=F[:, 2], cmap="viridis")
    ax3.set_xlabel("length (m)")
    ax3.set_ylabel("energy (J)")
    ax3.set_zlabel("risk")
    ax2 = fig.add_subplot(1, 2, 2)
    sns.regplot(x=F[:, 0], y=F[:, 1], ax=ax2, scatter_kws={"s": 8}, line_kws={"color": "k", "lw": 1})
    r = np.corrcoef(F[:, 0], F[:, 1])[0, 1] if len(F) > 2 and np.ptp(F[:, 0]) > 0 else np.nan
    ax2.set_xlabel("length (m)")
    ax2.set_ylabel("energy (J)")
    ax2.set_title(f"Pearson r = {r:.3f} over {len(F)} solutions")
    fig.suptitle(title)
    fig.tight_layout()
    return fig, float(r)


# ---- one planned path over the obstacles (the paper's Fig. 3) -----------------------------------


def path_figure(instance, cells, levels, title: str, corridor: int = 3, level_m: float = 5.0):
    """The path in 3-D over the obstacles within ``corridor`` cells of it, and its altitude
    profile against each visited cell's lowest and highest allowed altitude."""
    sns.set_theme(style="whitegrid", context="paper")
    cells, levels = np.asarray(cells), np.asarray(levels)
    rows, cols = instance.row_col(cells)
    altitude = level_m * (levels + 1)
    fig = plt.figure(figsize=(11, 4.5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    near = _corridor_cells(instance, rows, cols, corridor)
    r_near, c_near = instance.row_col(near)
    heights = level_m * instance.obstacle[near].astype(float)
    blocked = heights > 0
    ax3.bar3d(
        c_near[blocked] - 0.5,
        r_near[blocked] - 0.5,
        np.zeros(blocked.sum()),
        0.9,
        0.9,
        heights[blocked],
        color="0.7",
        alpha=0.2,
        shade=True,
        edgecolor="none",
    )
    ax3.plot(cols, rows, altitude, "-o", color="tab:blue", ms=2, lw=2.5, label="path", zorder=10)
    ax3.scatter(
        [cols[0], cols[-1]], [rows[0], rows[-1]], [altitude[0], altitude[-1]], color=["tab:green", "tab:red"], s=30
    )
    ax3.set_xlabel("column")
    ax3.set_ylabel("row")
    ax3.set_zlabel("altitude (m)")
    ax3.set_title(f"obstacles within {corridor} cells of the path")
    ax = fig.add_subplot(1, 2, 2)
    steps = np.arange(len(cells))
    ax.step(
        steps,
        level_m * (instance.obstacle[cells] + 1),
        where="mid",
        ls="--",
        color="0.4",
        label="lowest allowed (obstacle top)",
    )
    ax.step(steps, level_m * (instance.ceiling[cells] + 1), where="mid", ls=":", color="0.6", label="highest allowed")
    ax.plot(steps, altitude, "-o", color="tab:blue", lw=1.5, ms=3, label="path altitude (on arrival)")
    ax.set_xlabel("step")
    ax.set_ylabel("altitude (m)")
    ax.legend(fontsize=8, loc="upper right")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _corridor_cells(instance, rows, cols, radius: int) -> np.ndarray:
    n_rows, n_cols = instance.shape
    mask = np.zeros((n_rows, n_cols), dtype=bool)
    for r, c in zip(rows, cols):
        mask[max(0, r - radius) : r + radius + 1, max(0, c - radius) : c + radius + 1] = True
    rr, cc = np.nonzero(mask)
    cells = instance.cell(rr, cc)
    return cells[~instance.unused[cells]]
