"""Isolated two-disk collisions with the full engine (accuracy checks of the integrator).

The exact spring-dashpot values are ``e = exp(-pi / sqrt(2 m k_n / eta_n^2 - 1))``
(Eq. (e)) and ``t_c = pi / sqrt(2 k_n / m - (eta_n / m)^2)``; the measured contact duration
interpolates the zero crossings of the gap linearly between steps.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..params import ContactLaw, ShearBox


@dataclass(frozen=True)
class CollisionResult:
    """Outcome of one head-on collision.

    Attributes
    ----------
    restitution : float
        Measured ``-v_n' / v_n`` (normal relative velocity after / before).
    contact_duration : float
        Measured time with overlap, in ``2d/U``.
    steps : int
        Steps integrated.
    seconds : float
        Wall time of the integration.
    """

    restitution: float
    contact_duration: float
    steps: int
    seconds: float


def head_on_collision(
    contact: ContactLaw, dt: float, speed: float = 1.0, gap: float = 0.0123
) -> CollisionResult:
    """Collide two disks head-on with the DEM engine and measure ``e`` and the duration.

    Parameters
    ----------
    contact : ContactLaw
        Contact law (paper units).
    dt : float
        Time step (``2d/U``).
    speed : float
        Approach speed (normal relative velocity, units ``U/2``).
    gap : float
        Initial surface gap (units ``d``).
    """
    from .simulation import Simulation

    box = ShearBox(2, box_length=10.0)
    sim = Simulation(
        box, contact, dt=dt, threads=1, shear_velocity=0.0, noise=0.0, reorder_every=0, skin=0.3
    )
    sim.ids[:] = [0, 1]
    sim.x[:] = [5.0 - 0.5 - 0.5 * gap, 5.0 + 0.5 + 0.5 * gap]
    sim.y[:] = [5.0, 5.0]
    sim.vx[:] = [0.5 * speed, -0.5 * speed]
    sim.vy[:] = 0.0
    sim.fx[:] = 0.0
    sim.fy[:] = 0.0
    sim.state_changed()
    t_in = t_out = None
    g_old = sim.x[1] - sim.x[0] - 1.0
    steps = 0
    max_steps = int(10 * (gap / speed + contact.contact_time) / dt) + 100
    t0 = time.perf_counter()
    while steps < max_steps:
        sim.advance(1)
        steps += 1
        g = sim.x[1] - sim.x[0] - 1.0
        t = sim.t
        if g_old >= 0.0 > g:
            t_in = t - dt + dt * g_old / (g_old - g)
        elif g_old < 0.0 <= g:
            t_out = t - dt + dt * g_old / (g_old - g)
            break
        g_old = g
    seconds = time.perf_counter() - t0
    if t_in is None or t_out is None:
        raise RuntimeError("the two disks did not complete a collision")
    vx, _ = sim.velocities_now()
    e = float((vx[1] - vx[0]) / speed)
    return CollisionResult(
        restitution=e, contact_duration=float(t_out - t_in), steps=steps, seconds=seconds
    )


def accuracy_table(
    contact: ContactLaw | None = None, divisors: tuple[int, ...] = (10, 20, 50, 100)
) -> list[dict]:
    """Restitution and contact duration against the exact values for :math:`dt = t_c / k`.

    Parameters
    ----------
    contact : ContactLaw, optional
        The contact law (default: the paper's, :class:`ContactLaw`).
    divisors : tuple of int
        The values of :math:`k`; :math:`t_c` is the law's contact time (``2d/U``).

    Returns
    -------
    list of dict
        Per divisor: ``dt``, ``restitution``, ``restitution_exact``, ``restitution_rel_error``,
        ``contact_time``, ``contact_time_exact``, ``contact_time_rel_error``, ``seconds``,
        and the relative error of the mean oblique-collision loss (:func:`oblique_loss`)
        against ``dt = t_c / 400``, with and without the dashpot corrector:
        ``oblique_loss_rel_error``, ``oblique_loss_rel_error_no_corrector``.
    """
    contact = ContactLaw() if contact is None else contact
    e0, tc = contact.restitution, contact.contact_time
    loss_ref = oblique_loss(contact, tc / 400)
    rows = []
    for k in divisors:
        dt = tc / k
        # average over the phase of the first contact within a step (4 gaps)
        res = [head_on_collision(contact, dt, gap=0.0123 + q * dt / 4) for q in range(4)]
        e = float(np.mean([r.restitution for r in res]))
        d = float(np.mean([r.contact_duration for r in res]))
        rows.append(
            {
                "dt": dt,
                "dt_over_tc": 1.0 / k,
                "restitution": e,
                "restitution_exact": e0,
                "restitution_rel_error": e / e0 - 1.0,
                "contact_time": d,
                "contact_time_exact": tc,
                "contact_time_rel_error": d / tc - 1.0,
                "seconds": float(sum(r.seconds for r in res)),
                "oblique_loss_rel_error": oblique_loss(contact, dt) / loss_ref - 1.0,
                "oblique_loss_rel_error_no_corrector": (
                    oblique_loss(contact, dt, corrector=False) / loss_ref - 1.0
                ),
            }
        )
    return rows


def oblique_loss(
    contact: ContactLaw,
    dt: float,
    *,
    samples: int = 200,
    corrector: bool = True,
    seed: int = 1,
) -> float:
    """Mean fractional loss of relative kinetic energy in oblique two-disk collisions.

    Impact parameters ``b`` are stratified over ``[0, 1)`` (uniform: the weight of ``b`` in
    the collision rate of a 2D gas) and the phase of the first contact within a step is
    random, so the mean is the per-collision dissipation a sheared gas sees.  A frictionless
    spring-dashpot collision has no closed form once the normal turns during the contact;
    compare with the same function at a small ``dt`` (the tests use ``t_c / 400``).

    Parameters
    ----------
    contact, dt
        As in :func:`head_on_collision`.
    samples : int
        Number of collisions (>= 1).
    corrector : bool
        The engine's dashpot corrector (:class:`~shearband.dem.Simulation`).
    seed : int
        Seed of the impact parameters and phases.

    Returns
    -------
    float
        ``< 1 - |v_rel'|^2 / |v_rel|^2 >`` over the collisions.
    """
    from .simulation import Simulation

    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise ValueError(f"samples = {samples!r} must be an integer in [1, inf)")
    rng = np.random.default_rng(seed)
    b = (np.arange(samples) + rng.uniform(size=samples)) / samples
    phase = rng.uniform(size=samples)
    box = ShearBox(2, box_length=20.0)
    steps = int(round(1.0 / dt))  # 1 time unit: approach over 0.2 d + contact at speed 1
    losses = np.empty(samples)
    for k in range(samples):
        gap = np.sqrt(1.0 - b[k] ** 2) + 0.2 + phase[k] * dt
        pos = np.array([[9.0, 10.0], [9.0 + gap, 10.0 + b[k]]])
        vel = np.array([[0.5, 0.0], [-0.5, 0.0]])
        sim = Simulation.from_state(
            box, pos, vel, contact, dt, shear_velocity=0.0, reorder_every=0, corrector=corrector
        )
        sim.advance(steps)
        v = sim.frame().velocities
        assert v is not None  # a DEM frame always carries velocities
        dv = np.diff(v, axis=0)[0]
        losses[k] = 1.0 - float(dv @ dv)
    return float(losses.mean())
