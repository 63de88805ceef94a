"""The algorithm table is the one list the command line, tuning, params check, report and dvc.yaml follow."""

from pathlib import Path

import pytest
import yaml
from pymoo.core.algorithm import Algorithm as PymooAlgorithm
from pymoo.core.crossover import Crossover
from pymoo.core.mutation import Mutation
from pymoo.core.sampling import Sampling

from flyover.cli import COMMANDS
from flyover.core.errors import InputError
from flyover.instances.generator import generate
from flyover.pipeline.params import parse
from flyover.reports.tables import ALGORITHM_LABELS
from flyover.solvers.emo import problem
from flyover.solvers.emo.algorithms import BUILDERS
from flyover.solvers.emo.components import COMPONENTS
from flyover.solvers.emo.operators import RandomWalkSampling
from flyover.solvers.emo.run import default_config, solve
from flyover.solvers.emo.table import ALGORITHMS, LABELS, MODES, TABLE
from flyover.tuning.space import default_values

ROOT = Path(__file__).resolve().parents[2]


def test_spec_defaults_are_the_tables():
    # SPEC §6: population and crossover probability per algorithm, MP = 1, mu = 1/(path length)
    # SMS-EMOA, not the paper's: NSGA-II's values
    spec = {"nsga2": (100, 0.9), "nsga3": (92, 1.0), "spea2": (100, 0.8), "smsemoa": (100, 0.9)}
    assert set(TABLE) == set(spec)
    for name, (pop_size, cr) in spec.items():
        config = default_config(name)
        assert (config.pop_size, config.cr, config.mp, config.mu) == (pop_size, cr, 1.0, None)
        assert {k: default_values(name)[k] for k in ("pop_size", "cr", "mp", "mu")} == TABLE[name].defaults


def test_each_entry_names_a_pymoo_algorithm_class():
    for entry in TABLE.values():
        cls = entry.pymoo_type()
        assert issubclass(cls, PymooAlgorithm) and cls.__name__ == entry.pymoo_class.rpartition(":")[2]


@pytest.mark.parametrize("mode", MODES)
def test_every_mode_of_the_table_is_a_run_the_solver_makes(mode):
    """Each mode the table lists runs, with the objectives it names (three, or the weighted sum of
    length and energy beside risk); any other is refused in one line."""
    instance = generate(12, 1, 0)
    path_problem = problem.PathProblem(instance, mode)
    X = RandomWalkSampling()(path_problem, 6).get("X")
    assert path_problem.evaluate(X, return_values_of=["F"]).shape == (6, 3 if mode == problem.THREE else 2)
    assert len(solve(instance, default_config("nsga2", mode), 200, 1).F) > 0
    with pytest.raises(InputError, match="unknown mode"):
        default_config("nsga2", mode + "x").validate()


def test_every_component_has_its_operator():
    """The component table of build_operators covers every component a configuration may name,
    and builds the operator class of its kind."""
    kinds = {"init": Sampling, "crossover": Crossover, "mutation": Mutation}
    for slot, names in COMPONENTS.items():
        assert set(BUILDERS[slot]) == set(names), slot
        for name in names:
            operator = BUILDERS[slot][name]({"bias": 1.0, "seed_share": 0.4, "share": 0.5}, 0.9, 1.0, None)
            assert isinstance(operator, kinds[slot]), (slot, name)


def test_report_labels_and_dvc_plot_columns_follow_the_table():
    assert ALGORITHM_LABELS == LABELS and set(LABELS) == set(ALGORITHMS)
    dvc = yaml.safe_load((ROOT / "dvc.yaml").read_text())
    [plot] = dvc["plots"]
    [columns] = next(iter(plot.values()))["y"].values()  # results/plots/convergence.csv
    from flyover.pipeline.stages.report import plot_columns
    from flyover.solvers.emo.components import OPERATOR_SETS

    assert sorted(columns) == sorted(plot_columns(ALGORITHMS, OPERATOR_SETS))
    paper = [c for c in columns if "flyover" not in c and "random" not in c]  # the columns they always had
    assert sorted(paper) == sorted(f"{name}_{kind}" for name in TABLE for kind in ("tuned", "default"))
    random = [c for c in columns if c.endswith("_random")]  # the random configurator's, every set
    assert sorted(random) == sorted(f"{name}_{s}random" for name in TABLE for s in ("", "flyover_"))


def test_params_check_refuses_a_name_outside_the_table():
    raw = yaml.safe_load((ROOT / "params.yaml").read_text())
    assert parse(raw).algorithms == tuple(raw.get("algorithms", ALGORITHMS))
    raw["algorithms"] = ["nsga2", "moead"]
    with pytest.raises(InputError) as refused:
        parse(raw)
    assert "moead" in str(refused.value) and all(name in str(refused.value) for name in ALGORITHMS)


def test_solve_command_offers_the_tables_names():
    assert COMMANDS["solve"][0] == "flyover.solvers.emo.cli"
    from flyover.cli import build_parser

    parser = build_parser(["solve"])
    [solve] = [a for a in parser._subparsers._group_actions[0].choices.values() if a.prog.endswith("solve")]
    [option] = [a for a in solve._actions if "--algorithm" in a.option_strings]
    assert option.help == "|".join(ALGORITHMS)
