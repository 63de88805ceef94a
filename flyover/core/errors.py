"""The one error type that the command line turns into a one-line message and exit status 2."""

import os
import re

# numpy 2 writes a scalar's repr as np.float64(4.43): a message shows the plain number
_NUMPY_SCALAR = re.compile(r"\bnp\.(?:float|int|uint|bool)(?:\d+|_)\((.*?)\)")


class InputError(Exception):
    """Bad input: a file, a field or an argument that breaks the model. ``str(error)`` is the
    one line shown to the user; ``where`` (a file name) is prefixed when known; numbers are
    plain (no numpy repr)."""

    def __init__(self, problem: str, where: str | os.PathLike | None = None):
        problem = _NUMPY_SCALAR.sub(r"\1", str(problem))
        self.problem, self.where = problem, where
        super().__init__(f"{where}: {problem}" if where else problem)

    def at(self, where) -> "InputError":
        """The same problem, located in a file."""
        return InputError(self.problem, str(where)) if self.where is None else self
