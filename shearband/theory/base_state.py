r"""The uniform simple-shear state of the Jenkins-Richman equations.

:math:`\nu = \nu_0`, :math:`u = \varepsilon y` (in the DEM box
:math:`\varepsilon (y - L/2)`: a Galilean shift), :math:`w = 0` and a uniform
:math:`\theta_0` fixed by the balance of viscous heating and collisional dissipation in
Eq. (hy4):

.. math::

    \eta \theta^{1/2} \varepsilon^2 / 2 = C \nu^2 g \theta^{3/2}
    \quad\Rightarrow\quad
    \theta_0 = \varepsilon^2 T_0, \qquad T_0 = \frac{\eta(\nu_0)}{2 C \nu_0^2 g(\nu_0)},

with :math:`C = (1 - e^2)/\sqrt{2 \pi}` (Eq. (chi) as printed) or twice that
(``dissipation="enskog"``), or the DEM's measured :math:`\eta(\nu)` and :math:`C(\nu)`
(``closure_model=MeasuredClosures.from_rheology(path)``, ``dissipation="measured"``).  The
heating is
:math:`-P : \nabla v = \eta \theta^{1/2} e_{xy} \, du/dy = \eta \theta^{1/2} \varepsilon^2/2`
because :math:`e_{xy} = \varepsilon/2`.  :math:`\theta_0/\varepsilon^2` is independent of
:math:`\varepsilon` exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..params import check_range
from .closures import NU_MAX, Closures, nu2g


def check_nu0(nu0: float) -> float:
    r"""Validate a mean area fraction: :math:`0 < \nu_0 < 0.7` (Eq. (radial))."""
    return check_range("nu0", nu0, 0.0, NU_MAX, low_open=True, high_open=True)


def check_eps(eps: float) -> float:
    r"""Validate the dimensionless shear rate: :math:`\varepsilon > 0`."""
    return check_range("eps", eps, 0.0, None, low_open=True)


@dataclass(frozen=True)
class BaseState:
    r"""Uniform shear state :math:`\phi_0 = (\nu_0, \varepsilon y, 0, \theta_0)` (paper units).

    Parameters
    ----------
    nu0 : float
        Mean area fraction in (0, 0.7).
    restitution : float
        Restitution coefficient :math:`e` in (0, 1).
    eps : float
        Shear rate :math:`\varepsilon = 2d/L` (> 0).
    dissipation : {"paper", "enskog", "measured"}
        Dissipation model of :class:`~shearband.theory.closures.Closures` ("measured" only
        with a ``closure_model`` that says so).
    closure_model : Closures, optional
        The constitutive functions (e.g. :meth:`MeasuredClosures.from_rheology`); default Table I
        for ``restitution`` and ``dissipation``.  Its restitution and dissipation label must
        match the two parameters; measured closures refuse a ``nu0`` outside their data.

    Examples
    --------
    The paper's dilute setup, :math:`\nu_0 = 0.18` in a box of :math:`L = 189\,d`:

    >>> from shearband.params import ContactLaw
    >>> from shearband.theory import BaseState
    >>> base = BaseState(0.18, ContactLaw().restitution, eps=2 / 189)
    >>> round(base.T0, 2), base.box_length
    (54.91, 189.0)
    >>> abs(base.energy_residual()) < 1e-12  # heating balances the collisional cooling
    True
    """

    nu0: float
    restitution: float
    eps: float
    dissipation: str = "paper"
    closure_model: Closures | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "nu0", check_nu0(self.nu0))
        object.__setattr__(self, "eps", check_eps(self.eps))
        model = self.closure_model
        if model is None:
            # validates restitution and dissipation
            object.__setattr__(
                self, "restitution", Closures(self.restitution, self.dissipation).restitution
            )
            return
        if not isinstance(model, Closures):
            raise TypeError(f"closure_model must be a Closures, got {model!r}")
        e = check_range("restitution", self.restitution, 0.0, 1.0, low_open=True, high_open=True)
        if abs(e - model.restitution) > 1e-9:
            raise ValueError(
                f"restitution = {e!r} differs from that of the closures ({model.restitution!r})"
            )
        if self.dissipation != model.dissipation:
            raise ValueError(
                f"dissipation = {self.dissipation!r} differs from that of the closures "
                f"({model.dissipation!r})"
            )
        object.__setattr__(self, "restitution", model.restitution)
        model.check_nu0(self.nu0)

    @property
    def closures(self) -> Closures:
        """The constitutive functions: ``closure_model`` if given, else Table I for ``e``."""
        if self.closure_model is not None:
            return self.closure_model
        return Closures(self.restitution, self.dissipation)

    @property
    def T0(self) -> float:
        r"""Reduced temperature :math:`T_0 = \theta_0 / \varepsilon^2 = \eta / (2 C \nu_0^2 g)`."""
        c = self.closures
        C = c.cooling_coefficient(self.nu0)
        return float(c.shear_viscosity(self.nu0) / (2.0 * C * nu2g(self.nu0)))

    @property
    def theta0(self) -> float:
        r"""Base temperature :math:`\theta_0 = \varepsilon^2 T_0`.

        In :math:`U^2/4`; the convention :math:`\theta = \langle |V|^2 \rangle`.
        """
        return self.eps**2 * self.T0

    @property
    def theta0_cg(self) -> float:
        r"""The same temperature in the convention of Eq. (cgtm).

        That is :math:`\langle |V|^2 \rangle / 2 = \theta_0/2`, in :math:`U^2/4`.
        """
        return 0.5 * self.theta0

    @property
    def box_length(self) -> float:
        r""":math:`L = 2/\varepsilon` in :math:`d`."""
        return 2.0 / self.eps

    def energy_residual(self) -> float:
        r"""Relative residual of the energy balance, :math:`(H - \chi) / H` (:math:`H` heating)."""
        c = self.closures
        th = self.theta0
        heating = c.shear_viscosity(self.nu0) * th**0.5 * self.eps**2 / 2.0
        chi = c.dissipation_rate(self.nu0, th)
        return float((heating - chi) / heating)
