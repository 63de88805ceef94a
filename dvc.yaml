# The study pipeline: `dvc repro` (or `flyover study`) reruns exactly what changed.
# Each stage runs one package, reads params.yaml's shared section merged with
# profiles.<profile>.<section>, and writes only its outputs. data/ is never committed to git.
stages:
  instances:
    cmd: python -m flyover.pipeline.stages.instances
    params:
      - profile
      - only
      - instances
      - profiles.${profile}.instances
    deps:
      # the stage's code: its import closure (tests/pipeline/test_dependencies.py)
      - flyover/__init__.py
      - flyover/core/__init__.py
      - flyover/core/errors.py
      - flyover/core/guarded.py
      - flyover/core/io.py
      - flyover/core/paramsfile.py
      - flyover/core/records.py
      - flyover/pipeline/__init__.py
      - flyover/pipeline/layout.py
      - flyover/pipeline/params.py
      - flyover/pipeline/records.py
      - flyover/pipeline/stage.py
      - flyover/pipeline/stages/__init__.py
      - flyover/pipeline/stages/instances.py
      - instances/__init__.py
      - instances/constants.py
      - instances/dataset.py
      - instances/generator.py
      - instances/limits.py
      - instances/matfile.py
      - instances/model.py
      - instances/paths.py
      - instances/published.py
      - solvers/__init__.py
      - solvers/emo/__init__.py
      - solvers/emo/checkpoint.py
      - solvers/emo/components.py
      - solvers/emo/config.py
      - solvers/emo/table.py
      - solvers/exact/__init__.py
      - solvers/exact/front.py
      - solvers/objective_kernels.py
      - solvers/objectives.py
      - solvers/paths.py
      - tuning/__init__.py
      - tuning/configurators.py
      - tuning/space.py
      - tuning/tuned.py
    outs:
      - data/instances

  reference:
    cmd: python -m flyover.pipeline.stages.reference
    params:
      - profile
      - reference
      - profiles.${profile}.reference
    deps:
      - data/instances
      - references  # the published reference fronts the stage takes (flyover references check)
      # the stage's code: its import closure (tests/pipeline/test_dependencies.py)
      - flyover/__init__.py
      - flyover/core/__init__.py
      - flyover/core/cache.py
      - flyover/core/errors.py
      - flyover/core/guarded.py
      - flyover/core/io.py
      - flyover/core/paramsfile.py
      - flyover/core/records.py
      - flyover/pipeline/__init__.py
      - flyover/pipeline/cache.py
      - flyover/pipeline/cluster.py
      - flyover/pipeline/layout.py
      - flyover/pipeline/params.py
      - flyover/pipeline/plan.py
      - flyover/pipeline/progress.py
      - flyover/pipeline/records.py
      - flyover/pipeline/references.py
      - flyover/pipeline/sources.py
      - flyover/pipeline/stage.py
      - flyover/pipeline/stages/__init__.py
      - flyover/pipeline/stages/reference.py
      - instances/__init__.py
      - instances/constants.py
      - instances/dataset.py
      - instances/generator.py
      - instances/limits.py
      - instances/matfile.py
      - instances/model.py
      - instances/paths.py
      - instances/published.py
      - reports/__init__.py
      - reports/variants.py
      - solvers/__init__.py
      - solvers/emo/__init__.py
      - solvers/emo/algorithms.py
      - solvers/emo/checkpoint.py
      - solvers/emo/chromosome.py
      - solvers/emo/components.py
      - solvers/emo/config.py
      - solvers/emo/counters.py
      - solvers/emo/kernels.py
      - solvers/emo/operators.py
      - solvers/emo/problem.py
      - solvers/emo/run.py
      - solvers/emo/search_graph.py
      - solvers/emo/search_operators.py
      - solvers/emo/table.py
      - solvers/exact/__init__.py
      - solvers/exact/apex.py
      - solvers/exact/boa.py
      - solvers/exact/boba.py
      - solvers/exact/dijkstra.py
      - solvers/exact/front.py
      - solvers/exact/graph.py
      - solvers/exact/heap.py
      - solvers/exact/namoa.py
      - solvers/exact/open_lists.py
      - solvers/exact/pareto.py
      - solvers/exact/policy.py
      - solvers/exact/search_state.py
      - solvers/exact/sssp.py
      - solvers/exact/staircase.py
      - solvers/exact/supported.py
      - solvers/indicators.py
      - solvers/objective_kernels.py
      - solvers/objectives.py
      - solvers/paths.py
      - tuning/__init__.py
      - tuning/box.py
      - tuning/configurators.py
      - tuning/reference.py
      - tuning/runner.py
      - tuning/space.py
      - tuning/tuned.py
      - tuning/tuning_box.py
    outs:
      - data/reference
      # one file per finished instance: kept across reruns so an interrupted stage loses nothing
      - data/cache/reference:
          persist: true
          cache: false

  tune:
    foreach: ${algorithms}
    do:
      cmd: python -m flyover.pipeline.stages.tune ${item}
      params:
        - profile
        - mode
        - operators
        - tuning
        - profiles.${profile}.tuning
      deps:
        - data/instances
        - data/reference
        # the stage's code: its import closure (tests/pipeline/test_dependencies.py)
        - flyover/__init__.py
        - flyover/core/__init__.py
        - flyover/core/cache.py
        - flyover/core/errors.py
        - flyover/core/guarded.py
        - flyover/core/io.py
        - flyover/core/paramsfile.py
        - flyover/core/records.py
        - flyover/pipeline/__init__.py
        - flyover/pipeline/cache.py
        - flyover/pipeline/layout.py
        - flyover/pipeline/params.py
        - flyover/pipeline/plan.py
        - flyover/pipeline/progress.py
        - flyover/pipeline/records.py
        - flyover/pipeline/references.py
        - flyover/pipeline/sources.py
        - flyover/pipeline/stage.py
        - flyover/pipeline/stages/__init__.py
        - flyover/pipeline/stages/tune.py
        - instances/__init__.py
        - instances/constants.py
        - instances/dataset.py
        - instances/generator.py
        - instances/limits.py
        - instances/matfile.py
        - instances/model.py
        - instances/paths.py
        - instances/published.py
        - reports/__init__.py
        - reports/variants.py
        - solvers/__init__.py
        - solvers/emo/__init__.py
        - solvers/emo/algorithms.py
        - solvers/emo/checkpoint.py
        - solvers/emo/chromosome.py
        - solvers/emo/components.py
        - solvers/emo/config.py
        - solvers/emo/counters.py
        - solvers/emo/kernels.py
        - solvers/emo/operators.py
        - solvers/emo/problem.py
        - solvers/emo/run.py
        - solvers/emo/search_graph.py
        - solvers/emo/search_operators.py
        - solvers/emo/table.py
        - solvers/exact/__init__.py
        - solvers/exact/apex.py
        - solvers/exact/boa.py
        - solvers/exact/boba.py
        - solvers/exact/dijkstra.py
        - solvers/exact/front.py
        - solvers/exact/graph.py
        - solvers/exact/heap.py
        - solvers/exact/namoa.py
        - solvers/exact/open_lists.py
        - solvers/exact/pareto.py
        - solvers/exact/search_state.py
        - solvers/exact/sssp.py
        - solvers/exact/staircase.py
        - solvers/exact/supported.py
        - solvers/indicators.py
        - solvers/objective_kernels.py
        - solvers/objectives.py
        - solvers/paths.py
        - tuning/__init__.py
        - tuning/box.py
        - tuning/configurators.py
        - tuning/reference.py
        - tuning/results.py
        - tuning/resume.py
        - tuning/runner.py
        - tuning/seeds.py
        - tuning/smac_parts.py
        - tuning/space.py
        - tuning/tuned.py
        - tuning/tuner.py
        - tuning/tuning_box.py
      outs:
        - data/tuning/${item}
        # SMAC3's run folders: kept across reruns so an interrupted tuning resumes
        - data/cache/tuning/${item}:
            persist: true
            cache: false

  evaluate:
    foreach: ${algorithms}
    do:
      cmd: python -m flyover.pipeline.stages.evaluate ${item}
      params:
        - profile
        - mode
        - operators
        - evaluation
        - profiles.${profile}.evaluation
        - tuning  # tuning.configurators: the variants it runs (and dask_scheduler: where)
        - profiles.${profile}.tuning
      deps:
        - data/instances
        - data/reference
        - data/tuning/${item}
        # the stage's code: its import closure (tests/pipeline/test_dependencies.py)
        - flyover/__init__.py
        - flyover/core/__init__.py
        - flyover/core/cache.py
        - flyover/core/errors.py
        - flyover/core/guarded.py
        - flyover/core/io.py
        - flyover/core/paramsfile.py
        - flyover/core/records.py
        - flyover/pipeline/__init__.py
        - flyover/pipeline/cache.py
        - flyover/pipeline/cluster.py
        - flyover/pipeline/layout.py
        - flyover/pipeline/params.py
        - flyover/pipeline/plan.py
        - flyover/pipeline/progress.py
        - flyover/pipeline/records.py
        - flyover/pipeline/references.py
        - flyover/pipeline/runs.py
        - flyover/pipeline/sources.py
        - flyover/pipeline/stage.py
        - flyover/pipeline/stages/__init__.py
        - flyover/pipeline/stages/evaluate.py
        - instances/__init__.py
        - instances/constants.py
        - instances/dataset.py
        - instances/generator.py
        - instances/limits.py
        - instances/matfile.py
        - instances/model.py
        - instances/paths.py
        - instances/published.py
        - reports/__init__.py
        - reports/variants.py
        - solvers/__init__.py
        - solvers/emo/__init__.py
        - solvers/emo/algorithms.py
        - solvers/emo/checkpoint.py
        - solvers/emo/chromosome.py
        - solvers/emo/components.py
        - solvers/emo/config.py
        - solvers/emo/counters.py
        - solvers/emo/kernels.py
        - solvers/emo/operators.py
        - solvers/emo/problem.py
        - solvers/emo/run.py
        - solvers/emo/search_graph.py
        - solvers/emo/search_operators.py
        - solvers/emo/table.py
        - solvers/exact/__init__.py
        - solvers/exact/apex.py
        - solvers/exact/boa.py
        - solvers/exact/boba.py
        - solvers/exact/dijkstra.py
        - solvers/exact/front.py
        - solvers/exact/graph.py
        - solvers/exact/heap.py
        - solvers/exact/namoa.py
        - solvers/exact/open_lists.py
        - solvers/exact/pareto.py
        - solvers/exact/search_state.py
        - solvers/exact/sssp.py
        - solvers/exact/staircase.py
        - solvers/exact/supported.py
        - solvers/indicators.py
        - solvers/objective_kernels.py
        - solvers/objectives.py
        - solvers/paths.py
        - tuning/__init__.py
        - tuning/box.py
        - tuning/configurators.py
        - tuning/reference.py
        - tuning/runner.py
        - tuning/seeds.py
        - tuning/space.py
        - tuning/tuned.py
        - tuning/tuning_box.py
      outs:
        - data/evaluation/${item}.json
        # one file per finished run: kept across reruns so an interrupted stage loses nothing
        - data/runs/${item}:
            persist: true
            cache: false

  report:
    cmd: python -m flyover.pipeline.stages.report
    params:
      - profile
      - algorithms
      - operators
      - mode
      - report
      - profiles.${profile}
    deps:
      - data/instances
      - data/reference
      - data/tuning
      - data/evaluation
      - data/runs
      - reports/data/paper_table1.csv
      # the stage's code: its import closure (tests/pipeline/test_dependencies.py)
      - flyover/__init__.py
      - flyover/core/__init__.py
      - flyover/core/cache.py
      - flyover/core/errors.py
      - flyover/core/guarded.py
      - flyover/core/io.py
      - flyover/core/paramsfile.py
      - flyover/core/records.py
      - flyover/pipeline/__init__.py
      - flyover/pipeline/cache.py
      - flyover/pipeline/layout.py
      - flyover/pipeline/params.py
      - flyover/pipeline/plan.py
      - flyover/pipeline/progress.py
      - flyover/pipeline/records.py
      - flyover/pipeline/references.py
      - flyover/pipeline/stage.py
      - flyover/pipeline/stages/__init__.py
      - flyover/pipeline/stages/report.py
      - flyover/pipeline/study.py
      - instances/__init__.py
      - instances/constants.py
      - instances/dataset.py
      - instances/generator.py
      - instances/limits.py
      - instances/matfile.py
      - instances/model.py
      - instances/paths.py
      - instances/published.py
      - reports/__init__.py
      - reports/configurators.py
      - reports/figures.py
      - reports/machine.py
      - reports/paper.py
      - reports/readme.py
      - reports/scoring.py
      - reports/stats.py
      - reports/tables.py
      - reports/variants.py
      - solvers/__init__.py
      - solvers/emo/__init__.py
      - solvers/emo/algorithms.py
      - solvers/emo/checkpoint.py
      - solvers/emo/chromosome.py
      - solvers/emo/components.py
      - solvers/emo/config.py
      - solvers/emo/counters.py
      - solvers/emo/kernels.py
      - solvers/emo/operators.py
      - solvers/emo/problem.py
      - solvers/emo/run.py
      - solvers/emo/search_graph.py
      - solvers/emo/search_operators.py
      - solvers/emo/table.py
      - solvers/exact/__init__.py
      - solvers/exact/apex.py
      - solvers/exact/boa.py
      - solvers/exact/boba.py
      - solvers/exact/dijkstra.py
      - solvers/exact/front.py
      - solvers/exact/graph.py
      - solvers/exact/heap.py
      - solvers/exact/namoa.py
      - solvers/exact/open_lists.py
      - solvers/exact/pareto.py
      - solvers/exact/search_state.py
      - solvers/exact/sssp.py
      - solvers/exact/staircase.py
      - solvers/exact/supported.py
      - solvers/indicators.py
      - solvers/objective_kernels.py
      - solvers/objectives.py
      - solvers/paths.py
      - tuning/__init__.py
      - tuning/box.py
      - tuning/configurators.py
      - tuning/reference.py
      - tuning/runner.py
      - tuning/space.py
      - tuning/tuned.py
      - tuning/tuning_box.py
    # persist: DVC leaves the previous report in place; the stage keeps it until the new one is
    # complete (flyover.pipeline.stages.report.build)
    outs:
      - results/out:
          persist: true
      - results/plots:
          persist: true
      - results/README.md:
          persist: true
    metrics:
      - results/metrics.json:
          persist: true

# `dvc plots show`: median study-box HV over instances and seeds, per algorithm and variant (add a
# new algorithm's columns here). The file also holds each column's median CPU seconds (NAME_cpu);
# the report's convergence_cpu figure draws HV against them.
plots:
  - HV convergence (study box, 2-D, median over instances and seeds):
      x: evaluations
      y:
        results/plots/convergence.csv: [spea2_tuned, spea2_default, spea2_random, spea2_flyover_tuned,
                                        spea2_flyover_default, spea2_flyover_random,
                                        nsga2_tuned, nsga2_default, nsga2_random, nsga2_flyover_tuned,
                                        nsga2_flyover_default, nsga2_flyover_random,
                                        nsga3_tuned, nsga3_default, nsga3_random, nsga3_flyover_tuned,
                                        nsga3_flyover_default, nsga3_flyover_random,
                                        smsemoa_tuned, smsemoa_default, smsemoa_random, smsemoa_flyover_tuned,
                                        smsemoa_flyover_default, smsemoa_flyover_random]
      x_label: function evaluations
      y_label: HV (study box)
