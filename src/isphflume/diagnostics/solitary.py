"""Solitary-wave diagnostics from particle arrays: free surface, crest, celerity, errors.

Pure numpy; no solver needed. The simulation loop passes flat particle arrays of equal
length: positions ``x``, ``z`` (m, z upward from the bed), velocities ``u``, ``w`` (m/s) and
boolean masks ``fluid`` / ``free_surface``. SI units throughout: lengths in m, times in s,
speeds in m/s; "dimensionless" results say what they are divided by.

A particle stands for a cell ``dx`` wide and ``dx`` high centred on it, so the free surface
above a column is the highest particle's z plus dx/2.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from isphflume.geometry import stretched_half_layer
from isphflume.theory.solitary import SolitaryWave

__all__ = [
    "crest",
    "decay_coefficient",
    "crest_fit",
    "fit_celerity",
    "flux_error",
    "gauge_elevation",
    "profile_rms_error",
    "surface_elevation",
    "velocity_profile",
    "velocity_profile_error",
]


def _flat(a: ArrayLike, dtype=float) -> np.ndarray:
    return np.asarray(a, dtype=dtype).ravel()


def surface_elevation(
    x: ArrayLike,
    z: ArrayLike,
    free_surface: ArrayLike | None,
    fluid: ArrayLike,
    depth: float,
    dx: float,
    x_grid: ArrayLike,
    stretched: bool = False,
) -> np.ndarray:
    """Free-surface elevation eta (m) above still water at each point of ``x_grid`` (m).

    Method: for each grid point xg the bin is the closed interval [xg - dx, xg + dx] (width
    2 dx, centred on xg; bins may overlap if the grid is finer than 2 dx). eta is the highest
    z among the *fluid* particles in the bin, plus dx/2 (the particle represents a cell dx
    high), minus ``depth``. NaN where a bin holds no fluid particle. ``stretched``: plus
    half the particle's layer as its column stretches instead of dx/2 (the column of
    particles dx^2 each, strained uniformly in the vertical over a flat bed at z = 0:
    :func:`~isphflume.geometry.stretched_half_layer`, the surface sph.surface_offset
    = "stretched" puts p = 0 on).

    ``free_surface`` (the solver's surface flag) is accepted but not used: the highest fluid
    particle of a bin is the surface one by construction, and the flag can miss particles.
    For a lattice of spacing dx filling the water, the result is within dx/2 of the true
    surface at a column, plus up to dx |d eta/dx| from the bin's neighbouring columns.
    """
    del free_surface  # kept in the signature for the simulation loop; not needed
    x = _flat(x)
    z = _flat(z)
    fluid = _flat(fluid, dtype=bool)
    if not (x.shape == z.shape == fluid.shape):
        raise ValueError("x, z and fluid must have the same length")
    xg = np.atleast_1d(np.asarray(x_grid, dtype=float))
    shape = xg.shape
    xg = xg.ravel()
    xf, zf = x[fluid], z[fluid]
    order = np.argsort(xf, kind="stable")
    xs, zs = xf[order], zf[order]
    lo = np.searchsorted(xs, xg - dx, side="left")
    hi = np.searchsorted(xs, xg + dx, side="right")
    # Range maxima by reduceat over interleaved (lo, hi) pairs; a -inf sentinel keeps every
    # index valid (hi may equal len(xs)).
    zpad = np.append(zs, -np.inf)
    idx = np.empty(2 * xg.size, dtype=np.intp)
    idx[0::2] = lo
    idx[1::2] = hi
    zmax = np.maximum.reduceat(zpad, idx)[0::2] if xg.size else np.empty(0)
    half = stretched_half_layer(zmax, depth, dx) if stretched else 0.5 * dx
    eta = zmax + half - depth
    eta[hi <= lo] = np.nan
    return eta.reshape(shape)


def gauge_elevation(
    x: ArrayLike,
    z: ArrayLike,
    fluid: ArrayLike,
    depth: float,
    dx: float,
    x_gauge: float,
    stretched: bool = False,
) -> float:
    """Free-surface elevation eta (m) at one gauge position ``x_gauge`` (m).

    Same method as :func:`surface_elevation` with a single bin [x_gauge - dx, x_gauge + dx];
    NaN if the bin holds no fluid particle.
    """
    return float(surface_elevation(x, z, None, fluid, depth, dx, [float(x_gauge)], stretched)[0])


def crest(x_grid: ArrayLike, eta: ArrayLike) -> tuple[float, float]:
    """Crest position (m) and crest elevation (m) of an eta profile on ``x_grid``.

    Method: the highest finite bin, refined by the parabola through it and its two
    neighbours (sub-bin accuracy; the grid need not be uniform). A run of adjacent bins tied
    at the maximum (a flat top, as the particle surface is quantised in steps of dx) counts
    as one highest bin placed at the run's midpoint, and its neighbours are the bins just
    outside the run. The vertex is used only if the parabola is concave and the vertex lies
    between the two neighbours; otherwise, or where a neighbour is missing or NaN, the
    highest bin itself is returned. NaN bins are ignored; (NaN, NaN) if none is finite.
    """
    xg = _flat(x_grid)
    e = _flat(eta)
    if xg.shape != e.shape:
        raise ValueError("x_grid and eta must have the same length")
    finite = np.isfinite(e)
    if not finite.any():
        return float("nan"), float("nan")
    emax = np.max(e[finite])
    i = int(np.flatnonzero(finite & (e == emax))[0])
    j = i
    while j + 1 < e.size and e[j + 1] == emax:  # extend over a tied flat top
        j += 1
    xm = 0.5 * (xg[i] + xg[j])
    if i == 0 or j == e.size - 1 or not (finite[i - 1] and finite[j + 1]):
        return float(xm), float(emax)
    x1, x3 = xg[i - 1], xg[j + 1]
    y1, y3 = e[i - 1], e[j + 1]
    x2, y2 = xm, emax
    # parabola y = a (x - x2)^2 + b (x - x2) + y2 through the three points
    d1, d3 = x1 - x2, x3 - x2
    den = d1 * d3 * (d1 - d3)
    if den == 0.0:
        return float(xm), float(emax)
    a = (d3 * (y1 - y2) - d1 * (y3 - y2)) / den
    b = (d1 * d1 * (y3 - y2) - d3 * d3 * (y1 - y2)) / den
    if not a < 0.0:
        return float(xm), float(emax)
    off = -b / (2.0 * a)
    if not (d1 <= off <= d3):
        return float(xm), float(emax)
    return float(x2 + off), float(y2 - b * b / (4.0 * a))


def crest_fit(
    x_grid: ArrayLike, eta: ArrayLike, width: float, x_guess: float | None = None
) -> tuple[float, float]:
    """Crest position (m) and height (m) of A sech^2((x - x0)/L) fitted to eta.

    The particle surface is noisy, and the highest bin (:func:`crest`) is biased upward
    by the noise; a least-squares fit of a solitary-wave shape over the crest region
    averages it out.  Fitted: A, x0 and L, on the finite bins within ``width`` (m; the
    wave's half-width h/alpha is the natural choice) of ``x_guess`` (default: the highest
    bin).  On the exact Grimshaw third-order profile (sampled every 0.02 m, h = 0.2 m) it
    reads H low by 0.11, 0.26, 0.42, 0.67, 0.92, 1.14 % at eps = 0.1 ... 0.6 (that
    profile is narrower at its crest than sech^2); with noise of 0.02 h added, within
    1 %, where the highest bin reads 7-47 % high (tests/test_diagnostics.py).  The fit is
    bounded: 0 <= A <= 2 max(eta), |x0 - x_guess| <= width, 0.2 width <= L <= 5 width.
    Falls back to :func:`crest` where the window has fewer than 6 finite bins, no positive
    elevation, or the fit fails or lands on a bound.
    """
    from scipy.optimize import curve_fit

    xg = _flat(x_grid)
    e = _flat(eta)
    raw = crest(xg, e)
    if not np.isfinite(raw[0]) or not width > 0:
        return raw
    x0 = raw[0] if x_guess is None else float(x_guess)
    m = np.isfinite(e) & (np.abs(xg - x0) < width)
    if m.sum() < 6:
        return raw

    def shape(x, a, xc, el):
        return a / np.cosh((x - xc) / el) ** 2

    import warnings

    from scipy.optimize import OptimizeWarning

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OptimizeWarning)  # flat water before a wave
            top = float(np.max(e[m]))
            if not top > 0.0:
                return raw
            p0 = (min(max(raw[1], 0.1 * top), 2.0 * top), x0, 0.7 * width)
            bounds = ([0.0, x0 - width, 0.2 * width], [2.0 * top, x0 + width, 5.0 * width])
            (a, xc, el), _ = curve_fit(shape, xg[m], e[m], p0=p0, bounds=bounds, maxfev=2000)
    except (RuntimeError, ValueError):
        return raw
    lo, hi = np.asarray(bounds[0]), np.asarray(bounds[1])
    fitted = np.array([a, xc, el])
    span = hi - lo
    if not np.isfinite(fitted).all() or (np.minimum(fitted - lo, hi - fitted) < 1e-6 * span).any():
        return raw  # on a bound: not a wave shape this window can resolve
    return float(xc), float(a)


def fit_celerity(t: ArrayLike, x_crest: ArrayLike, t_min: float = 0.0) -> float:
    """Wave celerity (m/s): least-squares slope of crest position x_crest (m) against t (s).

    Method: ordinary least-squares straight line through the samples with t >= ``t_min``
    and finite t and x_crest. NaN if fewer than two such samples or only one distinct time.
    """
    t = _flat(t)
    xc = _flat(x_crest)
    if t.shape != xc.shape:
        raise ValueError("t and x_crest must have the same length")
    m = np.isfinite(t) & np.isfinite(xc) & (t >= t_min)
    if m.sum() < 2:
        return float("nan")
    tt, xx = t[m], xc[m]
    tc = tt - tt.mean()
    stt = float(np.dot(tc, tc))
    if stt == 0.0:
        return float("nan")
    return float(np.dot(tc, xx - xx.mean()) / stt)


def profile_rms_error(
    x_grid: ArrayLike,
    eta: ArrayLike,
    wave: SolitaryWave,
    x_crest: float,
    window: float,
) -> float:
    """RMS profile error (dimensionless): RMS(eta - eta_theory) / H over |x - x_crest| < window.

    Method: the theory is aligned at the measured crest, eta_theory = wave.eta(x, 0,
    x0=x_crest), so the number measures shape, not phase. Grid points with NaN eta (bins
    without fluid) are left out; NaN if no finite point lies in the window. ``x_grid``,
    ``x_crest`` and ``window`` in m, ``eta`` in m; divided by wave.height (m).
    """
    xg = _flat(x_grid)
    e = _flat(eta)
    if xg.shape != e.shape:
        raise ValueError("x_grid and eta must have the same length")
    m = np.isfinite(e) & (np.abs(xg - x_crest) < window)
    if not m.any():
        return float("nan")
    d = e[m] - wave.eta(xg[m], 0.0, x0=float(x_crest))
    return float(np.sqrt(np.mean(d * d)) / wave.height)


def velocity_profile(
    x: ArrayLike,
    z: ArrayLike,
    u: ArrayLike,
    w: ArrayLike,
    fluid: ArrayLike,
    x_station: float,
    dx: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Velocity profile over the depth at ``x_station`` (m): (z, u, w) in (m, m/s, m/s).

    Method: the fluid particles with |x - x_station| <= dx, sorted by z (stable sort, so
    particles at equal z keep their input order). No interpolation.
    """
    x, z, u, w = _flat(x), _flat(z), _flat(u), _flat(w)
    fluid = _flat(fluid, dtype=bool)
    if not (x.shape == z.shape == u.shape == w.shape == fluid.shape):
        raise ValueError("x, z, u, w and fluid must have the same length")
    m = fluid & (np.abs(x - x_station) <= dx)
    zs, us, ws = z[m], u[m], w[m]
    order = np.argsort(zs, kind="stable")
    return zs[order], us[order], ws[order]


def velocity_profile_error(
    z: ArrayLike,
    u: ArrayLike,
    w: ArrayLike,
    wave: SolitaryWave,
    x_station: float,
    t: float,
    x0: float,
) -> tuple[float, float]:
    """Velocity-profile errors (err_u, err_w), both divided by max |u_theory| (dimensionless).

    Method: u_theory = wave.u(x_station, z, t, x0), w_theory = wave.w(x_station, z, t, x0)
    (crest at x0 + C t, solitary.py semantics; ``wave`` Grimshaw's
    :class:`~isphflume.theory.solitary.SolitaryWave` or the exact
    :class:`~isphflume.theory.exact.ExactSolitaryWave`) at the particles' heights z (m);
    err_u = RMS(u - u_theory) / max|u_theory|, err_w = RMS(w - w_theory) / max|u_theory|,
    over the column. Both use the horizontal scale because w vanishes under the crest.
    (NaN, NaN) for an empty column or where u_theory is zero throughout.
    """
    z, u, w = _flat(z), _flat(u), _flat(w)
    if not (z.shape == u.shape == w.shape):
        raise ValueError("z, u and w must have the same length")
    if z.size == 0:
        return float("nan"), float("nan")
    xs = np.full_like(z, float(x_station))
    ut = wave.u(xs, z, t, x0)
    wt = wave.w(xs, z, t, x0)
    scale = float(np.max(np.abs(ut)))
    if not scale > 0.0:
        return float("nan"), float("nan")
    err_u = float(np.sqrt(np.mean((u - ut) ** 2)) / scale)
    err_w = float(np.sqrt(np.mean((w - wt) ** 2)) / scale)
    return err_u, err_w


def flux_error(u: ArrayLike, eta: float, depth: float, celerity: float) -> float:
    """How far a column's mean horizontal velocity is from the one a wave of permanent
    form must carry, as a fraction (dimensionless).

    A wave that travels unchanged at celerity c carries through every section the flux
    int_0^{h+eta} u dz = c eta (mass conservation in the frame of the wave), so the
    depth-mean velocity is c eta / (h + eta), exactly: for the exact solitary wave, and for
    any flume whose wave keeps its form.  ``u``: the column's particle velocities (m/s,
    e.g. from :func:`velocity_profile`: their mean stands for the depth mean); ``eta``
    (m) the surface elevation there; ``depth`` h (m); ``celerity`` c (m/s).  Returns
    mean(u) (h + eta) / (c eta) - 1; NaN for an empty column or eta <= 0.
    """
    u = _flat(u)
    if u.size == 0 or not eta > 0.0:
        return float("nan")
    return float(np.mean(u) * (depth + eta) / (celerity * eta) - 1.0)


def _tail_slope(
    dist: np.ndarray, eta: np.ndarray, height: float, lo: float, hi: float, method: str
) -> float:
    """Slope of the tail fit on one side; dist >= 0 is the distance from the crest (m)."""
    order = np.argsort(dist, kind="stable")
    d, e = dist[order], eta[order]
    ok = np.isfinite(e)
    d, e = d[ok], e[ok]
    # the tail proper: from the crest out to the first point below lo*H (excludes trailing
    # waves, reflections and noise beyond it)
    below = np.flatnonzero(e <= lo * height)
    if below.size:
        d, e = d[: below[0]], e[: below[0]]
    m = (e > lo * height) & (e < hi * height)
    if m.sum() < 2 or np.ptp(d[m]) == 0.0:
        return float("nan")
    r = e[m] / height
    if method == "sech2":
        y = np.arccosh(1.0 / np.sqrt(r))  # = k X for eta = H sech^2(k X)
        return -2.0 * float(np.polyfit(d[m], y, 1)[0])  # as a slope of ln(eta): -2k
    return float(np.polyfit(d[m], np.log(e[m]), 1)[0])


def decay_coefficient(
    x_grid: ArrayLike,
    eta: ArrayLike,
    x_crest: float,
    height: float,
    depth: float,
    lo: float = 0.05,
    hi: float = 0.5,
    method: str = "sech2",
) -> tuple[float, float]:
    """Outskirts decay coefficient beta h (dimensionless) measured ahead of and behind the crest.

    Returns (ahead, behind), each beta h = 2 k h where the tail is fitted as
    eta ~ H sech^2(k X) ~ 4 H exp(-2 k X), X = |x - x_crest|: the number to compare with the
    theory's 2 alpha (SolitaryWave.decay_coefficient) and Stokes' beta h
    (SolitaryWave.decay_coefficient_stokes, fig. 13b).

    Window: on each side separately, the points from the crest outward up to the first one
    with eta <= lo*H, keeping those with lo*H < eta < hi*H (``height`` H, ``depth`` h, m).

    Methods (least-squares straight lines with a free intercept, so a small crest or height
    error does not bias the slope):

    * ``"sech2"`` (default): fit arccosh(sqrt(H/eta)) = k X + c, return 2 k h. Exact for a
      sech^2 profile on any window; far out it tends to the ln fit, so it measures the same
      exponential decay. On the exact Grimshaw third-order profile it gives 2 alpha within
      1 % for eps <= 0.4 (0.991 x 2 alpha, between Stokes' value and 2 alpha, at eps = 0.5).
    * ``"exp"``: fit ln(eta) = -beta X + c, return beta h = -slope h. On the default window
      (eta down to only 0.05 H) this reads ~10 % low for a sech^2 profile (0.897 x 2 alpha),
      because there sech^2 is not yet a pure exponential; use small lo, hi for it.

    NaN on a side with fewer than two usable points.
    """
    if method not in ("sech2", "exp"):
        raise ValueError(f"method must be 'sech2' or 'exp', got {method!r}")
    if not 0.0 < lo < hi <= 1.0:
        raise ValueError(f"need 0 < lo < hi <= 1, got lo={lo}, hi={hi}")
    xg = _flat(x_grid)
    e = _flat(eta)
    if xg.shape != e.shape:
        raise ValueError("x_grid and eta must have the same length")
    big_x = xg - float(x_crest)
    ahead = big_x >= 0.0
    behind = big_x <= 0.0
    s_ahead = _tail_slope(big_x[ahead], e[ahead], height, lo, hi, method)
    s_behind = _tail_slope(-big_x[behind], e[behind], height, lo, hi, method)
    return -s_ahead * depth, -s_behind * depth
