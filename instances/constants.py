"""The physical constants of SPEC §3, in one place. Override by building another ``Constants``."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class Constants:
    cell_m: float = 5.0  # horizontal size of a cell
    level_m: float = 5.0  # vertical step between levels; level k (1-based) is at k * level_m
    mass_kg: float = 3.0  # W, drone and battery
    g: float = 9.81
    disc_area_m2: float = 0.2  # zeta, area of one spinning blade disc
    rotors: int = 6  # n
    speed_mps: float = 10.0  # nu
    rho0: float = 1.225  # sea-level air density, kg/m^3

    def altitudes(self, n_levels: int) -> np.ndarray:
        """Altitude of each 0-based level."""
        return self.level_m * np.arange(1, n_levels + 1, dtype=np.float64)

    def hover_power(self, rho_ratio):
        """P(rho) = (W g)^(3/2) / sqrt(2 rho zeta n), rho = rho0 * ratio in kg/m^3 (SPEC §3)."""
        weight = self.mass_kg * self.g
        return weight**1.5 / np.sqrt(2.0 * self.rho0 * np.asarray(rho_ratio) * self.disc_area_m2 * self.rotors)

    def max_levels(self) -> int:
        """The most levels whose top still has air (eq. 2's density is positive below
        1 / AIR_DENSITY_LAPSE metres)."""
        return math.ceil(1.0 / (AIR_DENSITY_LAPSE * self.level_m)) - 1

    def as_dict(self) -> dict:
        return asdict(self)


AIR_DENSITY_LAPSE = 2.2558e-5  # eq. 2, per metre of altitude

DEFAULT = Constants()


def air_density_ratio(altitude_m):
    """Eq. 2: air density at an altitude relative to sea level."""
    return (1.0 - AIR_DENSITY_LAPSE * np.asarray(altitude_m, dtype=np.float64)) ** 4.2577
