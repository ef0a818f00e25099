"""What a running job shows and hears: the progress line (a tqdm bar on a terminal, a plain line every 30 s in a
log, which `qdp status` reads) and SIGTERM/SIGINT turned into a stop request (the loop checkpoints and stops)."""

from __future__ import annotations

import signal
import sys
import time
from contextlib import contextmanager


@contextmanager
def stop_requests(request_stop):
    """Within the block, SIGTERM and SIGINT call request_stop(signum, frame) instead of ending the process
    (the loop checkpoints and stops at the next step); the previous handlers come back afterwards."""
    handlers = {sig: signal.signal(sig, request_stop) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)


class Progress:
    """A tqdm bar on a terminal, otherwise a plain line every `every_s` seconds."""

    def __init__(self, total: int, start: int, label: str, every_s: float = 30.0):
        self.total, self.label, self.every_s = total, label, every_s
        self.bar = None
        self.last = time.monotonic()
        self.last_step = start
        if sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=start, desc=label, unit="step", dynamic_ncols=True)

    def update(self, step: int, info) -> None:
        """`info` is a callable giving the status text; it is called only when something is shown."""
        if self.bar is not None:
            if step % 200 == 0:
                self.bar.n = step
                self.bar.set_postfix_str(info(), refresh=True)
            return
        now = time.monotonic()
        if now - self.last >= self.every_s:
            rate = (step - self.last_step) / max(now - self.last, 1e-9)  # since the previous line
            print(f"[{self.label}] step {step}/{self.total} ({rate:.0f} steps/s) {info()}", file=sys.stderr,
                  flush=True)
            self.last, self.last_step = now, step

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
