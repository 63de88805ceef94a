"""One training instance's tuning box and its HV: the numbers a trial is scored with (what the
box is and how its pilots fix it: ``flyover.tuning.box``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TuningBox:
    """One instance's tuning box: (length, energy, risk) ideal and nadir, and the reference front's
    HV in it (the denominator of the HV ratio)."""

    ideal: tuple[float, ...]
    nadir: tuple[float, ...]
    reference_hv: float

    def hv(self, F) -> float:
        """HV of (n, 3) objective vectors in the tuning box: Table I's two-objective space."""
        from flyover.solvers.indicators import Box, combined_hv

        return combined_hv(F, Box(np.array(self.ideal), np.array(self.nadir)))

    def as_tuple(self) -> tuple:
        """A tuple of floats (part of the trials' settings, whose repr must be the same on resume)."""
        return (tuple(self.ideal), tuple(self.nadir), float(self.reference_hv))

    @classmethod
    def from_tuple(cls, value) -> TuningBox:
        ideal, nadir, reference_hv = value
        return cls(tuple(map(float, ideal)), tuple(map(float, nadir)), float(reference_hv))


def make_box(ideal, pilot_fronts, reference_F) -> TuningBox:
    """The box from the ideal to the worst of the pilot fronts and the reference front; the
    reference front's HV in it."""
    from flyover.solvers.indicators import as_points

    reference_F = as_points(reference_F, 3)
    stacked = np.vstack([as_points(F, 3) for F in pilot_fronts] + [reference_F, np.asarray(ideal, float).reshape(1, 3)])
    box = TuningBox(tuple(map(float, ideal)), tuple(map(float, stacked.max(axis=0))), 0.0)
    return TuningBox(box.ideal, box.nadir, box.hv(reference_F))
