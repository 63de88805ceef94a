"""The flight path as the solvers use it: :class:`flyover.instances.paths.FlightPath`, its readers
and :func:`flatten`.

The type lives next to the instance model (a path is read and checked against an instance); the
solvers import it from here.
"""

from flyover.instances.paths import FlightPath, flatten, path_from_json, read_paths

__all__ = ["FlightPath", "flatten", "path_from_json", "read_paths"]
