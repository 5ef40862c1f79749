"""Names of the branches of a 4x4 spectrum, from its structure alone (theory-free).

The generator of a layering mode in the symmetric basis (:mod:`.series`) is a real matrix,
so its eigenvalues are real or complex-conjugate pairs.  The hydrodynamic expectation is two
real branches and one pair (a slow real mode, an acoustic pair, a further real mode); the
names are given by structure and order, never by a theory:

* complex pairs, by decreasing real part: ``"acoustic"``, ``"acoustic2"``;
* real eigenvalues, by decreasing real part: ``"slow"``, ``"fourth"``, ``"real3"``,
  ``"real4"``;
* complex eigenvalues without a conjugate partner (a generator that is not real, e.g. a
  synthetic test process): ``"complex1"`` ... by decreasing real part.

A pair is reported once, by its member with ``Im >= 0``.  The same function names the
theory's eigenvalues (:mod:`shearband.compare.spectrum`), so a measured branch is held
against the theory branch of the same name.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["PAIR_NAMES", "REAL_NAMES", "is_oscillatory", "match_eigenvalues", "name_branches"]

PAIR_NAMES: tuple[str, ...] = ("acoustic", "acoustic2")
REAL_NAMES: tuple[str, ...] = ("slow", "fourth", "real3", "real4")


def name_branches(eigenvalues: np.ndarray, real_tol: float = 1e-9) -> dict[str, complex]:
    r"""``{name: eigenvalue}`` for the eigenvalues of a real 4x4 generator (module docstring).

    Parameters
    ----------
    eigenvalues : array (4,) complex
        Eigenvalues (rates, any unit).
    real_tol : float
        :math:`\lvert \operatorname{Im}\rvert \le \mathtt{real\_tol} \cdot \max(1, \lvert
        \lambda\rvert )` counts as real.

    Returns
    -------
    dict
        Branch name -> eigenvalue (pairs by their ``Im >= 0`` member).
    """
    ev = np.asarray(eigenvalues, dtype=complex).ravel()
    scale = max(1.0, float(np.max(np.abs(ev)))) if ev.size else 1.0
    is_real = np.abs(ev.imag) <= real_tol * scale
    reals = sorted(ev[is_real].real, reverse=True)
    rest = [complex(z) for z in ev[~is_real]]
    pairs: list[complex] = []
    single: list[complex] = []
    while rest:
        z = rest.pop(0)
        d = [abs(w - z.conjugate()) for w in rest]
        j = int(np.argmin(d)) if d else -1
        if j >= 0 and d[j] <= 1e-6 * max(abs(z), 1e-300):
            rest.pop(j)
            pairs.append(complex(z.real, abs(z.imag)))
        else:
            single.append(z)
    out: dict[str, complex] = {}
    for name, z in zip(PAIR_NAMES, sorted(pairs, key=lambda z: -z.real), strict=False):
        out[name] = z
    for name, r in zip(REAL_NAMES, reals, strict=False):
        out[name] = complex(r, 0.0)
    for i, z in enumerate(sorted(single, key=lambda z: (-z.real, -z.imag))):
        out[f"complex{i + 1}"] = z
    return out


def is_oscillatory(name: str) -> bool:
    """True for the names of complex branches (pairs and unpaired complex eigenvalues)."""
    return name.startswith(("acoustic", "complex"))


def match_eigenvalues(reference: np.ndarray, values: np.ndarray) -> np.ndarray:
    r"""Reorder ``values`` so that ``values[i]`` is the one nearest ``reference[i]``.

    A minimum-cost assignment (scipy's Hungarian algorithm) of the distances
    :math:`|v_j - r_i| / (|r_i| + \delta)` (:math:`\delta` tiny); used to carry the
    branch labels of a point estimate over to its bootstrap replicates.

    Parameters
    ----------
    reference : numpy.ndarray
        Reference eigenvalues :math:`r_i` (complex, flattened), e.g. rates in
        :math:`1/(2d/U)`.
    values : numpy.ndarray
        The eigenvalues :math:`v_j` to reorder (same size and unit as ``reference``).

    Returns
    -------
    numpy.ndarray
        ``values`` (complex, 1-d) in the order of ``reference``.
    """
    ref = np.asarray(reference, dtype=complex).ravel()
    val = np.asarray(values, dtype=complex).ravel()
    tiny = 1e-300 + 1e-12 * float(np.max(np.abs(ref))) if ref.size else 1.0
    cost = np.abs(val[None, :] - ref[:, None]) / (np.abs(ref)[:, None] + tiny)
    rows, cols = linear_sum_assignment(np.where(np.isfinite(cost), cost, 1e300))
    out = np.empty_like(ref)
    out[rows] = val[cols]
    return out
