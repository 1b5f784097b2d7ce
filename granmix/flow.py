"""Is the bed flowing as a rolling drum should? Surface angle, regime, wall drag."""
from __future__ import annotations

import math

import numpy as np

SLUMPING_SPREAD_DEG = 8.0    # 10-90 % range of the surface angle above which the bed slumps


def theil_sen_slope(x: np.ndarray, y: np.ndarray) -> float:
    i, j = np.triu_indices(len(x), 1)
    dx = x[j] - x[i]
    ok = dx != 0
    return float(np.median((y[j] - y[i])[ok] / dx[ok]))


def surface_angle(x: np.ndarray, y: np.ndarray, radius: np.ndarray, drum_radius: float,
                  n_bins: int = 12, span: float = 0.7) -> float:
    """Angle (deg) of the free surface: robust line through the top particle of each x-bin.

    Positive when the surface rises towards +x, as it does for a drum turning
    counter-clockwise (the deck's sense of rotation).
    """
    edges = np.linspace(-span * drum_radius, span * drum_radius, n_bins + 1)
    which = np.digitize(x, edges) - 1
    xs, ys = [], []
    for b in range(n_bins):
        sel = which == b
        if sel.sum() >= 2:
            k = np.argmax(y[sel] + radius[sel])
            xs.append(x[sel][k]); ys.append((y[sel] + radius[sel])[k])
    if len(xs) < 3:
        return float("nan")
    return math.degrees(math.atan(theil_sen_slope(np.array(xs), np.array(ys))))


def wall_following(x, y, vx, vy, drum_radius: float, omega: float, shell: float) -> float:
    """Mean tangential speed over omega*r of particles in the bottom shell near the wall.

    1 means the bed there turns rigidly with the wall; 0 means the wall slips
    under a bed at rest.
    """
    r = np.hypot(x, y)
    sel = (r > drum_radius - shell) & (y < -0.5 * drum_radius)
    if not sel.any():
        return float("nan")
    vt = (-y[sel] * vx[sel] + x[sel] * vy[sel]) / r[sel]
    return float(np.mean(vt) / (omega * np.mean(r[sel])))


FLOWING_SPEED = 0.1          # x sqrt(g d_large): a particle moving faster than this relative to the drum flows
REST_FLOWING = 0.02          # a frame in which fewer particles than this fraction flow: the bed rests


def flowing_fraction(x, y, vx, vy, radius, omega: float, g: float = 9.81) -> float:
    """Fraction of the particles that move relative to the drum (faster than FLOWING_SPEED x
    sqrt(g d_large), the speed scale of a surface avalanche) rather than with it: the rigid
    rotation counter-clockwise at omega is v = omega (-y, x). A slumping bed rests between
    avalanches (about 0), a rolling one always has its flowing layer."""
    if len(x) == 0:
        return float("nan")
    rel = np.hypot(np.asarray(vx) + omega * np.asarray(y), np.asarray(vy) - omega * np.asarray(x))
    return float(np.mean(rel > FLOWING_SPEED * math.sqrt(g * 2.0 * float(np.max(radius)))))


def rest_fraction(flowing) -> float | None:
    """Fraction of frames in which the bed rests with the drum (fewer than REST_FLOWING of its
    particles flowing): Henein's slumping regime directly, independent of the surface angle's
    scatter; 0 for a rolling bed. With the angle test, it decides bed_regime."""
    a = np.asarray([v for v in flowing if v is not None and math.isfinite(v)], float)
    return float(np.mean(a < REST_FLOWING)) if len(a) else None


def rest_label(rest: float | None) -> str:
    """A rest fraction as the tables show it ("-": the run has no velocities to read), to 3
    decimals: 0.051 is beyond REST_ROLLING and must not read as 0.05."""
    return "-" if rest is None else f"{rest:.3f}"


REST_ROLLING = 0.05          # at most this fraction of frames at rest: the bed flows continuously


def flows_continuously(angle_regime_name: str, rest: float | None) -> bool:
    """A bed that rolls in Henein's sense: never resting with the drum (rest fraction at most
    REST_ROLLING: 1 frame in 20; the dry runs of stop 18 had 0.00-0.03, the slumping wet ones
    0.13-0.35) and not called slumping by the angle test. An angle test on its threshold
    (indeterminate) is decided by the velocities."""
    return angle_regime_name != "slumping" and rest is not None and rest <= REST_ROLLING


def bed_regime(angle_regime_name: str, rest: float | None) -> str:
    """The regime a verdict compares (fixed at stop 20, before the runs it judges): `rolling`
    when the bed flows continuously (flows_continuously: the velocities' rest fraction, with the
    angle test as a second opinion that can only veto), else `slumping`. The angle test alone
    could not decide beds whose 10-90 % angle range sits near its 8-degree threshold (wet 5b at
    every cohesion, dry 3a), while the rest fraction separates resting from flowing beds by a
    wide gap. A run without velocities keeps the angle test's answer (it may be indeterminate);
    so does one with too few frames for the angle test (unknown): no regime from a handful."""
    if rest is None or angle_regime_name == "unknown":
        return angle_regime_name
    return "rolling" if flows_continuously(angle_regime_name, rest) else "slumping"


def regime(angles, flowing) -> dict:
    """The bed's regime over a window of frames (bed_regime) with the evidence it rests on: the
    angle test (angle_regime) and the rest fraction of the frames' flowing fractions."""
    by_angle = angle_regime(angles)
    rest = rest_fraction(flowing)
    return by_angle | {"regime": bed_regime(by_angle["angle_regime"], rest), "rest_fraction": rest}


def regime_of(record: dict) -> dict:
    """regime, angle_regime and rest_fraction of a stored flow record. A record written before
    stop 20 held the angle test's answer under `regime` (and no angle_regime): it is read as
    the angle test and the bed regime derived from it and its rest fraction, so that a kept
    result is judged by today's definition."""
    rest = record.get("rest_fraction")
    angle = record.get("angle_regime", record["regime"])
    return {"regime": record["regime"] if "angle_regime" in record else bed_regime(angle, rest),
            "angle_regime": angle, "rest_fraction": rest}


REGIME_Z = 2.0               # a regime is claimed when the threshold lies outside spread +- 2 errors
REGIME_RESAMPLES = 400       # circular block bootstrap of the spread


def _spread(a: np.ndarray) -> float:
    lo, hi = np.percentile(a, [10, 90])
    return float(hi - lo)


def spread_error(a: np.ndarray, block: int | None = None, resamples: int = REGIME_RESAMPLES) -> float:
    """Standard error of the 10-90 % range of a correlated series: circular block bootstrap with
    blocks of `block` frames (default block_length(a)), a fixed seed so that a series always
    gives the same answer."""
    n = len(a)
    block = block or block_length(a)
    rng = np.random.default_rng(20051)
    starts = rng.integers(0, n, size=(resamples, math.ceil(n / block)))
    idx = ((starts[:, :, None] + np.arange(block)) % n).reshape(resamples, -1)[:, :n]
    lo, hi = np.percentile(a[idx], [10, 90], axis=1)
    return float(np.std(hi - lo, ddof=1))


def block_length(a: np.ndarray) -> int:
    """Frames per bootstrap block: 2 tau_int, at least 2."""
    from .stats import integrated_autocorrelation_time
    return max(2, math.ceil(2.0 * integrated_autocorrelation_time(a)))


MIN_BLOCKS = 5               # fewer independent blocks in the window: the spread's error is not known


def angle_regime(angles) -> dict:
    """Rolling (steady angle) or slumping (saw-tooth avalanches) from the angle series, graded
    by the spread's own uncertainty: `rolling` when the 10-90 % range plus REGIME_Z of its
    errors stays at or below SLUMPING_SPREAD_DEG, `slumping` when the range minus them is
    above it, `indeterminate` when the threshold lies inside (a bed on the threshold, as 3a:
    no regime claimed by the angles alone: bed_regime decides by the velocities)."""
    a = np.asarray([v for v in angles if math.isfinite(v)], float)
    if len(a) < 4:
        return {"angle_regime": "unknown", "angle_mean_deg": None, "angle_spread_deg": None}
    block = block_length(a)
    spread, err = _spread(a), spread_error(a, block)
    if len(a) < MIN_BLOCKS * block:
        name = "indeterminate"               # too few independent stretches to grade the spread
    elif spread - REGIME_Z * err > SLUMPING_SPREAD_DEG:
        name = "slumping"
    elif spread + REGIME_Z * err <= SLUMPING_SPREAD_DEG:
        name = "rolling"
    else:
        name = "indeterminate"
    return {"angle_regime": name, "angle_mean_deg": float(np.mean(a)), "angle_spread_deg": spread,
            "angle_spread_err_deg": err, "threshold_deg": SLUMPING_SPREAD_DEG, "z": REGIME_Z}
