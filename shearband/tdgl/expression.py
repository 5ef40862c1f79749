r"""A whitelist parser for coefficient expressions in ``tau`` (nothing read is ever run).

Coefficient files (``--coeffs`` JSON, FileStorage info) may give :math:`D_1(\tau)`,
:math:`D_2(\tau)` as expression strings such as ``"0.5 + 0.5*exp(-4*tau)"``.  Such text must never
reach ``eval``, ``exec``, ``sympy.sympify`` or ``sympy.parse_expr`` (``sympify`` evaluates its
input: ``"__import__('os').system('...') or tau"`` runs a shell command).  This module parses the
text with :func:`ast.parse` (which only builds a syntax tree, it runs nothing), walks the whole tree
and accepts only

* numbers: integer and floating-point literals (finite, magnitude below ``1e300``);
  no complex literals, no strings, no booleans;
* the names ``tau`` (the slow time :math:`\tau = \epsilon^2 t`) and ``t`` (an alias of ``tau``);
* the operators ``+ - * / **`` and unary ``-`` / ``+``;
* calls of the functions in :data:`FUNCTIONS` by their bare name, with a fixed number of
  positional arguments (no keywords, no ``*args``).

Everything else is refused with a :class:`ExpressionError` (a ``ValueError``) naming what
was found: attribute access (``a.b``), any other name (``__import__``, ``os``, ``pi``), any
other call (``(lambda: 0)()``, ``exp.__call__(1)``), lambdas, subscripts, comprehensions,
conditionals, comparisons, f-strings, ``^`` (use ``**``).  Input longer than
:data:`MAX_LENGTH` characters, with more than :data:`MAX_NODES` syntax-tree nodes or nested
deeper than :data:`MAX_DEPTH` is refused before or while walking (bounded work).

The sympy expression is then *built* from the checked tree by this module (sympy numbers,
one real symbol ``tau``, sympy's elementary functions): user text is never handed to sympy.
Powers of two numbers are evaluated in floating point first, so ``9**9**9**9`` is refused
as an overflow instead of asking sympy for an integer with 10^(10^8) digits.

Written by hand (instead of py-pde's ``ScalarExpression``, which hands the text to
``sympy.sympify``) because the whitelist has to be enforced *before* sympy sees the text.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable
from typing import Any

__all__ = [
    "FUNCTIONS",
    "MAX_DEPTH",
    "MAX_LENGTH",
    "MAX_NODES",
    "VARIABLES",
    "ExpressionError",
    "parse_expression",
    "tau_symbol",
]

#: Longest accepted expression (characters).
MAX_LENGTH = 1000
#: Most syntax-tree nodes an expression may have.
MAX_NODES = 400
#: Deepest nesting of the syntax tree.
MAX_DEPTH = 100
#: Names that denote the slow time.
VARIABLES = ("tau", "t")
#: Largest magnitude of a number (literal or folded constant).
_MAX_NUMBER = 1e300

#: Accepted functions: name -> (sympy attribute, number of arguments).
FUNCTIONS: dict[str, tuple[str, int]] = {
    "exp": ("exp", 1),
    "log": ("log", 1),
    "sqrt": ("sqrt", 1),
    "sin": ("sin", 1),
    "cos": ("cos", 1),
    "tan": ("tan", 1),
    "sinh": ("sinh", 1),
    "cosh": ("cosh", 1),
    "tanh": ("tanh", 1),
    "asin": ("asin", 1),
    "acos": ("acos", 1),
    "atan": ("atan", 1),
    "abs": ("Abs", 1),
    "erf": ("erf", 1),
    "min": ("Min", 2),
    "max": ("Max", 2),
}


class ExpressionError(ValueError):
    """An expression string that is not a plain formula in ``tau``."""


def tau_symbol() -> Any:
    """The one sympy symbol of the expressions (real ``tau``)."""
    import sympy  # deferred: sympy is heavy, loaded on first use

    return sympy.Symbol("tau", real=True)


def _describe(node: ast.AST) -> str:
    """Short human name of a refused syntax-tree node."""
    names = {
        ast.Attribute: "attribute access",
        ast.Subscript: "a subscript",
        ast.Lambda: "a lambda",
        ast.ListComp: "a comprehension",
        ast.SetComp: "a comprehension",
        ast.DictComp: "a comprehension",
        ast.GeneratorExp: "a generator expression",
        ast.IfExp: "a conditional expression",
        ast.Compare: "a comparison",
        ast.BoolOp: "'and'/'or'",
        ast.JoinedStr: "an f-string",
        ast.List: "a list",
        ast.Tuple: "a tuple",
        ast.Dict: "a dict",
        ast.Set: "a set",
        ast.Starred: "'*' unpacking",
        ast.NamedExpr: "an assignment expression",
        ast.Await: "'await'",
        ast.Yield: "'yield'",
    }
    for cls, text in names.items():
        if isinstance(node, cls):
            return text
    return type(node).__name__


class _Builder:
    """Check a syntax tree against the whitelist and build the sympy expression."""

    _BINOPS = (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow)

    def __init__(self, text: str) -> None:
        import sympy  # deferred: sympy is heavy, loaded on first use

        self.sympy = sympy
        self.tau = tau_symbol()
        self.text = text
        self.nodes = 0

    def fail(self, what: str, node: ast.AST | None = None) -> ExpressionError:
        where = ""
        if node is not None:
            seg = ast.get_source_segment(self.text, node) or ""
            if seg:
                where = f" ({seg[:40]}{'...' if len(seg) > 40 else ''})"
        return ExpressionError(f"{what}{where} is not allowed in an expression in tau")

    def build(self, node: ast.AST, depth: int = 0) -> Any:
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise ExpressionError(f"more than {MAX_NODES} terms (limit of an expression)")
        if depth > MAX_DEPTH:
            raise ExpressionError(f"nested deeper than {MAX_DEPTH} levels")
        sp = self.sympy
        if isinstance(node, ast.Constant):
            v = node.value
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                kind = {str: "a string", bytes: "a string", complex: "a complex number"}.get(
                    type(v), repr(v)
                )
                raise self.fail(kind, node)
            if not (math.isfinite(v) and abs(v) < _MAX_NUMBER):
                raise ExpressionError(f"the number {v!r} is outside (-1e300, 1e300)")
            return sp.Integer(v) if isinstance(v, int) else sp.Float(v)
        if isinstance(node, ast.Name):
            if node.id in VARIABLES:
                return self.tau
            raise ExpressionError(
                f"the name {node.id!r} is not allowed in an expression in tau (only "
                f"{', '.join(VARIABLES)}, numbers and the functions {', '.join(FUNCTIONS)})"
            )
        if isinstance(node, ast.UnaryOp):
            if isinstance(node.op, ast.USub):
                return -self.build(node.operand, depth + 1)
            if isinstance(node.op, ast.UAdd):
                return self.build(node.operand, depth + 1)
            raise self.fail(f"the operator {type(node.op).__name__}", node)
        if isinstance(node, ast.BinOp):
            if isinstance(node.op, ast.BitXor):
                raise self.fail("'^' (write powers as **)", node)
            if not isinstance(node.op, self._BINOPS):
                raise self.fail(f"the operator {type(node.op).__name__}", node)
            a = self.build(node.left, depth + 1)
            b = self.build(node.right, depth + 1)
            return self._binop(node.op, a, b)
        if isinstance(node, ast.Call):
            return self._call(node, depth)
        raise self.fail(_describe(node), node)

    def _binop(self, op: ast.operator, a: Any, b: Any) -> Any:
        sp = self.sympy
        if isinstance(op, ast.Pow) and isinstance(a, sp.Number) and isinstance(b, sp.Number):
            # fold in floating point: sympy would evaluate integer powers exactly
            try:
                value = float(a) ** float(b)
            except OverflowError:
                raise ExpressionError(f"{a}**{b} is outside (-1e300, 1e300)") from None
            except ZeroDivisionError:
                raise ExpressionError(f"{a}**{b} divides by zero") from None
            if isinstance(value, complex) or not math.isfinite(value):
                raise ExpressionError(f"{a}**{b} is not a finite real number")
            if abs(value) >= _MAX_NUMBER:
                raise ExpressionError(f"{a}**{b} is outside (-1e300, 1e300)")
            exact = a**b if abs(float(b)) <= 64 else sp.Float(value)
            return exact
        if isinstance(op, ast.Div) and isinstance(b, sp.Number) and b == 0:
            raise ExpressionError("division by zero")
        if isinstance(op, ast.Add):
            out = a + b
        elif isinstance(op, ast.Sub):
            out = a - b
        elif isinstance(op, ast.Mult):
            out = a * b
        elif isinstance(op, ast.Div):
            out = a / b
        else:
            out = a**b
        if isinstance(out, sp.Number):
            try:
                ok = bool(out.is_finite) and abs(float(out)) < _MAX_NUMBER
            except (OverflowError, TypeError):
                ok = False
            if not ok:
                raise ExpressionError("a constant in the expression is outside (-1e300, 1e300)")
        return out

    def _call(self, node: ast.Call, depth: int) -> Any:
        if not isinstance(node.func, ast.Name):
            raise self.fail(f"calling {_describe(node.func)}", node)
        name = node.func.id
        if name not in FUNCTIONS:
            raise ExpressionError(
                f"the function {name!r} is not allowed in an expression in tau (allowed: "
                f"{', '.join(FUNCTIONS)})"
            )
        if node.keywords:
            raise self.fail(f"a keyword argument to {name}()", node)
        attr, nargs = FUNCTIONS[name]
        if any(isinstance(a, ast.Starred) for a in node.args):
            raise self.fail(f"'*' unpacking in {name}()", node)
        if len(node.args) != nargs:
            raise ExpressionError(f"{name}() takes {nargs} argument(s), got {len(node.args)}")
        args = [self.build(a, depth + 1) for a in node.args]
        func: Callable[..., Any] = getattr(self.sympy, attr)
        return func(*args)


def parse_expression(text: Any) -> Any:
    """Check ``text`` against the whitelist and return the sympy expression in ``tau``.

    Parameters
    ----------
    text : str
        A formula in ``tau`` (units: those of the coefficient it defines), e.g.
        ``"0.3*exp(-tau/2) + sin(tau)**2"``.

    Returns
    -------
    sympy.Expr
        Built by this module from the checked syntax tree; its only free symbol is
        :func:`tau_symbol` (or none, for a constant).

    Raises
    ------
    TypeError
        ``text`` is not a string.
    ExpressionError
        Anything outside the whitelist (see the module docstring), too long, or a constant
        that overflows.  Nothing in ``text`` is executed either way.

    Examples
    --------
    >>> from shearband.tdgl.expression import parse_expression
    >>> parse_expression("0.5*exp(-4*tau)")
    0.5*exp(-4*tau)
    >>> parse_expression("__import__('os').system('true')")  # doctest: +IGNORE_EXCEPTION_DETAIL
    Traceback (most recent call last):
    ...
    shearband.tdgl.expression.ExpressionError: calling attribute access ... is not allowed ...
    """
    if not isinstance(text, str):
        raise TypeError(f"an expression must be a string, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ExpressionError(
            f"the expression has {len(text)} characters; at most {MAX_LENGTH} are accepted"
        )
    if not text.strip():
        raise ExpressionError("the expression is empty")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError) as exc:
        msg = exc.msg if isinstance(exc, SyntaxError) else type(exc).__name__
        raise ExpressionError(f"not a formula ({msg})") from None
    try:
        return _Builder(text).build(tree.body)
    except RecursionError:  # pragma: no cover - MAX_DEPTH stops far earlier
        raise ExpressionError(f"nested deeper than {MAX_DEPTH} levels") from None
