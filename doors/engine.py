"""Where units of work run: in this process, in a local process pool, or as Ray tasks.

The dataset generator maps its blocks and the experiment grid its runs through an engine, so
either can move to a cluster without a change to what it produces. An engine is a context
manager (entered once around all its maps; nested entries share one session) whose
:meth:`~Engine.map_unordered` yields ``(item, fn(item))`` as the items finish.

- ``local`` (:class:`LocalEngine`): one worker runs the items in this process, in order; more
  run in as many spawned processes (spawn, not fork: a worker creates its own GL context and
  torch is not fork-safe). An exception stops the map as it is.
- ``ray`` (:class:`RayEngine`): each item is a Ray task on the cluster at ``address``, or on a
  Ray instance started here with ``workers`` CPUs. A task that raises or whose worker dies is
  retried ``max_retries`` times; then :class:`~doors.errors.TaskFailed` names the item. Ray is
  an optional dependency (``pip install 'ssnp-doors[ray]'``). docs/distributed.md.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import multiprocessing
import os
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator
from typing import Any, TypeVar

from doors.cli import ArgumentParser
from doors.errors import EngineUnavailable, MissingExtra, TaskFailed, require

ENGINES = ("local", "ray")
RAY_EXTRA = "pip install 'ssnp-doors[ray]'"
MAX_RETRIES = 2
"""Retries of a Ray task that raised or lost its worker, before the map stops."""
FORWARDED_ENV = ("PYOPENGL_PLATFORM",)
"""Environment variables of this process that every Ray worker gets (rendering over EGL)."""

T = TypeVar("T")
R = TypeVar("R")


class Engine(ABC):
    """Maps a function over items; the subclasses say where."""

    in_process = False
    """Whether the items run in this process (progress bars of the work itself can show)."""
    workers = 1
    """How many items run at once."""

    def __init__(self) -> None:
        self._depth = 0

    def __enter__(self) -> Engine:
        if self._depth == 0:
            self._start()
        self._depth += 1
        return self

    def __exit__(self, *exc_info: object) -> None:
        self._depth -= 1
        if self._depth == 0:
            self._stop()

    @abstractmethod
    def _start(self) -> None:
        """Acquire the workers (a pool, a Ray session)."""

    @abstractmethod
    def _stop(self) -> None:
        """Release them, cancelling what is still pending."""

    @abstractmethod
    def map_unordered(
        self, fn: Callable[[T], R], items: Iterable[T], describe: Callable[[T], str] = str
    ) -> Iterator[tuple[T, R]]:
        """``(item, fn(item))`` for every item, as each finishes; ``describe`` names an item in
        errors. Leaving the loop early (an exception, Ctrl-C) cancels the items not started."""


class LocalEngine(Engine):
    """This process for one worker, else a pool of ``workers`` spawned processes, each set up
    by ``initializer(*initargs)``."""

    def __init__(self, workers: int = 1, initializer: Callable | None = None, initargs: tuple = ()):
        super().__init__()
        self.workers = workers
        self.in_process = workers == 1
        self._initializer, self._initargs = initializer, tuple(initargs)
        self._pool: concurrent.futures.ProcessPoolExecutor | None = None

    def _start(self) -> None:
        if not self.in_process:
            self._pool = concurrent.futures.ProcessPoolExecutor(
                self.workers,
                mp_context=multiprocessing.get_context("spawn"),
                initializer=self._initializer,
                initargs=self._initargs,
            )

    def _stop(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
            self._pool = None

    def map_unordered(
        self, fn: Callable[[T], R], items: Iterable[T], describe: Callable[[T], str] = str
    ) -> Iterator[tuple[T, R]]:
        if self._pool is None:
            for item in items:
                yield item, fn(item)
            return
        # Only unfinished futures are kept: a finished one may hold a large result.
        pending = {self._pool.submit(fn, item): item for item in items}
        try:
            while pending:
                done, _ = concurrent.futures.wait(
                    pending, return_when=concurrent.futures.FIRST_COMPLETED
                )
                for future in done:
                    yield pending.pop(future), future.result()
        finally:
            for future in pending:
                future.cancel()


def import_ray() -> Any:
    """The ``ray`` module; :class:`doors.errors.MissingExtra` naming the ``ray`` extra if it
    is not installed."""
    return require("ray", "ray")


def _apply(fn: Callable[[T], R], item: T) -> R:
    """What each Ray task runs."""
    return fn(item)


class RayEngine(Engine):
    """Each item a Ray task needing ``num_cpus`` CPUs and ``num_gpus`` GPUs.

    Entering connects to the cluster at ``address`` or, without one, starts a Ray instance here
    with ``workers`` CPUs (at most the machine's); a Ray session this process already holds is
    used as it is (and left running). Workers get :data:`FORWARDED_ENV` from this process.
    """

    def __init__(
        self,
        workers: int = 1,
        address: str | None = None,
        max_retries: int = MAX_RETRIES,
        num_cpus: float = 1,
        num_gpus: float = 0,
    ):
        super().__init__()
        self.ray = import_ray()
        self.workers, self.address, self.max_retries = workers, address, max_retries
        self.resources = {"num_cpus": num_cpus, "num_gpus": num_gpus}
        self._owned = False

    def _start(self) -> None:
        if self.ray.is_initialized():
            return
        env = {name: os.environ[name] for name in FORWARDED_ENV if name in os.environ}
        cpus = min(self.workers, os.cpu_count() or 1)
        local = {} if self.address else {"num_cpus": cpus, "include_dashboard": False}
        try:
            self.ray.init(
                address=self.address or "local",  # "local": never join a cluster by accident
                runtime_env={"env_vars": env},
                logging_level="WARNING",
                **local,
            )
        except ConnectionError as error:
            message = f"cannot reach the Ray cluster at {self.address}: {error}"
            raise EngineUnavailable(message) from error
        self._owned = True

    def _stop(self) -> None:
        if self._owned:
            self.ray.shutdown()
            self._owned = False

    def map_unordered(
        self, fn: Callable[[T], R], items: Iterable[T], describe: Callable[[T], str] = str
    ) -> Iterator[tuple[T, R]]:
        ray = self.ray
        self._check_resources()
        task = ray.remote(_apply).options(
            max_retries=self.max_retries, retry_exceptions=True, **self.resources
        )
        shared = ray.put(fn)  # sent to the object store once, not with every task
        pending = {task.remote(shared, item): item for item in items}
        try:
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1, timeout=1.0)
                for ref in done:
                    item = pending.pop(ref)
                    yield item, self._result(ref, describe(item))
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)

    def _check_resources(self) -> None:
        """:class:`EngineUnavailable` if no task could ever be scheduled (it would wait forever),
        say one GPU per task on a cluster without GPUs."""
        have = self.ray.cluster_resources()
        for option, name in (("num_cpus", "CPU"), ("num_gpus", "GPU")):
            need, there = self.resources[option], have.get(name, 0)
            if need > there:
                raise EngineUnavailable(
                    f"each task needs {need:g} {name}, the Ray cluster has {there:g}"
                )

    def _result(self, ref: Any, name: str) -> Any:
        try:
            return self.ray.get(ref)
        except self.ray.exceptions.RayError as error:
            cause = getattr(error, "cause", None) or error
            reason = " ".join(f"{type(cause).__name__}: {cause}".split()[:40])
            raise TaskFailed(
                f"{name} failed {self.max_retries + 1} times; the last time: {reason}"
            ) from error


def make_engine(
    kind: str,
    workers: int = 1,
    address: str | None = None,
    *,
    initializer: Callable | None = None,
    initargs: tuple = (),
    num_cpus: float = 1,
    num_gpus: float = 0,
) -> Engine:
    """The engine ``kind`` (one of :data:`ENGINES`) with ``workers`` workers: the local pool's
    ``initializer``, Ray's cluster ``address`` and per-task resources."""
    if kind == "ray":
        return RayEngine(workers, address, num_cpus=num_cpus, num_gpus=num_gpus)
    if kind != "local":
        raise ValueError(f"engine must be one of {ENGINES}, got {kind!r}")
    return LocalEngine(workers, initializer, initargs)


def add_arguments(parser: argparse.ArgumentParser, cap: str) -> None:
    """The ``--engine`` and ``--ray-address`` flags; ``cap`` names the flag that caps a local
    Ray instance's CPUs."""
    parser.add_argument(
        "--engine",
        choices=ENGINES,
        default="local",
        help=f"where the work runs: local processes, or Ray tasks ({RAY_EXTRA}; "
        "docs/distributed.md) (default: %(default)s)",
    )
    parser.add_argument(
        "--ray-address",
        metavar="ADDR",
        help="with --engine ray: the cluster to join (as `ray start --head` prints it); "
        f"default: a Ray instance started here with the CPUs {cap} allows",
    )


def check_arguments(parser: ArgumentParser, args: argparse.Namespace) -> None:
    """One-line error (exit status 2) for ``--ray-address`` without ``--engine ray``, or for
    ``--engine ray`` without Ray installed."""
    if args.ray_address and args.engine != "ray":
        parser.fail("--ray-address needs --engine ray")
    if args.engine == "ray":
        try:
            import_ray()
        except MissingExtra as error:
            parser.fail(f"--engine ray: {error}")
