r"""One-dimensional profiles of coarse-grained fields, paper Sec. III D.

The paper averages the fields over the ``xi`` direction, then over K = 100 snapshots
around each time, and then (anti)symmetrises about the box centre:

* ``nu_bar(zeta) = [nu(zeta) + nu(-zeta)] / 2``           Eq. (barnu), likewise theta, Eq. (barth)
* :math:`\bar{u}(\zeta) = [u(\zeta) - u(-\zeta)] / 2`              Eq. (barux), likewise w,
  Eq. (baruy)

Coordinates: :math:`\zeta = \epsilon (y - L/2)` with :math:`\epsilon = 2/L` is the paper's scaled
coordinate, so the box is :math:`-1 \le \zeta < 1` and the streaming profile is :math:`u = \zeta`
(in :math:`U/2`), which is antisymmetric, as Eq. (tdgl_ux) expects (:math:`u_{\mathrm{TDGL}} = \zeta
- \ldots`).  The paper's range ":math:`0 < \zeta < L^*/2`" is the half box written in units of ``d``
(:math:`0 < y - L/2 < L/2`); in the scaled coordinate it is :math:`0 < \zeta < 1`, the grid used
here.

The 2D grid's cell centres :math:`y_j = (j + 1/2) h` map to :math:`\zeta_j = (2j + 1)/n_y - 1`,
which for even ``n_y`` are symmetric about 0 (:math:`\mathtt{zeta\_}{n-1-j} = -\zeta_j`), so the
reflection is exact, without interpolation.

Standard errors are ``std(ddof=1) / sqrt(K)`` over the K per-snapshot profiles (each snapshot is
symmetrised first, so the correlation of :math:`\pm \zeta` is accounted for). Consecutive DEM frames
are correlated in time; the error then understates the true uncertainty of the mean by
:math:`\sqrt{2 \tau_{\mathrm{corr}} / \mathtt{dt\_frame}}` for correlated frames.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pde

#: Parity of each field under ``zeta -> -zeta``: +1 symmetrised, -1 antisymmetrised.
#: The uniform shear state is invariant under the point reflection ``(x, y) -> -(x, y)`` about
#: the box centre, which maps velocities to their negatives and leaves a rank-2 tensor as it
#: is: the stress components are all even.
PARITY: dict[str, int] = {
    "nu": 1,
    "theta": 1,
    "u": -1,
    "w": -1,
    "theta_bias": 1,
    "sigma_xx": 1,
    "sigma_xy": 1,
    "sigma_yy": 1,
}


@dataclass(frozen=True)
class ProfileStats:
    """Sample mean of 1D profiles with the standard error of the mean.

    Attributes
    ----------
    mean, stderr : pde.FieldCollection
        ScalarFields on a 1D ``CartesianGrid`` in ``zeta``, labelled like the input.
    n_samples : int
        Number of snapshots K averaged.
    """

    mean: pde.FieldCollection
    stderr: pde.FieldCollection
    n_samples: int


def zeta_grid(n_cells: int, half: bool = False) -> pde.CartesianGrid:
    r"""The 1D grid in :math:`\zeta` of a box with ``n_cells`` cells in y.

    Parameters
    ----------
    n_cells : int
        Cells of the 2D grid in y.
    half : bool
        False: the whole box :math:`[-1, 1]` (periodic); True: :math:`[0, 1]` with
        ``n_cells / 2`` cells (not periodic), the domain of Eqs. (barnu)-(baruy).

    Returns
    -------
    pde.CartesianGrid
        In the scaled coordinate :math:`\zeta = 2 (y - L/2) / L` (dimensionless).
    """
    if half:
        if n_cells % 2:
            raise ValueError(
                f"n_cells = {n_cells} must be even to reflect the cell centres about zeta = 0"
            )
        return pde.CartesianGrid([(0.0, 1.0)], n_cells // 2, periodic=False)
    return pde.CartesianGrid([(-1.0, 1.0)], n_cells, periodic=True)


def _scalar(field: object) -> pde.ScalarField:
    if not isinstance(field, pde.ScalarField):
        raise TypeError(f"expected scalar fields, got {type(field).__name__}")
    return field


def _fields_of(fields: pde.FieldCollection | pde.ScalarField) -> list[pde.ScalarField]:
    if isinstance(fields, pde.FieldCollection):
        return [_scalar(f) for f in fields]
    if isinstance(fields, pde.ScalarField):
        return [fields]
    raise TypeError(f"fields must be a pde.FieldCollection or ScalarField, got {type(fields)}")


def x_average(fields: pde.FieldCollection | pde.ScalarField) -> pde.FieldCollection:
    r"""Average 2D fields over x; the result lives on the ``zeta`` grid :math:`[-1, 1]`.

    Parameters
    ----------
    fields : FieldCollection or ScalarField
        Fields on the box grid ``[[0, L], [0, L]]`` (axis 0 = x, axis 1 = y).

    Returns
    -------
    pde.FieldCollection
        ``<f>_x(zeta)`` with :math:`\zeta = \epsilon (y - L/2)`, labels kept.  Cells where a ratio
        field is undefined (NaN: no particle within the kernel's reach, i.e. ``nu = 0``
        there) are left out of the average; a row without any defined cell gives NaN.
    """
    out = []
    for f in _fields_of(fields):
        if f.grid.dim != 2:
            raise ValueError(f"x_average needs 2D fields, got a {f.grid.dim}D field {f.label!r}")
        g = zeta_grid(f.grid.shape[1])
        data = f.data
        if np.isnan(data).any():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN rows stay NaN
                mean = np.nanmean(data, axis=0)
        else:
            mean = data.mean(axis=0)
        out.append(pde.ScalarField(g, mean, label=f.label))
    return pde.FieldCollection(out, copy_fields=False)


def symmetric_part(at_plus: np.ndarray, at_minus: np.ndarray, parity: int) -> np.ndarray:
    r""":math:`[X(\zeta) + p\, X(-\zeta)] / 2` from the values at :math:`\pm\zeta`.

    The one formula of Eqs. (barnu)-(baruy): :func:`symmetrise` applies it to a profile on
    the zeta grid (by reflecting the cell centres), the TDGL profile model of the comparison
    (:class:`shearband.compare.reconstruction.ProfileModel`) to a function of zeta.

    Parameters
    ----------
    at_plus, at_minus : ndarray
        :math:`X(\zeta)` and :math:`X(-\zeta)` (any units, the same for both).
    parity : int
        :math:`p = +1` (symmetric part: ``nu``, ``theta``) or :math:`-1` (antisymmetric
        part: ``u``, ``w``).

    Returns
    -------
    ndarray
        In the units of ``X``.
    """
    return 0.5 * (at_plus + parity * at_minus)


def symmetrise(field: pde.ScalarField, parity: int) -> pde.ScalarField:
    r""":math:`[f(\zeta) + \text{parity} f(-\zeta)] / 2` on :math:`0 < \zeta < 1`, Eqs.
    (barnu)-(baruy).

    Parameters
    ----------
    field : ScalarField
        A profile on the ``zeta`` grid :math:`[-1, 1]` with an even number of cells.
    parity : {+1, -1}
        +1 symmetrises (nu, theta), -1 antisymmetrises (u, w).
    """
    if parity not in (1, -1):
        raise ValueError(f"parity = {parity!r} is not one of +1, -1")
    g = field.grid
    bounds = np.asarray(g.axes_bounds, dtype=float)
    if g.dim != 1 or not np.allclose(bounds, [[-1.0, 1.0]]):
        raise ValueError(f"field {field.label!r} must live on the zeta grid [-1, 1], got {bounds}")
    n = g.shape[0]
    half = zeta_grid(n, half=True)
    d = field.data
    m = n // 2
    data = symmetric_part(d[m:], d[m - 1 :: -1], parity)
    return pde.ScalarField(half, data, label=field.label)


def symmetrise_collection(
    profiles: pde.FieldCollection, parities: Mapping[str, int] = PARITY
) -> pde.FieldCollection:
    """(Anti)symmetrise every profile by its label's parity (:data:`PARITY`).

    Parameters
    ----------
    profiles : pde.FieldCollection
        Profiles on the zeta grid (:func:`zeta_grid`), labelled by field name.
    parities : Mapping of str to int
        Parity (+1 or -1) of each label.

    Returns
    -------
    pde.FieldCollection
        The (anti)symmetrised profiles, in the same units.

    Raises
    ------
    ValueError
        If a profile's label has no parity.
    """
    out = []
    for f in _fields_of(profiles):
        if f.label is None or f.label not in parities:
            raise ValueError(
                f"no parity known for the field {f.label!r}; known: {', '.join(parities)}"
            )
        out.append(symmetrise(f, parities[f.label]))
    return pde.FieldCollection(out, copy_fields=False)


def sample_average(collections: Sequence[pde.FieldCollection]) -> ProfileStats:
    """Mean and standard error of the mean over K field collections on one grid.

    The standard error is ``std(ddof=1) / sqrt(K)`` (NaN for K = 1).  Undefined (NaN)
    values are left out, per point: the mean and error there use the K' < K samples where
    the value is defined.
    """
    items = list(collections)
    if not items:
        raise ValueError("collections is empty: nothing to average")
    first = items[0]
    labels = [f.label for f in first]
    for c in items[1:]:
        if [f.label for f in c] != labels or c.grid != first.grid:
            raise ValueError("collections must all have the same labels and grid")
    k = len(items)
    mean_f, err_f = [], []
    for j, label in enumerate(labels):
        stack = np.stack([c[j].data for c in items])
        count = np.isfinite(stack).sum(axis=0)
        with warnings.catch_warnings(), np.errstate(invalid="ignore", divide="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN / single samples
            mean = np.nanmean(stack, axis=0)
            err = np.where(count > 1, np.nanstd(stack, axis=0, ddof=1) / np.sqrt(count), np.nan)
        mean_f.append(pde.ScalarField(first[j].grid, mean, label=label))
        err_f.append(pde.ScalarField(first[j].grid, err, label=label))
    return ProfileStats(
        pde.FieldCollection(mean_f, copy_fields=False),
        pde.FieldCollection(err_f, copy_fields=False),
        k,
    )


def paper_profiles(
    snapshots: Sequence[pde.FieldCollection], symmetric: bool = True
) -> ProfileStats:
    r"""The paper's profiles of K coarse-grained snapshots, Eqs. (barnu)-(baruy).

    x-average each snapshot, (anti)symmetrise it (if ``symmetric``) and take the sample
    mean with its standard error.

    Parameters
    ----------
    snapshots : sequence of FieldCollection
        2D fields of K snapshots (from :func:`shearband.coarse.coarse_grain`).
    symmetric : bool
        True: results on :math:`0 < \zeta < 1` (Eqs. barnu-baruy); False: the plain x- and
        sample-averaged profiles on :math:`-1 < \zeta < 1`.
    """
    per_sample = []
    for fc in snapshots:
        prof = x_average(fc)
        per_sample.append(symmetrise_collection(prof) if symmetric else prof)
    return sample_average(per_sample)
