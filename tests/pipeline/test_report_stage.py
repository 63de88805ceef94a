"""The report's scoring of a synthetic study (two variants, a reference front), checked against
moocore directly: Table I is the study-box HV in the paper's two-objective space, Table II the
exact-box HV percentage in three objectives. The data are chosen so that the other box or the
other space would give different numbers."""

import moocore
import numpy as np
import pytest

from flyover.pipeline.records import InstanceEntry, ReferenceEntry
from flyover.pipeline.stages.report import Run, Study, instance_rows, score
from flyover.reports.tables import table_one, table_two
from flyover.solvers.emo.checkpoint import Checkpoint

IDEAL = np.array([10.0, 100.0, 1.0])
PAYOFF_NADIR = np.array([40.0, 600.0, 9.0])
REFERENCE = np.array([[10.0, 300.0, 5.0], [15.0, 200.0, 3.0], [20.0, 150.0, 1.5], [28.0, 120.0, 1.0]])
TUNED = {
    0: np.array([[11.0, 320.0, 5.5], [16.0, 210.0, 3.2], [24.0, 160.0, 1.6]]),
    1: np.array([[12.0, 310.0, 5.2], [18.0, 190.0, 3.5], [29.0, 125.0, 1.1]]),
    2: np.array([[10.5, 305.0, 5.1], [21.0, 170.0, 2.0]]),
}
DEFAULT = {
    0: np.array([[13.0, 350.0, 6.0], [35.0, 500.0, 1.2]]),  # one point far outside the exact box
    1: np.array([[17.0, 260.0, 4.0], [26.0, 180.0, 2.5]]),
    2: np.array([[14.0, 330.0, 4.8], [30.0, 140.0, 2.2]]),
}


def _study() -> Study:
    runs = [
        Run("nsga2", variant, "X", seed, 100, F, [], (Checkpoint(100, F),))
        for variant, fronts in (("tuned", TUNED), ("default", DEFAULT))
        for seed, F in fronts.items()
    ]
    reference = {"X": ReferenceEntry(True, "namoa*dr", None, "", 4, tuple(IDEAL), tuple(PAYOFF_NADIR), 0.0)}
    instances = [InstanceEntry("X", "X.mat", "X-1", "X", "generated", None, 8, 1, 0)]
    return Study(None, instances, reference, {"X": REFERENCE}, runs={"X": runs})


def _normalised(F, low, high):
    return (F - low) / (high - low)


def _hv_2d(F, low, high):
    Fn = _normalised(F, low, high)
    return moocore.hypervolume(np.column_stack([0.5 * Fn[:, 0] + 0.5 * Fn[:, 1], Fn[:, 2]]), ref=[1.1, 1.1])


def _hv_3d(F, low, high):
    return moocore.hypervolume(_normalised(F, low, high), ref=[1.1, 1.1, 1.1])


def test_tables_use_the_study_box_in_2d_and_the_exact_box_in_3d():
    study = _study()
    scores = score(study)
    everything = np.vstack([*TUNED.values(), *DEFAULT.values(), REFERENCE, IDEAL[None]])
    study_nadir, exact_nadir = everything.max(axis=0), REFERENCE.max(axis=0)
    rows = instance_rows(study)

    one = table_one(rows, ("nsga2",), scores.study_hv)
    medians = [np.median([_hv_2d(F, IDEAL, study_nadir) for F in fronts.values()]) for fronts in (TUNED, DEFAULT)]
    assert one.columns == [("nsga2", "tuned"), ("nsga2", "default")]
    assert one.median_hv[0] == pytest.approx(medians, abs=1e-12)
    assert one.percent[0] == pytest.approx(100 * np.array(medians) / max(medians), abs=1e-9)
    # the wrong box or the wrong space would not give these numbers
    for wrong in (lambda F: _hv_2d(F, IDEAL, exact_nadir), lambda F: _hv_3d(F, IDEAL, study_nadir)):
        assert abs(np.median([wrong(F) for F in TUNED.values()]) - medians[0]) > 1e-3

    (two,) = table_two(rows, ("nsga2",), scores.hv_percent, scores.igd_plus, {"X": True})
    reference_hv = _hv_3d(REFERENCE, IDEAL, exact_nadir)
    for variant, fronts in (("tuned", TUNED), ("default", DEFAULT)):
        percents = [100 * _hv_3d(F, IDEAL, exact_nadir) / reference_hv for F in fronts.values()]
        assert two.hv_percent[variant].median == pytest.approx(np.median(percents), abs=1e-9)
        assert two.hv_percent[variant].q75 <= 100
        igd = [
            moocore.igd_plus(_normalised(F, IDEAL, exact_nadir), _normalised(REFERENCE, IDEAL, exact_nadir))
            for F in fronts.values()
        ]
        assert two.igd_plus[variant].median == pytest.approx(np.median(igd), abs=1e-12)
    wrong = [100 * _hv_3d(F, IDEAL, study_nadir) / _hv_3d(REFERENCE, IDEAL, study_nadir) for F in TUNED.values()]
    assert abs(np.median(wrong) - two.hv_percent["tuned"].median) > 1e-3
    wrong = [100 * _hv_3d(F, IDEAL, PAYOFF_NADIR) / _hv_3d(REFERENCE, IDEAL, PAYOFF_NADIR) for F in TUNED.values()]
    assert abs(np.median(wrong) - two.hv_percent["tuned"].median) > 1e-3
