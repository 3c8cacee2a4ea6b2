"""Running an experiment's independent jobs: in this process, in local worker processes, or on Ray.

Every job must seed itself from its own arguments, so where and in which order jobs run does not
change their results. Worker processes use one torch thread each (the job sets it).
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterator, Sequence
from typing import Any


def run_jobs(
    job: Callable[[Any], Any], arguments: Sequence[Any], workers: int = 1, ray_address: str | None = None
) -> Iterator[Any]:
    """Results of job(a) for every a, in completion order. `job` must be a module-level function.

    ray_address: None for local processes; "local" starts a Ray instance here; else a cluster address
    (Ray is the optional extra `pip install -e ".[cluster]"`).
    """
    if ray_address is not None:
        import ray

        ray.init(address=None if ray_address == "local" else ray_address, ignore_reinit_error=True)
        remote = ray.remote(num_cpus=1)(job)
        pending = [remote.remote(a) for a in arguments]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])
        return
    if workers <= 1:
        yield from map(job, arguments)
        return
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        yield from pool.imap_unordered(job, arguments)
