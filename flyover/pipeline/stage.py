"""The entry point every pipeline stage runs under (``python -m flyover.pipeline.stages.NAME``)."""

from __future__ import annotations

import sys
import time

KEPT = "finished runs are kept"


def run_stage(name: str, work, argv=None, kept: str = KEPT) -> int:
    """Run one pipeline stage: read params.yaml (one-line error and exit 2 if it is bad), then
    ``work(params, argv)``, guarded as every command is; ``kept`` is what an interrupt leaves
    (said in its one line). Prints the stage's wall-clock time."""
    from flyover.core.guarded import guarded_run
    from flyover.pipeline.params import load

    argv = list(sys.argv[1:] if argv is None else argv)
    started = time.perf_counter()

    def stage():
        work(load("params.yaml"), argv)
        print(f"{name}: done in {time.perf_counter() - started:.1f} s")

    return guarded_run(name, stage, interrupted=f"interrupted; {kept}, rerun to continue")
