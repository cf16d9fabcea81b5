"""When a compression test has gone far enough.

A test stops at the first of: the stress fell after the peak below
``post_peak`` x f_c (the curve's descending branch is then on record), the
strain reached ``max_strain``, ``max_steps`` steps were taken, or ``max_wall``
seconds of wall-clock time passed (a bound for scripted runs).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..validation import check_range


@dataclass(frozen=True)
class StopCriteria:
    """``post_peak`` in (0, 1) (None: never on stress), ``max_strain`` > 0,
    ``max_steps`` and ``max_wall`` (s) optional; ``min_drop_samples`` samples must
    follow the peak before the stress criterion can fire (noise guard)."""

    post_peak: float | None = 0.5
    max_strain: float = 0.01
    max_steps: int | None = None
    max_wall: float | None = None
    min_drop_samples: int = 5

    def __post_init__(self):
        if self.post_peak is not None:
            check_range("post_peak", self.post_peak, 0.0, 1.0, low_inclusive=False,
                        high_inclusive=False)
        check_range("max_strain", self.max_strain, 0.0, 1.0, low_inclusive=False)
        if self.max_steps is not None:
            check_range("max_steps", self.max_steps, 1, None)
        if self.max_wall is not None:
            check_range("max_wall", self.max_wall, 0.0, None, low_inclusive=False)
        check_range("min_drop_samples", self.min_drop_samples, 1, None)

    def reason(self, strain: np.ndarray, stress: np.ndarray, steps: int,
               wall: float) -> str | None:
        """Why to stop now (a short phrase), or None to go on."""
        if strain.size and strain[-1] >= self.max_strain:
            return f"strain reached {self.max_strain:g}"
        if self.max_steps is not None and steps >= self.max_steps:
            return f"{self.max_steps} steps taken"
        if self.max_wall is not None and wall >= self.max_wall:
            return f"wall-clock limit {self.max_wall:g} s"
        if self.post_peak is not None and stress.size > self.min_drop_samples:
            kp = int(np.argmax(stress))
            fc = float(stress[kp])
            if (fc > 0 and stress.size - 1 - kp >= self.min_drop_samples
                    and np.all(stress[-self.min_drop_samples:] < self.post_peak * fc)):
                return f"stress fell below {self.post_peak:g} f_c after the peak"
        return None
