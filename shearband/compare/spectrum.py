r"""The measured layering spectrum against the theory's branches, both dissipation options.

The measurement (:mod:`shearband.modes`) is theory-free; this module brings the theory
(:mod:`shearband.theory`) beside it:

* :func:`theory_branches` — the four eigenvalues of the layering matrix ``M(0, k_n)`` of mode
  ``n`` (:math:`k_n = 2 \pi n / L`), named by the same structural rule as the measured ones
  (:func:`shearband.modes.branches.name_branches`), in :math:`1/(2d/U)` (the theory's ``sigma``
  times :math:`\epsilon^2`);
* :func:`spectrum_records` — the JSON records of ``shearband spectrum`` / ``shearband
  modes``: one per (mode, branch, method), keys ``mode``, ``k`` (1/d), ``method``,
  ``branch``, ``rate_re``, ``rate_re_err``, ``rate_im``, ``rate_im_err`` (:math:`1/(2d/U)`;
  ``rate_re < 0`` decay, ``rate_im >= 0``), ``theory_paper_re``, ``theory_paper_im``,
  ``theory_enskog_re``, ``theory_enskog_im`` (the theory branch of the same name),
  ``area_fraction``, ``box_length``, ``restitution``, and ``flags``;
* :func:`dispersion_table` — the same as a Markdown table with relative differences;
* :func:`dispersion_plot` — the same as a figure, beside the theory's curves;
* :func:`eigenvector_profile` — the density, velocity and temperature profiles of a theory
  eigenvector as a :class:`shearband.dem.initial.LayerProfile` (a seeded DEM start);
* :func:`finite_box_onset` — the area fraction at which the theory's mode ``n`` becomes
  unstable in a box of side ``L``;
* :func:`amplitude_prediction` — the slow decay rate the cubic/quintic amplitude equation
  predicts for a decaying layer of given amplitude (the nonlinear test).

Conventions: the theory's ``theta`` is :math:`\langle \lvert V\rvert ^2 \rangle`, the DEM's
temperature :math:`\langle \lvert V\rvert ^2 \rangle /2`; the DEM box's area fraction is :math:`N
\pi / (4 L^2)`.  No coefficient is fitted to the DEM here.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..docstrings import fill_in_docstring
from ..modes.branches import name_branches
from ..modes.fluctuation import BranchEstimate
from ..plots.spectrum import dispersion_figure
from .stability_map import DISSIPATIONS, _base, _first_sign_change

__all__ = [
    "DISSIPATIONS",
    "amplitude_prediction",
    "dispersion_table",
    "eigenvector_profile",
    "finite_box_onset",
    "slowest_rate",
    "spectrum_records",
    "theory_branches",
    "theory_curves",
]


@fill_in_docstring
def theory_branches(
    area_fraction: float, restitution: float, box_length: float, mode: int, dissipation: str
) -> dict[str, complex]:
    r"""Named eigenvalues of the layering matrix of mode ``n`` (:math:`1/(2d/U)`).

    ``layering_spectrum(BaseState(nu0, e, 2/L, dissipation), pi n)`` times
    :math:`\epsilon^2` (per :math:`\tau` to per :math:`2d/U`), named by
    :func:`shearband.modes.branches.name_branches` (pairs by their :math:`\mathrm{Im} \ge 0`
    member).

    Parameters
    ----------
    area_fraction : float
        {ARG_AREA_FRACTION}
    restitution : float
        {ARG_RESTITUTION}
    box_length : float
        Box side :math:`L`, in :math:`d` (:math:`\epsilon = 2/L`).
    mode : int
        Layering mode :math:`n` (wavenumber :math:`\pi n` in :math:`\zeta`, :math:`2\pi n/L`
        in :math:`1/d`).
    dissipation : str
        The dissipation option of the theory (``"paper"`` or ``"enskog"``).

    Returns
    -------
    dict of str to complex
        Branch name to eigenvalue, in :math:`1/(2d/U)`.
    """
    from ..theory import layering_spectrum  # deferred: loads scipy

    base = _base(area_fraction, restitution, box_length, dissipation)
    ev = layering_spectrum(base, math.pi * mode) * base.eps**2
    return name_branches(ev)


@fill_in_docstring
def theory_curves(
    area_fraction: float,
    restitution: float,
    box_length: float,
    k_max: float,
    points: int = 200,
) -> dict[str, dict[str, tuple[np.ndarray, np.ndarray]]]:
    """Branches of the layering spectrum on a grid of ``k`` in ``(0, k_max]`` (1/d).

    Parameters
    ----------
    area_fraction : float
        {ARG_AREA_FRACTION}
    restitution : float
        {ARG_RESTITUTION}
    box_length : float
        {ARG_BOX_LENGTH}
    k_max : float
        Largest wavenumber, in :math:`1/d`.
    points : int
        Number of wavenumbers.

    Returns
    -------
    dict
        ``{option: {branch: (k, rates)}}``: ``k`` in :math:`1/d`, complex rates in
        :math:`1/(2d/U)` (NaN where the structure at that ``k`` lacks the branch), for both
        dissipation options.
    """
    from ..theory import layering_spectrum  # deferred: loads scipy

    k = np.linspace(k_max / points, k_max, points)
    out: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
    for d in DISSIPATIONS:
        base = _base(area_fraction, restitution, box_length, d)
        ev = layering_spectrum(base, k / base.eps) * base.eps**2
        named = [name_branches(row) for row in ev]
        branches = sorted({b for row in named for b in row})
        out[d] = {b: (k, np.array([row.get(b, np.nan + 0j) for row in named])) for b in branches}
    return out


def dispersion_plot(
    path: str | Path,
    records: list[dict[str, Any]],
    area_fraction: float,
    restitution: float,
    box_length: float,
    modes: int,
) -> Path:
    r"""The dispersion figure (PNG at ``path``, 150 dpi): measured ``records`` beside the
    theory's curves (:func:`shearband.plots.spectrum.draw_dispersion`).

    Parameters
    ----------
    path : str or Path
        PNG file to write.
    records : list of dict
        Records of :func:`spectrum_records`.
    area_fraction, restitution : float
        The DEM's area fraction ``nu_0`` and restitution ``e``.
    box_length : float
        Box side ``L`` (``d``); the top axis labels the modes ``n`` at :math:`k_n = 2 \pi n / L`.
    modes : int
        Highest mode ``n`` shown (the curves run to ``k = 2 pi (modes + 1/2) / L``, 1/d).

    Returns
    -------
    Path
        The file written.
    """
    k_max = 2 * math.pi * (modes + 0.5) / box_length
    return dispersion_figure(
        path,
        records,
        theory_curves(area_fraction, restitution, box_length, k_max),
        box_length=box_length,
        title=(
            rf"layering spectrum: $\nu_0$ = {area_fraction:.4g}, $L$ = {box_length:g} $d$, "
            f"$e$ = {restitution:.4f}"
        ),
    )


@fill_in_docstring
def slowest_rate(area_fraction: float, restitution: float, box_length: float) -> float:
    r"""The smallest :math:`|\mathrm{Re}|` of the ``n = 1`` slow branch over both options.

    Parameters
    ----------
    area_fraction : float
        {ARG_AREA_FRACTION}
    restitution : float
        {ARG_RESTITUTION}
    box_length : float
        {ARG_BOX_LENGTH}

    Returns
    -------
    float
        The rate, in :math:`1/(2d/U)`.
    """
    rates = [
        abs(theory_branches(area_fraction, restitution, box_length, 1, d)["slow"].real)
        for d in DISSIPATIONS
    ]
    return min(rates)


@fill_in_docstring
def finite_box_onset(
    restitution: float,
    box_length: float,
    dissipation: str,
    mode: int = 1,
    nu_range: tuple[float, float] = (0.02, 0.68),
) -> float | None:
    """Area fraction where the theory's mode ``n`` first becomes unstable (Re of its
    leading eigenvalue crosses 0), scanning ``nu_range``; None if it stays stable.

    Parameters
    ----------
    restitution : float
        {ARG_RESTITUTION}
    box_length : float
        {ARG_BOX_LENGTH}
    dissipation : str
        The theory's dissipation option.
    mode : int
        Layering mode :math:`n`.
    nu_range : tuple of float
        Area fractions scanned (67 points, then Brent's method to :math:`10^{-6}`).

    Returns
    -------
    float or None
        The onset area fraction (dimensionless).
    """
    from ..theory import layering_spectrum  # deferred: loads scipy

    def lead(nu: float) -> float:
        base = _base(nu, restitution, box_length, dissipation)
        return float(layering_spectrum(base, math.pi * mode)[0].real)

    return _first_sign_change(lead, np.linspace(nu_range[0], nu_range[1], 67), rising=True)


@fill_in_docstring
def eigenvector_profile(
    area_fraction: float,
    restitution: float,
    box_length: float,
    mode: int,
    branch: str,
    dissipation: str,
    amplitude: float,
    temperature_base: float,
) -> Any:
    """The theory eigenvector of ``branch`` at mode ``n`` as a seeded DEM start.

    The eigenvector ``phi`` of the raw fields (:math:`d\\nu, du, dw, d\\theta`) is scaled so that
    the relative density modulation is ``amplitude`` (:math:`\\nu/\\nu_0 = 1 + a \\cos(\\pi n
    \\zeta)`).  The velocity profile is expressed in units of the thermal speed and the temperature
    modulation relative to the base temperature, so that the eigenvector's *shape* is kept when the
    DEM's base temperature ``temperature_base`` (:math:`\\langle \\lvert V\\rvert ^2 \\rangle /2`,
    :math:`U^2/4`) differs from the theory's :math:`\\theta_0/2`: velocities are multiplied by
    :math:`\\sqrt{2 T_\\mathrm{base} / \\theta_0}`.

    Parameters
    ----------
    area_fraction : float
        {ARG_AREA_FRACTION}
    restitution : float
        {ARG_RESTITUTION}
    box_length : float
        {ARG_BOX_LENGTH}
    mode : int
        Layering mode :math:`n`.
    branch : str
        Branch name (:mod:`shearband.modes.branches`), e.g. ``"slow"``.
    dissipation : str
        The theory's dissipation option.
    amplitude : float
        Relative density modulation :math:`a` (dimensionless).
    temperature_base : float
        The DEM's base temperature :math:`\\langle|V|^2\\rangle/2`, in :math:`U^2/4`.

    Returns
    -------
    shearband.dem.initial.LayerProfile
    """
    from ..dem.initial import LayerProfile  # deferred: loads numba, scipy
    from ..theory.linear import layering_matrix  # deferred: loads scipy

    base = _base(area_fraction, restitution, box_length, dissipation)
    ev, vr = np.linalg.eig(layering_matrix(base, math.pi * mode))
    names = name_branches(ev)
    if branch not in names:
        raise ValueError(f"branch = {branch!r} is not one of {', '.join(names)} at mode {mode}")
    j = int(np.argmin(np.abs(ev - names[branch])))
    phi = vr[:, j] / vr[0, j]  # dnu = 1
    scale = amplitude * base.nu0  # 2 A with A = a nu0 / 2
    speed = math.sqrt(2.0 * temperature_base / base.theta0)
    return LayerProfile(
        mode=int(mode),
        density=complex(amplitude),
        velocity_x=complex(scale * phi[1] * speed),
        velocity_y=complex(scale * phi[2] * speed),
        temperature=complex(scale * phi[3] / base.theta0),
        temperature_base=float(temperature_base),
    )


def _rel(measured: float, theory: float) -> float:
    return (measured - theory) / abs(theory) if theory != 0 else math.nan


def spectrum_records(
    estimates: Iterable[tuple[int, BranchEstimate]],
    area_fraction: float,
    restitution: float,
    box_length: float,
) -> list[dict[str, Any]]:
    r"""JSON records of measured branches with the theory beside them (module docstring).

    Parameters
    ----------
    estimates : iterable of (mode, BranchEstimate)
        Measured branches.
    area_fraction, restitution, box_length : float
        The DEM box (:math:`\nu_0 = N \pi / (4 L^2)`, ``e``, ``L`` in ``d``).

    Returns
    -------
    list of dict
        Sorted by mode, method, branch.
    """
    cache: dict[tuple[int, str], dict[str, complex]] = {}
    out = []
    for mode, est in estimates:
        rec: dict[str, Any] = {
            "mode": int(mode),
            "k": 2.0 * math.pi * mode / box_length,
            "method": est.rate.estimator,
            "branch": est.name,
            "rate_re": float(est.rate.value),
            "rate_re_err": float(est.rate.err),
            "rate_im": float(abs(est.frequency.value)),
            "rate_im_err": float(est.frequency.err),
        }
        for part, re_err, im_err in getattr(est, "error_parts", ()):
            rec[f"rate_re_err_{part}"] = float(re_err)  # the parts of a seeded error
            rec[f"rate_im_err_{part}"] = float(im_err)
        for d in DISSIPATIONS:
            key = (int(mode), d)
            if key not in cache:
                cache[key] = theory_branches(area_fraction, restitution, box_length, mode, d)
            th = cache[key].get(est.name)
            rec[f"theory_{d}_re"] = None if th is None else float(th.real)
            rec[f"theory_{d}_im"] = None if th is None else float(abs(th.imag))
        rec.update(
            area_fraction=float(area_fraction),
            box_length=float(box_length),
            restitution=float(restitution),
            flags=list(est.flags),
            lag=est.lag,
            window=None if est.rate.window is None else [float(w) for w in est.rate.window],
        )
        out.append(rec)
    order = {"fluctuation": 0, "seeded": 1}
    branch_order = {"slow": 0, "acoustic": 1, "fourth": 2}
    out.sort(key=lambda r: (r["mode"], order.get(r["method"], 9), branch_order.get(r["branch"], 9)))
    return out


def _fmt(x: float | None, digits: int = 3) -> str:
    if x is None or not math.isfinite(x):
        return "—"
    return f"{x:.{digits}e}"


def dispersion_table(records: Sequence[Mapping[str, Any]]) -> str:
    r"""Markdown table: measured Re/Im with errors, both theories, relative differences.

    ``rel`` is :math:`(\mathrm{DEM} - \text{theory}) / \lvert \text{theory}\rvert` of the real part
    (and of the imaginary part for the acoustic branch).
    """
    head = (
        "| n | k (1/d) | branch | method | DEM Re ± err | DEM Im ± err | paper Re, Im | "
        "enskog Re, Im | rel. Re paper / enskog | rel. Im paper / enskog |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n"
    )
    rows = []
    for r in records:
        osc = r["branch"].startswith(("acoustic", "complex"))
        im = f"{_fmt(r['rate_im'])} ± {_fmt(r['rate_im_err'], 1)}" if osc else "0"
        rel_re = " / ".join(
            f"{_rel(r['rate_re'], r[f'theory_{d}_re']):+.0%}"
            if r[f"theory_{d}_re"] is not None
            else "—"
            for d in DISSIPATIONS
        )
        rel_im = (
            " / ".join(
                f"{_rel(r['rate_im'], r[f'theory_{d}_im']):+.0%}" if r[f"theory_{d}_im"] else "—"
                for d in DISSIPATIONS
            )
            if osc
            else ""
        )
        th = [
            f"{_fmt(r[f'theory_{d}_re'])}, {_fmt(r[f'theory_{d}_im']) if osc else 0}"
            for d in DISSIPATIONS
        ]
        flags = f" ({', '.join(r['flags'])})" if r.get("flags") else ""
        rows.append(
            f"| {r['mode']} | {r['k']:.4f} | {r['branch']} | {r['method']}{flags} | "
            f"{_fmt(r['rate_re'])} ± {_fmt(r['rate_re_err'], 1)} | {im} | {th[0]} | {th[1]} | "
            f"{rel_re} | {rel_im} |"
        )
    return head + "\n".join(rows) + "\n"


@fill_in_docstring
def amplitude_prediction(
    area_fraction: float,
    restitution: float,
    box_length: float,
    dissipation: str,
    amplitude0: float,
    times: np.ndarray,
    order: int = 5,
) -> dict[str, float]:
    """What the amplitude equation predicts for a decaying ``n = 1`` layer.

    The Stuart-Watson equation of the least stable ``n = 1`` mode
    (:func:`shearband.theory.landau_expansion`, time :math:`2d/U`)

    .. math:: \\dot A = s A + \\beta_t A |A|^2 + \\gamma_t A |A|^4

    (``gamma_t`` dropped for ``order = 3``), with ``A`` normalised to the density (:math:`\\delta
    \\nu = A e^{i \\pi \\zeta} + \\text{c.c.}`, so :math:`A = \\nu_0 c_1` for the measured relative
    density mode ``c_1``), is integrated from ``A(times[0]) = amplitude0`` and a single exponential
    is fitted to it on ``times`` (the window of the measured fit).

    Parameters
    ----------
    area_fraction : float
        {ARG_AREA_FRACTION}
    restitution : float
        {ARG_RESTITUTION}
    box_length : float
        {ARG_BOX_LENGTH}
    dissipation : str
        The theory's dissipation option.
    amplitude0 : float
        :math:`A` at ``times[0]`` (density units, :math:`A = \\nu_0 c_1`).
    times : numpy.ndarray
        The fit window, in :math:`2d/U`.
    order : {3, 5}
        Order of the amplitude equation.

    Returns
    -------
    dict
        ``linear_rate`` (``s``), ``fitted_rate`` (the exponential fit), ``shift``
        (``fitted_rate - s``), ``beta_t``, ``gamma_t`` (:math:`1/(2d/U)`).
    """
    from scipy.integrate import solve_ivp  # deferred: scipy is heavy, loaded on first use

    from ..theory import landau_expansion  # deferred: loads scipy

    base = _base(area_fraction, restitution, box_length, dissipation)
    exp = landau_expansion(base, math.pi, n_harm=3)
    s = float(np.real(exp.s))
    beta = float(np.real(exp.beta_t))
    gamma = float(np.real(exp.gamma_t)) if order >= 5 else 0.0
    t = np.asarray(times, dtype=float)

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        a2 = y * y
        return y * (s + beta * a2 + gamma * a2 * a2)

    sol = solve_ivp(rhs, (t[0], t[-1]), [float(amplitude0)], t_eval=t, rtol=1e-10, atol=1e-14)
    y = np.abs(sol.y[0])
    slope = float(np.polyfit(t - t[0], np.log(y), 1)[0])
    return {
        "linear_rate": s,
        "fitted_rate": slope,
        "shift": slope - s,
        "beta_t": beta,
        "gamma_t": gamma,
    }
