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
      - flyover/pipeline/stages/instances.py
      - instances/generator.py
      - instances/dataset.py
      - instances/published.py
      - instances/matfile.py
      - instances/model.py
      - instances/constants.py
      - flyover/pipeline/params.py
      - flyover/pipeline/layout.py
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
      - flyover/pipeline/stages/reference.py
      - solvers/exact
      - solvers/objectives.py
      - instances/model.py
      - instances/matfile.py
      - instances/constants.py
      - tuning/reference.py
      - flyover/pipeline/cache.py
      - flyover/pipeline/params.py
      - flyover/pipeline/layout.py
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
        - tuning
        - solvers/emo
        - solvers/exact
        - solvers/indicators.py
        - solvers/objectives.py
        - solvers/paths.py
        - instances/paths.py
        - instances/model.py
        - instances/matfile.py
        - instances/constants.py
        - flyover/pipeline/cache.py
        - flyover/pipeline/params.py
        - flyover/pipeline/layout.py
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
      deps:
        - data/instances
        - data/reference
        - data/tuning/${item}
        - flyover/pipeline/stages/evaluate.py
        - reports/variants.py
        - solvers/emo
        - solvers/exact
        - solvers/indicators.py
        - solvers/objectives.py
        - solvers/paths.py
        - instances/paths.py
        - instances/model.py
        - instances/matfile.py
        - instances/constants.py
        - tuning/runner.py
        - tuning/reference.py
        - tuning/seeds.py
        - tuning/space.py
        - flyover/pipeline/cache.py
        - flyover/pipeline/params.py
        - flyover/pipeline/layout.py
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
      - flyover/pipeline/stages/report.py
      - flyover/pipeline/study.py
      - reports/scoring.py
      - reports/tables.py
      - reports/paper.py
      - reports/data/paper_table1.csv
      - reports/stats.py
      - reports/figures.py
      - reports/readme.py
      - reports/machine.py
      - reports/variants.py
      - flyover/pipeline/params.py
      - flyover/pipeline/layout.py
      - solvers/indicators.py
      - solvers/exact/front.py
      - solvers/paths.py
      - instances/paths.py
      - instances/matfile.py
    outs:
      - reports/out
      - reports/plots
      - reports/README.md
    metrics:
      - reports/metrics.json

# `dvc plots show`: median study-box HV over instances and seeds, per algorithm and variant (add a
# new algorithm's columns here). The file also holds each column's median CPU seconds (NAME_cpu);
# the report's convergence_cpu figure draws HV against them.
plots:
  - HV convergence (study box, 2-D, median over instances and seeds):
      x: evaluations
      y:
        reports/plots/convergence.csv: [spea2_tuned, spea2_default, spea2_flyover_tuned, spea2_flyover_default,
                                        nsga2_tuned, nsga2_default, nsga2_flyover_tuned, nsga2_flyover_default,
                                        nsga3_tuned, nsga3_default, nsga3_flyover_tuned, nsga3_flyover_default]
      x_label: function evaluations
      y_label: HV (study box)
