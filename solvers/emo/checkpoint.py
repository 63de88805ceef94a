"""A run's checkpoint: the population's non-dominated objective vectors after some evaluations.

Apart from run.py so that the study's records read a run's checkpoints without loading pymoo."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Checkpoint:
    """The population's non-dominated objective vectors (n, 3) after ``evaluations``."""

    evaluations: int
    points: np.ndarray

    def to_json(self) -> dict:
        return {"evaluations": self.evaluations, "points": [[float(v) for v in f] for f in self.points]}
