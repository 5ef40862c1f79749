"""The TDGL's start amplitude :math:`A(\\xi, \\zeta)` from a DEM frame or density field.

The amplitude is the envelope of the carrier :math:`\\exp(i q_c \\zeta)` in the density,

.. math::

    \\frac{\\delta\\nu}{\\nu_0}(\\xi, \\zeta)
    = \\frac{2}{\\nu_0}\\,\\mathrm{Re}\\big[s\\,A(\\xi, \\zeta)\\,c_\\nu\\,
      e^{i \\pi m_b \\zeta}\\big],

with ``c_nu`` the density entry of the coefficient record's eigenvector (which carries the
factor :math:`\\epsilon^{1/2}` of the weakly nonlinear expansion), ``s`` the amplitude scaling
(``"physical"``: ``s = 1``; ``"literal"``: :math:`s = \\epsilon^{-1/2}`, Eqs. (tdgl_nu)-(tdgl_th) as
printed; :func:`shearband.compare.reconstruction.amplitude_scale`) and :math:`q_c = \\pi m_b` the
carrier rounded to a box mode (:func:`shearband.compare.amplitude.carrier_mode`).  A layer
:math:`\\nu = \\nu_0 (1 + a \\cos(\\pi m_b \\zeta + \\phi))` therefore starts the TDGL at

.. math::

    A = \\frac{a\\,\\nu_0\\,e^{i\\phi}}{2\\,s\\,c_\\nu},

dimensionless.  :func:`start_amplitude` demodulates: it takes the relative density modes ``c_m``
(:math:`m = 1\\ldots \\text{modes}`; exact sums over the particles of a frame, or the Fourier
coefficients of a coarse-grained ``nu`` field along ``zeta``, row by row in ``xi``) and sets the
envelope's mode :math:`m - m_b` to :math:`\\nu_0 c_m / (s c_\\nu)`
(:func:`shearband.compare.amplitude.modes_to_envelope`; the analytic-signal assumption). With a
Lees-Edwards operator (``coefficients.kelvin != "none"``) the TDGL runs in sheared coordinates and
the lab-frame envelope is mapped there at the frame's ``tau``
(:func:`~shearband.tdgl.frames.to_sheared_frame`).

Coordinates: :math:`(\\xi, \\zeta) = \\epsilon (x - L/2, y - L/2)` in :math:`[-1, 1)^2`, :math:`L =
2/\\epsilon`; the returned field's grid is :func:`~shearband.tdgl.grid.default_grid` with its axes
labelled ``xi``, ``zeta``.

Not a start amplitude: :func:`~shearband.tdgl.frames.to_slow_grid` of ``nu`` (or of
:math:`\\nu - \\nu_0`) only relabels the grid; its values stay an area fraction, which still
oscillates with the carrier and is off the amplitude by :math:`1/(2 \\lvert s c_\\nu\\rvert )`
(about 5 for the theory's records at L = 189, where :math:`c_\\nu = \\epsilon^{1/2} = 0.103`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..tdgl.grid import default_grid

if TYPE_CHECKING:
    import pde

    from ..tdgl.coefficients import TDGLCoefficients

__all__ = ["DEFAULT_MODES", "start_amplitude", "start_amplitude_from_modes"]

#: Density modes ``c_1..c_M`` demodulated by default (the carrier and its neighbours).
DEFAULT_MODES = 4


def _needs(coefficients: Any) -> None:
    from ..tdgl.coefficients import TDGLCoefficients  # deferred

    if not isinstance(coefficients, TDGLCoefficients):
        raise TypeError(f"coefficients must be TDGLCoefficients, got {type(coefficients).__name__}")
    missing = [k for k in ("eigenvector", "nu0", "q_c") if getattr(coefficients, k) is None]
    if missing:
        raise ValueError(
            f"the start amplitude needs the coefficients' {', '.join(missing)} (a theory "
            "record has them: shearband coeffs --json)"
        )


def _frame_modes(frame: Any, eps: float, n_xi: int, modes: int, xi_modes: int) -> np.ndarray:
    """Per-row density modes ``c_m(xi_k)`` (shape (n_xi, modes + 1)) of a frame's particles:
    exact sums ``(1/N) sum_j exp(-i pi (p xi_j + m zeta_j))`` for ``|p| <= xi_modes``,
    summed back onto the cell centres ``xi_k``.
    """
    pos = np.asarray(frame.positions, dtype=float)
    L = 2.0 / eps
    xi = eps * (pos[:, 0] - L / 2)
    zeta = eps * (pos[:, 1] - L / 2)
    m = np.arange(modes + 1)
    p = np.arange(-xi_modes, xi_modes + 1)
    ez = np.exp(-1j * np.pi * np.outer(zeta, m))  # (N, M + 1)
    ex = np.exp(-1j * np.pi * np.outer(xi, p))  # (N, P)
    c = ex.T @ ez / pos.shape[0]  # c_{p, m}
    xk = -1.0 + (2.0 * np.arange(n_xi) + 1.0) / n_xi
    rows: np.ndarray = np.exp(1j * np.pi * np.outer(xk, p)) @ c  # c_m(xi_k)
    return rows


def start_amplitude(
    source: Any,
    coefficients: TDGLCoefficients,
    *,
    shape: tuple[int, int] = (64, 64),
    tau: float | None = None,
    modes: int = DEFAULT_MODES,
    xi_modes: int | None = None,
    amplitude_scaling: str = "physical",
) -> pde.ScalarField:
    r"""The TDGL start amplitude :math:`A(\xi, \zeta)` of a DEM frame or coarse-grained density.

    Parameters
    ----------
    source : shearband.io.Frame or pde.ScalarField
        A trajectory frame (particle positions in :math:`[0, L)^2`, units ``d``) or the
        coarse-grained area fraction ``nu`` on the DEM grid :math:`[0, L]^2` (e.g. the ``nu``
        of :class:`shearband.coarse.CoarseGrainer`; dimensionless).  ``L`` must be
        :math:`2/\epsilon` of the coefficients.
    coefficients : TDGLCoefficients
        The coefficients the TDGL runs with; ``eps``, ``nu0``, ``q_c`` and ``eigenvector``
        are used (a theory record has them).
    shape : (int, int)
        TDGL grid :math:`(n_\xi, n_\zeta)` on :math:`[-1, 1)^2`.
    tau : float, optional
        Slow time :math:`\epsilon^2 t` of the source, where a Lees-Edwards operator maps the
        lab-frame envelope to sheared coordinates; default a frame's own ``tau``.  Needed
        for a field when ``coefficients.kelvin != "none"``.
    modes : int
        Highest density mode ``M`` demodulated (:math:`1 \le M`; modes beyond the grid's
        ``zeta`` resolution are dropped).
    xi_modes : int, optional
        Frames only: highest streamwise mode :math:`\lvert p\rvert` of the particle sums (0: the
        xi-uniform envelope of the x-averaged density, as the scene's ``initial = "dem"``);
        default all that ``n_xi`` resolves (:math:`n_\xi/2 - 1`).  A field keeps the streamwise
        structure it has, resampled to ``n_xi``.
    amplitude_scaling : {"physical", "literal"}
        ``s`` of the module docstring.

    Returns
    -------
    pde.ScalarField
        Complex, dimensionless, on ``default_grid(shape)`` (axes ``xi``, ``zeta``), in the
        frame the TDGL runs in (sheared coordinates at ``tau`` for a Lees-Edwards operator,
        lab coordinates for ``kelvin = "none"``); label ``"A"``.

    Raises
    ------
    ValueError, TypeError
        A box that is not :math:`2/\epsilon`, missing coefficient entries, bad sizes.
    """
    import pde  # deferred: keeps the import of this module light

    from ..io import Frame  # deferred: keeps the import of this module light
    from ..tdgl.frames import to_sheared_frame, to_slow_grid  # deferred
    from .amplitude import carrier_mode, density_scale, modes_to_envelope, profile_modes  # deferred

    _needs(coefficients)
    eps, nu0 = float(coefficients.eps), float(coefficients.nu0)  # type: ignore[arg-type]
    if not (isinstance(modes, (int, np.integer)) and modes >= 1):
        raise ValueError(f"modes = {modes!r} is outside the valid range [1, inf)")
    grid = default_grid(tuple(shape))
    if grid.num_axes != 2:
        raise ValueError(f"shape = {shape!r} must be (n_xi, n_zeta)")
    nxi, nz = grid.shape
    mb = carrier_mode(coefficients)
    scale = density_scale(coefficients, amplitude_scaling)
    zeta0 = float(grid.axes_coords[1][0])
    if isinstance(source, Frame):
        L = float(source.box_length)
        if not math.isclose(L * eps, 2.0, rel_tol=1e-6):
            raise ValueError(
                f"the frame's box L = {L:g} d is not 2/eps = {2 / eps:g} d of the coefficients"
            )
        top = nxi // 2 - 1 if nxi % 2 == 0 else nxi // 2
        p = top if xi_modes is None else int(xi_modes)
        if not 0 <= p <= top:
            raise ValueError(f"xi_modes = {xi_modes!r} is outside the valid range [0, {top}]")
        c = _frame_modes(source, eps, nxi, int(modes), p)
        if tau is None:
            tau = float(source.tau)
    elif isinstance(source, pde.ScalarField):
        if xi_modes is not None:
            raise ValueError("xi_modes applies to frames only (a field keeps its xi structure)")
        slow = to_slow_grid(source, eps, shape=(nxi, nz))
        rho = np.asarray(slow.data, dtype=float) / nu0
        c = profile_modes(slow.grid.axes_coords[1], rho, int(modes))
    else:
        raise TypeError(
            f"source must be a shearband.io.Frame or a pde.ScalarField of nu on the DEM "
            f"grid, got {type(source).__name__}"
        )
    env = modes_to_envelope(c, carrier_mode=mb, scale=scale, n=nz, zeta0=zeta0)
    state = pde.ScalarField(grid, np.asarray(env, dtype=complex), dtype=complex, label="A")
    if coefficients.kelvin != "none":
        if tau is None or not math.isfinite(tau):
            raise ValueError(
                f"tau = {tau!r}: a Lees-Edwards operator (kelvin = {coefficients.kelvin!r}) "
                "runs in sheared coordinates, which need the source's slow time tau"
            )
        state = to_sheared_frame(state, float(tau), eps)
        state.label = "A"
    return state


def start_amplitude_from_modes(
    modes: np.ndarray,
    coefficients: TDGLCoefficients,
    *,
    shape: tuple[int, int] = (64, 64),
    amplitude_scaling: str = "physical",
) -> pde.ScalarField:
    r"""The xi-uniform TDGL start amplitude of x-averaged relative density modes.

    The envelope's mode :math:`m - m_b` is :math:`\nu_0 c_m / (s c_\nu)` (module docstring; the
    modes are already relative, so ``nu_0`` drops out), the same on every ``xi`` row: the
    start of the scene's ``tdgl.initial = "dem"``, demodulated from the density modes of the
    DEM's first snapshot group (:class:`shearband.compare.history.BandHistory`).

    Parameters
    ----------
    modes : array_like
        Complex relative density modes ``c_0..c_M`` (dimensionless; ``c_0 = 1``).
    coefficients : TDGLCoefficients
        The coefficients the TDGL runs with (``q_c`` and ``eigenvector`` are used).
    shape : (int, int)
        TDGL grid :math:`(n_\xi, n_\zeta)` on :math:`[-1, 1)^2`.
    amplitude_scaling : {"physical", "literal"}
        ``s`` of the module docstring.

    Returns
    -------
    pde.ScalarField
        Complex, dimensionless, on ``default_grid(shape)``; label ``"A"``.
    """
    import pde  # deferred: keeps the import of this module light

    from .amplitude import carrier_mode, density_scale, modes_to_envelope  # deferred: as above

    _needs(coefficients)
    grid = default_grid(tuple(shape))
    if grid.num_axes != 2:
        raise ValueError(f"shape = {shape!r} must be (n_xi, n_zeta)")
    nxi, nz = grid.shape
    env = modes_to_envelope(
        np.asarray(modes),
        carrier_mode=carrier_mode(coefficients),
        scale=density_scale(coefficients, amplitude_scaling),
        n=nz,
        zeta0=float(grid.axes_coords[1][0]),
    )
    data = np.broadcast_to(env[None, :], (nxi, nz)).astype(complex)
    return pde.ScalarField(grid, data, dtype=complex, label="A")
