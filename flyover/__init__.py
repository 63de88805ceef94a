"""flyover: multi-objective UAV path planning, from instances to the study's report.

The command line (``flyover``) fronts the stages, each a package of its own:
``instances`` (model, files, generator), ``solvers`` (objectives, exact and evolutionary
solvers), ``tuning`` (automatic configuration) and ``reports`` (tables and figures).
"""

__version__ = "0.1.0"

# The libraries install as flyover.<name> from the repository's root folders (pyproject.toml's
# package-dir), through the link tree of the strict editable install (build/__editable__.*/flyover).
# Run from the repository's root, this folder comes first on sys.path and would hide that tree:
# the package's path holds every flyover/ folder on sys.path, as a package split over folders does.
from pkgutil import extend_path  # noqa: E402

__path__ = extend_path(__path__, __name__)
