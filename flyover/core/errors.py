"""The one error type that the command line turns into a one-line message and exit status 2."""

import os


class InputError(Exception):
    """Bad input: a file, a field or an argument that breaks the model. ``str(error)`` is the
    one line shown to the user; ``where`` (a file name) is prefixed when known."""

    def __init__(self, problem: str, where: str | os.PathLike | None = None):
        self.problem, self.where = problem, where
        super().__init__(f"{where}: {problem}" if where else problem)

    def at(self, where) -> "InputError":
        """The same problem, located in a file."""
        return InputError(self.problem, str(where)) if self.where is None else self
