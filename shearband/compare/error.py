r"""The relative standard deviation of Eq. (err), with the paper's ambiguity resolved.

Eq. (err) reads :math:`\text{Err} = \sqrt{\bar{(X_{\mathrm{DEM}} - X_{\mathrm{TDGL}})^2} /
\bar{X_{\mathrm{TDGL}}^2}}` "where we omit the arguments (zeta, tau)" without saying what is
averaged.  Two readings:

``"ratio_of_means"`` (default)
    :math:`\sqrt{\langle (X_{\mathrm{DEM}} - X_{\mathrm{TDGL}})^2 \rangle / \langle
    X_{\mathrm{TDGL}}^2 \rangle}`, ``<.>`` the mean over all zeta points and times of the
    comparison: the relative root-mean-square deviation.  It is finite whenever the model is not
    identically zero, and it is the reading of the printed formula (one fraction under one square
    root, the bar on numerator and denominator separately).
``"mean_of_ratios"``
    :math:`\sqrt{\langle (X_{\mathrm{DEM}} - X_{\mathrm{TDGL}})^2 / X_{\mathrm{TDGL}}^2 \rangle}`:
    the pointwise relative deviation, averaged.  It diverges where ``X_TDGL`` crosses zero, which
    the antisymmetric velocity profiles (Eqs. barux, baruy) do at ``zeta = 0`` (``w`` everywhere
    near zero), so it is offered for comparison only.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

ERROR_MEANS: tuple[str, ...] = ("ratio_of_means", "mean_of_ratios")


def _flat(x: np.ndarray | Sequence[np.ndarray]) -> np.ndarray:
    if isinstance(x, np.ndarray):
        return x.ravel()
    return np.concatenate([np.asarray(a, dtype=float).ravel() for a in x])


def relative_error(
    dem: np.ndarray | Sequence[np.ndarray],
    tdgl: np.ndarray | Sequence[np.ndarray],
    mean: str = "ratio_of_means",
) -> float:
    """Relative standard deviation of Eq. (err).

    Parameters
    ----------
    dem, tdgl : array or sequence of arrays
        ``X_DEM`` and the scaled ``X_TDGL`` (Eq. scaling) at the same points; a
        sequence holds one array per time (the arrays may differ in length between
        times but must match between ``dem`` and ``tdgl``).
    mean : {"ratio_of_means", "mean_of_ratios"}
        What the bar averages (see the module docstring).

    Returns
    -------
    float
        Err (dimensionless); ``inf`` for "mean_of_ratios" if ``X_TDGL`` has a zero.

    Examples
    --------
    >>> import numpy as np
    >>> from shearband.compare import relative_error
    >>> relative_error(np.array([1.0, 3.0]), np.array([1.0, 2.0]))
    0.4472135954999579
    """
    if mean not in ERROR_MEANS:
        raise ValueError(f"mean = {mean!r} is not one of {ERROR_MEANS}")
    if isinstance(dem, np.ndarray) != isinstance(tdgl, np.ndarray) or (
        not isinstance(dem, np.ndarray) and len(dem) != len(tdgl)
    ):
        raise ValueError("dem and tdgl must both be arrays or sequences of the same length")
    a, b = _flat(dem), _flat(tdgl)
    if a.shape != b.shape:
        raise ValueError(f"dem has {a.size} points but tdgl has {b.size}")
    if a.size == 0:
        raise ValueError("dem and tdgl are empty")
    diff2 = (a - b) ** 2
    if mean == "ratio_of_means":
        den = float(np.mean(b**2))
        return float(np.sqrt(np.mean(diff2) / den)) if den > 0 else float("inf")
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(b != 0, diff2 / np.where(b != 0, b**2, 1.0), np.inf)
    return float(np.sqrt(np.mean(ratio)))
