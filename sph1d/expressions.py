"""Safe arithmetic expressions of time, for boundary values that change in time.

A case file may give a wall value as a string such as ``"0.01*cos(2*pi*t)"``.
:func:`parse` reads it with Python's :mod:`ast` and accepts only numbers, the
names ``t``, ``pi`` and ``e``, the operators ``+ - * / **``, unary ``-`` and
``+``, parentheses, and calls of a fixed set of numpy functions (one argument,
or two for ``max`` and ``min``). ``parse(..., variable="x")`` reads an
expression of ``x`` instead (a bed height ``z(x)``). Anything else
(attributes, subscripts, other names, keywords, comparisons, ...) is a
:class:`~sph1d.errors.ParameterError` naming the expression and what is
allowed. Nothing is passed to :func:`eval`: the checked tree is turned into
nested closures.

An expression without ``t`` is a constant and comes back as a ``float``, so a
system whose boundary values are constants stays autonomous; one with ``t``
comes back as a :class:`TimeExpression`, a callable of ``t`` (a float or a
numpy array) that remembers its text.

>>> parse("2*pi")
6.283185307179586
>>> f = parse("0.01*cos(2*pi*t)")
>>> float(f(0.5))
-0.01
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable
from typing import Any

import attrs
import numpy as np

from .errors import ParameterError, SimulationError

#: Functions an expression may call (numpy ufuncs, so ``t`` may be an array).
FUNCTIONS: dict[str, Callable[[Any], Any]] = {
    "sin": np.sin,
    "cos": np.cos,
    "tan": np.tan,
    "arcsin": np.arcsin,
    "arccos": np.arccos,
    "arctan": np.arctan,
    "sinh": np.sinh,
    "cosh": np.cosh,
    "tanh": np.tanh,
    "exp": np.exp,
    "log": np.log,
    "log10": np.log10,
    "sqrt": np.sqrt,
    "abs": np.abs,
}

#: Functions of two arguments (elementwise, so either may be an array).
FUNCTIONS2: dict[str, Callable[[Any, Any], Any]] = {"max": np.maximum, "min": np.minimum}

#: Named constants.
CONSTANTS: dict[str, float] = {"pi": math.pi, "e": math.e}

#: The name of the variable.
VARIABLE = "t"

_BINARY: dict[type, Callable[[Any, Any], Any]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_UNARY: dict[type, Callable[[Any], Any]] = {ast.USub: operator.neg, ast.UAdd: operator.pos}

#: Longest expression accepted (guards the parser against pathological input).
MAX_LENGTH = 1000
#: Deepest nesting accepted (keeps evaluation far from Python's recursion limit).
MAX_DEPTH = 100

ALLOWED = "numbers, t, pi, e, + - * / **, unary - and +, parentheses and the functions " + ", ".join(
    sorted([*FUNCTIONS, *FUNCTIONS2])
)


class _RejectedError(Exception):
    """Internal: what is wrong with an expression (formatted by :func:`parse`)."""


def _build(node: ast.AST, depth: int = 0, variable: str = VARIABLE) -> tuple[Callable[[Any], Any], bool]:
    """A closure evaluating ``node`` at ``t`` (or ``variable``), and whether it depends on it."""
    if depth > MAX_DEPTH:
        raise _RejectedError(f"nested deeper than {MAX_DEPTH} levels")
    depth += 1
    if isinstance(node, ast.Constant):
        value = node.value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise _RejectedError(f"{value!r} is not a real number")
        try:
            c = np.float64(value)  # numpy arithmetic: overflow gives inf, never a huge int
        except OverflowError:  # an integer literal beyond the largest float
            raise _RejectedError(
                f"the number {str(value)[:12]}... ({len(str(value))} digits) is beyond the largest float"
                " (1.8e308)"
            ) from None
        return (lambda t: c), False
    if isinstance(node, ast.Name):
        if node.id == variable:
            return (lambda t: t), True
        if node.id in CONSTANTS:
            c = np.float64(CONSTANTS[node.id])
            return (lambda t: c), False
        raise _RejectedError(f"unknown name {node.id!r}")
    if isinstance(node, ast.BinOp):
        op = _BINARY.get(type(node.op))
        if op is None:
            raise _RejectedError(f"operator {type(node.op).__name__} is not allowed")
        (a, ta), (b, tb) = _build(node.left, depth, variable), _build(node.right, depth, variable)
        return (lambda t: op(a(t), b(t))), ta or tb
    if isinstance(node, ast.UnaryOp):
        uop = _UNARY.get(type(node.op))
        if uop is None:
            raise _RejectedError(f"operator {type(node.op).__name__} is not allowed")
        a, ta = _build(node.operand, depth, variable)
        return (lambda t: uop(a(t))), ta
    if isinstance(node, ast.Call):
        name = node.func.id if isinstance(node.func, ast.Name) else None
        if name in FUNCTIONS2:
            if node.keywords or len(node.args) != 2:
                raise _RejectedError(f"{name}() takes exactly two positional arguments")
            fn2 = FUNCTIONS2[name]
            (a1, t1), (a2, t2) = (_build(arg, depth, variable) for arg in node.args)
            return (lambda t: fn2(a1(t), a2(t))), t1 or t2
        if name not in FUNCTIONS:
            what = ast.unparse(node.func)
            raise _RejectedError(f"{what!r} is not an allowed function")
        if node.keywords or len(node.args) != 1:
            raise _RejectedError(f"{name}() takes exactly one positional argument")
        fn = FUNCTIONS[name]
        a, ta = _build(node.args[0], depth, variable)
        return (lambda t: fn(a(t))), ta
    raise _RejectedError(f"{type(node).__name__} ({ast.unparse(node)!r}) is not allowed")


@attrs.frozen(eq=False)
class TimeExpression:
    """A checked expression of ``t``: ``expr(t)`` evaluates it (``t`` a float or an array)."""

    text: str
    _fn: Callable[[Any], Any] = attrs.field(repr=False, alias="fn")
    variable: str = VARIABLE

    def __call__(self, t: Any) -> Any:
        """The value at ``t`` (a number or an array of numbers); another argument is a ParameterError."""
        try:
            if t is None or isinstance(t, str | bytes):
                raise TypeError
            at = np.asarray(t, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(
                f"the expression {self.text!r} is evaluated at a number or an array of numbers"
                f" ({self.variable}), not at {t!r:.60}"
            ) from None
        with np.errstate(all="ignore"):
            value = self._fn(at)
        if not np.all(np.isfinite(value)):
            at = np.broadcast_to(np.asarray(t, dtype=float), np.shape(value))
            k = np.flatnonzero(~np.isfinite(np.asarray(value)).ravel())[0] if np.ndim(value) else 0
            where, bad = float(np.ravel(at)[k]), float(np.ravel(value)[k])
            raise SimulationError(
                f"the expression {self.text!r} is not finite at {self.variable} = {where!r} (it is {bad!r})"
            )
        return float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=float)

    def __str__(self) -> str:
        return self.text


def parse(text: str, *, name: str = "expression", variable: str = VARIABLE) -> float | TimeExpression:
    """Check ``text`` and return a float (no ``t`` in it) or a :class:`TimeExpression`.

    Raises :class:`ParameterError` naming the parameter (``name``), the
    expression and what is allowed if it is not an expression of that
    grammar, or if its value is not finite (a constant, or a time expression
    at t = 0, where every run starts).
    """
    if not isinstance(text, str):
        raise ParameterError(f"{name} must be a string expression of {variable}, got {text!r}")
    try:
        if len(text) > MAX_LENGTH:
            raise _RejectedError(f"longer than {MAX_LENGTH} characters")
        try:
            tree = ast.parse(text.strip(), mode="eval")
        except SyntaxError as exc:
            raise _RejectedError(f"not a valid expression ({exc.msg})") from None
        except (RecursionError, MemoryError, ValueError):
            raise _RejectedError("too deeply nested or not parseable") from None
        try:
            fn, depends = _build(tree.body, 0, variable)
        except RecursionError:
            raise _RejectedError("too deeply nested") from None
        expr = TimeExpression(text.strip(), fn, variable)
        with np.errstate(all="ignore"):
            at0 = float(fn(np.asarray(0.0)))
        if not math.isfinite(at0):
            where = f"at {variable} = 0" if depends else "as a constant"
            raise _RejectedError(f"its value {where} is {at0!r}, not a finite number")
    except _RejectedError as exc:
        shown = text if len(text) <= 80 else text[:77] + "..."
        allowed = ALLOWED if variable == VARIABLE else ALLOWED.replace("numbers, t,", f"numbers, {variable},")
        raise ParameterError(
            f"{name} = {shown!r}: {exc}; an expression of {variable} may use {allowed}"
        ) from None
    return expr if depends else at0


def value_or_expression(value: Any, *, name: str = "value") -> float | str | Callable[[float], float]:
    """Normalise a boundary parameter: a finite number, an expression string, or a callable.

    Numbers (not booleans) become floats; a string is checked with
    :func:`parse` and becomes a float if it is constant, else stays the
    (stripped) string so the component's parameters remain plain data for a
    result's provenance; a callable of ``t`` is kept as is.
    """
    if isinstance(value, bool):
        raise ParameterError(f"{name} must be a number or an expression of t, got {value!r}")
    if isinstance(value, int | float | np.integer | np.floating):
        value = float(value)
        if not math.isfinite(value):
            raise ParameterError(f"{name} must be a finite number, got {value!r}")
        return value
    if isinstance(value, str):
        parsed = parse(value, name=name)
        return parsed if isinstance(parsed, float) else parsed.text
    if callable(value):
        return value
    raise ParameterError(
        f"{name} must be a number, an expression of t (a string) or a callable, got {value!r}"
    )


def evaluate(value: float | str | Callable[[float], float]) -> float | Callable[[float], float]:
    """The float or callable of ``t`` that a normalised parameter stands for."""
    return parse(value) if isinstance(value, str) else value
