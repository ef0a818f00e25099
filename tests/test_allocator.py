"""qdp.engine.allocator: an update reuses the memory the previous one freed instead of page-faulting it in again."""

import subprocess
import sys

import pytest

FAULTS = """
import resource, sys, torch
from qdp.config import make_config
from qdp.engine import allocator
from qdp.engine.update import TD3Learner
if sys.argv[1] == "off":
    allocator._done = False  # as if glibc's thresholds could not be raised: TD3Learner leaves them as they are
torch.set_num_threads(1)
E, B = 2, 256
learner = TD3Learner(make_config({"method": "td3", "seeds": (0, 1), "td3.compile": False,
                                  "td3.hidden_dtype": "float32"}), 17, 6, torch.device("cpu"))
batch = (torch.randn(E, B, 17), torch.rand(E, B, 6) * 2 - 1, torch.randn(E, B), torch.randn(E, B, 17),
         torch.zeros(E, B))
noise = torch.randn(E, B, 6)
for _ in range(30):
    learner.update(batch, noise)
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(20):
    learner.update(batch, noise)
print((resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before) / 20)
"""


def faults_per_update(mode: str) -> float:
    out = subprocess.run([sys.executable, "-c", FAULTS, mode], capture_output=True, text=True, timeout=300, check=True)
    return float(out.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc")
def test_an_update_page_faults_only_without_the_raised_thresholds():
    from qdp.engine.allocator import keep_freed_memory

    if not keep_freed_memory():
        pytest.skip("not glibc")
    kept, default = faults_per_update("on"), faults_per_update("off")
    # 2 seeds' activations (512 KiB each) come from mmap by default: hundreds of faults an update; kept, next to none
    assert kept < 5 and default > 50, (kept, default)
