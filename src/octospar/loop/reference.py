"""The flight reference (§2.2, §7.4, App. G.2): a y ramp after a wait, x and z on the blade.

As in App. G.2 the reference is zero until ``t_wait``; then y_ref = v_y (t - t_wait) and
(x_ref, z_ref) follows the blade at y_ref and t. ``follow``:

* ``deflection`` — the blade's deflection about the first section's centre
  (:func:`~octospar.environment.oscillation`), as the thesis flies it;
* ``centre_line`` — the flown geometry's own centre line (:func:`~octospar.environment.centre_line`):
  in the spar, Table B.1's section centres plus the deflection, the line the walls are built
  around. In the thesis's tube both are the same.

``pauses``: the ramp waits inside each (start, end) [s] (end ``inf``: it waits from start on), as the
loop makes it wait while no sensor delivers. The ramp's own time runs at a rate that is 1 outside the
waits; inside one it falls by 1 / ``stop_s`` per second, to 0 at most, and after it rises as fast back
to 1 (``stop_s`` 0: it stops and goes on at once). The blade keeps real time: x and z follow it at the
waited y and the real t, since the walls move with it.

``velocity``: ``zero`` as App. G.2 flies it, or ``trajectory``, the reference's own velocity.
The trajectory is known ahead (Assumption 24), so velocity and acceleration are available over
any preview; they are central differences of the position over +-50 ms, which smooths the kinks
of the spar's piecewise-linear centre line (its acceleration there would be a spike) and is
within 0.4 % of the exact derivatives of the blade's 0.7 Hz oscillation.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from octospar.environment import centre_line, oscillation
from octospar.params import Blade

_H = 0.05  # s, difference step for the reference's velocity and acceleration
_GRID_BLOCK = 256  # a lookahead's grid positions are evaluated this many samples ahead at a time
#: the finest grid [µs]: a finer one (a sample time sharing few factors with 50 ms) would evaluate more positions
#: per tick than the direct lookahead's 3 (n + 1), so it is looked ahead directly
_GRID_MIN_US = 1000


def _rate_knots(pauses: list[tuple[float, float]], stop_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Knots [s] and rates [-] of the ramp time's rate through the (sorted) waits, the rate falling and
    rising by 1 / ``stop_s`` [s] per second; a wait that begins while the rate recovers starts from there."""
    knots: list[float] = []
    rates: list[float] = []
    for i, (start, end) in enumerate(pauses):
        r0 = float(np.interp(start, knots, rates)) if knots else 1.0
        low = max(r0 - (end - start) / stop_s, 0.0)
        pts = [(start, r0)] + ([(start + r0 * stop_s, 0.0)] if start + r0 * stop_s < end else [])
        if np.isfinite(end):
            pts += [(end, low), (end + (1.0 - low) * stop_s, 1.0)]
        k, r = np.array(pts).T
        nxt = pauses[i + 1][0] if i + 1 < len(pauses) else np.inf
        while knots and knots[-1] >= start:  # the previous wait's recovery ends where this one begins
            knots.pop()
            rates.pop()
        knots += [*k[k < nxt], *([nxt] if k[-1] >= nxt else [])]
        rates += [*r[k < nxt], *([float(np.interp(nxt, k, r))] if k[-1] >= nxt else [])]
    return np.array(knots), np.array(rates)


@functools.cache
def _steps(n: int, step_s: float) -> np.ndarray:
    """step_s * [0, 1, ..., n - 1] [s], read-only: the same each tick."""
    out = step_s * np.arange(n)
    out.flags.writeable = False
    return out


@functools.cache
@functools.lru_cache(maxsize=64)
def _grid_of(step_s: float) -> tuple[int, int, int] | None:
    """The lookahead's grid for a sample time step_s [s]: g = gcd(step_s, H) [µs] and step_s and H in steps
    of g; None where step_s is not a positive whole number of µs or g is under ``_GRID_MIN_US``."""
    us = step_s * 1e6
    if not math.isfinite(us) or abs(us - round(us)) > 1e-6 or round(us) < 1:
        return None
    h_us = round(_H * 1e6)
    g_us = math.gcd(round(us), h_us)
    return (g_us, round(us) // g_us, h_us // g_us) if g_us >= _GRID_MIN_US else None


class Differentiated:
    """Velocity, acceleration and a preview controller's lookahead as central differences over +-50 ms of
    the subclass's ``position(t) -> (..., 3)`` [m], which must be a function of t alone: the lookahead keeps
    the positions it computed (:meth:`_on_grid`)."""

    def position(self, t) -> np.ndarray:  # pragma: no cover - the subclass's
        raise NotImplementedError

    def velocity(self, t) -> np.ndarray:
        """d/dt of :meth:`position`, shape (..., 3) [m/s]."""
        t = np.asarray(t, dtype=float)
        return (self.position(t + _H) - self.position(t - _H)) / (2 * _H)

    def acceleration(self, t) -> np.ndarray:
        """d²/dt² of :meth:`position`, shape (..., 3) [m/s²]."""
        t = np.asarray(t, dtype=float)
        return (self.position(t + _H) - 2 * self.position(t) + self.position(t - _H)) / _H**2

    @functools.cached_property
    def _grids(self) -> dict[int, tuple[int, np.ndarray, np.ndarray, np.ndarray]]:
        """By grid step g [µs]: the index i0 of the first kept sample, and the velocities, accelerations and
        previews ([0, p] and [v, p], so the positions too) at (i0 + i) g (read-only; the derivatives NaN within
        H of the block's ends)."""
        return {}

    def _on_grid(self, t: float, n: int, step_s: float) -> tuple[np.ndarray, ...] | None:
        """The velocities [m/s] and accelerations [m/s²] (each (n + 1, 3)), and the previews [0, p] and [v, p]
        of the positions p [m] ((n + 1, 2, 6)), read-only views, at
        t + k step_s, k = 0..n, read from those kept at the whole multiples of g, the greatest common divisor of
        step_s and H (None where t, step_s or H is off that grid, or g is under ``_GRID_MIN_US``). Each is
        computed once for ``_GRID_BLOCK`` samples ahead, the derivatives from the kept positions by the central
        differences of :meth:`velocity` and :meth:`acceleration`, entry by entry as they are: a loop's
        lookahead moves one sample a tick, and one evaluation serves hundreds."""
        grid = _grid_of(step_s)
        if grid is None or not math.isfinite(t):
            return None
        g_us, a, c = grid
        g = g_us / 1e6
        i0 = round(t / g)
        if abs(t - i0 * g) > 1e-9:
            return None
        lo, hi = i0 - c, i0 + a * n + c
        kept = self._grids.get(g_us)
        if kept is None or lo < kept[0] or hi >= kept[0] + len(kept[1]):
            # the times in whole µs, then one division: correctly rounded
            p = self.position(np.arange(lo, hi + a * _GRID_BLOCK + 1) * float(g_us) / 1e6)
            v, acc = np.full_like(p, np.nan), np.full_like(p, np.nan)
            v[c:-c] = (p[2 * c :] - p[: -2 * c]) / (2 * _H)
            acc[c:-c] = (p[2 * c :] - 2 * p[c:-c] + p[: -2 * c]) / _H**2
            previews = np.zeros((len(p), 2, 6))  # [0, p] and [v, p]: the lookahead's previews at each sample
            previews[:, :, 3:] = p[:, None]
            previews[:, 1, :3] = v
            for arr in (v, acc, previews):
                arr.flags.writeable = False
            kept = self._grids[g_us] = (lo, v, acc, previews)
        at = slice(i0 - kept[0], i0 - kept[0] + a * n + 1, a)
        return kept[1][at], kept[2][at], kept[3][at]

    def _lookahead(self, t: float, n: int, step_s: float, with_velocity: bool):
        """[v_ref (zero unless ``with_velocity``), p_ref] at t + k step_s, k = 1..n, and the velocity [m/s]
        and acceleration [m/s²] at k = 0..n-1, each (n, .), from the positions on a grid (:meth:`_on_grid`;
        read-only views) or, off it, from one evaluation of the position."""
        found = self._on_grid(t, n, step_s)
        if found is not None:
            v, acc, previews = found
            return previews[1:, 1 if with_velocity else 0], v[:-1], acc[:-1]
        ts = t + _steps(n + 1, step_s)
        p_minus, p, p_plus = self.position(np.concatenate([ts - _H, ts, ts + _H])).reshape(3, n + 1, 3)
        v, acc = (p_plus - p_minus) / (2 * _H), (p_plus - 2 * p + p_minus) / _H**2
        out = np.zeros((n, 6))
        out[:, 3:] = p[1:]
        if with_velocity:
            out[:, :3] = v[1:]
        return out, v[:-1], acc[:-1]


@dataclass(frozen=True)
class Reference(Differentiated):
    """Reference position (and its derivatives) as a function of time."""

    blade: Blade
    speed_y_m_s: float
    t_wait_s: float = 1.0
    follow: Literal["deflection", "centre_line"] = "deflection"
    velocity_mode: Literal["zero", "trajectory"] = "zero"
    pauses: tuple[tuple[float, float], ...] = ()
    stop_s: float = 0.0

    @functools.cached_property
    def _rate(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Knots [s] and rates [-] of the ramp time's piecewise-linear rate, and the ramp time at each knot."""
        knots, rates = _rate_knots(sorted(self.pauses), self.stop_s)
        area = knots[0] + np.r_[0.0, np.cumsum(np.diff(knots) * (rates[1:] + rates[:-1]) / 2)]
        return knots, rates, area

    def ramp_time(self, t) -> np.ndarray:
        """The ramp's own time at time(s) t [s]: t less what the waits of :attr:`pauses` took before t."""
        t = np.asarray(t, dtype=float)
        if not self.pauses:
            return t
        if self.stop_s == 0:
            return t - sum((np.clip(t - start, 0.0, end - start) for start, end in self.pauses), np.zeros_like(t))
        knots, rates, area = self._rate
        j = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 1)
        rate = np.interp(t, knots, rates)  # the last knot's rate after it
        return np.where(t < knots[0], t, area[j] + (t - knots[j]) * (rates[j] + rate) / 2)

    def waiting(self, start_s: float, end_s: float = np.inf) -> Reference:
        """This reference, waiting from ``start_s`` until ``end_s`` [s] too (a later wait from the same
        start replaces the open one)."""
        kept = tuple(w for w in self.pauses if w[0] != start_s)
        return dataclasses.replace(self, pauses=(*kept, (float(start_s), float(end_s))))

    def position(self, t) -> np.ndarray:
        """[x, y, z]_ref at time(s) t, shape (..., 3) [m]."""
        t = np.asarray(t, dtype=float)
        y = self.speed_y_m_s * np.maximum(self.ramp_time(t) - self.t_wait_s, 0.0)
        x, z = oscillation(self.blade, y, t) if self.follow == "deflection" else centre_line(self.blade, y, t)
        moving = t >= self.t_wait_s
        out = np.zeros((*t.shape, 3))  # x and z zero before the wait ends (np.stack of np.where costs 3 times as much)
        out[..., 1] = y
        np.copyto(out[..., 0], x, where=moving)
        np.copyto(out[..., 2], z, where=moving)
        return out

    def lookahead(self, t: float, n: int, step_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """What a preview controller needs, from one evaluation of the position: :meth:`preview`, and the
        velocity [m/s] and acceleration [m/s²] at t + k step_s, k = 0..n-1, each shape (n, 3) (where t and step_s
        are on the lookahead's grid, all three read-only views of arrays kept for the next calls: copy what you
        change)."""
        return self._lookahead(t, n, step_s, self.velocity_mode == "trajectory")

    def preview(self, t: float, n: int, step_s: float) -> np.ndarray:
        """[p'_ref, p_ref] at t + k step_s, k = 1..n, shape (n, 6) (Assumption 24)."""
        ts = t + step_s * np.arange(1, n + 1)
        out = np.zeros((n, 6))
        out[:, 3:] = self.position(ts)
        if self.velocity_mode == "trajectory":
            out[:, :3] = self.velocity(ts)
        return out
