"""The stage entry points of dvc.yaml, one module per stage: ``python -m flyover.pipeline.stages.NAME``."""

from flyover.core.guarded import guard_a_stage_process

# a stage: Ctrl-C while its modules are imported is one line; a stage's worker ends with the stage
guard_a_stage_process()
