"""The turbine's yaw and yaw rate as the executive sees them, ROS-free.

A nacelle yawing with the wind turns the rotor plane about the tower axis. The matcher follows it
(TurbineMatch: one accepted pose per evaluation, ~1 Hz, each stamped with the evidence it rests
on); the executive must react to the MOTION, not to settled steps of it. `YawTrack` keeps the
accepted match yaws by evidence time (the executive's clock minus the evidence age) over
`window_s` and fits a straight line: its slope is the yaw rate, its value at `now` the yaw
extrapolated to now (the evidence is older than now by its age).

`sweep` gives the yaw offsets (rad, relative to a reference yaw) of every rotor plane the disc can
reach within a time: all planes between the newest match and the yaw extrapolated to now, plus
what `max_rate` turns in either direction within `reaction_s` (a yaw drive may start or reverse at
any moment), plus, in the measured direction, what `max_rate` turns within `horizon_s`. The
offsets are spaced so finely that a point of the turbine `radius_m` from the tower axis moves at
most 2 x `tol_m` between neighbours (the clearance between two sampled planes is at most `tol_m`
below the smaller of the two).
"""
import math
from collections import deque

import numpy as np


class YawTrack:
    def __init__(self, window_s, rate_threshold_rad_s, min_span_fraction=0.5):
        if not (window_s > 0 and rate_threshold_rad_s > 0):
            raise ValueError("YawTrack: window_s and rate_threshold must be > 0")
        self.window_s = float(window_s)
        self.threshold = float(rate_threshold_rad_s)
        self.min_span = float(min_span_fraction) * self.window_s
        self.samples = deque()  # (evidence time s, unwrapped yaw rad)
        self._fit = None  # (t_ref, yaw at t_ref, rate rad/s)

    def reset(self):
        self.samples.clear()
        self._fit = None

    def add(self, t_evidence, yaw):
        """One accepted match (evidence time on the executive's clock, yaw rad). A repeated
        evidence time is the same evaluation (ignored); an older one (a clock jump, a restart)
        starts the track again. True when the sample was new."""
        t, y = float(t_evidence), float(yaw)
        if self.samples:
            t_last, y_last = self.samples[-1]
            if abs(t - t_last) < 1e-3:
                return False
            if t < t_last:
                self.reset()
            else:
                y = y_last + math.remainder(y - y_last, 2 * math.pi)
        self.samples.append((t, y))
        while self.samples and self.samples[0][0] < t - self.window_s:
            self.samples.popleft()
        self._refit()
        return True

    def _refit(self):
        self._fit = None
        if len(self.samples) < 2:
            return
        t = np.array([s[0] for s in self.samples])
        y = np.array([s[1] for s in self.samples])
        if t[-1] - t[0] < self.min_span:
            return
        tm, ym = t.mean(), y.mean()
        rate = float(np.sum((t - tm) * (y - ym)) / np.sum((t - tm) ** 2))
        self._fit = (float(tm), float(ym), rate)

    @property
    def rate(self):
        """Yaw rate (rad/s, + = counter-clockwise seen from above), None before the window holds
        enough samples."""
        return None if self._fit is None else self._fit[2]

    @property
    def moving(self):
        return self._fit is not None and abs(self._fit[2]) >= self.threshold

    def newest(self):
        return None if not self.samples else self.samples[-1][1]

    def yaw_at(self, t):
        """The fitted yaw at time t (rad, unwrapped like the samples); the newest sample when
        there is no fit."""
        if self._fit is None:
            return self.newest()
        tm, ym, rate = self._fit
        return ym + rate * (float(t) - tm)

    def sweep(self, now, ref_yaw, max_rate, reaction_s, horizon_s=0.0, radius_m=30.0,
              tol_m=0.05):
        """Yaw offsets (rad, sorted, relative to ref_yaw) of every plane reachable: see the module
        docstring. Without samples: the reaction band about ref_yaw."""
        cur = [0.0]
        if self.samples:
            cur.append(math.remainder(self.newest() - ref_yaw, 2 * math.pi))
            cur.append(math.remainder(self.yaw_at(now) - ref_yaw, 2 * math.pi))
        lo = min(cur) - max_rate * reaction_s
        hi = max(cur) + max_rate * reaction_s
        r = self.rate
        if horizon_s > 0 and r is not None and abs(r) >= self.threshold:
            ext = cur[-1] + math.copysign(max_rate * horizon_s, r)
            lo, hi = min(lo, ext), max(hi, ext)
        step = 2.0 * tol_m / max(radius_m, 1e-3)
        n = max(2, int(math.ceil((hi - lo) / step)) + 1)
        return np.linspace(lo, hi, n)
