"""qdp.engine.allocator: an update reuses the memory the previous one freed instead of page-faulting it in again
(measured by scripts/lab/page_faults.py, the script docs/performance.md quotes)."""

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parent.parent / "scripts" / "lab" / "page_faults.py"


def faults_per_update(*flags: str) -> float:
    out = subprocess.run([sys.executable, str(SCRIPT), "--seeds", "2", "--eager", "--threads", "1", "--updates", "20",
                          *flags], capture_output=True, text=True, timeout=300, check=True)
    return float(out.stdout.split(": ", 1)[1].split()[0])


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc")
def test_an_update_page_faults_only_without_the_raised_thresholds():
    from qdp.engine.allocator import keep_freed_memory

    if not keep_freed_memory():
        pytest.skip("not glibc")
    kept, default = faults_per_update(), faults_per_update("--off")
    # 2 seeds' activations (512 KiB each) come from mmap by default: hundreds of faults an update; kept, a few (a
    # machine's own rare faults: 0 here, 6.5 on CI's machine against its 1283 by default), under a twentieth of them
    assert default > 50 and kept < default / 20, (kept, default)
