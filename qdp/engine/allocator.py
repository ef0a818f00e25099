"""Keep freed memory in the process: glibc's malloc hands large freed blocks back to the kernel, and each update then
pays for them again in page faults.

An update allocates and frees the same activation and gradient buffers every call (at E=8, 16 critic groups x 256 x
256 floats: 4 MiB each). glibc serves blocks above its mmap threshold with mmap and returns them with munmap, and trims
the top of its heap once more than its trim threshold is free, so the next update touches fresh pages: ~1000 minor page
faults per update at E=8 (a tenth of the compiled update's time; docs/performance.md). Raising both thresholds keeps
those blocks in the heap for the next update. Process-wide, and it changes no number: where memory comes from, not what
is computed. Without glibc (musl, macOS, Windows) it does nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
"""mallopt's parameter numbers (glibc's malloc.h)."""

MMAP_THRESHOLD = 32 << 20
"""Blocks above this still come from mmap (the replay buffers); glibc's largest allowed value on 64-bit."""

TRIM_THRESHOLD = 1 << 30
"""Free memory at the heap's top kept for reuse before glibc returns it to the kernel."""

_done: bool | None = None


def keep_freed_memory() -> bool:
    """Raise glibc's mmap and trim thresholds, once per process; True if they are raised (now or before)."""
    global _done
    if _done is None:
        _done = False
        if sys.platform.startswith("linux"):
            try:
                libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
                mallopt = getattr(libc, "mallopt", None)
                if mallopt is not None:
                    _done = bool(mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and bool(
                        mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD))
            except OSError:
                pass
    return _done
