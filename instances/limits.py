"""What a test case may declare and hold before flyover computes with it: sizes and levels (the
generator's own limits, so that no array past them is built), and densities whose objectives
stay finite. Kept apart from the model and the constants, whose sources key the study's caches."""

from __future__ import annotations

import math

import numpy as np

from flyover.instances.constants import DEFAULT, Constants
from flyover.instances.generator import MAX_RISK_VALUES

# The most values a field may hold (the risk table of the generator's largest grid, 328 MB) and the
# most levels (above them eq. 2 leaves the top level without air).
MAX_FIELD_VALUES = MAX_RISK_VALUES
MAX_FILE_LEVELS = DEFAULT.max_levels()


def non_finite_objective(rho_ratio, n_cells: int, constants: Constants = DEFAULT) -> str | None:
    """Why some path's objectives would not be finite numbers with these densities (ratios, one
    per level) on a grid of ``n_cells``, or None: the hover power at the mean density of any two
    levels, and the longest path's sums, must be finite and positive."""
    rho = np.asarray(rho_ratio, dtype=np.float64)
    if rho.size == 0:
        return None
    try:
        return _non_finite(rho, n_cells, constants)
    except OverflowError:  # Python's float power of the weight
        return "the constants make the hover power overflow, so the energy objective would not be finite"


def _non_finite(rho: np.ndarray, n_cells: int, c: Constants) -> str | None:
    with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
        for k in (int(np.argmax(rho)), int(np.argmin(rho))):  # the power is monotone in rho
            power = float(c.hover_power(rho[k]))
            if not (np.isfinite(rho[k] + rho[k]) and np.isfinite(power) and power > 0):
                return (
                    f"rho at level {k + 1} is {rho[k]:.6g}: the hover power there is not a finite "
                    "positive number, so the energy objective would not be finite"
                )
        climb = c.level_m * (rho.size - 1)
        step = math.hypot(c.cell_m * math.sqrt(2.0), climb)
        worst = float(c.hover_power(rho.min())) * step / c.speed_mps + c.mass_kg * c.g * climb
        if not np.isfinite(worst * max(n_cells, 1)):
            return (
                f"rho down to {rho.min():.6g} over {rho.size} levels and {n_cells} cells: the energy of "
                "a long path would overflow"
            )
    return None
