"""The steadiness test that ends a warm-up.

The warm-up is cut into windows of ``window`` d of bottom-wall displacement. Over each window
the test averages the sidewall velocity profile (mean v_x of the grains touching a sidewall, in
slices ``slice_width`` thick, looked at 50 times per window) and the top wall's height.
The flow is called steady when, between two consecutive windows,

- the profile changes by at most ``velocity_tol`` V in every slice that both windows sampled at
  least ``min_samples`` times, and
- the mean top wall height changes by at most ``top_tol`` d.

So the test sees a drift faster than about velocity_tol V per window; a slower one passes. The
window must be long enough that the window-to-window noise of a slice mean sits well below the
tolerance (docs/studies.md, "Steadiness").
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class SteadinessTest:
    V: float
    z_max: float
    velocity_tol: float
    top_tol: float
    slice_width: float = 2.0
    min_samples: int = 20
    # running sums of the current window, and the previous window's means
    acc_v: np.ndarray = field(default=None, repr=False)
    acc_n: np.ndarray = field(default=None, repr=False)
    acc_top: float = 0.0
    acc_steps: int = 0
    prev_v: np.ndarray = field(default=None, repr=False)
    prev_n: np.ndarray = field(default=None, repr=False)
    prev_top: float = np.nan
    windows: int = 0
    last_velocity_change: float = np.nan
    last_top_change: float = np.nan

    def __post_init__(self):
        n = max(1, int(np.ceil(self.z_max / self.slice_width)))
        for name in ("acc_v", "acc_n", "prev_v", "prev_n"):
            if getattr(self, name) is None:
                setattr(self, name, np.zeros(n))
        self.prev_v = np.asarray(self.prev_v, float)

    def add_step(self, top_z: float) -> None:
        self.acc_top += top_z
        self.acc_steps += 1

    def add_sample(self, z: np.ndarray, vx: np.ndarray) -> None:
        """The sidewall grains' heights and v_x at one sample."""
        k = np.clip((np.asarray(z) / self.slice_width).astype(int), 0, len(self.acc_v) - 1)
        self.acc_v += np.bincount(k, weights=vx, minlength=len(self.acc_v))
        self.acc_n += np.bincount(k, minlength=len(self.acc_n))

    def end_window(self) -> bool:
        """Close the window: True when it and the previous one pass the test."""
        with np.errstate(invalid="ignore", divide="ignore"):
            mean_v = self.acc_v / self.acc_n
        top = self.acc_top / max(self.acc_steps, 1)
        steady = False
        if self.windows > 0:
            both = (self.acc_n >= self.min_samples) & (self.prev_n >= self.min_samples)
            change = np.abs(mean_v[both] - self.prev_v[both]) / abs(self.V)
            self.last_velocity_change = float(change.max()) if both.any() else np.nan
            self.last_top_change = float(abs(top - self.prev_top))
            steady = bool(both.any() and self.last_velocity_change <= self.velocity_tol
                          and self.last_top_change <= self.top_tol)
        self.prev_v, self.prev_n, self.prev_top = mean_v, self.acc_n.copy(), top
        self.acc_v = np.zeros_like(self.acc_v)
        self.acc_n = np.zeros_like(self.acc_n)
        self.acc_top, self.acc_steps = 0.0, 0
        self.windows += 1
        return steady

    # checkpoints store the test as flat arrays
    _SCALARS = ("acc_top", "acc_steps", "prev_top", "windows", "last_velocity_change", "last_top_change")
    _ARRAYS = ("acc_v", "acc_n", "prev_v", "prev_n")

    def to_arrays(self, prefix: str = "steady_") -> dict:
        out = {prefix + k: np.asarray(getattr(self, k)) for k in self._ARRAYS + self._SCALARS}
        return out

    def load_arrays(self, d, prefix: str = "steady_") -> None:
        for k in self._ARRAYS:
            setattr(self, k, np.array(d[prefix + k], float))
        for k in self._SCALARS:
            v = d[prefix + k]
            setattr(self, k, int(v) if k in ("acc_steps", "windows") else float(v))
