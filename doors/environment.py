"""The machine and the numerical libraries a result was computed with.

A training run is deterministic on one machine and environment, but another CPU or another
build of torch or of numpy's BLAS may order floating-point sums differently, which moves a
result by about as much as a seed does. So every run records :func:`environment` (in its
``summary.json``), and benchmarks record it beside their figures.
"""

from __future__ import annotations

import os
import platform
import sys
from typing import Any

SIMD_FLAGS = ("sse4_2", "avx", "avx2", "fma", "f16c", "avx512f", "avx512_bf16", "avx512_vnni",
              "amx_bf16", "amx_tile")  # fmt: skip
"""The CPU flags that decide which kernels torch and the BLAS pick."""


def cpu_model() -> str:
    """The CPU's model name (Linux ``/proc/cpuinfo``), else what ``platform`` knows."""
    return _cpuinfo("model name") or platform.processor() or platform.machine() or "unknown"


def cpu_flags() -> list[str]:
    """Which of :data:`SIMD_FLAGS` the CPU has (Linux ``/proc/cpuinfo``; empty elsewhere)."""
    flags = set((_cpuinfo("flags") or "").split())
    return [flag for flag in SIMD_FLAGS if flag in flags]


def _cpuinfo(field: str) -> str | None:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            for line in info:
                if line.startswith(field):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


def usable_cpus() -> int:
    """CPUs this process may run on (its affinity), which is what a worker pool can use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def environment() -> dict[str, Any]:
    """The CPU (model, SIMD flags, usable CPUs), Python, numpy (version, BLAS) and, if this
    process has imported it, torch (version, build, the CPU kernels it dispatches to, threads)."""
    import numpy as np

    blas = np.show_config(mode="dicts").get("Build Dependencies", {}).get("blas", {})
    record: dict[str, Any] = {
        "cpu": cpu_model(),
        "cpu_flags": cpu_flags(),
        "usable_cpus": usable_cpus(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numpy_blas": f"{blas.get('name', 'unknown')} {blas.get('version', '')}".strip(),
    }
    torch = sys.modules.get("torch")
    if torch is not None:
        record.update(
            torch=torch.__version__,
            torch_git=torch.version.git_version,
            torch_cpu_capability=torch.backends.cpu.get_cpu_capability(),
            torch_threads=torch.get_num_threads(),
        )
    return record
