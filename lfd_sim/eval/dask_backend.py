"""Running the harness's trials on a Dask distributed cluster (optional extra: ``pip install 'lfd_sim[dask]'``).

The same :func:`lfd_sim.eval.trials.run_trial_spec` runs on every Dask worker, which caches the model
and policies in its own process. Workers read the demonstrations file by its path, so on a cluster
of several machines the output folder (or the ``--demos`` file) must be on a shared file system.
"""

from __future__ import annotations

from typing import Any, Iterator

from lfd_sim.core.errors import InputError
from lfd_sim.eval.trials import TrialSpec, run_trial_spec


def _client(workers: int, scheduler: str) -> tuple[Any, Any]:
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as exc:
        raise InputError(f"--scheduler {scheduler!r} needs Dask distributed, which is not installed "
                         f"(pip install 'lfd_sim[dask]'): {exc}") from exc
    if scheduler == "local":
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        return Client(cluster), cluster
    if not scheduler.startswith(("tcp://", "tls://", "inproc://", "ucx://")):
        raise InputError(f"--scheduler {scheduler!r}: expected 'local' or an address like tcp://host:8786")
    try:
        return Client(scheduler, timeout="20s"), None
    except OSError as exc:
        raise InputError(f"--scheduler {scheduler!r}: cannot connect to the Dask scheduler ({exc})") from exc


def execute_dask(specs: list[TrialSpec], workers: int, scheduler: str) -> Iterator[dict[str, Any]]:
    """Submit every spec with ``Client.submit`` (one task each, ``pure=False``); yield records as they finish."""
    from dask.distributed import as_completed

    client, cluster = _client(workers, scheduler)
    futures = []
    try:
        futures = [client.submit(run_trial_spec, s, pure=False, key=f"trial-{s.method}-{s.trial}-{id(s)}")
                   for s in specs]
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        for fut in futures:
            fut.cancel()
        client.close()
        if cluster is not None:
            cluster.close()
