"""The ground floor: what every layer may import and which imports nothing else of the project.

``errors`` (InputError, the one-line failure), ``io`` (the one atomic writer), ``paramsfile`` (the
one params.yaml reader) and ``guarded`` (the one guarded run of a command or stage).
"""
