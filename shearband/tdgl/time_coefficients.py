r"""Time-dependent coefficients :math:`D_1(\tau)`, :math:`D_2(\tau)` of the hybrid TDGL equations.

A :class:`TimeCoefficient` is a real function of the slow time :math:`\tau = \varepsilon^2 t`
(units: those of the coefficient, :math:`\xi^2/\tau` for :math:`D_1` and
:math:`\xi \zeta/\tau` for :math:`D_2`).  One small
class per kind:

=====================  =====================================================  ==============
class                  what it holds                                          JSON form
=====================  =====================================================  ==============
ConstantCoefficient    a number                                               number
TableCoefficient       nodes :math:`(\tau_i, f_i)`, linear between them,      ``{"tau": [..],
                       constant beyond the ends (the record convention)       "values": [..]}``
ExpressionCoefficient  a formula in ``tau`` checked by the whitelist parser   string
                       :func:`~shearband.tdgl.expression.parse_expression`
CallableCoefficient    a Python or numba function :math:`f(\tau)`             (none)
=====================  =====================================================  ==============

Each kind gives its value (:meth:`~TimeCoefficient.__call__`), its integral over a time step
(:meth:`~TimeCoefficient.integral`: exact for constants and tables, adaptive Gauss-Kronrod
quadrature to about :math:`10^{-13}` relative otherwise), a numba function for the compiled
right-hand side (:meth:`~TimeCoefficient.make_numba`) and its JSON form
(:meth:`~TimeCoefficient.to_json`).  Build them with :meth:`TimeCoefficient.from_spec` (or
the named constructors); nothing read from a file is evaluated as code.

Expressions are integrated numerically, not by ``sympy.integrate``: sympy may take minutes
on harmless-looking input (``exp(-tau**2)*cos(3*tau)**5`` takes 146 s) and its closed forms
can contain functions that have no floating-point implementation; adaptive quadrature
(:func:`scipy.integrate.quad`) is bounded in time and accurate to round-off for the smooth
coefficients of the theory, also over long, stiff steps where a fixed rule would not be.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from ..params import check_real
from .expression import parse_expression, tau_symbol

__all__ = [
    "CallableCoefficient",
    "ConstantCoefficient",
    "ExpressionCoefficient",
    "TableCoefficient",
    "TimeCoefficient",
]


#: Largest magnitude a coefficient may take during a run (what an expression's constants
#: are held to, :mod:`shearband.tdgl.expression`).
_MAX_VALUE = 1e300


def _quad(f: Callable[[float], float], t0: float, t1: float) -> float:
    """Integral of a smooth scalar function from ``t0`` to ``t1`` (Gauss-Kronrod, QUADPACK)."""
    from scipy.integrate import quad  # deferred: scipy is heavy, loaded on first use

    if t0 == t1:
        return 0.0
    value, _ = quad(f, t0, t1, epsabs=0.0, epsrel=1e-13, limit=200)
    return float(value)


class TimeCoefficient:
    """A real function of the slow time ``tau`` (abstract base; see the module docstring).

    Attributes
    ----------
    kind : str
        ``"constant"``, ``"table"``, ``"expression"`` or ``"callable"``.
    """

    kind: ClassVar[str] = ""

    # ---- constructors ------------------------------------------------------------
    @staticmethod
    def constant(value: float, name: str = "coefficient") -> ConstantCoefficient:
        r"""A constant ``value``.

        Parameters
        ----------
        value : float
            The value, in the unit of the coefficient (:math:`\xi^2/\tau` for :math:`D_1`).
        name : str
            The coefficient's name in error messages (e.g. ``"D1"``).

        Returns
        -------
        ConstantCoefficient
        """
        return ConstantCoefficient(value, name)

    @staticmethod
    def table(
        tau: Sequence[float], values: Sequence[float], name: str = "coefficient"
    ) -> TableCoefficient:
        r"""Tabulated values, interpolated linearly and constant beyond the ends.

        Parameters
        ----------
        tau : sequence of float
            Increasing slow times :math:`\tau` of the nodes.
        values : sequence of float
            Values at the nodes, in the unit of the coefficient.
        name : str
            As in :meth:`constant`.

        Returns
        -------
        TableCoefficient
        """
        return TableCoefficient(tau, values, name)

    @staticmethod
    def expression(text: str, name: str = "coefficient") -> ExpressionCoefficient:
        """An expression in ``tau`` (e.g. ``"0.3*exp(-tau/2)"``), see :mod:`.expression`.

        Parameters
        ----------
        text : str
            The expression, a function of ``tau`` (parsed, never evaluated as Python code).
        name : str
            As in :meth:`constant`.

        Returns
        -------
        ExpressionCoefficient
        """
        return ExpressionCoefficient(text, name)

    @staticmethod
    def from_callable(
        func: Callable[[float], float],
        integral: Callable[[float], float] | None = None,
        name: str = "coefficient",
    ) -> CallableCoefficient:
        r"""A Python or numba callable :math:`f(\tau)` (optionally with its antiderivative).

        Parameters
        ----------
        func : callable
            :math:`f(\tau)`, real.
        integral : callable, optional
            An antiderivative :math:`F(\tau)` of ``func`` (default: adaptive quadrature).
        name : str
            As in :meth:`constant`.

        Returns
        -------
        CallableCoefficient
        """
        return CallableCoefficient(func, integral, name)

    @classmethod
    def from_spec(cls, spec: Any, name: str = "coefficient") -> TimeCoefficient:
        """Build from a number, expression string, ``(tau, values)`` pair, dict or callable.

        Parameters
        ----------
        spec :
            ``None`` (zero), a real number, an expression string, ``{"expression": text}``,
            ``{"tau": [...], "values": [...]}``, a pair of sequences, a callable or a
            :class:`TimeCoefficient` (returned as is).
        name : str
            As in :meth:`constant`.
        """
        if isinstance(spec, TimeCoefficient):
            return spec
        if spec is None:
            return ConstantCoefficient(0.0, name)
        if isinstance(spec, str):
            return ExpressionCoefficient(spec, name)
        if isinstance(spec, Mapping):
            if "expression" in spec:
                return ExpressionCoefficient(spec["expression"], name)
            if "tau" in spec and "values" in spec:
                return TableCoefficient(spec["tau"], spec["values"], name)
            raise ValueError(
                f"{name} dict must have keys 'tau' and 'values' or 'expression', "
                f"got keys {sorted(map(str, spec))}"
            )
        if isinstance(spec, (tuple, list)) and len(spec) == 2 and np.ndim(spec[0]) == 1:
            return TableCoefficient(spec[0], spec[1], name)
        if callable(spec):
            return CallableCoefficient(spec, None, name)
        if isinstance(spec, (complex, np.complexfloating)) and complex(spec).imag != 0:
            raise TypeError(f"{name} must be real, got {spec!r}")
        return ConstantCoefficient(spec, name)

    # ---- interface -----------------------------------------------------------------
    def __call__(self, tau: float | np.ndarray) -> Any:
        """Value at slow time ``tau`` (float, or array of the shape of ``tau``)."""
        raise NotImplementedError

    def integral(self, t0: float, t1: float) -> float:
        r"""Integral of the coefficient from ``t0`` to ``t1``.

        Parameters
        ----------
        t0, t1 : float
            Limits, in :math:`\tau`.

        Returns
        -------
        float
            :math:`\int_{t_0}^{t_1} f(\tau) \, d\tau`, in the coefficient's unit times :math:`\tau`.
        """
        raise NotImplementedError

    @property
    def is_zero(self) -> bool:
        """True if the coefficient vanishes identically (its term is then not compiled)."""
        return False

    @property
    def is_constant(self) -> bool:
        """True if the coefficient does not depend on ``tau``."""
        return False

    def table_nodes(self) -> tuple[np.ndarray, np.ndarray] | None:
        """``(tau, values)`` of a table (or a constant as one node), else ``None``."""
        return None

    def check_range(
        self, t0: float, t1: float, name: str = "coefficient", samples: int = 2049
    ) -> None:
        r"""Refuse a coefficient not finite and below :math:`10^{300}` on :math:`[t_0, t_1]`.

        Checked before a run (the solver would otherwise overflow part way through): the values at
        ``samples`` equally spaced times and the integral over :math:`[t_0, t_1]` (units: those of
        the coefficient, times in :math:`\tau`).

        Parameters
        ----------
        t0, t1 : float
            The run's range, in :math:`\tau`.
        name : str
            As in :meth:`constant`.
        samples : int
            Number of equally spaced sample times.

        Raises
        ------
        ValueError
            Naming the coefficient, the first bad :math:`\tau` and the run's range.
        """
        if self.is_constant:
            return
        taus = np.linspace(float(t0), float(t1), samples)
        where = f"inside the run's range [{t0:g}, {t1:g}]"
        with np.errstate(all="ignore"):
            try:
                values = np.broadcast_to(np.asarray(self(taus), dtype=float), taus.shape)
            except (OverflowError, ZeroDivisionError, ValueError, FloatingPointError) as exc:
                raise ValueError(f"{name} cannot be evaluated {where}: {exc}") from None
        bad = ~(np.abs(values) < _MAX_VALUE)
        if bad.any():
            raise ValueError(
                f"{name} = {values[bad][0]:g} at tau = {taus[bad][0]:.6g} {where}: it must "
                f"stay finite and below {_MAX_VALUE:g} in magnitude"
            )
        try:
            total = self.integral(float(t0), float(t1))
        except (OverflowError, ZeroDivisionError, ValueError) as exc:
            raise ValueError(f"{name} cannot be integrated {where}: {exc}") from None
        if not abs(total) < _MAX_VALUE:
            raise ValueError(f"the integral of {name} {where} is {total:g}, not finite")

    def make_numba(self) -> Callable[[float], float]:
        r"""A numba-compiled scalar function :math:`f(\tau)`."""
        raise NotImplementedError

    def to_json(self) -> Any:
        """JSON-safe form (see the module docstring)."""
        raise NotImplementedError

    def _key(self) -> Any:
        """What makes two coefficients of the same kind equal (default: the JSON form)."""
        return self.to_json()

    def __repr__(self) -> str:
        return f"TimeCoefficient.{self.kind}({self._repr_arg()})"

    def _repr_arg(self) -> str:
        return repr(self.to_json())

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, TimeCoefficient):
            return NotImplemented
        return type(self) is type(other) and self._key() == other._key()

    __hash__ = None  # type: ignore[assignment]


def _njit_scalar(func: Callable[[float], float]) -> Callable[[float], float]:
    import numba  # deferred: numba is heavy, loaded on first use

    if isinstance(func, numba.core.registry.CPUDispatcher):
        return func
    try:
        return numba.njit(func)
    except Exception as exc:  # pragma: no cover - numba error types vary
        raise TypeError(f"coefficient callable {func!r} is not numba-compilable: {exc}") from exc


class ConstantCoefficient(TimeCoefficient):
    r"""A constant coefficient :math:`f(\tau) = \text{value}`."""

    kind = "constant"

    def __init__(self, value: Any, name: str = "coefficient") -> None:
        self.value = check_real(name, value)

    def __call__(self, tau: float | np.ndarray) -> Any:
        return self.value + 0.0 * np.asarray(tau, dtype=float)

    def integral(self, t0: float, t1: float) -> float:
        return self.value * (t1 - t0)

    @property
    def is_zero(self) -> bool:
        return self.value == 0.0

    @property
    def is_constant(self) -> bool:
        return True

    def table_nodes(self) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(1), np.array([self.value])

    def make_numba(self) -> Callable[[float], float]:
        import numba  # deferred: numba is heavy, loaded on first use

        c = self.value

        @numba.njit(cache=False)
        def f_const(t):
            return c

        return f_const

    def to_json(self) -> float:
        return float(self.value)


class TableCoefficient(TimeCoefficient):
    """Tabulated values, linear between the nodes and constant beyond the ends.

    Parameters
    ----------
    tau : sequence of float
        Strictly increasing slow times (units ``tau``).
    values : sequence of float
        Coefficient values at ``tau`` (same length).
    """

    kind = "table"

    def __init__(
        self, tau: Sequence[float], values: Sequence[float], name: str = "coefficient"
    ) -> None:
        try:
            t = np.asarray(tau, dtype=float).ravel()
            v = np.asarray(values, dtype=float).ravel()
        except (TypeError, ValueError) as exc:
            raise TypeError(f"{name} table must hold real numbers: {exc}") from None
        if t.size == 0 or t.size != v.size:
            raise ValueError(
                f"{name} table: tau_table has {t.size} entries and the value table {v.size};"
                " they must have the same length >= 1"
            )
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise ValueError(f"{name} table holds non-finite values")
        if t.size > 1 and np.any(np.diff(t) <= 0):
            raise ValueError(f"{name} table: tau_table must be strictly increasing, got {t}")
        self.tau, self.values = t, v
        # cumulative integral at the nodes (exact for the piecewise-linear function)
        cum = np.zeros_like(t)
        if t.size > 1:
            cum[1:] = np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))
        self._cum = cum

    def __call__(self, tau: float | np.ndarray) -> Any:
        return np.interp(tau, self.tau, self.values)

    def _antiderivative(self, t: float) -> float:
        tau, val, cum = self.tau, self.values, self._cum
        if t <= tau[0]:
            return float(val[0] * (t - tau[0]))
        if t >= tau[-1]:
            return float(cum[-1] + val[-1] * (t - tau[-1]))
        i = int(np.searchsorted(tau, t, side="right") - 1)
        s = (val[i + 1] - val[i]) / (tau[i + 1] - tau[i])
        d = t - tau[i]
        return float(cum[i] + val[i] * d + 0.5 * s * d * d)

    def integral(self, t0: float, t1: float) -> float:
        if self.tau.size == 1:
            return float(self.values[0] * (t1 - t0))
        return self._antiderivative(t1) - self._antiderivative(t0)

    @property
    def is_zero(self) -> bool:
        return bool(np.all(self.values == 0.0))

    @property
    def is_constant(self) -> bool:
        return bool(np.all(self.values == self.values[0]))

    def table_nodes(self) -> tuple[np.ndarray, np.ndarray]:
        return self.tau, self.values

    def make_numba(self) -> Callable[[float], float]:
        import numba  # deferred: numba is heavy, loaded on first use

        tau, val = self.tau.copy(), self.values.copy()
        if tau.size == 1:
            return ConstantCoefficient(float(val[0])).make_numba()

        @numba.njit(cache=False)
        def f_table(t):
            return np.interp(t, tau, val)

        return f_table

    def to_json(self) -> dict[str, list[float]]:
        return {"tau": self.tau.tolist(), "values": self.values.tolist()}

    def _repr_arg(self) -> str:
        return f"<{self.tau.size} nodes>"


class ExpressionCoefficient(TimeCoefficient):
    """A formula in ``tau``, checked by the whitelist parser (never evaluated as code).

    Parameters
    ----------
    text : str
        E.g. ``"0.5 + 0.5*exp(-4*tau)"``; see :mod:`shearband.tdgl.expression` for what is
        accepted.
    name : str
        The coefficient's name, for error messages.
    """

    kind = "expression"

    def __init__(self, text: str, name: str = "coefficient") -> None:
        import sympy  # deferred: sympy is heavy, loaded on first use

        if not isinstance(text, str) or not text.strip():
            raise TypeError(f"{name} expression must be a non-empty string, got {text!r}")
        try:
            expr = parse_expression(text)
        except ValueError as exc:
            shown = text if len(text) <= 60 else text[:57] + "..."
            raise type(exc)(f"{name} = {shown!r}: {exc}") from None
        self.text = text.strip()
        self.expr = expr
        tau = tau_symbol()
        # lambdify prints the checked sympy expression (whitelisted functions, numbers and
        # tau only) as Python source; no user text reaches it
        from scipy import special

        self._np_func = sympy.lambdify(tau, expr, modules=[{"erf": special.erf}, "numpy"])
        self._math_func = sympy.lambdify(tau, expr, modules="math")
        try:
            v0 = float(self._math_func(0.0))
        except (ValueError, ZeroDivisionError, OverflowError, TypeError) as exc:
            raise ValueError(
                f"{name} = {self.text!r} cannot be evaluated at tau = 0: {exc}"
            ) from None
        check_real(f"{name}({self.text!r}) at tau = 0", v0)

    def __call__(self, tau: float | np.ndarray) -> Any:
        return self._np_func(np.asarray(tau, dtype=float)) + 0.0 * np.asarray(tau)

    def integral(self, t0: float, t1: float) -> float:
        try:
            return _quad(self._math_func, t0, t1)
        except (OverflowError, ZeroDivisionError) as exc:
            raise ValueError(
                f"{self.text!r} cannot be integrated over tau in [{t0:g}, {t1:g}]: {exc}"
            ) from None

    @property
    def is_zero(self) -> bool:
        return bool(self.expr == 0)

    @property
    def is_constant(self) -> bool:
        return not self.expr.free_symbols

    def make_numba(self) -> Callable[[float], float]:
        return _njit_scalar(self._math_func)

    def to_json(self) -> str:
        return self.text


class CallableCoefficient(TimeCoefficient):
    r"""A Python or numba callable ``f(tau) -> float`` (API only: not JSON-serialisable).

    Parameters
    ----------
    func : callable
        The coefficient as a function of ``tau``.  For the numba right-hand side it must be
        compilable by :func:`numba.njit` (or already be a numba function).
    antiderivative : callable, optional
        :math:`F(\tau)` with :math:`F' = f`; without it, integrals use adaptive quadrature.
    """

    kind = "callable"

    def __init__(
        self,
        func: Callable[[float], float],
        antiderivative: Callable[[float], float] | None = None,
        name: str = "coefficient",
    ) -> None:
        if not callable(func):
            raise TypeError(f"{name} must be callable, got {func!r}")
        check_real(f"{name}(0)", func(0.0))
        self.func, self.antiderivative = func, antiderivative

    def __call__(self, tau: float | np.ndarray) -> Any:
        f = self.func
        if np.ndim(tau) == 0:
            return float(f(float(tau)))
        return np.array([f(float(s)) for s in np.ravel(tau)]).reshape(np.shape(tau))

    def integral(self, t0: float, t1: float) -> float:
        if self.antiderivative is not None:
            return float(self.antiderivative(t1) - self.antiderivative(t0))
        return _quad(self.func, t0, t1)

    def make_numba(self) -> Callable[[float], float]:
        return _njit_scalar(self.func)

    def to_json(self) -> Any:
        raise ValueError(
            "a coefficient given as a Python callable cannot be written to JSON; give it as "
            "an expression string in tau or as a table"
        )

    def _key(self) -> Any:
        return id(self.func)

    def _repr_arg(self) -> str:
        return repr(self.func)
