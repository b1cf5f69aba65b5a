"""Exact solutions of the bundled cases, to machine precision.

The film-flow start-up (the paper's eq. 2 with the source term restored,
erratum 1 in docs/numerics.md) solves ``V_t = nu V_yy + G`` on ``0 < y < H`` with
``V(0) = 0``, ``V_y(H) = 0``, ``V(y, 0) = 0``:

    V = G/(2 nu) y (2H - y) - sum_n 16 G H^2 / ((2n-1)^3 pi^3 nu) sin(l_n y) exp(-nu l_n^2 t),
    l_n = (2n-1) pi / (2H).

The series needs ``O((nu t / H^2)^(-1/2))`` terms for round-off accuracy, so at
small times the equivalent image sum of the short-time solution is used
instead: ``w = G t - V`` solves the heat equation with ``w(0, t) = G t``, whose
half-space solution is ``F(y) = 4 G t i2erfc(y / (2 sqrt(nu t)))``
(Carslaw & Jaeger 1959, 2.5), and the zero-gradient end at H is an even
image, so ``w = sum_m (-1)^m [F(2mH + y) + F(2(m+1)H - y)]``.
"""

from __future__ import annotations

import math

import numpy as np


def erfc(x: np.ndarray) -> np.ndarray:
    """The complementary error function (scipy.special, imported on first use: the series
    paths, which the bundled cases take at their output times, never need it)."""
    from scipy.special import erfc as _erfc

    return _erfc(x)


def erfcx(z: np.ndarray) -> np.ndarray:
    """The scaled complementary error function ``exp(z**2) erfc(z)``, complex arguments included."""
    from scipy.special import erfcx as _erfcx

    return _erfcx(z)


_TAIL = 40.0  # exp(-40) ~ 4e-18: modes or images beyond this decay are below round-off
_MAX_TERMS = 400
_STOKES_SERIES = 60  # the Stokes series is summed when it needs at most this many terms
_MAX_IMAGES = 100_000  # a safety bound; the image sums stop once their terms fall below round-off


_CHUNK = 1 << 22  # entries of the (points x terms) block summed at once: 32 MiB
_NEVER = 1 << 62  # the term count of a form that would need more terms than any sum can take


def _count(x: float) -> int:
    """``ceil(x)`` as a term count; ``_NEVER`` for an infinite or NaN estimate (that form is not used).

    At extreme times (or parameters) the dimensionless time underflows or overflows, and so do the
    estimates of the terms each form needs: ``ceil(inf)`` raised OverflowError.
    """
    return math.ceil(x) if x < _NEVER else _NEVER


def _ratio(a: float, b: float) -> float:
    """``a / b`` for positive ``a``, infinite where ``b`` underflowed to 0."""
    return a / b if b > 0 else math.inf


def _sine_series(y: np.ndarray, wavenumbers: np.ndarray, amp: np.ndarray) -> np.ndarray:
    """``sum_n amp_n sin(k_n y)`` at every ``y``, in blocks of bounded memory (not points x terms)."""
    y = np.asarray(y, dtype=float)
    flat = y.ravel()
    out = np.empty(flat.size)
    rows = max(1, _CHUNK // max(1, wavenumbers.size))
    for start in range(0, flat.size, rows):
        block = flat[start : start + rows]
        out[start : start + rows] = np.sin(np.multiply.outer(block, wavenumbers)) @ amp
    return out.reshape(y.shape)


def _i2erfc(x: np.ndarray) -> np.ndarray:
    """Second repeated integral of erfc: ``((1 + 2x^2) erfc x - 2x exp(-x^2)/sqrt(pi)) / 4``.

    Zero to round-off beyond x = 27 (``exp(-x^2)`` underflows); the argument is capped there, where
    ``x^2`` would overflow and ``inf * 0`` give NaN.
    """
    x = np.minimum(x, 40.0)
    return ((1.0 + 2.0 * x * x) * erfc(x) - 2.0 * x * np.exp(-x * x) / math.sqrt(math.pi)) / 4.0


def film_flow(y: np.ndarray, t: float, depth: float, nu: float, G: float) -> np.ndarray:
    """Start-up of a gravity-driven film: velocity at heights ``y`` and time ``t``.

    ``depth`` H, kinematic viscosity ``nu``, along-slope gravity ``G = g sin(theta)``.
    Exact to round-off at every ``t >= 0`` (``V = 0`` at ``t = 0``).
    """
    y = np.asarray(y, dtype=float)
    if t < 0:
        raise ValueError(f"time must be non-negative, got {t}")
    if t == 0:
        return np.zeros_like(y)
    H = depth
    rate = nu * (math.pi / (2.0 * H)) ** 2 * t  # decay exponent of the first mode
    n_terms = _count((math.sqrt(_ratio(_TAIL, rate)) + 1.0) / 2.0)
    if n_terms <= _MAX_TERMS:
        k = 2.0 * np.arange(1, n_terms + 1) - 1.0
        amp = 16.0 * G * H * H / (k**3 * math.pi**3 * nu) * np.exp(-rate * k * k)
        series = _sine_series(y, k * (math.pi / (2.0 * H)), amp)
        return G / (2.0 * nu) * y * (2.0 * H - y) - series
    L = 2.0 * H
    scale = 2.0 * math.sqrt(nu * t)
    if scale == 0:  # nu t underflowed: inside the film the state is still the initial one to round-off
        return np.zeros_like(y)
    n_images = _count(math.sqrt(_TAIL) * scale / L) + 1
    w = np.zeros_like(y)
    for m in range(n_images + 1):
        w += (-1) ** m * (_i2erfc((m * L + y) / scale) + _i2erfc(((m + 1) * L - y) / scale))
    return G * t * (1.0 - 4.0 * w)


# -- the other bundled cases ---------------------------------------------------
#
# Every solution below is a steady part plus a decaying eigenfunction series,
# and, for short times where the series needs many terms (its coefficients fall
# only like 1/n when the initial state jumps at a wall), an equivalent sum of
# half-space solutions and their images (Carslaw & Jaeger 1959, 2.5-2.6, 3.3).
# Both forms are exact; each call takes the one that needs fewer terms, and
# stops a form once its terms fall below exp(-_TAIL) of the leading one.


def _check_time(t: float) -> None:
    if not (t >= 0 and math.isfinite(t)):
        raise ValueError(f"time must be a finite non-negative number, got {t!r}")


def _terms(tau: float, first: float) -> tuple[int, int]:
    """Terms needed by the eigen-series and by the image sum at ``tau = kappa t / L**2``.

    The series' n-th term decays like ``exp(-(first * n)**2 tau)``; the m-th image
    sits ``~2 m L`` away and weighs ``exp(-(m L)**2 / (kappa t))``.
    """
    n_series = _count(math.sqrt(_ratio(_TAIL, tau)) / first) + 1
    n_images = _count(math.sqrt(_TAIL * tau)) + 1
    return n_series, n_images


def slab_step(y: np.ndarray, t: float, length: float, kappa: float, *, form: str = "auto") -> np.ndarray:
    """Unit step at one face of a slab: ``u_t = kappa u_yy``, ``u(0) = 0``, ``u(L) = 1``, ``u(y, 0) = 0``.

    Series (separation of variables; with V0 = 1 the start-up Couette flow of Morris et al. 1997):
    ``u = y/L + sum_n 2 (-1)**n / (n pi) sin(n pi y / L) exp(-kappa (n pi / L)**2 t)``.
    Images (Carslaw & Jaeger 1959, 3.3): with ``s = 2 sqrt(kappa t)``,
    ``u = sum_m erfc(((2m+1) L - y) / s) - erfc(((2m+1) L + y) / s)``.
    The series converges like 1/n at t = 0, so short times use the images.
    ``form`` = "series" or "images" forces one of the two (for checking one against the other).
    """
    y = np.asarray(y, dtype=float)
    _check_time(t)
    if t == 0:
        return np.zeros_like(y)
    L = length
    tau = kappa * t / L**2
    n_series, n_images = _terms(tau, math.pi)
    if _use_series(form, n_series, n_images):
        n = np.arange(1, n_series + 1, dtype=float)
        amp = 2.0 * (-1.0) ** n / (n * math.pi) * np.exp(-((n * math.pi) ** 2) * tau)
        return y / L + _sine_series(y, n * (math.pi / L), amp)
    s = 2.0 * math.sqrt(kappa * t)
    if s == 0:  # kappa t underflowed: inside the slab the state is still the initial one to round-off
        return np.zeros_like(y)
    u = np.zeros_like(y)
    for m in range(n_images + 1):
        u += erfc(((2 * m + 1) * L - y) / s) - erfc(((2 * m + 1) * L + y) / s)
    return u


def _use_series(form: str, n_series: int, n_images: int) -> bool:
    if form not in ("auto", "series", "images"):
        raise ValueError(f"form must be 'auto', 'series' or 'images', got {form!r}")
    return form == "series" or (form == "auto" and n_series <= n_images)


def slab_step_insulated(
    y: np.ndarray, t: float, length: float, kappa: float, *, form: str = "auto"
) -> np.ndarray:
    """Unit step at y = 0 of a slab insulated at y = L: ``u(0) = 1``, ``u_y(L) = 0``, ``u(y, 0) = 0``.

    Series (separation of variables, Dirichlet-Neumann; Carslaw & Jaeger 1959, with T0 = 1, Ti = 0):
    ``u = 1 - sum_n 4 / ((2n-1) pi) sin(l_n y) exp(-kappa l_n**2 t)``, ``l_n = (2n-1) pi / (2L)``.
    Images (odd about y = 0, even about y = L):
    ``u = sum_m (-1)**m [erfc((2mL + y) / s) + erfc((2(m+1)L - y) / s)]``.
    """
    y = np.asarray(y, dtype=float)
    _check_time(t)
    if t == 0:
        return np.zeros_like(y)
    L = length
    tau = kappa * t / L**2
    # the k = 2n-1 modes decay like exp(-(k pi/2)**2 tau): n terms reach k ~ 2n, as in slab_step
    n_series, n_images = _terms(tau, math.pi)
    if _use_series(form, n_series, n_images):
        k = 2.0 * np.arange(1, n_series + 1) - 1.0
        amp = 4.0 / (k * math.pi) * np.exp(-((k * math.pi / 2.0) ** 2) * tau)
        return 1.0 - _sine_series(y, k * (math.pi / (2.0 * L)), amp)
    s = 2.0 * math.sqrt(kappa * t)
    if s == 0:  # kappa t underflowed: the initial state to round-off
        return np.zeros_like(y)
    u = np.zeros_like(y)
    for m in range(n_images + 1):
        u += (-1) ** m * (erfc((2 * m * L + y) / s) + erfc((2 * (m + 1) * L - y) / s))
    return u


def couette(y: np.ndarray, t: float, depth: float, nu: float, plate_velocity: float) -> np.ndarray:
    """Start-up Couette flow: plate y = 0 at rest, plate y = L moving at V0 from t = 0, fluid at rest.

    ``v = V0 y/L + sum_n 2 V0 (-1)**n / (n pi) sin(n pi y/L) exp(-nu n**2 pi**2 t / L**2)``
    (Morris, Fox & Zhu 1997, J. Comput. Phys. 136:214), i.e. ``V0`` times :func:`slab_step`.
    """
    return plate_velocity * slab_step(y, t, depth, nu)


def poiseuille(y: np.ndarray, t: float, depth: float, nu: float, force: float) -> np.ndarray:
    """Start-up Poiseuille flow between plates y = 0 and y = L driven by a body force F from rest.

    ``v = F/(2 nu) y (L - y) - sum_{n>=0} 4 F L**2 / (nu pi**3 (2n+1)**3) sin((2n+1) pi y/L)
    exp(-(2n+1)**2 pi**2 nu t / L**2)`` (separation of variables; the commonly quoted form
    ``F/(2 nu) y (y - L) + sum ...`` of Morris, Fox & Zhu 1997 is minus this and solves
    ``v_t = nu v_yy - F``, as substituting it shows; tests/test_exact.py checks both). The
    channel is two mirrored films of depth L/2 (the same modes and coefficients), so this is
    :func:`film_flow` with H = L/2, which holds on the whole of 0 <= y <= L.
    """
    return film_flow(y, t, 0.5 * depth, nu, force)


def _stokes_shape(y: np.ndarray, depth: float, kappa_c: complex) -> np.ndarray:
    """``cosh(k (H - y)) / cosh(k H)`` written with decaying exponentials (no overflow)."""
    H = depth
    return (np.exp(-kappa_c * y) + np.exp(-kappa_c * (2.0 * H - y))) / (1.0 + np.exp(-2.0 * kappa_c * H))


def stokes_film_periodic(
    y: np.ndarray, t: float, depth: float, nu: float, amplitude: float, omega: float
) -> np.ndarray:
    """Periodic state of a film on a bed oscillating as ``U0 cos(omega t)``, free surface at y = H.

    ``u = Re[U0 exp(i omega t) cosh(k (H - y)) / cosh(k H)]``, ``k = (1 + i)/delta = sqrt(i omega / nu)``,
    ``delta = sqrt(2 nu / omega)``: Stokes' second problem (Stokes 1851, Trans. Camb. Phil. Soc. 9:8)
    on a film of finite depth, whose free surface ``u_y(H) = 0`` the cosh satisfies.
    """
    y = np.asarray(y, dtype=float)
    kappa_c = complex(np.sqrt(1j * omega / nu))
    return amplitude * np.real(np.exp(1j * omega * t) * _stokes_shape(y, depth, kappa_c))


def stokes_semi_infinite(y: np.ndarray, t: float, nu: float, amplitude: float, omega: float) -> np.ndarray:
    """Stokes' second problem, periodic state: ``u = U0 exp(-y/delta) cos(omega t - y/delta)``."""
    y = np.asarray(y, dtype=float)
    delta = math.sqrt(2.0 * nu / omega)
    return amplitude * np.exp(-y / delta) * np.cos(omega * t - y / delta)


def _stokes_half_space(x: np.ndarray, t: float, nu: float, omega: float) -> np.ndarray:
    """Half-space start-up, unit amplitude: ``u(0, t) = cos(omega t)`` for t > 0, ``u(x, 0) = 0``.

    ``u = Re[exp(i w t)/2 (exp(-k x) erfc(a - b) + exp(k x) erfc(a + b))]`` with
    ``a = x / (2 sqrt(nu t))``, ``b = sqrt(i w t)``, ``k x = 2 a b`` (Carslaw & Jaeger 1959, 2.6;
    the inverse Laplace transform of ``exp(-x sqrt(s/nu)) / (s - i w)``). Writing
    ``erfc(z) = exp(-z**2) erfcx(z)`` and ``exp(i w t - b**2) = 1`` gives the overflow-free
    ``u = Re[exp(-a**2) (erfcx(a - b) + erfcx(a + b))] / 2``.
    """
    a = x / (2.0 * math.sqrt(nu * t))
    b = complex(np.sqrt(1j * omega * t))
    with np.errstate(over="ignore", under="ignore"):  # far out (tiny t) exp(-a**2) is 0, as it should be
        return 0.5 * np.real(np.exp(-a * a) * (erfcx(a - b) + erfcx(a + b)))


def stokes_film_transient(
    y: np.ndarray, t: float, depth: float, nu: float, amplitude: float, omega: float
) -> np.ndarray:
    """The decaying part ``u - u_periodic`` of the start-up from rest (eigen-series).

    ``w = u - u_p`` solves the heat equation with ``w(0) = 0``, ``w_y(H) = 0`` and
    ``w(y, 0) = -u_p(y, 0) = -Re[U0 f(y)]``, ``f = cosh(k (H - y)) / cosh(k H)``. On the
    Dirichlet-Neumann eigenbasis ``sin(l_n y)``, ``l_n = (2n-1) pi / (2H)``, Green's
    identity with ``f'' = k**2 f``, ``f(0) = 1``, ``f'(H) = 0`` gives
    ``(2/H) int_0^H f sin(l_n y) dy = (2/H) l_n / (l_n**2 + k**2)``, whose real part with
    ``k**2 = i omega / nu`` is ``(2/H) l_n**3 / (l_n**4 + (omega/nu)**2)``. Hence

        w = -U0 sum_n (2/H) l_n**3 / (l_n**4 + (omega/nu)**2) sin(l_n y) exp(-nu l_n**2 t).

    (Derived here; checked in the tests against a Duhamel integral of the step response.)
    """
    y = np.asarray(y, dtype=float)
    H = depth
    rate = nu * (math.pi / (2.0 * H)) ** 2 * t
    n_terms = math.ceil((math.sqrt(_TAIL / rate) + 1.0) / 2.0) if rate > 0 else 200_000
    lam = (2.0 * np.arange(1, n_terms + 1) - 1.0) * math.pi / (2.0 * H)
    amp = 2.0 / H * lam**3 / (lam**4 + (omega / nu) ** 2) * np.exp(-nu * lam**2 * t)
    return -amplitude * _sine_series(y, lam, amp)


def stokes_film(
    y: np.ndarray, t: float, depth: float, nu: float, amplitude: float, omega: float, *, form: str = "auto"
) -> np.ndarray:
    """Start-up from rest of a film on a bed oscillating as ``U0 cos(omega t)``, free surface at y = H.

    ``u_t = nu u_yy``, ``u(0, t) = U0 cos(omega t)`` for t > 0, ``u_y(H, t) = 0``, ``u(y, 0) = 0``.
    ``u`` is the periodic state (:func:`stokes_film_periodic`) plus the decaying series of
    :func:`stokes_film_transient`; at short times, where that series needs many terms, the
    equivalent image sum of the half-space start-up ``S`` (:func:`_stokes_half_space`),
    ``u = U0 sum_m (-1)**m [S(2mH + y) + S(2(m+1)H - y)]`` (odd images about the bed, even about
    the surface) is used instead. ``form`` = "series" or "images" forces one of the two.
    """
    y = np.asarray(y, dtype=float)
    _check_time(t)
    if t == 0:
        return np.zeros_like(y)
    H = depth
    tau = nu * t / H**2
    n_series = _count((math.sqrt(_ratio(_TAIL, tau * (math.pi / 2.0) ** 2)) + 1.0) / 2.0)
    if _use_series(form, n_series, _STOKES_SERIES):
        return stokes_film_periodic(y, t, H, nu, amplitude, omega) + stokes_film_transient(
            y, t, H, nu, amplitude, omega
        )
    if nu * t == 0:  # underflowed: the fluid is still at rest to round-off
        return np.zeros_like(y)
    u = np.zeros_like(y)
    lead = None
    for m in range(_MAX_IMAGES):
        pair = _stokes_half_space(2 * m * H + y, t, nu, omega) + _stokes_half_space(
            2 * (m + 1) * H - y, t, nu, omega
        )
        u += (-1) ** m * pair
        size = float(np.max(np.abs(pair))) if pair.size else 0.0
        lead = size if lead is None else max(lead, size)
        if m > 0 and size <= math.exp(-_TAIL) * max(lead, 1e-300):
            break
    return amplitude * u


def heat_dirichlet(
    y: np.ndarray, t: float, length: float, alpha: float, t_bottom: float, t_top: float, t_initial: float
) -> np.ndarray:
    """Heat conduction in a slab with fixed face temperatures: T(0) = T0, T(L) = T1, T(y, 0) = Ti.

    ``T = T0 + (T1 - T0) y/L + sum_n 2/(n pi) [(Ti - T0) - (Ti - T1)(-1)**n] sin(n pi y/L)
    exp(-alpha n**2 pi**2 t/L**2)`` (separation of variables; Carslaw & Jaeger 1959), evaluated
    by superposition as ``Ti + (T0 - Ti) u(L - y) + (T1 - Ti) u(y)`` with ``u`` the unit step of
    :func:`slab_step`.
    """
    y = np.asarray(y, dtype=float)
    _check_time(t)
    if t == 0:
        return np.full_like(y, t_initial)
    return (
        t_initial
        + (t_bottom - t_initial) * slab_step(length - y, t, length, alpha)
        + (t_top - t_initial) * slab_step(y, t, length, alpha)
    )


def heat_neumann(
    y: np.ndarray, t: float, length: float, alpha: float, t_bottom: float, t_initial: float
) -> np.ndarray:
    """Heat conduction in a slab held at T0 at y = 0 and insulated at y = L, from T(y, 0) = Ti.

    ``T = T0 + (Ti - T0) sum_n 4/((2n-1) pi) sin(l_n y) exp(-alpha l_n**2 t)``,
    ``l_n = (2n-1) pi / (2L)`` (separation of variables; Carslaw & Jaeger 1959), i.e.
    ``Ti + (T0 - Ti) u`` with ``u`` the unit step of :func:`slab_step_insulated`.
    """
    y = np.asarray(y, dtype=float)
    _check_time(t)
    if t == 0:
        return np.full_like(y, t_initial)
    return t_initial + (t_bottom - t_initial) * slab_step_insulated(y, t, length, alpha)


def advection_diffusion(
    x: np.ndarray, t: float, length: float, velocity: float, nu: float, amplitude: float, wavenumber: int
) -> np.ndarray:
    """``u_t + c u_x = nu u_xx`` on a periodic interval from ``u(x, 0) = A sin(2 pi k x / L)``.

    One Fourier mode, advected and damped: ``u = A exp(-nu q**2 t) sin(q (x - c t))``
    with ``q = 2 pi k / L``.
    """
    _check_time(t)
    q = 2.0 * math.pi * wavenumber / length
    return amplitude * math.exp(-nu * q * q * t) * np.sin(q * (np.asarray(x, dtype=float) - velocity * t))


def burgers_sine(x: np.ndarray, t: float, length: float, nu: float, amplitude: float = 1.0) -> np.ndarray:
    """Viscous Burgers ``u_t + u u_x = nu u_xx``, ``u(0) = u(L) = 0``, from ``u(x, 0) = U sin(pi x / L)``.

    The Cole-Hopf transformation (Cole 1951; Hopf 1950) ``u = -2 nu theta_x / theta``
    turns it into the heat equation for ``theta``, with
    ``theta(x, 0) = exp(k cos(pi x / L))`` (up to a factor) and ``k = U L / (2 pi nu)``.
    Two exact forms are evaluated:

    * the Fourier series (the generating function of the modified Bessel
      functions ``I_n``)::

          u = (4 pi nu / L) sum_n n I_n(k) e^(-nu (n pi / L)**2 t) sin(n pi x / L) / theta,
          theta = I_0(k) + 2 sum_n I_n(k) e^(-nu (n pi / L)**2 t) cos(n pi x / L);

      it is accurate while ``theta`` varies little along x: where ``theta`` is
      ``exp(-2 k_t)`` times its largest value (``k_t = k e^(-nu pi**2 t / L**2)``),
      its sum cancels to that fraction and loses as many digits;
    * the heat-kernel integral ``theta = int G(x - s, t) exp(k cos(pi s / L)) ds``
      over the line (the initial state is its own even, 2L-periodic extension),
      so ``u = int (x - s)/t w(s) ds / int w(s) ds`` with positive weights
      ``w = exp(k cos(pi s / L) - (x - s)**2 / (4 nu t))``: a mean of
      ``(x - s)/t``, summed by the trapezoid rule (spectrally accurate for
      this smooth, Gaussian-decaying integrand) with no cancellation.

    The series is used once ``k_t < 1/2`` (at most half a digit lost), the
    integral before; both are exact to round-off (the tests compare them).
    At times so short that ``t (nu (pi/L)**2 + |U| pi / L)`` is below 2e-6 the
    integral's mean of ``(x - s)/t`` loses digits as ``sqrt(nu / t)``, and the
    Taylor series in t to second order, whose first neglected term is below
    round-off there, is used instead (:func:`_burgers_short`).
    At ``t = 0`` the initial state itself is returned.
    """
    _check_time(t)
    if not (nu > 0 and length > 0):
        raise ValueError(f"nu and length must be positive, got nu = {nu!r}, length = {length!r}")
    xa = np.asarray(x, dtype=float)
    if t == 0.0 or amplitude == 0.0:
        return amplitude * np.sin(np.pi * xa / length)
    rate = nu * (math.pi / length) ** 2 + abs(amplitude) * math.pi / length
    if t * rate <= _BURGERS_TAYLOR:
        return _burgers_short(xa, t, length, nu, amplitude)
    k = amplitude * length / (2.0 * math.pi * nu)
    if abs(k) * math.exp(-nu * (math.pi / length) ** 2 * t) < 0.5:
        return _burgers_series(xa, t, length, nu, k)
    return _burgers_integral(xa, t, length, nu, k, amplitude)


#: ``t`` times the initial state's rate below which :func:`burgers_sine` takes its Taylor series
#: in t: its first neglected term, ``(t rate)**3``, is then below round-off, while the
#: heat-kernel integral loses digits as ``sqrt(nu / t)`` (it gave 1e137 for 1 m/s at t = 1e-300 s)
_BURGERS_TAYLOR = 2e-6
#: most terms of the Cole-Hopf series, or nodes of its integral, one evaluation may take: beyond,
#: the Reynolds number is too high for the exact solution (1e10 m/s asked numpy for 400 GB)
_BURGERS_MAX_POINTS = 2_000_000


def _burgers_short(x: np.ndarray, t: float, length: float, nu: float, amplitude: float) -> np.ndarray:
    """Taylor series ``u0 + t u_t + t**2 / 2 u_tt`` about t = 0, the derivatives from the PDE.

    With ``u0 = U sin(a x)``, ``a = pi / L``: ``u_t = -nu a**2 U sin(a x) - U**2 a sin(2 a x) / 2``
    and ``u_tt = nu (u_t)_xx - (u0 u_t)_x``.
    """
    a, U = math.pi / length, amplitude
    s, c = np.sin(a * x), np.cos(a * x)
    s2, c2 = np.sin(2.0 * a * x), np.cos(2.0 * a * x)
    u0, u0x = U * s, U * a * c
    ut = -nu * a * a * U * s - 0.5 * U * U * a * s2
    utx = -nu * a**3 * U * c - U * U * a * a * c2
    utxx = nu * a**4 * U * s + 2.0 * U * U * a**3 * s2
    utt = nu * utxx - (u0x * ut + u0 * utx)
    return u0 + t * ut + 0.5 * t * t * utt


def _burgers_series(x: np.ndarray, t: float, length: float, nu: float, k: float) -> np.ndarray:
    from scipy.special import ive

    ka = abs(k)
    terms = 60 + 12 * math.sqrt(ka)
    if not terms <= _BURGERS_MAX_POINTS:
        raise ValueError(
            f"the Cole-Hopf series at U L / (2 pi nu) = {k:.3g} needs {terms:.3g} terms, more than"
            f" {_BURGERS_MAX_POINTS:.0e}: the Reynolds number is too high for the exact solution"
        )
    n = np.arange(1, int(terms) + 1, dtype=float)
    decay = np.exp(-nu * (n * math.pi / length) ** 2 * t)
    In = ive(n, ka) / ive(0, ka) * decay
    if k < 0:  # I_n(-k) = (-1)^n I_n(k)
        In = In * (-1.0) ** n
    keep = In > 1e-18 * In.max(initial=0.0)
    n, In = n[keep], In[keep]
    phase = np.pi * np.outer(x.ravel(), n) / length
    num = np.sin(phase) @ (n * In)
    den = 1.0 + 2.0 * (np.cos(phase) @ In)
    return ((4.0 * math.pi * nu / length) * num / den).reshape(x.shape)


def _burgers_integral(
    x: np.ndarray, t: float, length: float, nu: float, k: float, amplitude: float
) -> np.ndarray:
    width = math.sqrt(4.0 * nu * t)  # of the heat kernel
    if width == 0:  # nu t underflowed: the initial state to round-off
        return amplitude * np.sin(np.pi * x / length)
    z_max = math.sqrt(2.0 * abs(k) + 46.0)  # weights below exp(-46) of the largest beyond it
    # resolve the Gaussian, the curvature k cos adds, and the oscillation of cos over the range
    dz = min(0.1, 0.25 / math.sqrt(1.0 + 2.0 * math.pi * abs(amplitude) * t / length))
    dz = min(dz, length / (10.0 * math.pi * width))
    points = 2.0 * z_max / dz
    if not points <= _BURGERS_MAX_POINTS:
        raise ValueError(
            f"the Cole-Hopf integral at U L / (2 pi nu) = {k:.3g}, t = {t:.3g} s needs {points:.3g}"
            f" quadrature points, more than {_BURGERS_MAX_POINTS:.0e}: the Reynolds number is too high"
            " for the exact solution"
        )
    z = np.arange(-z_max, z_max + dz / 2, dz)
    flat = x.ravel()
    u = np.empty(flat.size)
    rows = max(1, _CHUNK // z.size)  # the (points x nodes) block in bounded memory
    for start in range(0, flat.size, rows):
        s = flat[start : start + rows, None] - width * z[None, :]
        phi = k * np.cos(np.pi * s / length) - z[None, :] ** 2
        w = np.exp(phi - phi.max(axis=1, keepdims=True))
        u[start : start + rows] = (w @ z) / w.sum(axis=1) * (width / t)
    return u.reshape(x.shape)
