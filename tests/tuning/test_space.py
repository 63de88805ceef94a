"""Configuration spaces: SPEC §6 defaults, ranges from params, one-line errors out of range."""

from __future__ import annotations

import pytest

from flyover.cli import main
from flyover.core.errors import InputError
from flyover.solvers.emo.run import RunConfig
from flyover.tuning.seeds import evaluation_seeds, is_evaluation_seed, is_tuning_seed, tuning_seeds
from flyover.tuning.space import (
    FIXED,
    PER_LENGTH,
    TASK_RANGES,
    check_ranges,
    config_space,
    from_run_values,
    to_run_values,
)

SPEC_DEFAULTS = {"nsga2": (100, 0.9), "nsga3": (92, 1.0), "spea2": (100, 0.8)}


@pytest.mark.parametrize("algorithm", sorted(SPEC_DEFAULTS))
def test_defaults_are_spec_6(algorithm):
    space = config_space(algorithm, TASK_RANGES)
    default = to_run_values(space.get_default_configuration(), algorithm)
    pop, cr = SPEC_DEFAULTS[algorithm]
    assert default == {"algorithm": algorithm, "pop_size": pop, "cr": cr, "mp": 1.0, "mu": None, "mode": "three"}
    assert space["mu_rule"].default_value == PER_LENGTH


def test_space_bounds_follow_the_ranges():
    ranges = {"pop_size": [30, 200], "cr": [0.6, 1.0], "mp": [0.1, 1.0], "mu": [0.0, 0.3]}
    space = config_space("nsga2", ranges)
    for name, (low, high) in ranges.items():
        assert (space[name].lower, space[name].upper) == (low, high)
    for config in space.sample_configuration(200):
        values = to_run_values(config, "nsga2")
        RunConfig(**values).validate()
        assert 30 <= values["pop_size"] <= 200 and 0.6 <= values["cr"] <= 1.0 and 0.1 <= values["mp"] <= 1.0
        assert (values["mu"] is None) == (config["mu_rule"] == PER_LENGTH)
        if values["mu"] is not None:
            assert 0.0 <= values["mu"] <= 0.3
    rules = {c["mu_rule"] for c in space.sample_configuration(50)}
    assert rules == {PER_LENGTH, FIXED}


def test_run_values_round_trip():
    space = config_space("spea2", TASK_RANGES)
    for values in (
        {"pop_size": 20, "cr": 0.5, "mp": 0.0, "mu": None},
        {"pop_size": 300, "cr": 1.0, "mp": 1.0, "mu": 0.5},
        {"pop_size": 57, "cr": 0.73, "mp": 0.2, "mu": 0.01},
    ):
        config = from_run_values(space, values)
        assert to_run_values(config, "spea2") == dict(values, algorithm="spea2", mode="three")


@pytest.mark.parametrize(
    "values, words",
    [
        ({"pop_size": 301, "cr": 0.9, "mp": 1.0, "mu": None}, "pop_size = 301 is outside [20, 300]"),
        ({"pop_size": 19, "cr": 0.9, "mp": 1.0, "mu": None}, "pop_size = 19 is outside"),
        ({"pop_size": 50.5, "cr": 0.9, "mp": 1.0, "mu": None}, "not an integer"),
        ({"pop_size": 100, "cr": 1.3, "mp": 1.0, "mu": None}, "cr = 1.3 is outside [0.5, 1.0]"),
        ({"pop_size": 100, "cr": 0.4, "mp": 1.0, "mu": None}, "cr = 0.4 is outside"),
        ({"pop_size": 100, "cr": 0.9, "mp": -0.1, "mu": None}, "mp = -0.1 is outside [0.0, 1.0]"),
        ({"pop_size": 100, "cr": 0.9, "mp": 1.0, "mu": 0.7}, "mu = 0.7 is outside [0.0, 0.5]"),
        ({"pop_size": 100, "cr": "high", "mp": 1.0, "mu": None}, "not a number"),
        ({"pop_size": 100, "mp": 1.0, "mu": None}, "lacks cr"),
    ],
)
def test_out_of_range_values_are_one_line_errors(values, words):
    space = config_space("nsga2", TASK_RANGES)
    with pytest.raises(InputError) as error:
        from_run_values(space, values)
    assert words in str(error.value) and "\n" not in str(error.value)


@pytest.mark.parametrize(
    "ranges, words",
    [
        ({"pop_size": [20, 300], "cr": [0.5, 1.0], "mp": [0.0, 1.0]}, "'mu' is missing"),
        (dict(TASK_RANGES, cr=[1.0, 0.5]), "low < high"),
        (dict(TASK_RANGES, cr=[0.5, 1.3]), "cr must lie in [0, 1]"),
        (dict(TASK_RANGES, pop_size=[20.5, 300]), "integers"),
        (dict(TASK_RANGES, seed=[1, 2]), "unknown tuning range 'seed'"),
        (dict(TASK_RANGES, mu=0.1), "[low, high]"),
    ],
)
def test_bad_ranges_are_one_line_errors(ranges, words):
    with pytest.raises(InputError) as error:
        check_ranges(ranges)
    assert words in str(error.value) and "\n" not in str(error.value)


def test_population_bound_is_the_solvers_own():
    from flyover.solvers.emo.run import RunConfig
    from flyover.tuning.space import MIN_POPULATION

    with pytest.raises(InputError, match=f"integers >= {MIN_POPULATION}"):
        check_ranges(dict(TASK_RANGES, pop_size=[MIN_POPULATION - 1, 300]))
    check_ranges(dict(TASK_RANGES, pop_size=[MIN_POPULATION, 300]))
    RunConfig("nsga2", MIN_POPULATION, 0.9, 1.0, None, "three").validate()
    with pytest.raises(InputError):
        RunConfig("nsga2", MIN_POPULATION - 1, 0.9, 1.0, None, "three").validate()


def test_the_space_takes_every_algorithm_and_mode_of_the_table_and_nothing_else():
    """The space's check is the table's (no copy of the names to drift from it)."""
    from flyover.core.errors import InputError
    from flyover.solvers.emo.table import ALGORITHMS, MODES
    from flyover.tuning.space import check_algorithm

    for name in ALGORITHMS:
        for mode in MODES:
            check_algorithm(name, mode)
    for name, mode in (("moead", "three"), ("nsga2", "both"), (None, "three")):
        with pytest.raises(InputError, match="unknown"):
            check_algorithm(name, mode)


def test_default_outside_the_ranges_is_refused():
    with pytest.raises(InputError, match="default value pop_size = 100 is outside"):
        config_space("nsga2", dict(TASK_RANGES, pop_size=[20, 60]))


def test_command_line_errors_are_one_line(tmp_path, capsys):
    params = tmp_path / "params.yaml"
    params.write_text("tuning:\n  ranges: {pop_size: [20, 300], cr: [0.5, 1.3], mp: [0, 1], mu: [0, 0.5]}\n")
    instance = tmp_path / "x.mat"
    instance.write_bytes(b"")
    cases = [
        (["--params", str(params)], "cr must lie in [0, 1]"),
        (["--algorithm", "nsga4"], "unknown algorithm 'nsga4'"),
        (["--objectives", "igd+"], "--objectives must be hv,igd+,count or hv"),
        (["--evaluations", "100"], "evaluations (100) must cover the largest population"),
        (["--trials", "0"], "trials must be an integer >= 1"),
        (["--smac-seed", "-1"], "--smac-seed must be between 0 and 2147483647"),
        (["--smac-seed", str(2**31)], "--smac-seed must be between 0 and 2147483647"),
        (["--instances", str(tmp_path / "missing.mat")], "no such instance file"),
    ]
    for change, words in cases:
        args = {
            "--algorithm": "nsga2",
            "--instances": str(instance),
            "--evaluations": "500",
            "--out": str(tmp_path / "t.json"),
            "--workers": "1",
        }
        args.update(dict(zip(change[::2], change[1::2])))
        assert main(["tune", *[x for kv in args.items() for x in kv]]) == 2
        err = capsys.readouterr().err
        assert words in err and err.count("\n") == 1, err
    assert not (tmp_path / "t.json").exists()
    run_dir = tmp_path / "new" / "run"
    assert (
        main(
            [
                "tune",
                "--algorithm",
                "nsga2",
                "--instances",
                str(tmp_path / "missing.mat"),
                "--evaluations",
                "500",
                "--workers",
                "1",
                "--run-dir",
                str(run_dir),
                "--out",
                str(tmp_path / "out" / "t.json"),
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert "no such instance file" in err and err.count("\n") == 1
    assert not (tmp_path / "new").exists() and not (tmp_path / "out").exists()


# ---- seeds --------------------------------------------------------------------------------------


def test_tuning_and_evaluation_seeds_are_disjoint():
    tuning, evaluation = tuning_seeds(10_000), evaluation_seeds(10_000)
    assert len(set(tuning)) == len(tuning) and len(set(evaluation)) == len(evaluation)
    assert not set(tuning) & set(evaluation)
    assert all(is_tuning_seed(s) and not is_evaluation_seed(s) for s in tuning)
    assert all(is_evaluation_seed(s) and not is_tuning_seed(s) for s in evaluation)
    assert max(tuning) < 2**32  # valid numpy seeds
    assert tuning_seeds(3) == tuning_seeds(5)[:3] and evaluation_seeds(3) == [0, 1, 2]
    with pytest.raises(InputError):
        tuning_seeds(-1)


# -- the flyover space: components and conditional parameters -------------------------------


def _active(config) -> set:
    return set(dict(config))


def test_flyover_space_parameters_exist_only_with_their_component():
    from flyover.solvers.emo.components import PARAMETERS as COMPONENT_PARAMETERS

    space = config_space("nsga2", TASK_RANGES, operators="flyover")
    default = space.get_default_configuration()
    assert to_run_values(default, "nsga2") == dict(
        algorithm="nsga2",
        pop_size=100,
        cr=0.9,
        mp=1.0,
        mu=None,
        mode="three",
        operators="flyover",
        init="seeded",
        mutation="reroute+altitude",
        crossover="relink",
        bias=1.0,
        seed_share=0.4,
        segment=8,
        window=2,
        share=0.5,
    )
    seen = set()
    for config in space.sample_configuration(300):
        active = _active(config)
        for name, (_, (slot, owners), _, _) in COMPONENT_PARAMETERS.items():
            assert (name in active) == (config[slot] in owners), (name, dict(config))
        levels = "levels" in config["mutation"].split("+")
        assert ("mu_rule" in active) == levels
        assert ("mu" in active) == (levels and config["mu_rule"] == FIXED)
        values = to_run_values(config, "nsga2")
        RunConfig(**values).validate()  # every configuration is a run the solver accepts
        assert from_run_values(space, values) == config
        seen.add((config["init"], config["mutation"], config["crossover"]))
    assert len(seen) == 3 * 6 * 2


def test_paper_space_is_unchanged_by_the_operator_sets():
    assert config_space("spea2", TASK_RANGES) == config_space("spea2", TASK_RANGES, operators="paper")
    assert "init" not in config_space("spea2", TASK_RANGES)


@pytest.mark.parametrize(
    "ranges, message",
    [
        (dict(TASK_RANGES, segment=[1, 10]), "tuning range segment must be integers in"),
        (dict(TASK_RANGES, share=[0.5, 0.2]), "tuning range share must be two finite numbers low < high"),
        (dict(TASK_RANGES, shares=[0.1, 0.2]), "unknown tuning range 'shares'"),
    ],
)
def test_component_ranges_are_checked_in_one_line(ranges, message):
    with pytest.raises(InputError, match=message) as caught:
        config_space("nsga2", ranges, operators="flyover")
    assert "\n" not in str(caught.value)
