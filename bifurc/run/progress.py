"""Progress reports of long runs: a callback after each accepted point, and a tqdm bar on stderr."""
from __future__ import annotations

import sys
import time
from contextlib import contextmanager

__all__ = ["watch", "ProgressBar"]


@contextmanager
def watch(problem, progress, label):
    """While open, call ``progress(label, lam)`` after each point the engine accepts on ``problem``.

    The engine calls ``problem.update(point)`` after every accepted point; the
    instance's ``update`` is wrapped (what it returns is passed on, so the
    problem adapts exactly as before) and restored on exit, so the problem
    holds no reference to the callback afterwards (it stays picklable).
    """
    if progress is None:
        yield problem
        return
    inner = problem.update

    def update(point):
        progress(label, float(point.lam))
        return inner(point)

    problem.update = update
    try:
        yield problem
    finally:
        del problem.update


class ProgressBar:
    """A tqdm bar on stderr that appears only once a run has taken more than ``delay`` seconds.

    Call it as ``bar(label, value)`` (the callback of the run functions): the
    bar counts points and shows the current branch and parameter value.
    """

    def __init__(self, name: str, delay: float = 2.0, unit: str = "point", stream=None, enabled: bool = True,
                 total: int | None = None):
        self.name, self.delay, self.unit, self.enabled, self.total = name, float(delay), unit, bool(enabled), total
        self.stream = sys.stderr if stream is None else stream
        self.t0 = time.perf_counter()
        self.bar = None

    def __call__(self, label, value=None):
        if not self.enabled:
            return
        if self.bar is None:
            # tqdm (~30 ms to import) only once the bar is due: a fast run never needs it.
            self._count = getattr(self, "_count", 0) + 1
            if time.perf_counter() - self.t0 < self.delay:
                return
            from tqdm import tqdm
            self.bar = tqdm(desc=self.name, unit=self.unit, file=self.stream, delay=0, leave=False,
                            dynamic_ncols=True, mininterval=0.5, initial=self._count - 1, total=self.total)
        self.bar.update(1)
        if label != self.bar.desc:
            self.bar.set_description_str(str(label), refresh=False)
        if value is not None:
            self.bar.set_postfix_str(f"{self.name} = {value:.8g}", refresh=False)

    def advance(self, k: int, label=None):
        """Count ``k`` more units (e.g. crossings of a return map)."""
        for _ in range(int(k)):
            self(self.name if label is None else label)

    def update(self, n: int = 1):
        """tqdm's ``update``: count ``n`` more units (the staircase's samples)."""
        self.advance(n)

    def close(self):
        if self.bar is not None:
            if time.perf_counter() - self.t0 >= self.delay:
                self.bar.refresh()  # the last state, once, before the line is cleared
            self.bar.close()
            self.bar = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
