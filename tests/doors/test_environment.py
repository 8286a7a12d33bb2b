"""doors.environment: what a result records of the machine and its numerical libraries."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from doors.environment import SIMD_FLAGS, cpu_flags, environment


def test_cpu_flags_are_the_simd_flags_proc_cpuinfo_lists():
    flags = cpu_flags()
    assert set(flags) <= set(SIMD_FLAGS)
    try:
        listed = Path("/proc/cpuinfo").read_text()
    except OSError:
        return
    for flag in SIMD_FLAGS:
        assert (flag in flags) == (f" {flag} " in listed.replace("\n", " ") + " ")


def test_torch_is_described_only_once_imported():
    code = (
        "from doors.environment import environment; a = environment(); import torch; "
        "b = environment(); print('torch' in a, b['torch'] == torch.__version__, "
        "b['torch_threads'] == torch.get_num_threads())"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True", "True"]
    assert environment()["numpy_blas"]
