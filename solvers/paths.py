"""The flight path as the solvers name it: ``Path`` is :class:`flyover.instances.paths.FlightPath`.

The type lives next to the instance model (a path is read and checked against an instance); this
module keeps the solvers' short name for it.
"""

from flyover.instances.paths import FlightPath, flatten, path_from_json, read_paths

Path = FlightPath

__all__ = ["FlightPath", "Path", "flatten", "path_from_json", "read_paths"]
