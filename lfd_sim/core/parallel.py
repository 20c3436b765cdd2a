"""Independent jobs on a few cores or a cluster: a tiny process pool (demonstrations, figures), spawned
interpreters (the harness's trials, the data-efficiency study's groups) and Dask, behind one
:func:`run_as_completed`.

:func:`parallel_map` gives its results back in input order, so what is computed does not depend on the
worker count; the others yield each result as it finishes, and their callers key the results.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import pickle
import signal
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, Callable, Iterable, Iterator, TypeVar

from lfd_sim.core.errors import InputError

T = TypeVar("T")
R = TypeVar("R")


_IN_WORKER = False  # this process is a worker lfd_sim started (set by die_with_parent)


def die_with_parent(then: Callable[[], None] | None = None) -> None:
    """Worker initializer: ask Linux to SIGKILL this worker when its parent dies (a killed run leaves
    no orphans behind), then run ``then``. Also marks the process as a worker, so that its own
    :func:`parallel_map` calls run inline instead of forking workers of their own."""
    global _IN_WORKER
    _IN_WORKER = True
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass
    if then is not None:
        then()


def default_workers() -> int:
    return max(1, min(2, os.cpu_count() or 1))


def parallel_map(fn: Callable[[T], R], items: Iterable[T], workers: int | None = None,
                 progress: Callable[[int, int], None] | None = None, start: str = "fork") -> list[R]:
    """``[fn(x) for x in items]``, in ``workers`` processes when that can help.

    Forking (the default ``start``) keeps start-up to milliseconds; it is used only on Linux and only
    for pure computations that hold no OpenGL context; ``start="spawn"`` gives fresh interpreters.
    With one worker or one item it runs inline, and so it does inside a worker (of lfd_sim's pools,
    or a daemonic one), so that nested calls do not multiply the processes on a few cores.
    """
    items = list(items)
    workers = default_workers() if workers is None else workers
    if _IN_WORKER or multiprocessing.current_process().daemon:
        workers = 1
    out: list[R] = []
    shared = _SHARED.get(os.getpid()) if start == "fork" else None
    own = None
    if workers <= 1 or len(items) <= 1 or start not in multiprocessing.get_all_start_methods():
        results: Iterable[R] = map(fn, items)
    elif shared is not None:
        if shared.pool is None:
            shared.pool = _pool(shared.workers, start)
        results = shared.pool.map(fn, items)
    else:
        own = _pool(min(workers, len(items)), start)
        results = own.map(fn, items)
    try:
        for r in results:
            out.append(r)
            if progress:
                progress(len(out), len(items))
    finally:
        if own is not None:
            own.shutdown(cancel_futures=True)
    return out


def _pool(workers: int, start: str) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context(start),
                               initializer=die_with_parent)


class _Shared:
    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.pool: ProcessPoolExecutor | None = None


_SHARED: dict[int, _Shared] = {}  # process id -> the pool of its open shared_pool() block


@contextlib.contextmanager
def shared_pool(workers: int | None = None) -> Iterator[None]:
    """Within the block, this process's :func:`parallel_map` calls share one pool of forked workers.

    An experiment calls parallel_map three times (demonstrations, DTW pairs, GP columns); each would
    fork and join its own workers. The shared pool forks them at the first call that needs them and
    joins them when the block ends. Jobs carry their own inputs, so the results are the same; only
    what the process changed in its own memory after the fork is not seen by the workers.
    """
    pid = os.getpid()
    if pid in _SHARED:  # nested: the outer block's pool serves
        yield
        return
    _SHARED[pid] = shared = _Shared(default_workers() if workers is None else workers)
    try:
        yield
    finally:
        del _SHARED[pid]
        if shared.pool is not None:
            shared.pool.shutdown(cancel_futures=True)


def call(job: tuple[Callable[..., Any], tuple, dict]) -> Any:
    """Run one (function, args, kwargs) job: for parallel_map over heterogeneous calls."""
    fn, args, kwargs = job
    return fn(*args, **kwargs)


class ForkServer:
    """A process forked now that prepares itself while the caller works on, then forks one child per job.

    ``initializer`` (say, importing matplotlib) runs once, in the server, at low priority (``nice``);
    every job then starts in a fresh fork of the prepared server, so jobs submitted together run
    side by side and none pays for the preparation again. Results come back in submission order
    from :meth:`results`; a job's exception is raised there. Where forking is unavailable the jobs
    run inline when their results are asked for. Use as a context manager, or call :meth:`close`.
    """

    def __init__(self, initializer: Callable[[], None] | None = None, nice: int = 10) -> None:
        self._jobs: list[tuple[Callable[..., Any], tuple]] = []
        self._conn = None
        self._process = None
        if "fork" not in multiprocessing.get_all_start_methods():
            self._initializer = initializer
            return
        ctx = multiprocessing.get_context("fork")
        self._conn, child = ctx.Pipe()
        self._process = ctx.Process(target=_serve, args=(child, initializer, nice), daemon=True)
        self._process.start()
        child.close()

    def submit(self, fn: Callable[..., Any], *args: Any) -> None:
        """Start ``fn(*args)`` in a child of the server now (inline: later, in :meth:`results`)."""
        if self._conn is None:
            self._jobs.append((fn, args))
            return
        # pickled here and unpickled in the job's own process: the server itself never imports for a job
        payload = pickle.dumps((fn, args), protocol=pickle.HIGHEST_PROTOCOL)
        try:
            self._conn.send((len(self._jobs), payload))
        except OSError as exc:  # BrokenPipeError: the server is gone
            raise RuntimeError(f"the fork server has died (exit code {self._process.exitcode}); "
                               "its jobs cannot run") from exc
        self._jobs.append((fn, ()))

    def results(self) -> list[Any]:
        """Wait for every job submitted so far; their results in submission order."""
        jobs, self._jobs = self._jobs, []
        if self._conn is None:
            if jobs and self._initializer is not None:
                self._initializer()
                self._initializer = None
            return [fn(*args) for fn, args in jobs]
        out: dict[int, Any] = {}
        error: BaseException | None = None
        while len(out) < len(jobs):
            try:
                job, ok, value = self._conn.recv()
            except EOFError:
                raise RuntimeError("the fork server died before its jobs finished") from None
            out[job] = value
            if not ok and error is None:
                error = value
        if error is not None:
            raise error
        return [out[i] for i in range(len(jobs))]

    def close(self) -> None:
        """Stop the server; jobs still running are killed with it."""
        if self._process is None:
            return
        try:
            self._conn.send(None)
        except (BrokenPipeError, OSError):
            pass
        self._conn.close()
        self._process.join(timeout=5.0)
        if self._process.is_alive():
            self._process.kill()
            self._process.join()
        self._process = None

    def __enter__(self) -> ForkServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _serve(conn: Any, initializer: Callable[[], None] | None, nice: int) -> None:
    """The server's loop: fork a child per job; pass each child's (job, ok, value) back in turn."""
    from multiprocessing.connection import wait

    die_with_parent()
    os.nice(nice)
    failed: BaseException | None = None  # a failed preparation fails every job, with its own error
    if initializer is not None:
        try:
            initializer()
        except Exception as exc:  # noqa: BLE001  (say, matplotlib missing: reported through the jobs)
            failed = exc
    running: dict[Any, tuple[int, int]] = {}  # reader -> (job, child pid)
    accepting = True
    while accepting or running:
        for ready in wait(([conn] if accepting else []) + list(running)):
            if ready is conn:
                try:
                    msg = conn.recv()
                except EOFError:
                    msg = None
                if msg is None:
                    accepting = False
                    continue
                job, payload = msg
                if failed is not None:
                    conn.send((job, False, failed))
                    continue
                reader, writer = multiprocessing.Pipe(duplex=False)
                pid = os.fork()
                if pid == 0:  # the job's process: run, report, leave without the server's clean-up
                    code = 0
                    try:
                        reader.close()
                        die_with_parent()
                        try:
                            fn, args = pickle.loads(payload)
                            reply = (job, True, fn(*args))
                        except BaseException as exc:  # noqa: BLE001  (handed to the caller, raised there)
                            reply = (job, False, exc)
                        try:
                            writer.send(reply)
                        except Exception:  # noqa: BLE001  (an unpicklable result or exception)
                            writer.send((job, False, RuntimeError(f"job {job}: {reply[2]!r}")))
                    except BaseException:  # noqa: BLE001
                        code = 1
                    finally:
                        os._exit(code)
                writer.close()
                running[reader] = (job, pid)
            else:
                job, pid = running.pop(ready)
                try:
                    reply = ready.recv()
                except EOFError:
                    reply = (job, False, RuntimeError(f"job {job}: its process {pid} died without a result"))
                ready.close()
                os.waitpid(pid, 0)
                try:
                    conn.send(reply)
                except (BrokenPipeError, OSError):
                    accepting, running = False, {}  # the caller is gone
    conn.close()


def as_completed_in_spawned(fn: Callable[[T], R], items: list[T], workers: int,
                            then: Callable[[], None] | None = None) -> Iterator[R]:
    """``fn(item)`` for each of ``items`` in ``workers`` spawned interpreters (fresh processes, each loading
    what it needs once; :func:`die_with_parent`, then ``then``, in each), yielded in completion order.
    Leaving the generator early (an interrupt) cancels what has not started. The harness's trials and
    the data-efficiency study's groups run here; :func:`parallel_map` is the forked, in-order map."""
    pool = ProcessPoolExecutor(max_workers=min(workers, len(items)), mp_context=multiprocessing.get_context("spawn"),
                               initializer=die_with_parent, initargs=(then,))
    try:
        for fut in as_completed([pool.submit(fn, item) for item in items]):
            yield fut.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _dask_client(workers: int, scheduler: str) -> tuple[Any, Any]:
    """A Dask client (and the LocalCluster it owns, or None) for ``scheduler``: "local" or an address."""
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


def as_completed_on_dask(fn: Callable[[T], R], items: list[T], workers: int, scheduler: str) -> Iterator[R]:
    """``fn(item)`` for each of ``items`` on a Dask cluster (optional extra ``pip install 'lfd_sim[dask]'``):
    ``scheduler`` "local" (a LocalCluster of ``workers`` processes, one thread each) or a scheduler's
    address; one ``Client.submit`` each (``pure=False``), yielded in completion order. Every worker
    loads what ``fn`` needs in its own process; on a cluster of several machines the files the items
    name must be on a shared file system."""
    from dask.distributed import as_completed as dask_completed

    client, cluster = _dask_client(workers, scheduler)
    futures = []
    try:
        futures = [client.submit(fn, item, pure=False, key=f"{fn.__name__}-{i}-{id(item)}") for i, item in enumerate(items)]
        for fut in dask_completed(futures):
            yield fut.result()
    finally:
        for fut in futures:
            fut.cancel()
        client.close()
        if cluster is not None:
            cluster.close()


def run_as_completed(fn: Callable[[T], R], items: list[T], workers: int = 1, scheduler: str | None = None,
                     then: Callable[[], None] | None = None) -> Iterator[R]:
    """The one executor of many independent jobs: ``fn(item)`` for each of ``items``, yielded as each
    finishes. ``workers`` 1 without a ``scheduler`` runs them in this process, in order; more, in that
    many spawned interpreters (:func:`as_completed_in_spawned`, ``then`` run in each); a ``scheduler``
    ("local" or an address), on Dask (:func:`as_completed_on_dask`). Leaving the generator early (an
    interrupt) cancels what has not started."""
    if not items:
        return
    if scheduler is not None:
        yield from as_completed_on_dask(fn, items, workers, scheduler)
    elif workers == 1:
        for item in items:
            yield fn(item)
    else:
        yield from as_completed_in_spawned(fn, items, workers, then)
