"""Exact solvers on the state graph (SPEC §4): weighted-sum Dijkstra, exact Pareto fronts by
label setting (BOA*, NAMOA*dr), (1+ε)-approximate fronts (apex-path pairs), supported points,
and the paper's MILP for tiny instances."""
