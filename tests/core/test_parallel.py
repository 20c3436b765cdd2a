"""The process helpers: parallel_map and the fork server behind the experiments' figures."""

from __future__ import annotations

import multiprocessing
import os

import pytest

from lfd_sim.core.parallel import ForkServer, parallel_map

_STATE: dict[str, int] = {}


def _prepare() -> None:
    _STATE["prepared_in"] = os.getpid()


def _where(tag: str) -> tuple[str, int, int, int | None]:
    """(tag, this process, its parent, the process the initializer ran in)."""
    return tag, os.getpid(), os.getppid(), _STATE.get("prepared_in")


def _fail(message: str) -> None:
    raise ValueError(message)


def _square(x: int) -> int:
    return x * x


def test_parallel_map_keeps_the_input_order_with_any_worker_count() -> None:
    assert parallel_map(_square, range(7), workers=2) == parallel_map(_square, range(7), workers=1) == [
        x * x for x in range(7)]


def test_fork_server_runs_each_job_in_a_fork_of_the_prepared_server() -> None:
    with ForkServer(initializer=_prepare) as server:
        for tag in "abc":
            server.submit(_where, tag)
        out = server.results()
    assert [o[0] for o in out] == ["a", "b", "c"]  # submission order
    pids, parents, prepared = {o[1] for o in out}, {o[2] for o in out}, {o[3] for o in out}
    assert len(pids) == 3 and os.getpid() not in pids  # one fresh process per job
    assert parents == prepared and len(parents) == 1  # all children of the one server, prepared once
    assert "prepared_in" not in _STATE  # ... and not here


def test_fork_server_raises_a_jobs_error_and_goes_on() -> None:
    with ForkServer() as server:
        server.submit(_square, 3)
        server.submit(_fail, "figure 2 broke")
        with pytest.raises(ValueError, match="figure 2 broke"):
            server.results()
        server.submit(_square, 4)  # the server still serves; earlier results do not leak into later calls
        assert server.results() == [16]


def test_fork_server_without_fork_runs_jobs_inline(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(multiprocessing, "get_all_start_methods", lambda: ["spawn"])
    server = ForkServer(initializer=_prepare)
    try:
        server.submit(_where, "x")
        assert "prepared_in" not in _STATE  # nothing ran yet
        (tag, pid, _, prepared), = server.results()
        assert tag == "x" and pid == prepared == os.getpid()
    finally:
        server.close()
        _STATE.clear()


def test_closing_the_fork_server_ends_its_process() -> None:
    server = ForkServer()
    process = server._process
    assert process is not None and process.is_alive()
    server.close()
    assert not process.is_alive()
    server.close()  # twice is harmless


def _refuse(message: str) -> None:
    raise ValueError(message)


class _BreaksOnUnpickling:
    def __reduce__(self) -> tuple:
        return _refuse, ("cannot be rebuilt",)


def test_a_job_that_cannot_be_unpickled_fails_alone() -> None:
    """Jobs are unpickled in their own process: a broken one fails that job, not the server."""
    with ForkServer() as server:
        server.submit(_square, _BreaksOnUnpickling())
        with pytest.raises(ValueError, match="cannot be rebuilt"):
            server.results()
        server.submit(_square, 5)
        assert server.results() == [25]


def _pid(_: int) -> int:
    return os.getpid()


def test_a_shared_pool_serves_every_call_in_its_block_with_the_same_workers() -> None:
    from lfd_sim.core.parallel import shared_pool

    with shared_pool(workers=2):
        first = set(parallel_map(_pid, range(6), workers=2))
        second = set(parallel_map(_pid, range(6), workers=2))
        with shared_pool():  # nested: the outer pool serves
            third = set(parallel_map(_pid, range(6), workers=2))
    used = first | second | third
    assert len(used) <= 2 and os.getpid() not in used  # the same two workers throughout
    assert set(parallel_map(_pid, range(6), workers=2)).isdisjoint(used)  # after the block: fresh workers


def _no_such_module() -> None:
    import lfd_sim_no_such_module  # noqa: F401


def test_a_failed_preparation_fails_each_job_with_its_error() -> None:
    with ForkServer(initializer=_no_such_module) as server:
        server.submit(_square, 2)
        with pytest.raises(ModuleNotFoundError, match="lfd_sim_no_such_module"):
            server.results()


def test_submitting_to_a_dead_server_says_so() -> None:
    server = ForkServer()
    server._process.kill()
    server._process.join()
    with pytest.raises(RuntimeError, match="fork server has died"):
        for _ in range(100):  # the first sends may still fill the pipe's buffer
            server.submit(_square, 2)
    server.close()


def _nested_pids(_: int) -> tuple[int, list[int]]:
    return os.getpid(), parallel_map(_pid, range(4), workers=2)


@pytest.mark.parametrize("start", ["fork", "spawn"])
def test_parallel_map_inside_a_worker_runs_inline(start: str) -> None:
    for worker, inner in parallel_map(_nested_pids, range(2), workers=2, start=start):
        assert set(inner) == {worker}  # the worker itself: no grandchildren on two cores
