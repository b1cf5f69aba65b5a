"""The SymPy kernel checks: every registered kernel passes them, and broken kernels fail them.

Each kernel is checked once per session (lru_cache); the whole file runs in a few seconds.
"""

from __future__ import annotations

import functools
import math
import sys
from fractions import Fraction as Fr
from typing import Any

import attrs
import numpy as np
import pytest

from sph1d import kernel_checks, kernels
from sph1d.kernel_checks import KernelReport, check_kernel
from sph1d.kernels import CubicSpline, Kernel, PiecewisePolynomialKernel
from sph1d.polynomial import Poly

NAMES = kernels.names()
CHECKS = [
    "support",
    "normalisation",
    "first moment",
    "brookshaw moment",
    "continuity",
    "numeric W",
    "numeric dW/dr",
    "numeric d2W/dr2",
    "second moment",
]


@functools.cache
def report(spec: Any) -> KernelReport:
    return check_kernel(spec)


def failed(rep: KernelReport) -> set[str]:
    return {c.name for c in rep.failed}


# -- every registered kernel passes -------------------------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_registered_kernel_passes(name: str) -> None:
    rep = report(name)
    assert rep.kernel == name
    assert [c.name for c in rep.checks] == CHECKS
    assert rep.ok, rep.format()


@pytest.mark.parametrize(
    ("name", "classes"),
    [
        # NUMERICS_REFERENCE 1.1 "Class": M4 has 3rd-derivative jumps at 0, 1, 2; M5's central piece is even
        ("cubic", {"0": 2, "1": 2, "2": 2}),
        ("quartic", {"0": math.inf, "1/2": 3, "3/2": 3, "5/2": 3}),
        ("quintic", {"0": 4, "1": 4, "2": 4, "3": 4}),
        ("wendland_c2", {"0": 2, "2": 2}),
        ("wendland_c4", {"0": 4, "2": 4}),
        ("wendland_c6", {"0": 6, "2": 6}),
    ],
)
def test_continuity_per_breakpoint(name: str, classes: dict[str, float]) -> None:
    value = report(name)["continuity"].value
    assert {str(b): c for b, c, exact in value} == classes
    assert all(exact for _, _, exact in value)


def test_gaussian_is_c0_at_the_cut_and_smooth_at_zero() -> None:
    (b0, c0, exact0), (b3, c3, exact3) = report("gaussian")["continuity"].value
    assert (str(b3), c3, exact3) == ("3", 0, True)  # the shift makes w(3) = 0, w'(3) = -6 exp(-9) != 0
    assert str(b0) == "0" and not exact0 and c0 >= kernel_checks.MAX_ORDER  # no odd derivative at 0


@pytest.mark.parametrize(("name", "m2"), sorted(kernel_checks.REFERENCE_M2.items()))
def test_second_moment_matches_reference(name: str, m2: Fr) -> None:
    value = report(name)["second moment"].value
    assert value == kernel_checks._sympy().Rational(m2.numerator, m2.denominator)


def test_shifted_gaussian_second_moment() -> None:
    # 2 sigma int_0^3 q^2 (exp(-q^2) - exp(-9)) dq with sigma = 1/(sqrt(pi) erf 3 - 6 exp(-9))
    s = 1 / (math.sqrt(math.pi) * math.erf(3) - 6 * math.exp(-9))
    expected = 2 * s * (math.sqrt(math.pi) * math.erf(3) / 4 - 1.5 * math.exp(-9) - 9 * math.exp(-9))
    assert float(report("gaussian")["second moment"].value) == pytest.approx(expected, rel=1e-14)


# -- broken kernels fail the check they break --------------------------------------------------------------


@attrs.frozen
class WrongSigma(CubicSpline):
    sigma = Fr(1, 2)  # should be 2/3


@attrs.frozen
class WrongDerivative(CubicSpline):
    def dw(self, q: np.ndarray) -> np.ndarray:
        return super().dw(q) * (1 + 1e-9)  # a relative slip of 1e-9


@attrs.frozen
class WrongContinuity(CubicSpline):
    continuity = 3  # M4 is C2


@attrs.frozen
class TopHat(PiecewisePolynomialKernel):
    """w = 1 on q < 1: normalised, but discontinuous at the support."""

    sigma = Fr(1, 2)
    continuity = 0  # wrong: it jumps at q = 1
    pieces = ((Fr(1), Poly((1,))),)


@attrs.frozen
class TruncatedGaussian(Kernel):
    """exp(-q^2) cut at 3h without the shift, as NUMERICS_REFERENCE 1.1 tabulates it."""

    support = 3.0
    sigma = 1 / (math.sqrt(math.pi) * math.erf(3.0))
    continuity = -1

    def w(self, q: np.ndarray) -> np.ndarray:
        return np.where(q < 3.0, np.exp(-q * q), 0.0)

    def dw(self, q: np.ndarray) -> np.ndarray:
        return np.where(q < 3.0, -2 * q * np.exp(-q * q), 0.0)

    def d2w(self, q: np.ndarray) -> np.ndarray:
        return np.where(q < 3.0, (4 * q * q - 2) * np.exp(-q * q), 0.0)

    def symbolic(self) -> tuple[Any, Any, list[tuple[Any, Any, Any]]]:
        import sympy as sp

        q = sp.Symbol("q", nonnegative=True)
        return q, 1 / (sp.sqrt(sp.pi) * sp.erf(3)), [(0, 3, sp.exp(-(q**2)))]


@attrs.frozen
class SuperGaussian(Kernel):
    """``exp(-q^4) - exp(-81)`` cut at 3: C^0 at the cut, where W' = -108 exp(-81) (1e-34 of W(0))."""

    support = 3.0
    continuity = 0

    def w(self, q: np.ndarray) -> np.ndarray:
        return np.where(q < 3.0, np.exp(-(q**4)) - math.exp(-81.0), 0.0)

    def dw(self, q: np.ndarray) -> np.ndarray:
        return np.where(q < 3.0, -4 * q**3 * np.exp(-(q**4)), 0.0)

    def d2w(self, q: np.ndarray) -> np.ndarray:
        return np.where(q < 3.0, (16 * q**6 - 12 * q**2) * np.exp(-(q**4)), 0.0)

    def symbolic(self) -> tuple[Any, Any, list[tuple[Any, Any, Any]]]:
        import sympy as sp

        q = sp.Symbol("q", nonnegative=True)
        w = sp.exp(-(q**4)) - sp.exp(-81)
        return q, 1 / (2 * sp.integrate(w, (q, 0, 3))), [(0, 3, w)]


def test_a_tiny_but_real_jump_is_a_jump() -> None:
    """The zero tolerance follows the kernel's scale: W'(3-) = -108 e^-81 != 0, so C^0, not C^5."""
    (_, _, _), (b3, c3, exact3) = report(SuperGaussian(h=1.0))["continuity"].value
    assert (str(b3), c3, exact3) == ("3", 0, True)


@attrs.frozen
class Cosine(Kernel):
    """A transcendental plugin-style kernel: w = 1 + cos(pi q / 2) on q < 2, sigma = 1/4, C1 at q = 2."""

    support = 2.0
    sigma = 0.25
    continuity = 1

    def w(self, q: np.ndarray) -> np.ndarray:
        return np.where(q < self.support, 1 + np.cos(np.pi * q / 2), 0.0)

    def dw(self, q: np.ndarray) -> np.ndarray:
        return np.where(q < self.support, -np.pi / 2 * np.sin(np.pi * q / 2), 0.0)

    def d2w(self, q: np.ndarray) -> np.ndarray:
        return np.where(q < self.support, -((np.pi / 2) ** 2) * np.cos(np.pi * q / 2), 0.0)

    def symbolic(self) -> tuple[Any, Any, list[tuple[Any, Any, Any]]]:
        import sympy as sp

        q = sp.Symbol("q", nonnegative=True)
        return q, sp.Rational(1, 4), [(0, 2, 1 + sp.cos(sp.pi * q / 2))]


@attrs.frozen
class CosineWrongSupport(Cosine):
    support = 2.5  # the numeric kernel runs past its symbolic pieces


@attrs.frozen
class NoSymbolic(Kernel):
    support = 1.0
    sigma = 1.0
    continuity = 0


def test_wrong_sigma_fails_normalisation() -> None:
    rep = report(WrongSigma)
    assert failed(rep) == {
        "normalisation",
        "brookshaw moment",
    }  # M2 is informational for an unregistered class
    assert rep["normalisation"].value == kernel_checks._sympy().Rational(3, 4)  # 2 * 1/2 * 3/4
    assert "expected 1" in rep["normalisation"].detail
    assert rep.kernel == "WrongSigma"  # not the inherited registered name "cubic"


def test_wrong_derivative_fails_numeric_dw_only() -> None:
    rep = report(WrongDerivative)
    assert failed(rep) == {"numeric dW/dr"}
    assert 1e-10 < rep["numeric dW/dr"].value < 1e-8


@attrs.frozen
class NotEven(CubicSpline):
    """W(r) computed from r itself, not |r|: the mistake the numeric first moment catches."""

    def W(self, r):
        r = np.asarray(r, dtype=float)
        return super().W(r) * (1.0 + 0.1 * np.tanh(r / self.h))


def test_numeric_kernel_that_is_not_even_fails_the_first_moment() -> None:
    rep = report(NotEven)
    assert "first moment" in failed(rep)
    assert "not even" in rep["first moment"].detail


def test_wrong_continuity_fails_continuity_only() -> None:
    rep = report(WrongContinuity)
    assert failed(rep) == {"continuity"}
    assert "class C^2, declared C^3" in rep["continuity"].detail


def test_discontinuous_kernel_fails_support_continuity_and_brookshaw() -> None:
    rep = report(TopHat)
    assert failed(rep) == {"support", "continuity", "brookshaw moment"}
    assert rep["normalisation"].passed
    assert rep["continuity"].value[-1][1:] == (-1, True)  # C^-1 at q = 1
    assert rep["brookshaw moment"].value == 0  # the edge delta that W' lacks carries all of it


def test_truncated_gaussian_misses_the_brookshaw_identity() -> None:
    """NUMERICS_REFERENCE 1.1: -int |q| W' dq = 0.999582232 for the plain cut Gaussian (hence the shift)."""
    rep = report(TruncatedGaussian)
    assert failed(rep) == {"brookshaw moment"}
    value = float(rep["brookshaw moment"].value)
    assert value == pytest.approx(1 - 6 * math.exp(-9) / (math.sqrt(math.pi) * math.erf(3)), rel=1e-15)
    assert round(value, 9) == 0.999582232


def test_transcendental_plugin_kernel_passes() -> None:
    rep = report(Cosine)
    assert rep.ok, rep.format()
    (_, _, ex0), (_, c2, ex2) = rep["continuity"].value
    assert (c2, ex2) == (1, True)
    assert not ex0  # cos is even: no odd derivative at 0 up to the highest order tried


def test_wrong_support_fails() -> None:
    rep = report(CosineWrongSupport)
    assert "support" in failed(rep)
    assert "kernel.support = 2.5" in rep["support"].detail


def test_missing_symbolic_form_is_a_failed_check() -> None:
    rep = report(NoSymbolic)
    assert not rep.ok
    assert [c.name for c in rep.checks] == ["symbolic form"]
    assert "NotImplementedError" in rep.checks[0].detail


def test_instance_keeps_its_h(monkeypatch: pytest.MonkeyPatch) -> None:
    seen: set[float] = set()
    with_h = kernel_checks._with_h

    def spy(kernel: Kernel, h: float) -> Kernel:
        seen.add(h)
        return with_h(kernel, h)

    monkeypatch.setattr(kernel_checks, "_with_h", spy)
    rep = check_kernel(kernels.create("wendland_c2", h=0.05))
    assert rep.ok, rep.format()
    assert seen == {0.05 * c for c in kernel_checks.H_FACTORS}


def test_format_is_a_table() -> None:
    text = report("cubic").format()
    lines = text.splitlines()
    assert lines[0] == "kernel cubic (sph1d)"
    assert len(lines) == 2 + len(CHECKS) + 1
    assert lines[-1].strip() == f"-> all {len(CHECKS)} checks passed"
    assert "FAIL" in report(WrongSigma).format()


# -- command line --------------------------------------------------------------------------------------------


@pytest.fixture
def cached(monkeypatch: pytest.MonkeyPatch) -> None:
    """main() uses the per-session cache instead of re-checking."""
    monkeypatch.setattr(kernel_checks, "check_kernel", report)


def test_main_one_kernel(cached: None, capsys: pytest.CaptureFixture[str]) -> None:
    assert kernel_checks.main(["cubic"]) == 0
    out = capsys.readouterr().out
    assert "kernel cubic" in out
    assert out.strip().endswith("1 kernel(s) checked: all checks passed")


def test_main_all(cached: None, capsys: pytest.CaptureFixture[str]) -> None:
    assert kernel_checks.main(["--all"]) == 0
    out = capsys.readouterr().out
    for name in NAMES:
        assert f"kernel {name} " in out


def test_main_unknown_name(capsys: pytest.CaptureFixture[str]) -> None:
    assert kernel_checks.main(["nope"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    err = captured.err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert err.startswith("sph1d: error: unknown kernel 'nope'; registered: ")


def test_main_unknown_name_checks_nothing(cached: None, capsys: pytest.CaptureFixture[str]) -> None:
    assert kernel_checks.main(["cubic", "cubic_splin"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert "did you mean 'cubic'?" in captured.err


def test_main_failing_kernel_returns_1(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(kernel_checks, "check_kernel", lambda name: report(WrongSigma))
    assert kernel_checks.main(["cubic"]) == 1
    assert "checks FAILED for WrongSigma" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [[], ["cubic", "--all"], ["--bogus"]])
def test_main_usage_errors(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert kernel_checks.main(argv) == 2
    assert "sph1d check-kernel" in capsys.readouterr().err


def test_main_help(capsys: pytest.CaptureFixture[str]) -> None:
    assert kernel_checks.main(["--help"]) == 0
    assert "--all" in capsys.readouterr().out


def test_without_sympy(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "sympy", None)  # `import sympy` now raises ImportError
    with pytest.raises(kernel_checks.SymPyMissingError, match=r"pip install sph1d\[check\]"):
        check_kernel("cubic")
    assert kernel_checks.main(["cubic"]) == 2
    err = capsys.readouterr().err
    assert "pip install sph1d[check]" in err and len(err.strip().splitlines()) == 1
