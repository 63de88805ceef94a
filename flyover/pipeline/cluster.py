"""The study's Dask cluster: ``tuning.dask_scheduler`` names it for every stage that runs in parallel.

The tuning hands its trials to the scheduler through SMAC3; the reference and evaluation stages
hand it their uncached instances and runs (``map_unordered``). A worker computes and returns a
result; the stage's own process writes every file, so a worker needs the instance and front
files at the paths the stage gives it (absolute paths: a shared file system, or the same machine)
and the same flyover installed, and nothing else. Results do not depend on where they ran.
"""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path
from typing import overload

from flyover.core.errors import InputError


@contextmanager
def connected(address: str):
    """A client of the running scheduler at ``address`` with at least one worker; one-line
    InputError when there is none."""
    from distributed import Client

    try:
        client = Client(address, timeout="30s")
        client.wait_for_workers(1, timeout=120)
    except (OSError, TimeoutError, ValueError) as error:
        raise InputError(f"cannot use the Dask scheduler {address}: {error}") from None
    try:
        yield client
    finally:
        client.close()


def map_unordered(function, items: list, address: str):
    """Yield ``(index, function(items[index]))`` as the cluster finishes them (each item once)."""
    from distributed import as_completed

    if not items:
        return
    with connected(address) as client:
        futures = client.map(function, items, pure=False)
        position = {future.key: index for index, future in enumerate(futures)}
        for future in as_completed(futures):
            yield position[future.key], future.result()


@overload
def absolute(path: str) -> str: ...
@overload
def absolute(path: None) -> None: ...
def absolute(path):
    return None if path is None else str(Path(path).resolve())
