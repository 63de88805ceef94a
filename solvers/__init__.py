"""The solvers: the objectives of a path, the exact and approximate fronts, the evolutionary
algorithms with their operators, and the indicators that score a front."""
