r"""The 1D layering hydrodynamic equations as a py-pde PDE.

:class:`LayeringHydro1D` evolves the fields :math:`\nu`, :math:`u - \zeta` (the deviation
:math:`u_d` from the base shear; periodic), :math:`w` and :math:`\theta` on a periodic grid
:math:`\zeta \in [-1, 1)` (:math:`\zeta = \varepsilon (y - L/2)`) in the slow time
:math:`\tau = \varepsilon^2 t`.  The fields are the raw ones (:math:`u`, :math:`w` in
:math:`U/2`, :math:`\theta = \langle |V|^2 \rangle` in :math:`U^2/4`), so a state compares
directly with x-averaged coarse-grained DEM profiles (after
:math:`\theta_\text{cg} = \theta/2`, see docs/findings.md).

Implementation choice: the right-hand side is the NumPy function
:func:`~shearband.theory.equations1d.layering_rate` (``evolution_rate``), not a numba
kernel from ``make_evolution_rate``: it uses FFT (spectral) derivatives, which numba
cannot compile, and it is shared with the complex-valued amplitude expansion.  At
the grid sizes used here (32-128 points) one evaluation takes about 0.1-0.3 ms, far less
than the 15-30 s a numba compilation would cost per run.  The equations are stiff
(temperature relaxes at a rate of order :math:`1/\varepsilon` in :math:`\tau`): use
``solver="scipy"`` with an implicit method; :func:`run_layering` does that efficiently.

Additive noise (for validating the spectrum estimators of :mod:`shearband.modes` on a system
whose eigenvalues are known): ``LayeringHydro1D(base, noise=var)`` adds Gaussian white noise
of variance ``var`` per unit :math:`\tau` and unit :math:`\zeta` to the :math:`u`, :math:`w`
and :math:`\theta` equations (:math:`\nu` is left noise-free, so mass is conserved), with its
spatial mean removed (no random walk of the mean momentum: a mean :math:`w` would advect the
layers) and so is its Nyquist component.  py-pde's Euler-Maruyama solver takes it
(``eq.solve(state, t_range, dt, solver="euler")``), but its first-order drift shifts the
acoustic rates by about :math:`|\lambda|^2 \Delta t / 2`; :func:`run_noisy_layering` instead
kicks the state with the same noise once per output interval :math:`h` and integrates the
deterministic equations exactly in between (fixed-step classical Runge-Kutta on many
realisations at once), so that in the linear regime the samples are exactly
:math:`x_{k+1} = e^{M h} (x_k + \xi_k)`: their time correlations decay with the PDE's own
eigenvalues.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from pde import CartesianGrid, FieldCollection, ScalarField
from pde.pdes.base import SDEBase

from .base_state import BaseState
from .equations1d import SpectralDerivative, layering_rate

logger = logging.getLogger(__name__)

LABELS: tuple[str, ...] = ("nu", "u", "w", "theta")


def zeta_grid(n: int) -> CartesianGrid:
    r"""Periodic grid :math:`\zeta \in [-1, 1)` with ``n`` cells."""
    if n < 8:
        raise ValueError(f"n = {n} is outside the valid range [8, inf)")
    return CartesianGrid([(-1.0, 1.0)], [n], periodic=True)


class LayeringHydro1D(SDEBase):
    r"""Eqs. (hy1)-(hy4) for ``x``-independent (layering) flow on a periodic ``zeta`` grid.

    The mathematical definition is, for :math:`\nu(y, t)`, the deviation
    :math:`u_d = u - \epsilon y` from the base shear, :math:`w(y, t)` and :math:`\theta(y, t)`
    (velocities in :math:`U/2`, :math:`\theta = \langle |V|^2 \rangle` in :math:`U^2/4`,
    time :math:`2d/U`),

    .. math::
        \partial_t \nu &= -\partial_y (\nu w), \\
        \partial_t u_d &= -w\, \partial_y u - \nu^{-1} \partial_y P_{xy}, \\
        \partial_t w &= -w\, \partial_y w - \nu^{-1} \partial_y P_{yy}, \\
        \partial_t \theta &= -w\, \partial_y \theta
            + \frac{2}{\nu} \left( -P_{xy}\, \partial_y u - P_{yy}\, \partial_y w
            - \partial_y q_y - \chi \right),

    with :math:`\partial_y u = \epsilon + \partial_y u_d` and the closures of Eqs.
    (stress), (heat), (chi) and Table I:

    .. math::
        P_{xy} = -\tfrac12 \eta(\nu) \theta^{1/2} \partial_y u, \qquad
        P_{yy} = p(\nu)\, \theta - \left(\xi(\nu) + \tfrac12 \eta(\nu)\right)
            \theta^{1/2} \partial_y w,

    .. math::
        q_y = -\kappa(\nu)\, \theta^{1/2} \partial_y \theta
            - \lambda(\nu)\, \theta^{3/2} \partial_y \nu, \qquad
        \chi = C \nu^2 g(\nu)\, \theta^{3/2} - C' \nu^2 g(\nu)\, \theta\, \partial_y w .

    The PDE evolves them in the slow time, :math:`\partial_\tau = \epsilon^{-2} \partial_t`,
    on :math:`\zeta = \epsilon (y - L/2) \in [-1, 1)`; ``noise`` adds white noise to the
    :math:`u_d, w, \theta` equations.

    Parameters
    ----------
    base : BaseState
        Uniform shear state (gives ``e``, ``eps``, the dissipation model).
    noise : float or sequence of 3 floats
        Variance (per unit ``tau`` and unit ``zeta``) of additive white noise in the ``u``,
        ``w``, ``theta`` equations, mean-free (module docstring); 0 (default): deterministic.
    rng : numpy.random.Generator, optional
        Generator of the noise.

    Notes
    -----
    State: a FieldCollection of ScalarFields labelled ``nu``, ``u`` (holding
    :math:`u - \zeta`), ``w``, ``theta``.  Rates are :math:`d/d\tau = \epsilon^{-2} d/dt`; the
    derivative :math:`d/dy = \epsilon d/d\zeta` is spectral on the uniform periodic grid.

    Examples
    --------
    The uniform shear state is a stationary solution of the equations:

    >>> import numpy as np
    >>> from shearband.params import ContactLaw
    >>> from shearband.theory import BaseState
    >>> from shearband.theory.hydro1d import LayeringHydro1D, zeta_grid
    >>> eq = LayeringHydro1D(BaseState(0.30, ContactLaw().restitution, eps=2 / 51.8))
    >>> state = eq.base_state(zeta_grid(32))
    >>> state.labels
    ['nu', 'u', 'w', 'theta']
    >>> float(np.abs(eq.evolution_rate(state).data).max())
    0.0
    """

    explicit_time_dependence = False
    complex_valued = False

    def __init__(
        self, base: BaseState, noise: float | Sequence[float] = 0.0, rng: Any = None
    ) -> None:
        var = np.broadcast_to(np.asarray(noise, dtype=float), (3,)).copy()
        if not np.all(np.isfinite(var)) or np.any(var < 0):
            raise ValueError(f"noise = {noise!r} is outside the valid range [0, inf)")
        super().__init__(rng=rng)
        self.base = base
        self.noise_variance = var
        # the noise enters through make_noise_realization (mean-free), not a variance
        self.use_noise_variance = False
        self.use_noise_realization = bool(np.any(var > 0))
        self._ddy: SpectralDerivative | None = None

    def noise_kick(self, shape: tuple[int, ...], interval: float) -> np.ndarray:
        r"""Mean-free noise integrated over ``interval``, shape ``(4, ..., n)``.

        Per cell of width :math:`2/n` the variance is :math:`\text{var} \cdot \Delta\tau / (2/n)`;
        :math:`\nu` gets none; the mean and (for even :math:`n`) the Nyquist component are removed:
        the spectral derivative of the Nyquist mode is zero, so :math:`u` and :math:`w` there would
        random-walk.

        Parameters
        ----------
        shape : tuple of int
            Shape of the state data, ``(4, ..., n)``.
        interval : float
            Integration interval, in :math:`\tau`.

        Returns
        -------
        numpy.ndarray
            The noise increment of every field (zero in :math:`\nu`), of shape ``shape``.
        """
        n = shape[-1]
        scale = np.sqrt(self.noise_variance * interval * n / 2.0)
        out = np.zeros(shape)
        g = self.rng.standard_normal((3, *shape[1:]))
        g -= g.mean(axis=-1, keepdims=True)
        if n % 2 == 0:  # the Nyquist mode has no derivative: noise there would random-walk
            alt = (-1.0) ** np.arange(n)
            g -= (g * alt).mean(axis=-1, keepdims=True) * alt
        out[1:] = g * scale.reshape((3,) + (1,) * (len(shape) - 1))
        return out

    def make_noise_realization(self, state: FieldCollection, backend: Any = None) -> Any:
        r"""py-pde's noise hook: a mean-free realization per unit :math:`\sqrt{\tau}`.

        Parameters
        ----------
        state : pde.FieldCollection
            A state of the shape the noise is made for.
        backend : object, optional
            py-pde's backend argument (not used: the noise is drawn with NumPy).

        Returns
        -------
        callable
            ``realization(state_data, t)`` giving one noise realization per unit
            :math:`\sqrt{\tau}`.
        """
        shape = state.data.shape

        def realization(state_data: np.ndarray, t: float) -> np.ndarray:
            return self.noise_kick(shape, 1.0)

        return realization

    def _derivative(self, n: int) -> SpectralDerivative:
        if self._ddy is None or self._ddy.n != n:
            self._ddy = SpectralDerivative(n, self.base.box_length)
        return self._ddy

    # py-pde types the state as its generic field type; this PDE needs a FieldCollection
    def evolution_rate(self, state: FieldCollection, t: float = 0) -> FieldCollection:  # type: ignore[override]
        r""":math:`\partial_\tau (\nu, u_d, w, \theta)` (see :func:`~.equations1d.layering_rate`).

        Parameters
        ----------
        state : pde.FieldCollection
            Fields ``nu``, ``u`` (holding :math:`u - \zeta`), ``w``, ``theta`` on the
            :math:`\zeta` grid.
        t : float
            Slow time :math:`\tau` (the equations do not depend on it).

        Returns
        -------
        pde.FieldCollection
            :math:`\partial_\tau (\nu, u_d, w, \theta)`, per unit :math:`\tau`.
        """
        data = state.data
        ddy = self._derivative(data.shape[-1])
        rate = layering_rate(data, self.base.closures, self.base.eps, ddy) / self.base.eps**2
        out = state.copy()
        out.data[:] = rate
        return out

    def base_state(self, grid: CartesianGrid) -> FieldCollection:
        r"""The uniform shear state :math:`(\nu_0, 0, 0, \theta_0)` on ``grid``."""
        vals = (self.base.nu0, 0.0, 0.0, self.base.theta0)
        return FieldCollection(
            [ScalarField(grid, v, label=lab) for v, lab in zip(vals, LABELS, strict=True)]
        )

    def mode_state(self, grid: CartesianGrid, phi: np.ndarray, n: int, amplitude: float):
        r"""Base state plus :math:`a \phi e^{i \pi n \zeta} + \text{c.c.}` (raw-field eigenvector).

        Parameters
        ----------
        grid : pde.CartesianGrid
            The periodic :math:`\zeta` grid (:func:`zeta_grid`).
        phi : numpy.ndarray
            Eigenvector of the raw fields :math:`(\delta\nu, \delta u, \delta w, \delta\theta)`
            (velocities in :math:`U/2`, :math:`\theta` in :math:`U^2/4`).
        n : int
            Mode number (scaled wavenumber :math:`q = \pi n`).
        amplitude : float
            Amplitude :math:`a` (of :math:`\delta\nu`, dimensionless).

        Returns
        -------
        pde.FieldCollection
            The perturbed state.
        """
        zeta = grid.axes_coords[0]
        wave = np.exp(1j * math.pi * n * zeta)
        state = self.base_state(grid)
        for i in range(4):
            state.data[i] += 2.0 * np.real(amplitude * phi[i] * wave)
        return state


def seeded_band_state(
    eq: LayeringHydro1D,
    grid: CartesianGrid,
    amplitude: float,
    mode: int,
    theta: float | None = None,
) -> FieldCollection:
    r"""The DEM's seeded layer on the base state: :math:`\nu = \nu_0 [1 + a \cos(\pi m \zeta)]`.

    The same density profile as the DEM's ``initial = "seeded"`` start
    (:mod:`shearband.dem.initial`), with :math:`u_d = w = 0` and a uniform temperature
    (default the base-state :math:`\theta_0` of ``eq``'s closures).

    Parameters
    ----------
    eq : LayeringHydro1D
        The equation (its base state gives :math:`\nu_0` and :math:`\theta_0`).
    grid : pde.CartesianGrid
        The periodic :math:`\zeta` grid (:func:`zeta_grid`).
    amplitude : float
        Relative amplitude :math:`a` of the layer, in ``[0, 1)``.
    mode : int
        Mode number :math:`m \ge 1` (wavelength :math:`L/m`).
    theta : float, optional
        The uniform start temperature :math:`\langle |V|^2 \rangle` in :math:`U^2/4`
        (> 0; default :math:`\theta_0`).

    Returns
    -------
    pde.FieldCollection
        The start state.
    """
    if not 0.0 <= amplitude < 1.0:
        raise ValueError(f"amplitude = {amplitude!r} is outside the valid range [0, 1)")
    if mode < 1:
        raise ValueError(f"mode = {mode!r} is outside the valid range [1, inf)")
    state = eq.base_state(grid)
    zeta = grid.axes_coords[0]
    state.data[0] = eq.base.nu0 * (1.0 + amplitude * np.cos(math.pi * mode * zeta))
    if theta is not None:
        if not theta > 0.0:
            raise ValueError(f"theta = {theta!r} is outside the valid range (0, inf)")
        state.data[3] = theta
    return state


def mode_amplitude(state: FieldCollection, n: int, component: int = 0) -> complex:
    r"""Complex amplitude :math:`a` of :math:`a e^{i \pi n \zeta} + \text{c.c.}` in one field.

    Parameters
    ----------
    state : pde.FieldCollection
        A state on the periodic :math:`\zeta` grid.
    n : int
        Mode number (scaled wavenumber :math:`q = \pi n`).
    component : int
        Index of the field (0: :math:`\nu`, 1: :math:`u`, 2: :math:`w`, 3: :math:`\theta`).

    Returns
    -------
    complex
        :math:`a`, in the unit of the field.
    """
    grid = state.grid
    zeta = grid.axes_coords[0]
    return complex(np.mean(state.data[component] * np.exp(-1j * math.pi * n * zeta)))


def run_layering(
    base: BaseState,
    state: FieldCollection,
    tau_end: float,
    n_out: int = 50,
    method: str = "BDF",
    rtol: float = 1e-8,
    atol: float = 1e-12,
    times: Sequence[float] | np.ndarray | None = None,
) -> tuple[np.ndarray, list[FieldCollection]]:
    r"""Integrate the layering equations from ``state`` to ``tau_end``.

    Uses :func:`scipy.integrate.solve_ivp` (implicit ``BDF`` by default) on
    :meth:`LayeringHydro1D.evolution_rate`'s kernel with ``vectorized=True``, so that
    the finite-difference Jacobian costs one batched evaluation; py-pde's own
    ``ScipySolver`` cannot pass that option through (it reshapes the state), and
    without it the stiff runs are several times slower.  ``LayeringHydro1D`` can of
    course also be run with any py-pde solver (``eq.solve(state, ...)``).

    Parameters
    ----------
    base : BaseState
        Uniform shear state.
    state : pde.FieldCollection
        Initial state (:class:`LayeringHydro1D`'s fields).
    tau_end : float
        End time, in :math:`\tau`.
    n_out : int
        Number of output intervals.
    method : str
        :func:`scipy.integrate.solve_ivp` method.
    rtol, atol : float
        Relative and absolute tolerances of the integrator.
    times : sequence of float, optional
        The output times in :math:`\tau` (increasing, from 0 to ``tau_end``) instead of the
        ``n_out + 1`` evenly spaced ones.

    Returns
    -------
    (times, states)
        The output times in :math:`\tau` and copies of the state at those times.
    """
    from scipy.integrate import solve_ivp  # deferred: scipy is heavy, loaded on first use

    n = state.data.shape[-1]
    ddy = SpectralDerivative(n, base.box_length)
    clo, eps = base.closures, base.eps

    def rhs(t, y):
        batch = y.ndim == 2
        f = y.reshape(4, n, -1) if batch else y.reshape(4, n)
        if batch:
            f = np.moveaxis(f, -1, 1)  # (4, k, n)
        r = layering_rate(f, clo, eps, ddy) / eps**2
        if batch:
            return np.moveaxis(r, 1, -1).reshape(4 * n, -1)
        return r.ravel()

    t_eval = np.linspace(0.0, tau_end, n_out + 1) if times is None else np.asarray(times, float)
    sol = solve_ivp(
        rhs,
        (0.0, tau_end),
        state.data.ravel(),
        method=method,
        rtol=rtol,
        atol=atol,
        t_eval=t_eval,
        vectorized=True,
    )
    if not sol.success:
        raise RuntimeError(f"layering integration failed: {sol.message}")
    states = []
    for i in range(sol.t.size):
        st = state.copy()
        st.data[:] = sol.y[:, i].reshape(4, n)
        states.append(st)
    return sol.t, states


def run_noisy_layering(
    eq: LayeringHydro1D,
    state: FieldCollection,
    tau_end: float,
    interval: float,
    *,
    realisations: int = 1,
    dt: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    r"""Noisy layering dynamics sampled every ``interval`` (module docstring).

    Parameters
    ----------
    eq : LayeringHydro1D
        The equation with its ``noise`` (and ``rng``).
    state : FieldCollection
        Start of every realisation (e.g. :meth:`LayeringHydro1D.base_state`).
    tau_end, interval : float
        Duration and output (kick) interval in :math:`\tau`.
    realisations : int
        Independent realisations integrated together.
    dt : float, optional
        Runge-Kutta substep (default: ``interval`` divided into steps no longer than
        :math:`1.5 / |\lambda_\text{max}|` of the grid's fastest linear mode).

    Returns
    -------
    (times, data)
        ``times`` (K,) in :math:`\tau`; ``data`` (realisations, K, 4, n) the fields
        :math:`\nu, u - \zeta, w, \theta` after each kick and interval.
    """
    from .linear import layering_spectrum  # deferred: loads scipy

    base = eq.base
    n = state.data.shape[-1]
    ddy = SpectralDerivative(n, base.box_length)
    clo, eps = base.closures, base.eps
    if dt is None:
        q = math.pi * np.arange(1, n // 2 + 1)
        lam = float(np.max(np.abs(layering_spectrum(base, q)))) + 1e-300
        dt = 1.5 / lam
    sub = max(1, int(math.ceil(interval / dt)))
    h = interval / sub
    steps = int(round(tau_end / interval))
    x = np.repeat(state.data[:, None, :], realisations, axis=1)  # (4, R, n)

    def rhs(f: np.ndarray) -> np.ndarray:
        return layering_rate(f, clo, eps, ddy) / eps**2

    out = np.empty((realisations, steps + 1, 4, n))
    out[:, 0] = np.moveaxis(x, 1, 0)
    for k in range(steps):
        if eq.use_noise_realization:
            x = x + eq.noise_kick(x.shape, interval)
        for _ in range(sub):
            k1 = rhs(x)
            k2 = rhs(x + 0.5 * h * k1)
            k3 = rhs(x + 0.5 * h * k2)
            k4 = rhs(x + h * k3)
            x = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        if not np.all(np.isfinite(x)):
            raise RuntimeError(
                f"noisy layering integration became non-finite at tau = {k * interval:g}"
            )
        out[:, k + 1] = np.moveaxis(x, 1, 0)
    return interval * np.arange(steps + 1), out
