"""Physical parameters of a sheared granular system, validated on construction.

All values are in the paper's units (mass ``m``, length ``d``, time :math:`2d/U`;
see :mod:`shearband.units`).  Every dataclass is frozen; invalid input raises a
``ValueError`` (or ``TypeError``) naming the parameter, its value and the valid
range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from . import units
from .docstrings import fill_in_docstring

#: Densest packing of equal disks (hexagonal), ``pi / (2 sqrt 3)``.
MAX_PACKING_FRACTION: float = math.pi / (2.0 * math.sqrt(3.0))

#: Default contact law of the paper (Sec. III A), in ``m U^2/d^2`` and ``m U/d``.
PAPER_K_N_U_UNITS: float = 500.0
PAPER_ETA_N_U_UNITS: float = 1.0


def check_real(name: str, value: object) -> float:
    """Return ``value`` as a finite float or raise naming ``name``.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : object
        Value to check.
    """
    if isinstance(value, bool) or (
        not isinstance(value, (int, float)) and not hasattr(value, "__float__")
    ):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x!r}")
    return x


def check_range(
    name: str,
    value: object,
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Validate that ``value`` is finite and inside the given interval.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : float
        Value to check.
    low, high : float, optional
        Interval bounds (``None`` for unbounded).
    low_open, high_open : bool
        Whether the bound itself is excluded.

    Returns
    -------
    float
        ``value`` as a float.
    """
    x = check_real(name, value)
    lo = "-inf" if low is None else f"{low:g}"
    hi = "inf" if high is None else f"{high:g}"
    left = "(" if low_open or low is None else "["
    right = ")" if high_open or high is None else "]"
    rng = f"{left}{lo}, {hi}{right}"
    bad = (low is not None and (x < low or (low_open and x == low))) or (
        high is not None and (x > high or (high_open and x == high))
    )
    if bad:
        raise ValueError(f"{name} = {x!r} is outside the valid range {rng}")
    return x


@dataclass(frozen=True)
class ContactLaw:
    r"""Linear spring-dashpot normal contact :math:`f_n = k_n \delta - \eta_n
    \delta_{\mathrm{dot}}`.

    Parameters
    ----------
    k_n : float
        Spring constant in paper units :math:`m U^2 / (4 d^2)` (the paper's
        :math:`500 m U^2/d^2` is ``2000``); must be > 0.
    eta_n : float
        Dashpot constant in paper units :math:`m U / (2 d)` (the paper's :math:`1.0 m U/d`
        is ``2.0``); must be >= 0 and small enough for the contact to rebound
        (:math:`\eta_n^2 < 2 m k_n`).
    mass : float
        Disk mass (1 in paper units).

    Attributes
    ----------
    restitution : float
        Normal restitution coefficient, Eq. (e).
    contact_time : float
        Duration of a binary collision ``t_c`` in :math:`2d/U`.
    """

    k_n: float = field(default_factory=lambda: units.spring_from_u_units(PAPER_K_N_U_UNITS))
    eta_n: float = field(default_factory=lambda: units.damping_from_u_units(PAPER_ETA_N_U_UNITS))
    mass: float = 1.0

    def __post_init__(self) -> None:
        k = check_range("k_n", self.k_n, 0.0, None, low_open=True)
        eta = check_range("eta_n", self.eta_n, 0.0, None)
        m = check_range("mass", self.mass, 0.0, None, low_open=True)
        if eta**2 >= 2.0 * m * k:
            raise ValueError(
                f"eta_n = {eta!r} gives an overdamped contact (no rebound) for k_n = {k!r}, "
                f"mass = {m!r}: the valid range is 0 <= eta_n < sqrt(2 m k_n) = "
                f"{math.sqrt(2 * m * k):.6g}"
            )
        object.__setattr__(self, "k_n", k)
        object.__setattr__(self, "eta_n", eta)
        object.__setattr__(self, "mass", m)

    @classmethod
    def from_u_units(
        cls, k_n: float = PAPER_K_N_U_UNITS, eta_n: float = PAPER_ETA_N_U_UNITS
    ) -> ContactLaw:
        """Build from the paper's quoted units: ``k_n`` in :math:`m U^2/d^2`, ``eta_n`` in :math:`m
        U/d`.

        Parameters
        ----------
        k_n : float
            Spring constant in :math:`m U^2/d^2` (the paper's 500), > 0.
        eta_n : float
            Dashpot constant in :math:`m U/d` (the paper's 1.0), >= 0.
        """
        k = check_range("k_n", k_n, 0.0, None, low_open=True)
        eta = check_range("eta_n", eta_n, 0.0, None)
        return cls(k_n=units.spring_from_u_units(k), eta_n=units.damping_from_u_units(eta))

    @classmethod
    def from_restitution(cls, restitution: float, k_n: float | None = None) -> ContactLaw:
        r"""Contact law with a given restitution coefficient ``e`` in (0, 1].

        Parameters
        ----------
        restitution : float
            Target ``e``; the dashpot is :math:`\eta_n = 2 \sqrt{m k_n / 2}
            \ln(1/e) / \sqrt{\pi^2 + \ln(e)^2}` (inverse of Eq. (e)).
        k_n : float, optional
            Spring constant in paper units (default: the paper's, 2000).
        """
        e = check_range("restitution", restitution, 0.0, 1.0, low_open=True)
        k = units.spring_from_u_units(PAPER_K_N_U_UNITS) if k_n is None else k_n
        k = check_range("k_n", k, 0.0, None, low_open=True)
        le = -math.log(e)
        eta = math.sqrt(2.0 * k) * le / math.sqrt(math.pi**2 + le**2)
        return cls(k_n=k, eta_n=eta)

    @property
    def restitution(self) -> float:
        """Normal restitution coefficient ``e``, Eq. (e)."""
        return units.restitution_coefficient(self.k_n, self.eta_n, self.mass)

    @property
    def contact_time(self) -> float:
        """Binary contact duration ``t_c`` in :math:`2d/U`."""
        return units.contact_time(self.k_n, self.eta_n, self.mass)

    def check_time_step(self, dt: float) -> float:
        r"""Validate an integration time step: :math:`0 < dt \le t_c / 10`.

        Returns
        -------
        float
            ``dt`` as a float.
        """
        return check_range("dt", dt, 0.0, self.contact_time / 10.0, low_open=True)

    def default_time_step(self) -> float:
        """The paper-independent default :math:`dt = t_c / 20` (in :math:`2d/U`)."""
        return self.contact_time / 20.0


@dataclass(frozen=True, init=False)
@fill_in_docstring
class ShearBox:
    r"""A square ``L x L`` box of ``n`` disks under Lees-Edwards shear.

    Give exactly one of ``box_length`` and ``area_fraction``; the other follows from
    :math:`\nu_0 = n \pi / (4 L^2)`.

    Parameters
    ----------
    n : int
        Number of disks, >= 2.
    box_length : float, optional
        Side ``L`` in ``d``.
    area_fraction : float, optional
        :math:`\nu_0 = n \pi / (4 L^2)`, in (0, pi/(2 sqrt 3)).

    Attributes
    ----------
    box_length : float
        {ARG_BOX_LENGTH}
    area_fraction : float
        Mean area fraction ``nu_0``.
    eps : float
        Shear rate :math:`2 d / L` (paper units).

    Examples
    --------
    >>> from shearband import ShearBox
    >>> box = ShearBox(1024, area_fraction=0.30)
    >>> round(box.box_length, 2), round(box.eps, 5)
    (51.78, 0.03863)
    >>> ShearBox.from_area_fraction(0.18, box_length=60.0).n
    825
    """

    n: int
    box_length: float
    area_fraction: float

    def __init__(
        self, n: int, box_length: float | None = None, area_fraction: float | None = None
    ) -> None:
        given: object = n
        if isinstance(given, bool) or not isinstance(given, int):
            if isinstance(given, float) and given.is_integer():
                n = int(given)
            else:
                raise TypeError(f"n must be an integer, got {given!r}")
        if n < 2:
            raise ValueError(f"n = {n} is outside the valid range [2, inf)")
        if (box_length is None) == (area_fraction is None):
            raise ValueError("give exactly one of box_length and area_fraction")
        disk_area = n * math.pi / 4.0
        if box_length is not None:
            lmin = math.sqrt(disk_area / MAX_PACKING_FRACTION)
            L = check_range("box_length", box_length, lmin, None, low_open=True)
            nu = disk_area / L**2
        else:
            nu = check_range(
                "area_fraction",
                area_fraction,
                0.0,
                MAX_PACKING_FRACTION,
                low_open=True,
                high_open=True,
            )
            L = math.sqrt(disk_area / nu)
        if L < 4.0:
            raise ValueError(
                f"box_length = {L!r} is outside the valid range [4, inf) "
                "(the Lees-Edwards cell list needs at least a few cells)"
            )
        object.__setattr__(self, "n", n)
        object.__setattr__(self, "box_length", L)
        object.__setattr__(self, "area_fraction", nu)

    @classmethod
    @fill_in_docstring
    def from_area_fraction(cls, area_fraction: float, box_length: float) -> ShearBox:
        r"""The box of side ``L`` that holds an area fraction closest to ``nu_0``.

        Parameters
        ----------
        area_fraction : float
            Wanted ``nu_0``; the box holds :math:`N = \operatorname{round}(\nu_0 L^2 4 / \pi)` disks
            (at least 2), so its own area fraction :math:`N \pi / (4 L^2)` differs from ``nu_0`` by
            the rounding.
        box_length : float
            {ARG_BOX_LENGTH}

        Returns
        -------
        ShearBox
            ``ShearBox(N, box_length=L)``.
        """
        nu = check_real("area_fraction", area_fraction)
        L = check_real("box_length", box_length)
        return cls(max(2, int(round(nu * L * L * 4.0 / math.pi))), box_length=L)

    @property
    def eps(self) -> float:
        r"""Dimensionless shear rate :math:`\epsilon = 2 d / L`."""
        return units.shear_rate(self.box_length)

    def check_state(self, positions, velocities):
        """Validate a particle state of this box; return it as float arrays.

        Parameters
        ----------
        positions, velocities : array_like, shape (n, 2)
            Positions in ``[0, L)`` (d) and velocities (U/2).

        Returns
        -------
        (ndarray, ndarray)

        Raises
        ------
        ValueError
            For a wrong shape, non-finite values or positions outside ``[0, L)``.
        """
        import numpy as np

        pos = np.asarray(positions, dtype=float)
        vel = np.asarray(velocities, dtype=float)
        if pos.shape != (self.n, 2) or vel.shape != (self.n, 2):
            raise ValueError(
                f"positions and velocities must have shape ({self.n}, 2), got {pos.shape} and "
                f"{vel.shape}"
            )
        if not (np.isfinite(pos).all() and np.isfinite(vel).all()):
            raise ValueError("positions and velocities must be finite")
        if pos.min() < 0.0 or pos.max() >= self.box_length:
            raise ValueError(f"positions must lie in [0, L) = [0, {self.box_length!r})")
        return pos, vel
