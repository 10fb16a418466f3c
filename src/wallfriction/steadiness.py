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

That tolerance is in units of V, so a creeping region at 1 % of V can change by tens of per
cent of its own speed and pass (docs/paper/README.md: the figure-3 band still widened in its
production). With ``trend_windows`` > 0 the test also asks that over the last trend_windows
windows, cut into ``blocks_per_window`` blocks each, no slice's profile has a trend (a straight
line through its block means) beyond its noise (trend_flags: 5 % false alarms over the slices)
and beyond ``relevant_drift`` of its own mean speed and ``RELEVANT_DRIFT_V`` V. The
production's profiles carry the same test over the production window
(reduce/profiles.trend_attrs).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# a trend counts against the warm-up only beyond both a share of the slice's own mean speed
# (SteadinessTest.relevant_drift, the case's steady_relevant_drift; this default, 10 %, is 0.04
# decades on the figures' log axes) and 1e-3 V (a thirtieth of the window test's 0.03 V): the
# bed at rest under the top wall (1e-4 V) creeps on as it compacts, and would otherwise hold
# every warm-up to its cap (in the figure-3 mu_pw = 0.3 production it went from 1e-4 to 6e-4 V)
RELEVANT_DRIFT = 0.1
RELEVANT_DRIFT_V = 1e-3
# the trend tests' false-alarm rate over all slices of a window (trend_flags)
TREND_ALARM = 0.05
# SteadinessTest.window_log's columns, as the output's warmup_window_<name> attributes
WINDOW_LOG_COLUMNS = ("velocity_change", "top_change", "trend_flagged", "trend_relative")
# SteadinessTest.window_profiles' rows per window: the sidewall grains' mean v_x and mean v_x^2
# per slice, and the grains counted in it over the window's looks (the output's
# warmup_profile_<name>)
WINDOW_PROFILE_ROWS = ("vx", "vx2", "looks")


def trend_rule(windows: int, relevant_drift: float = RELEVANT_DRIFT) -> str:
    """The warm-up's trend test in words, from the constants above (the run's warmup_test)."""
    return (f"no slice's v_x trend over the last {windows} windows beyond its noise "
            f"({100 * TREND_ALARM:g} % false alarms), {100 * relevant_drift:g} % of its speed "
            f"and {RELEVANT_DRIFT_V:g} V")


def line_trend(values: np.ndarray, t: np.ndarray, span: float) -> tuple[np.ndarray, np.ndarray]:
    """Per column of ``values`` ((n_points, n_slices), NaN where missing), the change over
    ``span`` of a least-squares line through (t, values), and its standard error from the
    residuals (n - 2 degrees of freedom); NaN where fewer than 3 points have a value."""
    trend = np.full(values.shape[1], np.nan)
    err = np.full(values.shape[1], np.nan)
    for k in range(values.shape[1]):
        ok = np.isfinite(values[:, k])
        if ok.sum() < 3:
            continue
        tk, yk = t[ok], values[ok, k]
        tc = tk - tk.mean()
        slope = (tc @ (yk - yk.mean())) / (tc @ tc)
        resid = yk - yk.mean() - slope * tc
        trend[k] = slope * span
        err[k] = np.sqrt(resid @ resid / (ok.sum() - 2) / (tc @ tc)) * span
    return trend, err


def trend_flags(trend: np.ndarray, err: np.ndarray, tested: np.ndarray, n_blocks: int,
                alarm: float = TREND_ALARM) -> tuple[float, np.ndarray]:
    """(threshold, flagged slices): a tested slice is flagged when |trend| exceeds threshold
    times its error, the threshold being the two-sided Student-t quantile (n_blocks - 2 degrees
    of freedom) at ``alarm`` divided by the number of slices tested (Bonferroni). So a window
    whose block means scatter independently about a constant raises a flag with probability at
    most ``alarm``; block means correlated over more than one block make flags likelier."""
    from scipy.stats import t as student_t

    n = int(tested.sum())
    if n == 0 or n_blocks < 4:
        return float("nan"), np.zeros(len(trend), bool)
    threshold = float(student_t.ppf(1.0 - alarm / (2.0 * n), n_blocks - 2))
    return threshold, tested & (np.abs(trend) > threshold * np.where(tested, err, np.inf))


@dataclass
class SteadinessTest:
    V: float
    z_max: float
    velocity_tol: float
    top_tol: float
    slice_width: float = 2.0
    min_samples: int = 20
    trend_windows: int = 0  # 0: no trend test
    window_steps: int = 0  # steps per window (the trend test's blocks are cut by step)
    blocks_per_window: int = 5
    relevant_drift: float = RELEVANT_DRIFT  # a trend counts beyond this share of the slice's speed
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
    # the trend test: the current window's block sums, and the last trend_windows windows'
    # (oldest first); the last test's flagged slices and their largest relative drift
    blk_v: np.ndarray = field(default=None, repr=False)
    blk_n: np.ndarray = field(default=None, repr=False)
    hist_v: np.ndarray = field(default=None, repr=False)
    hist_n: np.ndarray = field(default=None, repr=False)
    last_trend_flagged: int = -1
    last_trend_relative: float = np.nan
    last_trend_z: np.ndarray = field(default=None, repr=False)  # the flagged slices' centres (log)
    # one row per window closed: profile change (V), top wall change (d), slices the trend test
    # flagged (-1: off, or not enough windows yet) and their largest relative trend, so the
    # output keeps the whole approach to steadiness (a resumed job's log starts afresh)
    window_log: np.ndarray = field(default=None, repr=False)
    # and each closed window's sidewall profile ((windows, WINDOW_PROFILE_ROWS, slices); NaN
    # where not recorded), so the approach to steady state can be seen after the run
    # (studies/walls.py); acc_v2 sums v_x^2 over the current window
    window_profiles: np.ndarray = field(default=None, repr=False)
    acc_v2: np.ndarray = field(default=None, repr=False)

    def __post_init__(self):
        n = max(1, int(np.ceil(self.z_max / self.slice_width)))
        for name in ("acc_v", "acc_n", "prev_v", "prev_n", "acc_v2"):
            if getattr(self, name) is None:
                setattr(self, name, np.zeros(n))
        self.prev_v = np.asarray(self.prev_v, float)
        if self.trend_windows > 0 and self.window_steps < self.blocks_per_window:
            raise ValueError(f"the trend test needs at least {self.blocks_per_window} steps per window")
        if self.window_log is None:
            self.window_log = np.zeros((0, len(WINDOW_LOG_COLUMNS)))
        if self.window_profiles is None:
            self.window_profiles = np.zeros((0, len(WINDOW_PROFILE_ROWS), n))
        b = self.blocks_per_window
        for name, rows in (("blk_v", b), ("blk_n", b), ("hist_v", b * self.trend_windows),
                           ("hist_n", b * self.trend_windows)):
            if getattr(self, name) is None:
                setattr(self, name, np.zeros((rows, n)))

    def add_step(self, top_z: float) -> None:
        self.acc_top += top_z
        self.acc_steps += 1

    def add_sample(self, z: np.ndarray, vx: np.ndarray) -> None:
        """The sidewall grains' heights and v_x at one sample."""
        k = np.clip((np.asarray(z) / self.slice_width).astype(int), 0, len(self.acc_v) - 1)
        v = np.bincount(k, weights=vx, minlength=len(self.acc_v))
        c = np.bincount(k, minlength=len(self.acc_n))
        self.acc_v += v
        self.acc_v2 += np.bincount(k, weights=np.square(vx), minlength=len(self.acc_v))
        self.acc_n += c
        if self.trend_windows > 0:  # the block of the window this step falls in
            b = min(self.blocks_per_window - 1,
                    max(self.acc_steps - 1, 0) * self.blocks_per_window // self.window_steps)
            self.blk_v[b] += v
            self.blk_n[b] += c

    def _trend_holds(self) -> bool:
        """The trend test over the last trend_windows windows (True when off)."""
        if self.trend_windows <= 0:
            return True
        b = self.blocks_per_window
        self.hist_v = np.concatenate([self.hist_v[b:], self.blk_v])
        self.hist_n = np.concatenate([self.hist_n[b:], self.blk_n])
        self.blk_v, self.blk_n = np.zeros_like(self.blk_v), np.zeros_like(self.blk_n)
        if self.windows + 1 < self.trend_windows:  # not yet enough windows
            return False
        flagged, relative = self.trend_verdict()
        self.last_trend_z = (np.flatnonzero(flagged) + 0.5) * self.slice_width
        self.last_trend_flagged = int(flagged.sum())
        self.last_trend_relative = float(relative[flagged].max()) if flagged.any() else 0.0
        return not flagged.any()

    def trend_verdict(self) -> tuple[np.ndarray, np.ndarray]:
        """The trend test on the history as it stands (the last trend_windows closed windows):
        the flagged slices, and every slice's |trend| over them relative to its mean speed. So a
        checkpoint's test can be redone with another ``relevant_drift``."""
        means = self._block_means()
        n_blocks = len(means)
        trend, err = line_trend(means, np.arange(n_blocks, dtype=float), float(n_blocks))
        with np.errstate(invalid="ignore", divide="ignore"):
            speed = np.abs(self.hist_v.sum(0) / self.hist_n.sum(0))
            relative = np.abs(trend) / speed
        tested = np.isfinite(means).all(0) & (err > 0)
        _, flagged = trend_flags(trend, err, tested, n_blocks)
        flagged &= np.abs(trend) > np.maximum(self.relevant_drift * speed, RELEVANT_DRIFT_V * abs(self.V))
        return flagged, relative

    def block_history(self) -> dict:
        """What the trend test last looked at: the sidewall v_x / V of each block of the last
        trend_windows closed windows (oldest first; NaN where a block saw a slice fewer than
        the test's least looks), with each block's end in windows since the warm-up began and
        the slices' centres. Blocks from before the first window are left out. Empty without
        the trend test."""
        z = (np.arange(len(self.acc_v)) + 0.5) * self.slice_width
        if self.trend_windows <= 0:
            return {"block_end": np.zeros(0), "vx": np.zeros((0, len(z))), "z": z}
        end = self.windows - self.trend_windows + (np.arange(len(self.hist_v)) + 1) / self.blocks_per_window
        keep = end > 0
        return {"block_end": end[keep], "vx": self._block_means()[keep] / abs(self.V), "z": z}

    def _block_means(self) -> np.ndarray:
        """The history's block means of v_x, NaN where a block saw a slice fewer than
        min_samples / blocks_per_window times (what the trend test fits)."""
        least = max(1, self.min_samples // self.blocks_per_window)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(self.hist_n >= least, self.hist_v / self.hist_n, np.nan)

    def trend_text(self) -> str:
        """The last trend test, for the log ("" when off)."""
        if self.trend_windows <= 0:
            return ""
        head = f", trend over {self.trend_windows} windows: "
        if self.last_trend_flagged < 0:
            return head + "not enough windows yet"
        if self.last_trend_flagged == 0:
            return head + "none"
        return (head + f"{self.last_trend_flagged} slices flagged, up to "
                f"{100 * self.last_trend_relative:.0f} % at z = "
                + ", ".join(f"{h:g}" for h in self.last_trend_z) + " d")

    def end_window(self) -> bool:
        """Close the window: True when it and the previous one pass the test."""
        with np.errstate(invalid="ignore", divide="ignore"):
            mean_v = self.acc_v / self.acc_n
        top = self.acc_top / max(self.acc_steps, 1)
        trend_holds = self._trend_holds()
        steady = False
        if self.windows > 0:
            both = (self.acc_n >= self.min_samples) & (self.prev_n >= self.min_samples)
            change = np.abs(mean_v[both] - self.prev_v[both]) / abs(self.V)
            self.last_velocity_change = float(change.max()) if both.any() else np.nan
            self.last_top_change = float(abs(top - self.prev_top))
            steady = bool(both.any() and self.last_velocity_change <= self.velocity_tol
                          and self.last_top_change <= self.top_tol and trend_holds)
        with np.errstate(invalid="ignore", divide="ignore"):
            seen = self.acc_n >= self.min_samples
            profile = np.stack([np.where(seen, mean_v, np.nan),
                                np.where(seen, self.acc_v2 / self.acc_n, np.nan), self.acc_n])
        self.window_profiles = np.concatenate([self.window_profiles, profile[None]])
        self.prev_v, self.prev_n, self.prev_top = mean_v, self.acc_n.copy(), top
        self.acc_v = np.zeros_like(self.acc_v)
        self.acc_v2 = np.zeros_like(self.acc_v2)
        self.acc_n = np.zeros_like(self.acc_n)
        self.acc_top, self.acc_steps = 0.0, 0
        self.windows += 1
        row = (self.last_velocity_change if self.windows > 1 else np.nan, self.last_top_change
               if self.windows > 1 else np.nan, self.last_trend_flagged, self.last_trend_relative)
        self.window_log = np.vstack([self.window_log, np.array(row, float)])
        return steady

    # checkpoints store the test as flat arrays
    _SCALARS = ("acc_top", "acc_steps", "prev_top", "windows", "last_velocity_change", "last_top_change")
    _ARRAYS = ("acc_v", "acc_n", "prev_v", "prev_n")
    # only with the trend test (so checkpoints without it are as before)
    _TREND = ("blk_v", "blk_n", "hist_v", "hist_n", "last_trend_flagged", "last_trend_relative")
    _INTS = ("acc_steps", "windows", "last_trend_flagged")

    def _keys(self):
        return self._ARRAYS + self._SCALARS + (self._TREND if self.trend_windows > 0 else ())

    def to_arrays(self, prefix: str = "steady_") -> dict:
        out = {prefix + k: np.asarray(getattr(self, k)) for k in self._keys()}
        out[prefix + "window_log"] = self.window_log
        out[prefix + "window_profiles"] = self.window_profiles
        out[prefix + "acc_v2"] = self.acc_v2
        return out

    def load_arrays(self, d, prefix: str = "steady_") -> None:
        for k in self._keys():
            v = np.asarray(d[prefix + k])
            setattr(self, k, int(v) if k in self._INTS else (float(v) if v.ndim == 0 else np.array(v, float)))
        # checkpoints written before the window log (2026-12-17) hold only the window count
        log = d[prefix + "window_log"] if prefix + "window_log" in d else None
        self.window_log = (np.full((self.windows, len(WINDOW_LOG_COLUMNS)), np.nan) if log is None
                           else np.array(log, float).reshape(-1, len(WINDOW_LOG_COLUMNS)))
        # and before the window profiles (2026-12-24): the windows so far are NaN, and so is the
        # open window's v_x^2 (its v_x sums are whole, its v_x^2 sums began at the resume)
        n = len(self.acc_v)
        if prefix + "window_profiles" in d:
            self.window_profiles = np.array(d[prefix + "window_profiles"], float).reshape(
                -1, len(WINDOW_PROFILE_ROWS), n)
            self.acc_v2 = np.array(d[prefix + "acc_v2"], float)
        else:
            self.window_profiles = np.full((self.windows, len(WINDOW_PROFILE_ROWS), n), np.nan)
            self.acc_v2 = np.full(n, np.nan)
