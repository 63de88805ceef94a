"""The stage entry points of dvc.yaml, one module per stage: ``python -m flyover.pipeline.stages.NAME``."""
