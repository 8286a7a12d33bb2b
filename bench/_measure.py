"""How the harness measures: medians of repeated wall-clock timings, peak memory of a fresh
process, and a description of the machine.

Timings are wall-clock (``time.perf_counter``), because the 2-worker generator only gains in wall
time; each figure is the median of several repetitions, after one unmeasured warm-up call where
the first call pays for imports and caches. These machines are shared and noisy: compare
figures from one run, not across runs.

Memory peaks are the peak resident set size (``resource.getrusage(...).ru_maxrss``) of a fresh
``spawn`` process that runs only the measured work, so that nothing the harness did before
counts: ``RUSAGE_SELF`` for the process itself, ``RUSAGE_CHILDREN`` for the largest of the worker
processes it waited for. RSS includes the shared libraries (torch's among them); it is what
the operating system must provide, which is the question when sizing a machine.
"""

from __future__ import annotations

import datetime
import multiprocessing
import os
import queue as queue_module
import resource
import statistics
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from typing import Any

from bench.errors import FreshProcessError
from doors.environment import environment

LIBRARIES = (
    "numpy",
    "pin",
    "pybullet",
    "ruckig",
    "torch",
    "pyrender",
    "yourdfpy",
    "zarr",
    "scipy",
)
"""Distributions whose versions the report records."""


def median_seconds(function: Callable[[], Any], repeats: int, warmup: bool = True) -> float:
    """Median wall time [s] of ``repeats`` calls of ``function``, after an optional warm-up call."""
    if warmup:
        function()
    times = []
    for _ in range(max(1, repeats)):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


@dataclass(frozen=True)
class FreshRun:
    """The value a function returned in a fresh process, and that process's memory peaks."""

    value: Any
    peak_mib: float
    """Peak resident set size of the process [MiB]."""
    children_peak_mib: float
    """Largest peak RSS of the processes it started and waited for [MiB]; 0 if none."""


def _child(queue, function, args) -> None:
    try:
        value = function(*args)
    except BaseException as error:  # report anything to the parent instead of dying silently
        queue.put(("error", f"{type(error).__name__}: {error}", traceback.format_exc()))
        return
    kib = 1024.0 if sys.platform != "darwin" else 1024.0 * 1024.0  # ru_maxrss units
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / kib
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / kib
    queue.put(("ok", value, own, children))


def _receive(queue, process) -> tuple:
    """The child's message; an error if the child dies without one (killed, crashed)."""
    while True:
        try:
            return queue.get(timeout=1.0)
        except queue_module.Empty:
            if not process.is_alive():
                try:  # it may have sent its message just before exiting
                    return queue.get(timeout=1.0)
                except queue_module.Empty:
                    raise FreshProcessError(
                        f"the fresh process died without a result (exit code {process.exitcode})"
                    ) from None


def in_fresh_process(function: Callable[..., Any], *args: Any) -> FreshRun:
    """Run ``function(*args)`` (picklable, module-level) in a new ``spawn`` process."""
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    process = context.Process(target=_child, args=(queue, function, args))
    process.start()
    try:
        message = _receive(queue, process)
    finally:
        process.join()
    if message[0] == "error":
        raise FreshProcessError(f"{function.__name__} failed: {message[1]}\n{message[2]}")
    _, value, own, children = message
    return FreshRun(value, own, children)


def now() -> str:
    """The current time, UTC, to the minute."""
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def machine() -> dict[str, Any]:
    """The machine and software the figures were measured on."""
    versions = {}
    for name in LIBRARIES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return {
        "date": now(),
        "cpu_count": os.cpu_count(),
        **environment(),
        "libraries": versions,
    }
