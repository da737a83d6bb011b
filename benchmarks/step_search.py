"""The largest time step that meets a target error, shared by the time-step benchmarks.

``benchmarks/timestep_study.py`` (chains) and ``benchmarks/packing_timestep.py`` (packings)
both ask for the largest step whose measured error is at or below a target; they differ only in
how an error is measured, which they pass in as a function of the step.
"""

from __future__ import annotations

import math
from collections.abc import Callable


def largest_passing(error: Callable[[float], float], target: float, start: float,
                    rel: float = 0.05) -> float:
    """Largest dt with ``error(dt) <= target``, by bracketing up from ``start`` and bisecting.

    The errors are not monotonic in dt (they scatter by ~2x between neighbours): the bracket is
    the first failing step of a sqrt(2) ladder up from the first passing step (halving
    ``start`` until one passes), and the bisection (geometric, to ``rel``) keeps the passing
    end. So "largest" is the largest passing step found below the first failing one.

    Parameters
    ----------
    error : callable
        The measured error at a time step (s -> relative error; inf for a failed run).
    target : float
        The error to meet, > 0.
    start : float
        The first step tried (s), > 0: e.g. the rule's.
    rel : float
        Relative width of the final bracket, > 0.

    Returns
    -------
    float
        The step (s).
    """
    if not target > 0:
        raise ValueError(f"target must be > 0, got {target}")
    if not start > 0:
        raise ValueError(f"start must be > 0, got {start}")
    if not rel > 0:
        raise ValueError(f"rel must be > 0, got {rel}")
    lo = start
    while error(lo) > target:          # the first step fails: go down
        lo /= 2.0
        if lo < start * 1e-6:
            raise RuntimeError(f"no step down to {lo:.3g} s meets {target:g}")
    hi = lo * math.sqrt(2.0)
    while error(hi) <= target:
        lo, hi = hi, hi * math.sqrt(2.0)
    while hi / lo > 1.0 + rel:
        mid = math.sqrt(lo * hi)
        if error(mid) <= target:
            lo = mid
        else:
            hi = mid
    return lo
