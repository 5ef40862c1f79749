r"""Coefficients of the hybrid TDGL amplitude equations.

The equations (paper Eqs. (hybrid_GL3_red), (hybrid_GL5_red); on a 1D grid
Eqs. (red_TDGL3_layer), (GL5_red)) read, in the scaled units
:math:`\tau = \epsilon^2 t` and :math:`(\xi, \zeta) = \epsilon (x, y)` with the periodic ``zeta``
domain :math:`[-1, 1)` (length 2)::

    dA/dtau = sigma_c A + D1(tau) d_xi^2 A + D2(tau) d_xi d_zeta A + D d_zeta^2 A
              + beta_bar A |A|^2  [+ eps gamma_bar A |A|^4]

:class:`TDGLCoefficients` holds them.  It is built by hand, from the JSON-safe
record the theory module writes (``record.to_tdgl_dict()``, see
:meth:`TDGLCoefficients.from_theory`), from a dict or from a JSON file, and
round-trips through JSON (complex numbers as ``[re, im]``).

The time-dependent coefficients :math:`D_1(\tau)`, :math:`D_2(\tau)` are
:class:`~shearband.tdgl.time_coefficients.TimeCoefficient` objects (one class per kind, see
:mod:`shearband.tdgl.time_coefficients`): a constant, a table (linear interpolation,
constant beyond the ends, as the record convention says), an expression string in ``tau``
(checked by a whitelist parser, never evaluated as code; JSON-safe and numba-compilable) or
a Python/numba callable.  Reading a coefficient file runs no code from it.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..io import dumps, read_json, write_text_atomic
from ..params import check_real
from .json_numbers import parse_number as _number
from .json_numbers import to_json_number as _to_json_number
from .time_coefficients import TimeCoefficient

_logger = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_KELVIN",
    "REGIME_ORDER",
    "TAYLOR_REFUSAL",
    "TDGLCoefficients",
    "TimeCoefficient",
    "UnboundedEquationError",
    "default_kelvin",
]

#: Why the theory's Taylor-matched ``D1(tau)``, ``D2(tau)`` tables are not an operator.
TAYLOR_REFUSAL = (
    "the theory's Taylor-matched D1(tau), D2(tau) tables are diagnostics, not an operator: "
    "matched to the Kelvin growth rate in the lab labels they grow like (tau/eps)^2, are "
    "indefinite at almost every tau (D2^2 > 4 D1 D) and at the box wavenumbers k_xi = +-pi "
    "give rates of -200 per tau where the exact Kelvin rate is positive (transient growth); "
    "use kelvin='quadratic' (the Lees-Edwards form, default) or kelvin='exact' "
    "(docs/theory.md, section 6)"
)


#: The default of ``kelvin`` (constructor and :meth:`TDGLCoefficients.from_dict`): resolved
#: by :func:`default_kelvin`.
DEFAULT_KELVIN = "auto"


def default_kelvin(D1: Any, D2: Any) -> str:
    r"""The linear operator when none is named: ``"quadratic"`` unless ``D1``/``D2`` are given.

    Parameters
    ----------
    D1, D2 : TimeCoefficient
        The paper's lab-frame coefficients (:math:`\xi^2/\tau`, :math:`\xi \zeta/\tau`).

    Returns
    -------
    str
        ``"quadratic"`` (the Lees-Edwards form) if both are zero, else ``"none"`` (the
        paper's lab-frame form with them: the Lees-Edwards forms replace them).
    """
    return "quadratic" if D1.is_zero and D2.is_zero else "none"


def _record_eps(d: Mapping[str, Any]) -> Any:
    """``eps`` of a coefficient record: its key ``eps``, else ``2 / box_length``."""
    if d.get("eps") is not None:
        return d["eps"]
    L = d.get("box_length")
    if L is None:
        return math.nan  # refused by the constructor, after the record's other values
    L = check_real("box_length", L)
    if not L > 0:
        raise ValueError(f"box_length = {L!r} is outside the valid range (0, inf)")
    return 2.0 / L


class UnboundedEquationError(ValueError):
    """The requested amplitude equation has no bounded solution for these coefficients.

    Attributes
    ----------
    reason : str
        Why (the coefficients and the equation), without advice on how to proceed: callers
        that speak another language than Python (the command line) add their own.
    order : int or None
        The equation refused (3 or 5), or ``None`` when no order is bounded.
    """

    def __init__(self, reason: str, hint: str, order: int | None = None):
        super().__init__(f"{reason}; {hint}")
        self.reason = reason
        self.order = order


#: The equation each regime of the theory calls for (:meth:`TDGLCoefficients.default_order`).
REGIME_ORDER: dict[str, int] = {"supercritical": 3, "subcritical": 5}


# --------------------------------------------------------------------------------------
# the coefficient record
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TDGLCoefficients:
    r"""Coefficients of Eqs. (hybrid_GL3_red)/(hybrid_GL5_red), paper's scaled units.

    Parameters
    ----------
    sigma_c : float or complex
        Growth rate of the critical mode scaled by :math:`\epsilon^2` (units :math:`1/\tau`).
    D : float or complex
        Scaled diffusion coefficient along ``zeta`` (:math:`D = \bar{D}`), units
        :math:`\zeta^2/\tau`.  Must have :math:`\operatorname{Re} D \ge 0`.
    beta_bar : float or complex
        Scaled cubic coefficient (:math:`\beta = \epsilon \bar{\beta}`).  Supercritical: ``< 0``.
    gamma_bar : float or complex or None
        Scaled quintic coefficient (enters as ``eps * gamma_bar``); ``None`` if unknown
        (then only the cubic equation is available).
    eps : float
        :math:`\epsilon = 2 d / L` of the box (dimensionless, > 0); required (a ``ValueError``
        without it: there is no box-independent default).
    D1, D2 : TimeCoefficient or spec
        :math:`D_1(\tau)` (:math:`\xi^2/\tau`) and :math:`D_2(\tau)` (:math:`\xi \zeta/\tau`) of the
        paper's lab-frame form (``kelvin="none"`` only); any spec accepted by
        :meth:`TimeCoefficient.from_spec` (number, expression string, table, callable).
    kelvin : {"auto", "none", "quadratic", "exact"}
        The linear operator.  ``"none"``: the paper's form in the lab labels with the given
        ``D1``, ``D2``.  ``"quadratic"``: the Lees-Edwards form
        :math:`\sigma_c - D (p - k \tau/\epsilon)^2` in sheared coordinates; ``"exact"``: the
        theory's exact Kelvin amplitude per Fourier label (needs ``nu0``, ``restitution``, ``q_c``).
        See :mod:`shearband.tdgl.operators`; both Lees-Edwards forms need :math:`D_1 = D_2 = 0`.
        ``"auto"`` (the default, here and in :meth:`from_dict`): :func:`default_kelvin`,
        ``"quadratic"`` unless ``D1`` or ``D2`` is given (not zero), then ``"none"``.  The stored
        value is always the resolved one.
    q_c, nu0, restitution, regime, eigenvector, source, dissipation :
        Metadata of the record (see the shared convention); ``eigenvector`` maps the
        field names :math:`\nu, u, w, \theta` to complex numbers.

    Notes
    -----
    Construction checks well-posedness (:math:`\operatorname{Re} D \ge 0`; for tables and constants
    :math:`D_1 \ge 0` and :math:`D_2^2 \le 4 D_1 D` at every node, which is sufficient because
    :math:`D_1 D - D_2^2/4` is concave between nodes).  Boundedness is checked by
    :meth:`check_bounded`, which the PDE classes call.

    Examples
    --------
    >>> from shearband.tdgl import TDGLCoefficients
    >>> c = TDGLCoefficients(sigma_c=-0.15, D=0.05, beta_bar=-1.0, eps=2 / 189)
    >>> c.kelvin, TDGLCoefficients.from_dict(c.to_dict()) == c  # kelvin resolved from "auto"
    ('quadratic', True)
    >>> TDGLCoefficients(sigma_c=-0.15, D=-0.05, beta_bar=-1.0, eps=2 / 189)
    Traceback (most recent call last):
    ValueError: ...
    """

    sigma_c: float | complex
    D: float | complex
    beta_bar: float | complex
    gamma_bar: float | complex | None = None
    eps: float = math.nan  # required: NaN marks "not given"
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
    kelvin: str = DEFAULT_KELVIN

    def __post_init__(self) -> None:
        s = object.__setattr__
        s(self, "sigma_c", _number("sigma_c", self.sigma_c))
        s(self, "D", _number("D", self.D))
        s(self, "beta_bar", _number("beta_bar", self.beta_bar))
        if self.gamma_bar is not None:
            s(self, "gamma_bar", _number("gamma_bar", self.gamma_bar))
        s(self, "D1", TimeCoefficient.from_spec(self.D1, "D1"))
        s(self, "D2", TimeCoefficient.from_spec(self.D2, "D2"))
        if isinstance(self.eps, float) and math.isnan(self.eps):
            raise ValueError(
                "eps is required: eps = 2 d / L of the box (dimensionless, in (0, inf); a "
                "coefficient record may give box_length, L in d, instead)"
            )
        eps = check_real("eps", self.eps)
        if not eps > 0:
            raise ValueError(f"eps = {eps!r} is outside the valid range (0, inf)")
        s(self, "eps", eps)
        if self.kelvin == DEFAULT_KELVIN:
            s(self, "kelvin", default_kelvin(self.D1, self.D2))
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
        if self.kelvin == "taylor":
            raise ValueError(f"kelvin = 'taylor': {TAYLOR_REFUSAL}")
        from .operators import KELVIN_KINDS  # deferred: loads numba, py-pde, scipy

        if self.kelvin not in KELVIN_KINDS:
            raise ValueError(f"kelvin = {self.kelvin!r} is not one of {', '.join(KELVIN_KINDS)}")
        if self.kelvin != "none" and not (self.D1.is_zero and self.D2.is_zero):
            raise ValueError(
                f"kelvin = {self.kelvin!r} is the Lees-Edwards operator, which replaces the "
                "paper's D1, D2 (its own are D1 = D tau^2/eps^2, D2 = -2 D tau/eps in sheared "
                "coordinates); give D1 = D2 = 0 or kelvin = 'none'"
            )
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
        r"""Refuse coefficients for which the amplitude equation has no bounded solution.

        Parameters
        ----------
        order : {3, 5}
            3: Eq. (hybrid_GL3_red); 5: Eq. (hybrid_GL5_red).
        allow_unbounded : bool
            Log a warning instead of raising.

        Raises
        ------
        UnboundedEquationError
            Cubic with :math:`\operatorname{Re} \bar{\beta} > 0`; quintic with
            :math:`\operatorname{Re} \bar{\gamma} \ge 0` and
            :math:`\operatorname{Re} \bar{\beta} > 0` (every nonzero uniform solution then
            blows up in finite time); quintic without ``gamma_bar``.
        """
        if order not in (3, 5):
            raise ValueError(f"order = {order!r} must be 3 or 5")
        b = complex(self.beta_bar).real
        msg = None
        hint = "pass "
        if order == 3 and b > 0:
            msg = (
                f"the cubic equation (hybrid_GL3_red) with beta_bar = {self.beta_bar!r} > 0 "
                "has no bounded solution (the paper restricts it to beta_bar < 0, "
                "supercritical)"
            )
            hint = "use the quintic equation (order 5) with gamma_bar < 0, or pass "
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
                raise UnboundedEquationError(
                    msg, hint + "allow_unbounded=True to run anyway", order=order
                )

    @property
    def effective_regime(self) -> str:
        """The regime: the record's ``regime``, else from the signs of ``beta_bar``,
        ``gamma_bar`` (real parts): ``"supercritical"`` (``beta_bar < 0``),
        ``"subcritical"`` (``beta_bar > 0``, ``gamma_bar < 0``), else ``"neither"``.
        """
        if self.regime is not None:
            return self.regime
        b = complex(self.beta_bar).real
        if b < 0:
            return "supercritical"
        g = None if self.gamma_bar is None else complex(self.gamma_bar).real
        if b > 0 and g is not None and g < 0:
            return "subcritical"
        return "neither"

    def default_order(self) -> int:
        """The equation the regime calls for (:data:`REGIME_ORDER`).

        3 (Eq. hybrid_GL3_red) for a supercritical record, 5 (Eq. hybrid_GL5_red) for a
        subcritical one: the default of :func:`~shearband.tdgl.run.run_tdgl` and of
        ``shearband tdgl`` without ``--order``.

        Raises
        ------
        UnboundedEquationError
            The regime is ``"neither"``: no equation has a bounded solution (choose the
            order explicitly and allow an unbounded run to solve one anyway).
        """
        regime = self.effective_regime
        if regime in REGIME_ORDER:
            return REGIME_ORDER[regime]
        g = "none" if self.gamma_bar is None else f"{complex(self.gamma_bar).real:.4g}"
        raise UnboundedEquationError(
            f"the coefficients' regime is 'neither' (beta_bar = "
            f"{complex(self.beta_bar).real:.4g}, gamma_bar = {g}): no bounded solution of "
            "the cubic (hybrid_GL3_red, needs beta_bar < 0) nor of the quintic "
            "(hybrid_GL5_red, needs gamma_bar < 0)",
            "pass order=3 or 5 with allow_unbounded=True to run one anyway",
        )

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
        "kelvin",
    )

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> TDGLCoefficients:
        """Build from the TDGL coefficient record (docs/tdgl.md, "Coefficients").

        ``kelvin`` (the linear operator) is the record's key ``kelvin`` if present; else
        the constructor's default :func:`default_kelvin`: ``"quadratic"`` (the Lees-Edwards
        form) for a theory record (``source == "theory"``, whose ``D1``/``D2`` are
        diagnostics, see below) or a record without ``D1``/``D2``, and ``"none"`` (the
        paper's lab-frame form) for a record that gives its own ``D1``/``D2``.  ``eps`` is
        the record's key ``eps``, else ``2 / box_length`` from its key ``box_length``
        (``d``); a record with neither is refused.  A theory record's
        ``D1_table``/``D2_table`` are the Taylor-matched diagnostics: kept in
        :attr:`extra` (``taylor_*``), never used as the operator (``kelvin="none"`` with
        them is refused, see :data:`TAYLOR_REFUSAL`).  Otherwise ``D1``/``D2`` come from
        ``tau_table`` with ``D1_table``/``D2_table`` (linear interpolation), or from the keys
        ``D1``/``D2`` (number or expression string); missing means 0.  Unknown keys are
        kept in :attr:`extra`.
        """
        if not isinstance(d, Mapping):
            raise TypeError(f"coefficient record must be a dict, got {type(d).__name__}")
        for key in ("sigma_c", "D", "beta_bar"):
            if key not in d:
                raise ValueError(f"coefficient record lacks the required key {key!r}")
        kelvin = d.get("kelvin")
        if kelvin is not None and not isinstance(kelvin, str):
            raise TypeError(f"kelvin must be a string, got {kelvin!r}")
        theory = d.get("source") == "theory"
        tau = d.get("tau_table")

        def given(name: str) -> bool:
            v = d.get(name)
            tab = d.get(f"{name}_table")
            if v is not None and not (isinstance(v, (int, float)) and v == 0):
                return True
            return tab is not None and len(tab) > 0 and any(x != 0 for x in tab)

        explicit = given("D1") or given("D2")
        if kelvin is None or kelvin == DEFAULT_KELVIN:
            kelvin = "quadratic" if theory or not explicit else "none"
        extra = {k: v for k, v in d.items() if k not in set(cls._RECORD_KEYS) | {"D1", "D2"}}
        taylor = theory and explicit
        if taylor and kelvin in ("none", "taylor"):
            raise ValueError(
                f"kelvin = {kelvin!r} with the theory's D1/D2 tables: {TAYLOR_REFUSAL}"
            )
        if taylor:  # kept in the record as diagnostics
            for name in ("D1", "D2"):
                tab = d.get(f"{name}_table") or []
                if len(tab) != len(tau or []):
                    raise ValueError(
                        f"{name}_table has {len(tab)} entries but tau_table has "
                        f"{len(tau or [])}; they must be 1D of equal length"
                    )
            extra["taylor_tau_table"] = list(tau or [])
            extra["taylor_D1_table"] = list(d.get("D1_table") or [])
            extra["taylor_D2_table"] = list(d.get("D2_table") or [])

        def tdep(name: str) -> Any:
            tab = d.get(f"{name}_table")
            if taylor or (kelvin != "none" and not explicit):
                return 0.0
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

        return cls(
            sigma_c=d["sigma_c"],
            D=d["D"],
            beta_bar=d["beta_bar"],
            gamma_bar=d.get("gamma_bar"),
            eps=_record_eps(d),
            D1=tdep("D1"),
            D2=tdep("D2"),
            q_c=d.get("q_c"),
            nu0=d.get("nu0"),
            restitution=d.get("restitution"),
            regime=d.get("regime"),
            eigenvector=d.get("eigenvector"),
            source=d.get("source", "user"),
            dissipation=d.get("dissipation"),
            extra=extra,
            kelvin=kelvin,
        )

    @classmethod
    def from_json(cls, path: str | os.PathLike, what: str = "coefficient file") -> TDGLCoefficients:
        """Read the record from a JSON file.

        Every failure (missing or unreadable file, invalid JSON, a bad value, an expression
        outside the whitelist, a value of the wrong type) is one ``ValueError`` or
        ``FileNotFoundError`` whose message names the file and the key: what a file holds
        is the user's input, so a wrong type there is a bad value, not a bug.  Nothing in
        the file is run as code.

        Parameters
        ----------
        path : str or os.PathLike
            The JSON record (docs/tdgl.md, "Coefficients").
        what : str
            What the file is, for the messages.
        """
        data = read_json(path, what)
        try:
            return cls.from_dict(data)
        except (ValueError, TypeError) as exc:
            raise ValueError(f"{what} {os.fspath(path)}: {exc}") from None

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
            "kelvin": self.kelvin,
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
        text = dumps(self.to_dict(), indent=2)
        if path is not None:
            write_text_atomic(path, text)
        return text

    def replace(self, **changes: Any) -> TDGLCoefficients:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    # ---- convenience -------------------------------------------------------------
    @property
    def is_time_dependent(self) -> bool:
        """True if the linear operator depends on ``tau`` (``D1``/``D2``, or Lees-Edwards)."""
        return self.kelvin != "none" or not (self.D1.is_constant and self.D2.is_constant)

    def uniform_fixed_points(self, order: int) -> list[float]:
        r""":math:`|A|^2` of the nonzero uniform steady states (real coefficients only)."""
        s, b = complex(self.sigma_c).real, complex(self.beta_bar).real
        if order == 3:
            return [-s / b] if b != 0 and -s / b > 0 else []
        g = self.eps * complex(self.gamma_bar or 0.0).real
        if g == 0:
            return self.uniform_fixed_points(3)
        roots = np.roots([g, b, s])
        return sorted(float(r.real) for r in roots if abs(r.imag) < 1e-14 and r.real > 0)
