"""Symbolic checks of the kernel identities, for every registered kernel.

Each kernel gives its shape exactly through :meth:`Kernel.symbolic`:
``(q, sigma, [(lo, hi, w_expr), ...])``, the pieces of ``w(q)`` on
``q >= 0`` (``W(q) = sigma * w(q)`` in units of h = 1; the 1D kernel is the
even extension ``W(|x|)``). From that form SymPy proves

* **support**: the pieces run contiguously from q = 0 to ``kernel.support``;
  the numeric W, dW/dr, d2W/dr2 are exactly 0 for ``r >= support * h``; and
  ``w(R-) = 0`` when the kernel declares itself continuous;
* **normalisation**: ``integral W dx = 2 sigma integral_0^R w dq = 1``;
* **first moment**: ``integral x W(|x|) dx = 0`` over [-R, R] (zero by
  symmetry; integrated piece by piece on both halves all the same);
* **Brookshaw moment**: ``-integral |x| W'(|x|) dx = 1``, the identity that
  normalises the Brookshaw and Morris Laplacians
  (``integral F(|x|) (f(x0+x) - f(x0)) dx = f''/2`` with ``F = -W'/r``; docs/kernels.md);
* **continuity**: at every breakpoint, including q = 0 (where the odd
  derivatives of the even extension must vanish) and q = R (against the zero
  beyond), the first derivative order that jumps; the class is that order
  minus one, and the smallest class must equal the declared ``continuity``
  (the "class" column of docs/kernels.md);
* **numeric W, dW/dr, d2W/dr2**: the kernel's own float functions agree with
  the symbolic ones evaluated at 40 digits, to ``REL_TOL`` (1e-13) of the
  largest magnitude of that function, at many r (around every breakpoint too)
  and several h.

It also reports the second moment ``M2 = integral x^2 W dx`` (units h^2) and
compares it with the closed forms tabulated in docs/kernels.md for the built-in kernels.

Exact zeros: a difference is zero when ``sympy.simplify`` gives 0; a
transcendental difference it cannot reduce (as for the Gaussian) is
evaluated to 60 significant digits and accepted below 1e-45 times the largest
term of its expression: the tolerance follows the kernel's own scale, so a
jump of ``108 exp(-81)`` (1e-34 of a kernel whose value is 1) is a jump.

SymPy is imported here only, when a check runs, never by a simulation.
Command line: ``sph1d check-kernel NAME ...`` or ``sph1d check-kernel --all``;
without the ``sph1d`` command, ``python -c "from sph1d.kernel_checks import
main; main(['cubic'])"``.
"""

from __future__ import annotations

import functools
import math
import sys
from collections.abc import Callable, Iterable, Sequence
from fractions import Fraction
from typing import Any

import attrs
import numpy as np

from . import kernels
from .errors import SPH1DError
from .kernels import IncompleteKernelError

#: Relative tolerance of the numeric-vs-symbolic comparison, as a fraction of
#: the largest |W|, |W'| or |W''| over the samples: a few hundred ulps, well
#: above the rounding of a well-conditioned float evaluation (measured
#: <= 1.5e-14 for the built-ins) and far below any formula error.
REL_TOL = 1e-13
#: Digits and threshold of the numeric zero test used when simplify cannot decide.
ZERO_DIGITS = 60
#: a value is zero when below this fraction of the largest term of its expression: far below
#: any jump a kernel can have (a jump of 1e-34 relative to the kernel's scale is a jump) and far
#: above the round-off of a ZERO_DIGITS evaluation
ZERO_TOL = 1e-45
#: Multiples of the base h at which the numeric functions are compared.
H_FACTORS = (1.0, 0.37, 0.0123, 3.7)
#: M2 = integral q^2 W dq of the built-ins, in closed form (the M2 column of docs/kernels.md).
REFERENCE_M2 = {
    "cubic": Fraction(1, 3),
    "quartic": Fraction(5, 12),
    "quintic": Fraction(1, 2),
    "wendland_c2": Fraction(8, 21),
    "wendland_c4": Fraction(4, 15),
    "wendland_c6": Fraction(8, 39),
}
#: Highest derivative order tried at a breakpoint of a non-polynomial piece.
MAX_ORDER = 8


class SymPyMissingError(SPH1DError, ImportError):
    """SymPy, needed by the kernel checks only, is not installed."""


def _sympy() -> Any:
    try:
        import sympy
    except ImportError:
        raise SymPyMissingError(
            "the kernel checks need SymPy, which is not installed; install it with `pip install sph1d[check]`"
        ) from None
    return sympy


@attrs.frozen
class CheckResult:
    """One check: its name, whether it passed, and what was found.

    ``value`` carries the finding for programs: the SymPy value of an identity,
    the worst relative error of a numeric comparison, or, for the continuity,
    a tuple of ``(breakpoint, class, exact)`` (class ``math.inf`` for C^inf;
    ``exact`` False when the class is only a lower bound).
    """

    name: str
    passed: bool
    detail: str
    value: Any = attrs.field(default=None, eq=False, repr=False)


def _as_tuple(checks: Iterable[CheckResult]) -> tuple[CheckResult, ...]:
    return tuple(checks)


@attrs.frozen
class KernelReport:
    """The checks of one kernel."""

    kernel: str
    checks: tuple[CheckResult, ...] = attrs.field(converter=_as_tuple)
    origin: str = ""

    @property
    def ok(self) -> bool:
        """True when every check passed."""
        return all(c.passed for c in self.checks)

    @property
    def failed(self) -> list[CheckResult]:
        return [c for c in self.checks if not c.passed]

    def __getitem__(self, name: str) -> CheckResult:
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(name)

    def format(self) -> str:
        """A readable text table, one row per check."""
        head = f"kernel {self.kernel}" + (f" ({self.origin})" if self.origin else "")
        width = max([len(c.name) for c in self.checks] + [5])
        lines = [head, f"  {'check':<{width}}  result  detail"]
        for c in self.checks:
            lines.append(f"  {c.name:<{width}}  {'pass' if c.passed else 'FAIL':<6}  {c.detail}")
        n_bad = len(self.failed)
        lines.append(
            f"  -> all {len(self.checks)} checks passed"
            if n_bad == 0
            else f"  -> {n_bad} of {len(self.checks)} checks FAILED: {', '.join(c.name for c in self.failed)}"
        )
        return "\n".join(lines)


# -- the symbolic form -------------------------------------------------------------------------------


@attrs.frozen
class _Form:
    """A kernel's symbolic form, with the helpers the checks share."""

    sp: Any
    q: Any
    sigma: Any
    pieces: list[tuple[Any, Any, Any]]

    @property
    def support(self) -> Any:
        return self.pieces[-1][1]

    @property
    def breaks(self) -> list[Any]:
        """0, the interior breakpoints and R."""
        return [self.pieces[0][0]] + [hi for _, hi, _ in self.pieces]

    def integral(self, f: Callable[[Any], Any]) -> Any:
        """``2 sigma sum_pieces integral_lo^hi f(w) dq`` (the even extension over [-R, R])."""
        sp = self.sp
        total = sum(sp.integrate(f(e), (self.q, lo, hi)) for lo, hi, e in self.pieces)
        return 2 * self.sigma * total

    def is_polynomial(self, e: Any) -> bool:
        return bool(e.is_polynomial(self.q))


def _is_zero(sp: Any, e: Any) -> tuple[bool, str]:
    """Whether ``e`` (a number) is 0: exactly by simplify, else to ZERO_DIGITS digits."""
    e = sp.sympify(e)
    if e == 0:
        return True, "exact"
    s = sp.simplify(e)
    if s == 0:
        return True, "exact"
    if s.free_symbols:
        return False, f"not a number: {s}"
    v = complex(sp.N(s, ZERO_DIGITS))
    # the scale of the expression: its largest term (a sum of O(1) terms that cancels to 1e-50 is
    # zero; a lone term of 1e-34, such as exp(-81), is not)
    scale = max((abs(complex(sp.N(term, 20))) for term in sp.Add.make_args(s)), default=0.0)
    if abs(v) <= ZERO_TOL * scale:
        return True, f"|difference| < {ZERO_TOL:g} x its largest term at {ZERO_DIGITS} digits"
    return False, f"difference {_show(sp, s)}"


def _show(sp: Any, v: Any) -> str:
    """A short text form: exact when rational or small, else 16 digits."""
    v = sp.nsimplify(v) if isinstance(v, float) else sp.sympify(v)
    if v.is_Rational or len(str(v)) <= 24:
        return str(v)
    return str(sp.N(v, 16))


def _at(sp: Any, e: Any, q: Any, b: Any, side: str) -> Any:
    """``e`` at ``q = b``, by substitution or, where that is undefined, the one-sided limit."""
    v = e.subs(q, b)
    if v.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
        v = sp.limit(e, q, b, dir=side)
    return v


# -- individual checks -------------------------------------------------------------------------------


def _check_support(f: _Form, kernel: kernels.Kernel, hs: Sequence[float]) -> CheckResult:
    sp, problems, notes = f.sp, [], []
    if f.pieces[0][0] != 0:
        problems.append(f"first piece starts at {f.pieces[0][0]}, not 0")
    for (_, hi, _), (lo, _, _) in zip(f.pieces, f.pieces[1:], strict=False):
        if lo != hi:
            problems.append(f"pieces not contiguous at {hi} / {lo}")
    for lo, hi, _ in f.pieces:
        if not bool(hi > lo):
            problems.append(f"empty or reversed piece [{lo}, {hi})")
    R = float(f.support)
    if not math.isclose(R, float(kernel.support), rel_tol=1e-15, abs_tol=0.0):
        problems.append(f"last piece ends at {f.support} but kernel.support = {kernel.support}")
    notes.append(f"pieces {' '.join(f'[{lo},{hi})' for lo, hi, _ in f.pieces)}")
    n = 0
    for h in hs:
        k = _with_h(kernel, h)
        rad = k.support * h
        r = np.array([rad, np.nextafter(rad, np.inf), np.nextafter(np.nextafter(rad, np.inf), np.inf)])
        r = np.concatenate([r, rad * np.array([1 + 1e-12, 1.001, 1.5, 3.0]), np.linspace(rad, 10 * rad, 50)])
        # only r >= support * h in exact arithmetic: fl(support * h) itself may lie an ulp inside
        edge = Fraction(k.support) * Fraction(h)
        r = r[[Fraction(float(x)) >= edge for x in r]]
        n += r.size
        for label, fn in (("W", k.W), ("dW", k.dW), ("d2W", k.d2W)):
            try:
                v = np.asarray(fn(r), dtype=float)
            except NotImplementedError:
                continue  # reported by the numeric check
            if np.any(v != 0):
                i = int(np.flatnonzero(v != 0)[0])
                problems.append(f"{label}({r[i]!r}) = {v[i]!r} != 0 beyond the support (h = {h:g})")
                break
    notes.append(f"W, dW, d2W = 0 for r >= {kernel.support:g}h ({n} samples)")
    declared = getattr(kernel, "continuity", None)
    if isinstance(declared, int) and declared >= 0:
        end = _at(sp, f.pieces[-1][2], f.q, f.support, "-")
        zero, _ = _is_zero(sp, end)
        if zero:
            notes.append(f"w({f.support}-) = 0")
        else:
            problems.append(f"w({f.support}-) = {_show(sp, end)}, but the kernel declares C{declared}")
    return CheckResult("support", not problems, "; ".join(problems) if problems else "; ".join(notes))


def _identity(name: str, value: Any, target: Any, label: str, sp: Any) -> CheckResult:
    zero, how = _is_zero(sp, value - target)
    shown = _show(sp, sp.simplify(value))
    detail = f"{label} = {shown}" + (f" ({how})" if zero else f", expected {target}")
    return CheckResult(name, zero, detail, value)


def _check_normalisation(f: _Form) -> CheckResult:
    res = _identity("normalisation", f.integral(lambda e: e), 1, "2 sigma int_0^R w dq", f.sp)
    if not res.passed and f.sigma.has(f.sp.Float):
        res = attrs.evolve(res, detail=res.detail + " (sigma is a float: give it exactly in symbolic())")
    return res


def _check_first_moment(f: _Form, kernel: Any = None) -> CheckResult:
    """Zero first moment: symbolically of the even extension, and numerically of ``kernel.W``.

    The symbolic part holds for any even extension; the numeric part is what can
    fail: a kernel whose ``W(r)`` is not even in ``r`` (a plugin that forgot
    ``abs``) has a non-zero ``int x W(x) dx``, measured by Gauss-Legendre
    quadrature on each piece, relative to ``int |x| W(x) dx``.
    """
    sp = f.sp
    x = sp.Symbol("x", real=True)
    total = 0
    for lo, hi, e in f.pieces:
        total += sp.integrate(x * e.subs(f.q, x), (x, lo, hi))  # right half
        total += sp.integrate(x * e.subs(f.q, -x), (x, -hi, -lo))  # left half, W(|x|) = w(-x)
    res = _identity("first moment", f.sigma * total, 0, "int_-R^R x W(|x|) dx", sp)
    if kernel is None or not res.passed:
        return res
    nodes, weights = np.polynomial.legendre.leggauss(64)
    h = float(kernel.h)
    odd = absolute = 0.0
    for lo, hi, _ in f.pieces:
        a, b = float(lo) * h, float(hi) * h
        xs = 0.5 * (b - a) * nodes + 0.5 * (a + b)
        ws = 0.5 * (b - a) * weights
        for sign in (1.0, -1.0):
            wx = np.asarray(kernel.W(sign * xs), dtype=float)
            odd += float(np.sum(ws * sign * xs * wx))
            absolute += float(np.sum(ws * xs * np.abs(wx)))
    rel = abs(odd) / absolute if absolute > 0 else abs(odd)
    ok = rel < 1e-12
    detail = (
        res.detail
        + f"; numeric int x W(x) dx / int |x| W dx = {rel:.1e}"
        + ("" if ok else " (W is not even)")
    )
    return CheckResult("first moment", ok, detail, res.value)


def _check_brookshaw(f: _Form) -> CheckResult:
    sp = f.sp
    value = -f.integral(lambda e: f.q * sp.diff(e, f.q))
    return _identity("brookshaw moment", value, 1, "-int_-R^R |x| W'(|x|) dx", sp)


def _jump_orders(f: _Form, b: Any, index: int, max_order: int) -> tuple[float, bool]:
    """``(class, exact)`` at breakpoint ``b`` (index into f.breaks).

    ``exact`` is False when no jump was found up to the highest order tried
    (the class is then a lower bound) and True otherwise; a breakpoint between
    polynomial pieces with no jump up to their degree is C^inf (exact).
    """
    sp, q = f.sp, f.q
    last = len(f.breaks) - 1
    if index == 0:
        left, right = None, f.pieces[0][2]
    elif index == last:
        left, right = f.pieces[-1][2], sp.Integer(0)
    else:
        left, right = f.pieces[index - 1][2], f.pieces[index][2]
    exprs = [e for e in (left, right) if e is not None]
    poly = all(f.is_polynomial(e) for e in exprs)
    top = max(sp.degree(e, q) if e != 0 else 0 for e in exprs) if poly else max_order
    dl = left
    dr = right
    for k in range(int(top) + 1):
        if index == 0:
            # even extension: the k-th derivative from the left is (-1)^k times that from the right
            jump = 0 if k % 2 == 0 else 2 * _at(sp, dr, q, b, "+")
        else:
            jump = _at(sp, dr, q, b, "+") - _at(sp, dl, q, b, "-")
        if not _is_zero(sp, jump)[0]:
            return k - 1, True
        dr = sp.diff(dr, q)
        dl = sp.diff(dl, q) if dl is not None else None
    return (math.inf, True) if poly else (top, False)


def _class_text(c: float, exact: bool) -> str:
    if c == math.inf:
        return "C^inf"
    return f"C^{int(c)}" if exact else f">=C^{int(c)}"


def _check_continuity(f: _Form, kernel: kernels.Kernel) -> CheckResult:
    declared = getattr(kernel, "continuity", None)
    if not isinstance(declared, int):
        return CheckResult("continuity", False, f"the kernel declares no integer continuity ({declared!r})")
    max_order = max(MAX_ORDER, declared + 2)
    found = [_jump_orders(f, b, i, max_order) for i, b in enumerate(f.breaks)]
    per = ", ".join(f"q={b}: {_class_text(c, ex)}" for b, (c, ex) in zip(f.breaks, found, strict=True))
    c_min, ex_min = min(found, key=lambda t: (t[0], not t[1]))
    ok = ex_min and c_min == declared
    verdict = f"class {_class_text(c_min, ex_min)}, declared C^{declared}"
    value = tuple((b, c, ex) for b, (c, ex) in zip(f.breaks, found, strict=True))
    return CheckResult("continuity", ok, f"{per} -> {verdict}", value)


def _lambdified(f: _Form, order: int) -> list[Callable[[Any], Any]]:
    sp = f.sp
    return [sp.lambdify(f.q, f.sigma * sp.diff(e, f.q, order), modules="mpmath") for _, _, e in f.pieces]


def _sample_q(f: _Form) -> np.ndarray:
    """q at which the numeric functions are compared: a grid past R, and every breakpoint's neighbourhood."""
    R = float(f.support)
    qs = [np.linspace(0.0, 1.25 * R, 301)]
    for b in (float(x) for x in f.breaks):
        for d in (0.0, 1e-12, 1e-9, 1e-6, 1e-3):
            qs.append(np.array([b - d * max(b, 1.0), b + d * max(b, 1.0)]))
        qs.append(np.array([np.nextafter(b, -np.inf), np.nextafter(b, np.inf)]))
    q = np.concatenate(qs)
    return np.unique(q[q >= 0])


def _check_numeric(f: _Form, kernel: kernels.Kernel, hs: Sequence[float], order: int) -> CheckResult:
    """The float W (order 0), dW/dr (1) or d2W/dr2 (2) against the symbolic one at 40 digits."""
    import mpmath

    label = ("W", "dW/dr", "d2W/dr2")[order]
    name = f"numeric {label}"
    funcs = _lambdified(f, order)
    lo = np.array([float(a) for a, _, _ in f.pieces])
    hi = np.array([float(b) for _, b, _ in f.pieces])
    breaks = np.array([float(b) for b in f.breaks])
    q_base = _sample_q(f)
    worst, where, n = 0.0, "", 0
    for h in hs:
        k = _with_h(kernel, h)
        fn = (k.W, k.dW, k.d2W)[order]
        r = q_base * h
        try:
            num = np.asarray(fn(r), dtype=float)
        except NotImplementedError:
            return CheckResult(name, False, f"{type(kernel).__name__} does not implement {label}")
        if num.shape != r.shape:
            return CheckResult(name, False, f"{label} of an array of shape {r.shape} has shape {num.shape}")
        qf = np.abs(r) / h  # the q the kernel itself evaluates
        refs: list[list[float]] = []
        with mpmath.workdps(40):
            hm = mpmath.mpf(h)
            scale = hm ** (order + 1)
            for x in qf:
                xm = mpmath.mpf(float(x))
                beyond = False
                # the piece holding x (none beyond R, where W = 0); within 4 ulp of a breakpoint
                # both neighbours, since there a derivative of order above the class may jump
                cand = set(np.flatnonzero((lo <= x) & (x < hi)).tolist())
                for j in np.flatnonzero(np.abs(breaks - x) <= 4 * np.spacing(max(x, 1.0))).tolist():
                    cand.update({j - 1, j} & set(range(len(funcs))))
                    beyond = beyond or j == len(funcs)
                vals = [float(funcs[i](xm) / scale) for i in sorted(cand)]
                if beyond or x >= hi[-1]:
                    vals.append(0.0)
                refs.append(vals)
        mag = max(max(abs(v) for v in vals) for vals in refs) or 1.0
        err = np.array([min(abs(a - v) for v in vals) for a, vals in zip(num, refs, strict=True)]) / mag
        n += r.size
        i = int(np.argmax(err))
        if err[i] > worst or not where:
            worst, where = float(err[i]), f"q = {float(qf[i])!r}, h = {h:g}"
    ok = worst <= REL_TOL
    detail = (
        f"max |num - sym| / max|{label}| = {worst:.1e} at {where} (tol {REL_TOL:g}; {n} samples, {len(hs)} h)"
    )
    return CheckResult(name, ok, detail, worst)


def _check_m2(f: _Form, name: str, reference: bool) -> CheckResult:
    sp = f.sp
    m2 = sp.simplify(f.integral(lambda e: f.q**2 * e))
    shown = _show(sp, m2)
    if reference and name in REFERENCE_M2:
        ref = REFERENCE_M2[name]
        zero, _ = _is_zero(sp, m2 - sp.Rational(ref.numerator, ref.denominator))
        relation = "=" if zero else "!="
        detail = f"M2 = {shown} ({relation} {ref}, the table in docs/kernels.md)"
        return CheckResult("second moment", zero, detail, m2)
    return CheckResult("second moment", True, f"M2 = {shown} (informational)", m2)


# -- driver ------------------------------------------------------------------------------------------


def _with_h(kernel: kernels.Kernel, h: float) -> kernels.Kernel:
    return kernel if h == kernel.h else attrs.evolve(kernel, h=h)


def _name_and_kernel(spec: Any, h: float) -> tuple[str, kernels.Kernel]:
    kernel = kernels.create(spec, h=h) if isinstance(spec, (str, type)) else kernels.create(spec)
    cls = type(kernel)
    name = spec if isinstance(spec, str) else cls.__dict__.get("registered_name", cls.__qualname__)
    return name, kernel


def _exact(sp: Any, b: Any) -> Any:
    """A breakpoint as an exact SymPy number (a float becomes the rational it stores)."""
    b = sp.sympify(b)
    return sp.Rational(float(b)) if isinstance(b, sp.Float) else b


def _safe(name: str, fn: Callable[[], CheckResult]) -> CheckResult:
    """Run one check; an exception (say, a plugin form SymPy cannot handle) is a failure, not a crash."""
    try:
        return fn()
    except IncompleteKernelError as exc:  # no numeric sigma or shape: that check fails, the others run
        return CheckResult(name, False, str(exc))
    except SPH1DError:
        raise
    except Exception as exc:
        return CheckResult(name, False, f"check raised {type(exc).__name__}: {exc}")


def check_kernel(spec: Any, h: float = 1.0) -> KernelReport:
    """Check one kernel's identities symbolically and its numeric functions against them.

    Parameters
    ----------
    spec:
        A registered kernel name, a Kernel class, or an instance (which keeps
        its own h and parameters).
    h:
        Smoothing length of the kernel built from a name or class; the numeric
        comparison also uses ``H_FACTORS`` multiples of it.

    Raises :class:`~sph1d.errors.UnknownComponentError` for an unknown name and
    :class:`SymPyMissingError` without SymPy; every other problem is a failed check.
    """
    sp = _sympy()
    name, kernel = _name_and_kernel(spec, h)
    cls = type(kernel)
    entry = {e.name: e for e in kernels.registry.entries()}.get(name)
    registered = entry is not None and entry.cls is cls
    origin = entry.origin if entry is not None and registered else f"{cls.__module__}.{cls.__qualname__}"
    try:
        q, sigma, pieces = kernel.symbolic()
        f = _Form(
            sp, q, sp.sympify(sigma), [(_exact(sp, a), _exact(sp, b), sp.sympify(e)) for a, b, e in pieces]
        )
        if not f.pieces:
            raise ValueError("symbolic() returned no pieces")
    except Exception as exc:
        detail = f"symbolic() failed: {type(exc).__name__}: {exc}"
        return KernelReport(name, [CheckResult("symbolic form", False, detail)], origin)
    hs = [kernel.h * c for c in H_FACTORS]
    checks = [
        _safe("support", lambda: _check_support(f, kernel, hs)),
        _safe("normalisation", lambda: _check_normalisation(f)),
        _safe("first moment", lambda: _check_first_moment(f, kernel)),
        _safe("brookshaw moment", lambda: _check_brookshaw(f)),
        _safe("continuity", lambda: _check_continuity(f, kernel)),
        *(
            _safe(f"numeric {lab}", functools.partial(_check_numeric, f, kernel, hs, o))
            for o, lab in enumerate(("W", "dW/dr", "d2W/dr2"))
        ),
        _safe("second moment", lambda: _check_m2(f, name, registered)),
    ]
    return KernelReport(name, checks, origin)


def check_all(names: Sequence[str] | None = None) -> list[KernelReport]:
    """:func:`check_kernel` for the given names, or for every registered kernel (plugins included)."""
    return [check_kernel(n) for n in (kernels.names() if names is None else names)]


def main(argv: list[str] | None = None) -> int:
    """``sph1d check-kernel NAME ... | --all``: print the reports; 0 if all pass, 1 if not, 2 on bad input."""
    from .arguments import ArgumentParser

    parser = ArgumentParser(
        prog="sph1d check-kernel",
        description="Check kernel identities with SymPy (normalisation, moments, support, continuity class,"
        " numeric W/dW/d2W against the symbolic forms).",
    )
    parser.add_argument("names", nargs="*", metavar="NAME", help="registered kernel names")
    parser.add_argument("--all", action="store_true", help="check every registered kernel, plugins included")
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, or a usage error argparse has already printed
        return int(exc.code or 0)
    if bool(args.names) == bool(args.all):
        print(
            "sph1d: error: give kernel names or --all (not both); see 'sph1d check-kernel --help'",
            file=sys.stderr,
        )
        return 2
    try:
        names = kernels.names() if args.all else list(args.names)
        for n in names:
            kernels.get(n)  # unknown names fail before any check runs
        reports = []
        for n in names:
            report = check_kernel(n)
            print(report.format(), end="\n\n", flush=True)
            reports.append(report)
    except SPH1DError as exc:
        print(f"sph1d: error: {exc}", file=sys.stderr)
        return 2
    bad = [r.kernel for r in reports if not r.ok]
    print(
        f"{len(reports)} kernel(s) checked: "
        + ("all checks passed" if not bad else f"checks FAILED for {', '.join(bad)}")
    )
    return 1 if bad else 0
