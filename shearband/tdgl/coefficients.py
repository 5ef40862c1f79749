"""Coefficients of the hybrid TDGL amplitude equations.

The equations (paper Eqs. (hybrid_GL3_red), (hybrid_GL5_red); on a 1D grid
Eqs. (red_TDGL3_layer), (GL5_red)) read, in the scaled units
``tau = eps^2 t`` and ``(xi, zeta) = eps (x, y)`` with the periodic ``zeta``
domain ``[-1, 1)`` (length 2)::

    dA/dtau = sigma_c A + D1(tau) d_xi^2 A + D2(tau) d_xi d_zeta A + D d_zeta^2 A
              + beta_bar A |A|^2  [+ eps gamma_bar A |A|^4]

:class:`TDGLCoefficients` holds them.  It is built by hand, from the JSON-safe
record the theory module writes (``record.to_tdgl_dict()``, see
:meth:`TDGLCoefficients.from_theory`), from a dict or from a JSON file, and
round-trips through JSON (complex numbers as ``[re, im]``).

The time-dependent coefficients ``D1(tau)``, ``D2(tau)`` are
:class:`TimeCoefficient` objects: a constant, a table (linear interpolation,
constant beyond the ends, as the record convention says), an expression string
in ``tau`` (parsed by sympy, so it is JSON-safe, numba-compilable and
integrated in closed form where sympy can) or a Python/numba callable.
"""

from __future__ import annotations

import json
import logging
import math
import os
import tempfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..params import check_real

_logger = logging.getLogger(__name__)

__all__ = ["TimeCoefficient", "TDGLCoefficients", "UnboundedEquationError"]

#: Gauss-Legendre nodes/weights on [-1, 1] used to integrate callables over a step.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(12)


class UnboundedEquationError(ValueError):
    """The requested amplitude equation has no bounded solution for these coefficients."""


# --------------------------------------------------------------------------------------
# time-dependent coefficients
# --------------------------------------------------------------------------------------
class TimeCoefficient:
    """A real function of the slow time ``tau`` (units: those of the coefficient).

    Use the constructors :meth:`constant`, :meth:`table`, :meth:`expression`,
    :meth:`from_callable` or the dispatcher :meth:`from_spec`.

    Attributes
    ----------
    kind : str
        ``"constant"``, ``"table"``, ``"expression"`` or ``"callable"``.
    """

    def __init__(self, kind: str, **data: Any):
        self.kind = kind
        self._data = data
        if kind == "table":
            tau = data["tau"]
            val = data["values"]
            # cumulative integral at the nodes (exact for the piecewise-linear function)
            cum = np.zeros_like(tau)
            if len(tau) > 1:
                cum[1:] = np.cumsum(0.5 * (val[1:] + val[:-1]) * np.diff(tau))
            self._cum = cum
        elif kind == "expression":
            self._compile_expression(data["text"])

    # ---- constructors ------------------------------------------------------------
    @classmethod
    def constant(cls, value: float, name: str = "coefficient") -> TimeCoefficient:
        """A constant ``value``."""
        return cls("constant", value=check_real(name, value))

    @classmethod
    def table(
        cls, tau: Sequence[float], values: Sequence[float], name: str = "coefficient"
    ) -> TimeCoefficient:
        """Tabulated values, interpolated linearly and constant beyond the ends.

        Parameters
        ----------
        tau : sequence of float
            Strictly increasing slow times (units: ``tau = eps^2 t``).
        values : sequence of float
            Coefficient values at ``tau`` (same length).
        """
        t = np.asarray(tau, dtype=float).ravel()
        try:
            v = np.asarray(values, dtype=float).ravel()
        except TypeError as exc:
            raise TypeError(f"{name} table must hold real numbers, got {values!r}") from exc
        if t.size == 0 or t.size != v.size:
            raise ValueError(
                f"{name} table: tau_table has {t.size} entries and the value table {v.size};"
                " they must have the same length >= 1"
            )
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise ValueError(f"{name} table holds non-finite values")
        if t.size > 1 and np.any(np.diff(t) <= 0):
            raise ValueError(f"{name} table: tau_table must be strictly increasing, got {t}")
        return cls("table", tau=t, values=v)

    @classmethod
    def expression(cls, text: str, name: str = "coefficient") -> TimeCoefficient:
        """An expression in ``tau`` (e.g. ``"0.3*exp(-tau/2)"``), parsed by sympy."""
        if not isinstance(text, str) or not text.strip():
            raise TypeError(f"{name} expression must be a non-empty string, got {text!r}")
        try:
            return cls("expression", text=text.strip())
        except (SyntaxError, TypeError, ValueError) as exc:
            raise ValueError(f"{name} = {text!r} is not a valid expression in tau: {exc}") from exc

    @classmethod
    def from_callable(
        cls,
        func: Callable[[float], float],
        integral: Callable[[float], float] | None = None,
        name: str = "coefficient",
    ) -> TimeCoefficient:
        """A Python or numba callable ``f(tau) -> float``.

        Parameters
        ----------
        func : callable
            The coefficient as a function of ``tau``.  For the numba right-hand side it
            must be compilable by :func:`numba.njit` (or already be a numba function).
        integral : callable, optional
            An antiderivative ``F(tau)``; without it integrals over a time step use
            12-point Gauss-Legendre quadrature (error ~ (h f'')^24 terms: exact to
            round-off for smooth ``f`` on a time step).
        """
        if not callable(func):
            raise TypeError(f"{name} must be callable, got {func!r}")
        val = func(0.0)
        check_real(f"{name}(0)", val)
        return cls("callable", func=func, antiderivative=integral)

    @classmethod
    def from_spec(cls, spec: Any, name: str = "coefficient") -> TimeCoefficient:
        """Build from a number, expression string, ``(tau, values)`` pair, dict or callable."""
        if isinstance(spec, TimeCoefficient):
            return spec
        if spec is None:
            return cls.constant(0.0, name)
        if isinstance(spec, str):
            return cls.expression(spec, name)
        if isinstance(spec, Mapping):
            if "expression" in spec:
                return cls.expression(spec["expression"], name)
            if "tau" in spec and "values" in spec:
                return cls.table(spec["tau"], spec["values"], name)
            raise ValueError(
                f"{name} dict must have keys 'tau' and 'values' or 'expression', got {spec!r}"
            )
        if isinstance(spec, (tuple, list)) and len(spec) == 2 and np.ndim(spec[0]) == 1:
            return cls.table(spec[0], spec[1], name)
        if callable(spec):
            return cls.from_callable(spec, name=name)
        if isinstance(spec, (complex, np.complexfloating)) and complex(spec).imag != 0:
            raise TypeError(f"{name} must be real, got {spec!r}")
        return cls.constant(spec, name)

    # ---- expressions -------------------------------------------------------------
    def _compile_expression(self, text: str) -> None:
        import sympy

        tau = sympy.Symbol("tau", real=True)
        expr = sympy.sympify(text, locals={"tau": tau, "t": tau})
        extra = expr.free_symbols - {tau}
        if extra:
            raise ValueError(f"unknown symbols {sorted(map(str, extra))} (only tau allowed)")
        self._expr = expr
        self._np_func = sympy.lambdify(tau, expr, modules="numpy")
        self._math_func = sympy.lambdify(tau, expr, modules="math")
        try:
            anti = sympy.integrate(expr, tau)
        except Exception:  # sympy raises many types for hard integrals
            anti = None
        if anti is not None and not anti.has(sympy.Integral):
            self._anti = sympy.lambdify(tau, anti, modules="math")
        else:
            self._anti = None
        check_real("expression value at tau=0", float(self._np_func(0.0)))

    # ---- evaluation --------------------------------------------------------------
    def __call__(self, tau: float | np.ndarray) -> float | np.ndarray:
        """Value at slow time ``tau``."""
        k = self.kind
        if k == "constant":
            return self._data["value"] + 0.0 * np.asarray(tau, dtype=float)
        if k == "table":
            return np.interp(tau, self._data["tau"], self._data["values"])
        if k == "expression":
            return self._np_func(np.asarray(tau, dtype=float)) + 0.0 * np.asarray(tau)
        f = self._data["func"]
        if np.ndim(tau) == 0:
            return float(f(float(tau)))
        return np.array([f(float(s)) for s in np.ravel(tau)]).reshape(np.shape(tau))

    def _table_antiderivative(self, t: float) -> float:
        tau, val, cum = self._data["tau"], self._data["values"], self._cum
        if t <= tau[0]:
            return float(val[0] * (t - tau[0]))
        if t >= tau[-1]:
            return float(cum[-1] + val[-1] * (t - tau[-1]))
        i = int(np.searchsorted(tau, t, side="right") - 1)
        s = (val[i + 1] - val[i]) / (tau[i + 1] - tau[i])
        d = t - tau[i]
        return float(cum[i] + val[i] * d + 0.5 * s * d * d)

    def integral(self, t0: float, t1: float) -> float:
        """Exact (constant, table, closed-form expression) or Gauss-Legendre integral
        of the coefficient from ``t0`` to ``t1`` (units: coefficient x tau)."""
        k = self.kind
        if k == "constant":
            return self._data["value"] * (t1 - t0)
        if k == "table":
            tau = self._data["tau"]
            if tau.size == 1:
                return float(self._data["values"][0] * (t1 - t0))
            return self._table_antiderivative(t1) - self._table_antiderivative(t0)
        anti = self._anti if k == "expression" else self._data["antiderivative"]
        if anti is not None:
            return float(anti(t1) - anti(t0))
        f = self._math_func if k == "expression" else self._data["func"]
        mid, half = 0.5 * (t0 + t1), 0.5 * (t1 - t0)
        return float(half * sum(w * f(mid + half * x) for x, w in zip(_GL_X, _GL_W, strict=False)))

    @property
    def is_zero(self) -> bool:
        """True if the coefficient vanishes identically (its term is then not compiled)."""
        k = self.kind
        if k == "constant":
            return self._data["value"] == 0.0
        if k == "table":
            return bool(np.all(self._data["values"] == 0.0))
        if k == "expression":
            return bool(self._expr == 0)
        return False

    @property
    def is_constant(self) -> bool:
        """True if the coefficient does not depend on ``tau``."""
        k = self.kind
        if k == "constant":
            return True
        if k == "table":
            v = self._data["values"]
            return bool(np.all(v == v[0]))
        if k == "expression":
            return not self._expr.free_symbols
        return False

    def table_nodes(self) -> tuple[np.ndarray, np.ndarray] | None:
        """``(tau, values)`` of a table (or a constant as one node), else ``None``."""
        if self.kind == "table":
            return self._data["tau"], self._data["values"]
        if self.kind == "constant":
            return np.zeros(1), np.array([self._data["value"]])
        return None

    def make_numba(self) -> Callable[[float], float]:
        """Return a numba-compiled scalar function ``f(tau)`` (cache where possible)."""
        import numba

        k = self.kind
        if k in ("constant", "table"):
            tau, val = self.table_nodes()  # type: ignore[misc]
            tau = tau.copy()
            val = val.copy()
            if tau.size == 1:
                c = float(val[0])

                @numba.njit(cache=False)
                def f_const(t):
                    return c

                return f_const

            @numba.njit(cache=False)
            def f_table(t):
                return np.interp(t, tau, val)

            return f_table
        func = self._math_func if k == "expression" else self._data["func"]
        if isinstance(func, numba.core.registry.CPUDispatcher):
            return func
        try:
            return numba.njit(func)
        except Exception as exc:  # pragma: no cover - numba error types vary
            raise TypeError(
                f"coefficient callable {func!r} is not numba-compilable: {exc}"
            ) from exc

    # ---- serialisation -----------------------------------------------------------
    def to_json(self) -> Any:
        """JSON-safe form: number, expression string or ``{"tau": [...], "values": [...]}``."""
        k = self.kind
        if k == "constant":
            return float(self._data["value"])
        if k == "table":
            return {"tau": self._data["tau"].tolist(), "values": self._data["values"].tolist()}
        if k == "expression":
            return self._data["text"]
        raise ValueError(
            "a coefficient given as a Python callable cannot be written to JSON; give it as "
            "an expression string in tau or as a table"
        )

    def __repr__(self) -> str:
        k = self.kind
        if k == "constant":
            return f"TimeCoefficient.constant({self._data['value']!r})"
        if k == "table":
            return f"TimeCoefficient.table(<{self._data['tau'].size} nodes>)"
        if k == "expression":
            return f"TimeCoefficient.expression({self._data['text']!r})"
        return f"TimeCoefficient.from_callable({self._data['func']!r})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, TimeCoefficient):
            return NotImplemented
        if self.kind != other.kind:
            return False
        if self.kind == "table":
            return bool(
                np.array_equal(self._data["tau"], other._data["tau"])
                and np.array_equal(self._data["values"], other._data["values"])
            )
        if self.kind == "constant":
            return self._data["value"] == other._data["value"]
        if self.kind == "expression":
            return self._data["text"] == other._data["text"]
        return self._data["func"] is other._data["func"]

    __hash__ = None  # type: ignore[assignment]


# --------------------------------------------------------------------------------------
# JSON helpers
# --------------------------------------------------------------------------------------
def _number(name: str, value: Any, *, allow_complex: bool = True) -> float | complex:
    """Parse a JSON number or ``[re, im]`` pair; return float if the imaginary part is 0."""
    if isinstance(value, (list, tuple)) and len(value) == 2:
        re, im = check_real(f"{name}[0]", value[0]), check_real(f"{name}[1]", value[1])
        value = complex(re, im)
    if isinstance(value, (complex, np.complexfloating)):
        z = complex(value)
        if not (math.isfinite(z.real) and math.isfinite(z.imag)):
            raise ValueError(f"{name} must be finite, got {z!r}")
        if z.imag == 0:
            return z.real
        if not allow_complex:
            raise TypeError(f"{name} must be real, got {z!r}")
        return z
    return check_real(name, value)


def _to_json_number(value: float | complex | None) -> Any:
    if value is None:
        return None
    if isinstance(value, complex):
        return [value.real, value.imag]
    return float(value)


# --------------------------------------------------------------------------------------
# the coefficient record
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TDGLCoefficients:
    """Coefficients of Eqs. (hybrid_GL3_red)/(hybrid_GL5_red), paper's scaled units.

    Parameters
    ----------
    sigma_c : float or complex
        Growth rate of the critical mode scaled by ``eps^2`` (units ``1/tau``).
    D : float or complex
        Scaled diffusion coefficient along ``zeta`` (``D = Dbar``), units
        ``zeta^2/tau``.  Must have ``Re D >= 0``.
    beta_bar : float or complex
        Scaled cubic coefficient (``beta = eps * beta_bar``).  Supercritical: ``< 0``.
    gamma_bar : float or complex or None
        Scaled quintic coefficient (enters as ``eps * gamma_bar``); ``None`` if unknown
        (then only the cubic equation is available).
    eps : float
        ``eps = 2 d / L`` (dimensionless, > 0).
    D1, D2 : TimeCoefficient or spec
        ``D1(tau)`` (``xi^2/tau``) and ``D2(tau)`` (``xi zeta/tau``); any spec accepted by
        :meth:`TimeCoefficient.from_spec` (number, expression string, table, callable).
    q_c, nu0, restitution, regime, eigenvector, source, dissipation :
        Metadata of the record (see the shared convention); ``eigenvector`` maps the
        field names ``nu, u, w, theta`` to complex numbers.

    Notes
    -----
    Construction checks well-posedness (``Re D >= 0``; for tables and constants
    ``D1 >= 0`` and ``D2^2 <= 4 D1 D`` at every node, which is sufficient because
    ``D1 D - D2^2/4`` is concave between nodes).  Boundedness is checked by
    :meth:`check_bounded`, which the PDE classes call.
    """

    sigma_c: float | complex
    D: float | complex
    beta_bar: float | complex
    gamma_bar: float | complex | None = None
    eps: float = 2.0 / 189.0
    D1: Any = 0.0
    D2: Any = 0.0
    q_c: float | None = None
    nu0: float | None = None
    restitution: float | None = None
    regime: str | None = None
    eigenvector: Mapping[str, complex] | None = None
    source: str = "user"
    dissipation: str | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        s = object.__setattr__
        s(self, "sigma_c", _number("sigma_c", self.sigma_c))
        s(self, "D", _number("D", self.D))
        s(self, "beta_bar", _number("beta_bar", self.beta_bar))
        if self.gamma_bar is not None:
            s(self, "gamma_bar", _number("gamma_bar", self.gamma_bar))
        eps = check_real("eps", self.eps)
        if not eps > 0:
            raise ValueError(f"eps = {eps!r} is outside the valid range (0, inf)")
        s(self, "eps", eps)
        s(self, "D1", TimeCoefficient.from_spec(self.D1, "D1"))
        s(self, "D2", TimeCoefficient.from_spec(self.D2, "D2"))
        for name in ("q_c", "nu0", "restitution"):
            v = getattr(self, name)
            if v is not None:
                s(self, name, check_real(name, v))
        if self.regime is not None and self.regime not in (
            "supercritical",
            "subcritical",
            "neither",
        ):
            raise ValueError(
                f"regime = {self.regime!r} is not one of 'supercritical', 'subcritical', 'neither'"
            )
        if self.eigenvector is not None:
            if not isinstance(self.eigenvector, Mapping):
                raise TypeError(f"eigenvector must be a dict, got {self.eigenvector!r}")
            ev = {
                str(k): complex(_number(f"eigenvector[{k}]", v))
                for k, v in self.eigenvector.items()
            }
            s(self, "eigenvector", ev)
        s(self, "extra", dict(self.extra))
        self._check_well_posed()

    # ---- validation --------------------------------------------------------------
    def _check_well_posed(self) -> None:
        D = self.D
        if complex(D).real < 0:
            raise ValueError(
                f"D = {D!r}: Re D must be >= 0 (anti-diffusion makes the equation ill-posed)"
            )
        n1, n2 = self.D1.table_nodes(), self.D2.table_nodes()
        if n1 is None or n2 is None:
            return  # expressions/callables: checked by sampling in the PDE if needed
        tau = np.union1d(n1[0], n2[0])
        d1, d2 = self.D1(tau), self.D2(tau)
        if np.any(d1 < 0):
            i = int(np.argmin(d1))
            raise ValueError(f"D1(tau={tau[i]:g}) = {d1[i]:g} must be >= 0 (ill-posed)")
        bad = d2**2 > 4 * d1 * complex(D).real * (1 + 1e-12) + 1e-300
        if np.any(bad):
            i = int(np.argmax(bad))
            raise ValueError(
                f"D2(tau={tau[i]:g})^2 = {d2[i] ** 2:g} exceeds 4 D1 D = "
                f"{4 * d1[i] * complex(D).real:g}: the diffusion form "
                "D1 k_xi^2 + D2 k_xi k_zeta + D k_zeta^2 is then indefinite (ill-posed)"
            )

    def check_bounded(self, order: int, *, allow_unbounded: bool = False) -> None:
        """Refuse coefficients for which the amplitude equation has no bounded solution.

        Parameters
        ----------
        order : {3, 5}
            3: Eq. (hybrid_GL3_red); 5: Eq. (hybrid_GL5_red).
        allow_unbounded : bool
            Log a warning instead of raising.

        Raises
        ------
        UnboundedEquationError
            Cubic with ``Re beta_bar > 0``; quintic with ``Re gamma_bar >= 0`` and
            ``Re beta_bar > 0`` (every nonzero uniform solution then blows up in finite
            time); quintic without ``gamma_bar``.
        """
        if order not in (3, 5):
            raise ValueError(f"order = {order!r} must be 3 or 5")
        b = complex(self.beta_bar).real
        msg = None
        if order == 3 and b > 0:
            msg = (
                f"the cubic equation (hybrid_GL3_red) with beta_bar = {self.beta_bar!r} > 0 "
                "has no bounded solution (the paper restricts it to beta_bar < 0, "
                "supercritical); use the quintic equation with gamma_bar < 0"
            )
        if order == 5:
            if self.gamma_bar is None:
                raise ValueError("order = 5 needs gamma_bar, which is None in these coefficients")
            g = complex(self.gamma_bar).real
            if g >= 0 and b > 0:
                msg = (
                    f"the quintic equation (hybrid_GL5_red) with gamma_bar = {self.gamma_bar!r}"
                    f" >= 0 and beta_bar = {self.beta_bar!r} > 0 has no bounded solution "
                    "(the paper's 'neither' regime)"
                )
            elif g > 0:
                _logger.warning(
                    "gamma_bar = %r > 0: the quintic term destabilises large amplitudes; "
                    "solutions stay bounded only below |A|^2 = -beta_bar/(eps gamma_bar)",
                    self.gamma_bar,
                )
        if msg is not None:
            if allow_unbounded:
                _logger.warning("%s (allowed by allow_unbounded=True)", msg)
            else:
                raise UnboundedEquationError(msg + "; pass allow_unbounded=True to run anyway")

    # ---- constructors ------------------------------------------------------------
    _RECORD_KEYS = (
        "sigma_c",
        "q_c",
        "D",
        "beta_bar",
        "gamma_bar",
        "eps",
        "nu0",
        "restitution",
        "regime",
        "tau_table",
        "D1_table",
        "D2_table",
        "eigenvector",
        "source",
        "dissipation",
    )

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> TDGLCoefficients:
        """Build from the shared TDGL coefficient record (see COMMON conventions).

        ``D1``/``D2`` come from ``tau_table`` with ``D1_table``/``D2_table`` (linear
        interpolation), or from the optional keys ``D1``/``D2`` (number or expression
        string); missing means 0.  Unknown keys are kept in :attr:`extra`.
        """
        if not isinstance(d, Mapping):
            raise TypeError(f"coefficient record must be a dict, got {type(d).__name__}")
        for key in ("sigma_c", "D", "beta_bar"):
            if key not in d:
                raise ValueError(f"coefficient record lacks the required key {key!r}")
        tau = d.get("tau_table")

        def tdep(name: str) -> Any:
            tab = d.get(f"{name}_table")
            if name in d and d[name] is not None:
                return d[name]
            if tab is None or (hasattr(tab, "__len__") and len(tab) == 0):
                return 0.0
            if tau is None:
                raise ValueError(f"{name}_table given without tau_table")
            if np.ndim(tab) != 1 or len(tab) != len(tau):
                raise ValueError(
                    f"{name}_table has shape {np.shape(tab)} but tau_table has "
                    f"{len(tau)} entries; they must be 1D of equal length"
                )
            return {"tau": tau, "values": tab}

        known = set(cls._RECORD_KEYS) | {"D1", "D2"}
        return cls(
            sigma_c=d["sigma_c"],
            D=d["D"],
            beta_bar=d["beta_bar"],
            gamma_bar=d.get("gamma_bar"),
            eps=d.get("eps", 2.0 / 189.0),
            D1=tdep("D1"),
            D2=tdep("D2"),
            q_c=d.get("q_c"),
            nu0=d.get("nu0"),
            restitution=d.get("restitution"),
            regime=d.get("regime"),
            eigenvector=d.get("eigenvector"),
            source=d.get("source", "user"),
            dissipation=d.get("dissipation"),
            extra={k: v for k, v in d.items() if k not in known},
        )

    @classmethod
    def from_json(cls, path: str | os.PathLike) -> TDGLCoefficients:
        """Read the record from a JSON file."""
        with open(path, encoding="utf-8") as fh:
            return cls.from_dict(json.load(fh))

    @classmethod
    def from_theory(cls, record: Any) -> TDGLCoefficients:
        """Build from a theory result: any object with ``to_tdgl_dict()`` (or a dict)."""
        if isinstance(record, Mapping):
            return cls.from_dict(record)
        to_dict = getattr(record, "to_tdgl_dict", None)
        if to_dict is None:
            raise TypeError(
                f"from_theory needs an object with a to_tdgl_dict() method, got "
                f"{type(record).__name__}"
            )
        return cls.from_dict(to_dict())

    # ---- serialisation -----------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The JSON-safe record (complex numbers as ``[re, im]``).

        Tables (and constants) are written as ``tau_table``/``D1_table``/``D2_table``
        on the union of their nodes (exact for piecewise-linear functions);
        expressions under the keys ``D1``/``D2``.
        """
        out: dict[str, Any] = {
            "sigma_c": _to_json_number(self.sigma_c),
            "q_c": self.q_c,
            "D": _to_json_number(self.D),
            "beta_bar": _to_json_number(self.beta_bar),
            "gamma_bar": _to_json_number(self.gamma_bar),
            "eps": self.eps,
            "nu0": self.nu0,
            "restitution": self.restitution,
            "regime": self.regime,
            "source": self.source,
            "dissipation": self.dissipation,
            "eigenvector": None
            if self.eigenvector is None
            else {k: [v.real, v.imag] for k, v in self.eigenvector.items()},
        }
        n1, n2 = self.D1.table_nodes(), self.D2.table_nodes()
        tab_names = [n for n, nodes in (("D1", n1), ("D2", n2)) if nodes is not None]
        if tab_names:
            tau = np.unique(np.concatenate([nd[0] for nd in (n1, n2) if nd is not None]))
            out["tau_table"] = tau.tolist()
            for name in tab_names:
                out[f"{name}_table"] = np.asarray(getattr(self, name)(tau), float).tolist()
        else:
            out["tau_table"] = []
        for name, nodes in (("D1", n1), ("D2", n2)):
            if nodes is None:
                out[name] = getattr(self, name).to_json()
                out[f"{name}_table"] = []
        out.update(self.extra)
        return out

    def to_json(self, path: str | os.PathLike | None = None) -> str:
        """Return the record as JSON text; also write it atomically to ``path`` if given."""
        text = json.dumps(self.to_dict(), indent=2, allow_nan=False)
        if path is not None:
            path = os.fspath(path)
            fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(path)), suffix=".tmp")
            try:
                with os.fdopen(fd, "w", encoding="utf-8") as fh:
                    fh.write(text)
                os.replace(tmp, path)
            except BaseException:
                if os.path.exists(tmp):
                    os.unlink(tmp)
                raise
        return text

    def replace(self, **changes: Any) -> TDGLCoefficients:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    # ---- convenience -------------------------------------------------------------
    @property
    def is_time_dependent(self) -> bool:
        """True if ``D1`` or ``D2`` depends on ``tau``."""
        return not (self.D1.is_constant and self.D2.is_constant)

    def uniform_fixed_points(self, order: int) -> list[float]:
        """``|A|^2`` of the nonzero uniform steady states (real coefficients only)."""
        s, b = complex(self.sigma_c).real, complex(self.beta_bar).real
        if order == 3:
            return [-s / b] if b != 0 and -s / b > 0 else []
        g = self.eps * complex(self.gamma_bar or 0.0).real
        if g == 0:
            return self.uniform_fixed_points(3)
        roots = np.roots([g, b, s])
        return sorted(float(r.real) for r in roots if abs(r.imag) < 1e-14 and r.real > 0)
