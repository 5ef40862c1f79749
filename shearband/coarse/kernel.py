r"""The Gaussian coarse-graining function of the paper and its truncation.

The paper (Sec. III B) uses :math:`\psi(z) = e^{-z^2} / \pi` with :math:`z` in units of :math:`d`.
:class:`GaussianKernel` generalises it to a width :math:`w` (in :math:`d`),

.. math::

    \psi_w(\mathbf z) = \frac{e^{-\lvert \mathbf z\rvert^2 / w^2}}{\pi w^2}, \qquad
    \int \psi_w \, d^2 z = 1,

so ``w = 1`` is the paper's kernel.  The kernel is separable,
:math:`\psi_w(x, y) = g(x) g(y)` with :math:`g(s) = \exp(-s^2/w^2) / (\sqrt{\pi} w)`, and it is
truncated on the *square* :math:`\lvert x\rvert \le r_c, \lvert y\rvert \le r_c` with :math:`r_c =
\text{cutoff} \cdot w` (default ``cutoff = 4``), which is what makes the scatter cost :math:`O(N (2
r_c / h)^2)`.

Truncation error
----------------
The neglected mass of the square truncation is :math:`1 - \operatorname{erf}(\text{cutoff})^2 \sim 2
\operatorname{erfc}(\text{cutoff})`: ``3.1e-8`` for ``cutoff = 4`` (a disk of radius ``r_c`` would
neglect :math:`\exp(-\text{cutoff}^2) = 1.1\times 10^{-7}`).  Sampled on a grid of spacing ``h`` the
neglected tail can be larger by up to
:math:`4 h \exp(-\text{cutoff}^2) / (\sqrt{\pi} w)` (the first sample beyond ``r_c`` may lie as
close as ``r_c``; :meth:`GaussianKernel.sampled_truncation_error`): ``1.6e-7`` for :math:`h = 0.5
w`. A field value is changed by at most that fraction of the local kernel sum.

Normalisation on a grid
-----------------------
Two normalisations are offered (``normalisation=`` of :func:`shearband.coarse.coarse_grain`):

* ``"grid"`` (default): each particle's sampled weights are divided by their own grid sum,
  so every particle deposits exactly its area :math:`\pi/4` and the grid integral of ``nu``
  equals :math:`N \pi / 4` to round-off, on any grid.  A sampled Gaussian sums to
  :math:`\sqrt{\pi} w [1 + 2 \sum_m \exp(-\pi^2 m^2 w^2/h^2) \cos(2 \pi m p/h)]` per axis (Poisson
  summation; ``p`` the particle's position in its cell), so relative to the continuous
  kernel a particle's weight varies with its sub-cell position by at most
  :meth:`GaussianKernel.aliasing_error` :math:`\sim 4 \exp(-\pi^2 w^2 / h^2)` (2D): ``5.6e-8`` for
  ``L = 189`` on :math:`256^2` (:math:`h = 0.74 d`), but ``4.4e-2`` on :math:`128^2` (:math:`h =
  1.48 d`, an under-resolved kernel).
* ``"continuous"``: the literal :math:`1 / (\pi w^2)`; the point values are then exactly the
  paper's Eq. (cgdn) (up to truncation), and the grid integral carries the aliasing
  error above instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..params import check_range

NORMALISATIONS: tuple[str, ...] = ("grid", "continuous")


@dataclass(frozen=True)
class GaussianKernel:
    r"""Truncated Gaussian coarse-graining function ``psi_w`` (paper: ``w = 1``).

    Parameters
    ----------
    width : float
        Kernel width ``w`` in ``d`` (> 0); :math:`\psi_w(z) = \exp(-z^2/w^2) / (\pi w^2)`.
    cutoff : float
        Truncation half-width in units of ``w`` (>= 2): the kernel is zero outside the
        square :math:`\lvert x\rvert , \lvert y\rvert \le \text{cutoff} \cdot w`.

    Attributes
    ----------
    radius : float
        Truncation half-width :math:`r_c = \text{cutoff} \cdot \text{width}` in ``d``.
    """

    width: float = 1.0
    cutoff: float = 4.0

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "width", check_range("width", self.width, 0.0, None, low_open=True)
        )
        object.__setattr__(self, "cutoff", check_range("cutoff", self.cutoff, 2.0, None))

    @property
    def radius(self) -> float:
        """Truncation half-width ``r_c`` in ``d``."""
        return self.cutoff * self.width

    @property
    def truncation_error(self) -> float:
        r"""Mass fraction the square truncation neglects, :math:`1 -
        \operatorname{erf}(\text{cutoff})^2`.
        """
        t = math.erfc(self.cutoff)
        return 2.0 * t - t * t

    def sampled_truncation_error(self, spacing: float) -> float:
        r"""Bound on the mass fraction the truncation removes from a sampled kernel.

        :math:`1 - \operatorname{erf}(c)^2 + 4 h \exp(-c^2) / (\sqrt{\pi} w)` for spacing ``h``
        (``d``): per side and axis the sampled tail is at most the continuous tail plus ``h
        g(r_c)``.
        """
        h = check_range("spacing", spacing, 0.0, None, low_open=True)
        c = self.cutoff
        return self.truncation_error + 4.0 * h * math.exp(-c * c) / (
            math.sqrt(math.pi) * self.width
        )

    def aliasing_error(self, spacing: float) -> float:
        r"""Bound on the relative grid-sampling error of one particle's weight (2D).

        Parameters
        ----------
        spacing : float
            Grid spacing ``h`` in ``d``.

        Returns
        -------
        float
            :math:`(1 + a)^2 - 1` with :math:`a = 2 \sum_{m \ge 1} \exp(-\pi^2 m^2 w^2 / h^2)`: the
            largest relative deviation of a sampled kernel's grid sum from its integral.
        """
        h = check_range("spacing", spacing, 0.0, None, low_open=True)
        r = (math.pi * self.width / h) ** 2
        a = 2.0 * sum(math.exp(-r * m * m) for m in range(1, 6))
        return (1.0 + a) ** 2 - 1.0
