"""flyover: multi-objective UAV path planning, from instances to the study's report.

The command line (``flyover``) fronts the stages, each a package of its own:
``instances`` (model, files, generator), ``solvers`` (objectives, exact and evolutionary
solvers), ``tuning`` (automatic configuration) and ``reports`` (tables and figures).
"""

__version__ = "0.1.0"
