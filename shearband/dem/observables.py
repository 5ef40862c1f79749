"""Observables of a DEM run: time series recorded every ``observables_every`` steps.

An observable is a subclass of :class:`ObservableBase` with a unique class attribute
``name`` (defining the class registers it, the way py-pde registers its solvers); its
:meth:`~ObservableBase.compute` reads the state of a :class:`shearband.dem.Simulation` and
returns a scalar or an array of fixed shape (complex allowed), which the run loop appends to
the trajectory's ``/observables/NAME`` (:meth:`shearband.io.H5MDWriter.append_observable`).
Observables only read the state, so a run records the same trajectory bits with or without
them.  Their compiled parts live in :mod:`shearband.dem.kernels.observables`.

Registered here: ``temperature`` (:class:`Temperature`).  Planned: ``modes/...`` (Fourier
mode sums of the x-averaged densities), ``pressure_tensor``, ``dissipation``.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, ClassVar, Protocol

import numpy as np

from ..params import ContactLaw, ShearBox
from .kernels import ParticleArrays, streaming_temperature_of_state

__all__ = [
    "DEFAULT_OBSERVABLES_EVERY",
    "DEMState",
    "ObservableBase",
    "Temperature",
    "default_observables",
    "make_observables",
    "registered_observables",
]


class DEMState(Protocol):
    """What an observable may read of a simulation (a :class:`shearband.dem.Simulation`).

    The state in the kernels' particle order (``particle_arrays()``: positions in ``[0, L)``,
    half-step velocities, forces; :class:`~shearband.dem.kernels.integrator.ParticleArrays`),
    the full-step velocities (``velocities_now()``), ``box``, ``contact``, ``dt``,
    ``shear_velocity`` (``U/2``), ``step``, ``t`` (``2d/U``), ``offset`` (``d``).
    """

    box: ShearBox
    step: int

    @property
    def shear_velocity(self) -> float: ...

    @property
    def dt(self) -> float: ...

    @property
    def contact(self) -> ContactLaw: ...

    @property
    def t(self) -> float: ...

    @property
    def offset(self) -> float: ...

    def velocities_now(self) -> tuple[np.ndarray, np.ndarray]: ...

    def particle_arrays(self) -> ParticleArrays: ...


class ObservableBase:
    """Base class of the observables (registry by the class attribute :attr:`name`).

    Subclasses set :attr:`name` (a series name: letters, digits, ``_``, ``/`` between parts),
    :attr:`units` and :attr:`description`, and implement :meth:`compute`.
    """

    #: Name of the time series (and of the observable in ``--observables``).
    name: ClassVar[str] = ""
    #: Units of the recorded values (paper units).
    units: ClassVar[str] = ""
    #: One line on what is measured.
    description: ClassVar[str] = ""
    #: Recorded when a run names no observables (:func:`default_observables`); ``False`` for
    #: costly ones that a run must ask for by name.
    default: ClassVar[bool] = True

    _registry: ClassVar[dict[str, type[ObservableBase]]] = {}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if cls.name:
            if cls.name in ObservableBase._registry:
                raise TypeError(f"an observable named {cls.name!r} is already registered")
            ObservableBase._registry[cls.name] = cls

    def compute(self, sim: DEMState) -> float | np.ndarray:
        """The value of the observable for the current state of ``sim`` (read only)."""
        raise NotImplementedError


class Temperature(ObservableBase):
    """Granular temperature :math:`\\langle \\lvert V\\rvert ^2 \\rangle /2` per particle (units
    :math:`U^2/4`).

    .. math:: T = \\frac{1}{2N} \\sum_i |v_i - u(y_i) e_x|^2, \\qquad
              u(y) = \\frac{U}{L} \\left(y - \\frac{L}{2}\\right)

    with the full-step lab-frame velocities ``v_i`` and the linear streaming profile ``u`` (not the
    measured mean flow).  ``V_i`` is the same in every Lees-Edwards image (an image at :math:`y + L`
    moves at ``+U``, which is :math:`u(y + L) - u(y)`), so the positions folded into ``[0, L)`` give
    it directly.  The Eq. (cgtm) normalisation: the hydrodynamic ``theta`` of Table I is twice this.
    The same number as ``Simulation.diagnostics()["temperature"]``.
    """

    name = "temperature"
    units = "U^2/4"
    description = "<|V|^2>/2 per particle, V the velocity relative to the linear shear profile"

    def compute(self, sim: DEMState) -> float:
        r""":math:`\langle \lvert V\rvert ^2 \rangle /2` of the current state (units
        :math:`U^2/4`).
        """
        p, hdt, inv_m = sim.particle_arrays(), 0.5 * sim.dt, 1.0 / sim.contact.mass
        L = sim.box.box_length
        args = (p.x, p.y, p.vx, p.vy, p.fx, p.fy, hdt, inv_m, L, sim.shear_velocity)
        return float(streaming_temperature_of_state(*args))


def registered_observables() -> tuple[str, ...]:
    """Names of every registered observable."""
    return tuple(sorted(ObservableBase._registry))


#: The documented default interval of ``shearband dem --observables-every`` given without a
#: value (steps): recording the :func:`default_observables` there costs 2-4 % of a run
#: (``shearband bench dem --stress``: 2.4 % at N = 8192, 3.3 % at N = 2048, load 5.5).
DEFAULT_OBSERVABLES_EVERY = 200


def default_observables() -> tuple[str, ...]:
    """Names of the observables a run records when it names none (``default = True``).

    Every registered observable except the costly ones (``modes/layering``: 16 mode sums of
    four densities, about 0.5 ms per sample at ``N = 8192``, 30 steps' worth), which a run
    records only when asked by name (``--observables``, or ``shearband spectrum``).
    """
    return tuple(n for n in registered_observables() if ObservableBase._registry[n].default)


def make_observables(names: Iterable[str]) -> list[ObservableBase]:
    """Instances of the observables ``names``.

    Raises
    ------
    ValueError
        For an unknown name (naming the registered ones).
    """
    out: list[ObservableBase] = []
    for name in names:
        cls = ObservableBase._registry.get(name)
        if cls is None:
            raise ValueError(
                f"observables: unknown observable {name!r}; valid names are "
                f"{', '.join(registered_observables())}"
            )
        out.append(cls())
    return out


# ---------------------------------------------------------------------------------------
# stress: the pressure tensor (kinetic + contact) and the dashpots' dissipated power
# ---------------------------------------------------------------------------------------
class ContactState(DEMState, Protocol):
    """A :class:`DEMState` that also sums its stress (:meth:`shearband.dem.Engine.stress_sums`)."""

    def stress_sums(self) -> np.ndarray: ...


def stress_sums(sim: ContactState) -> np.ndarray:
    r"""``sim.stress_sums()``: kinetic :math:`\sum m V V` (3), contact :math:`\sum r f` (3, not
    divided by the area), the dissipated power and the contact count of the current state
    (:func:`shearband.dem.kernels.stress.pressure_sums`; evaluated once per step).
    """
    return sim.stress_sums()


def _tensor(xx: float, xy: float, yy: float, area: float) -> np.ndarray:
    return np.array([[xx, xy], [xy, yy]]) / area


class PressureTensor(ObservableBase):
    """Pressure tensor ``P`` (kinetic + contact), compressive positive (units :math:`m
    (U/2)^2/d^2`).

    .. math:: P = \\frac{1}{L^2} \\Big[ \\sum_i m V_i \\otimes V_i
              + \\sum_{i<j} r_{ij} \\otimes f_{ij} \\Big]

    ``V_i`` the velocity relative to the linear streaming profile (as :class:`Temperature`),
    ``r_ij`` the Lees-Edwards minimum-image branch vector, ``f_ij`` the spring-dashpot force on
    ``i`` from ``j`` at the snapshot's positions and full-step velocities
    (:mod:`shearband.dem.kernels.stress`).  The momentum flux: :math:`P_{xy} < 0` under the box's
    shear (:math:`du/dy > 0`), :math:`(P_{xx} + P_{yy})/2` the pressure; the sign of LAMMPS'
    ``compute pressure``.  Value shape ``(2, 2)``, symmetric.  Compare with the theory (whose
    momentum density is :math:`\\nu v`): :math:`P_{\\mathrm{theory}} = (\\pi/4) P`.
    """

    name = "pressure_tensor"
    units = "m (U/2)^2 / d^2"
    description = "pressure tensor (kinetic + contact), compressive positive, (2, 2)"

    def compute(self, sim: ContactState) -> np.ndarray:  # type: ignore[override]
        """``P`` of the current state, shape ``(2, 2)``."""
        s = stress_sums(sim)
        return _tensor(s[0] + s[3], s[1] + s[4], s[2] + s[5], sim.box.box_length**2)


class PressureTensorContact(ObservableBase):
    r"""The contact (virial) part of :class:`PressureTensor` alone (units :math:`m (U/2)^2/d^2`).

    :math:`(1/L^2) \sum_{i<j} r_{ij} (x) f_{ij}`; the kinetic part is ``pressure_tensor`` minus
    this.
    """

    name = "pressure_tensor_contact"
    units = "m (U/2)^2 / d^2"
    description = "contact part of the pressure tensor, (2, 2)"

    def compute(self, sim: ContactState) -> np.ndarray:  # type: ignore[override]
        """Contact part of ``P`` of the current state, shape ``(2, 2)``."""
        s = stress_sums(sim)
        return _tensor(s[3], s[4], s[5], sim.box.box_length**2)


class Dissipation(ObservableBase):
    r"""Power dissipated by the dashpots, :math:`\sum_{\mathrm{contacts}} \eta_n v_n^2` (whole box).

    Units :math:`m (U/2)^2 / (2d/U)` (energy per time).  In a steady sheared state it balances the
    shear work: :math:`\langle \Gamma \rangle = - \langle P_{xy} \rangle \epsilon' L^2` with
    :math:`\epsilon' = U_{le} / L` (= ``eps`` of the paper); per unit area and in the theory's
    units, :math:`\chi = (\pi/4) \Gamma / L^2`.
    """

    name = "dissipation"
    units = "m (U/2)^2 / (2d/U)"
    description = "power dissipated by the dashpots (whole box)"

    def compute(self, sim: ContactState) -> float:  # type: ignore[override]
        """``Gamma`` of the current state."""
        return float(stress_sums(sim)[6])


__all__ += ["ContactState", "Dissipation", "PressureTensor", "PressureTensorContact", "stress_sums"]


class LayeringModes(ObservableBase):
    """Fourier mode sums of the x-averaged densities, modes ``n = 1..16`` (``modes/layering``).

    Row :math:`n - 1` of the ``(16, 4)`` complex value holds, for :math:`k_n = 2 \\pi n / L`,

    .. math:: \\frac{1}{N} \\sum_j f_j\\, e^{-i k_n (y_j - L/2)}, \\qquad
              f_j \\in \\{1,\\; m V_{x,j},\\; m V_{y,j},\\; m |V_j|^2 / 2\\}

    (number, peculiar momenta, peculiar kinetic energy; ``V`` relative to the linear profile
    :math:`u(y) = (U/L)(y - L/2)`, the same in every Lees-Edwards image), from the full-step
    velocities.  Exact per-particle sums, no grid
    (:func:`shearband.dem.kernels.modes.layering_mode_sums_of_state`; about 0.2 ms at
    ``N = 8192``).  Read with :func:`shearband.modes.read_mode_series`.
    """

    name = "modes/layering"
    units = "1, m U/2, m U/2, m U^2/4 (per particle)"
    description = "layering-mode sums n = 1..16 of number, peculiar momenta and kinetic energy"
    #: Number of modes recorded.
    modes: ClassVar[int] = 16
    #: Costly (about 0.5 ms per sample at N = 8192): recorded only when named.
    default: ClassVar[bool] = False

    def compute(self, sim: DEMState) -> np.ndarray:
        """``(16, 4)`` complex mode sums of the current state."""
        from .kernels import layering_mode_sums_of_state

        p, m = sim.particle_arrays(), sim.contact.mass
        return layering_mode_sums_of_state(
            p.x, p.y, p.vx, p.vy, p.fx, p.fy, 0.5 * sim.dt, 1.0 / m, m, sim.box.box_length,
            sim.shear_velocity, self.modes,
        )  # fmt: skip


__all__ += ["LayeringModes"]
