"""The study: params.yaml, the run cache, the plan and the stage entry points that dvc.yaml runs.

This layer sits above the four libraries (instances, solvers, tuning, reports) and is the only
one that knows there is a pipeline.
"""
