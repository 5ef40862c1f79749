"""Example: the hybrid TDGL (Eq. hybrid_GL3_red) on several processes with py-pde's MPI solver.

Run with ``mpiexec -n 2 python docs/examples/tdgl_mpi.py OUT.npy`` (needs ``pip install -e
".[mpi]"``: mpi4py, numba-mpi and MPICH).  py-pde splits the periodic grid between the
processes; the right-hand side is built from py-pde's grid operators, which exchange ghost
cells between them (the fused serial kernel is not MPI-safe; see
``shearband.tdgl.pdes.make_operator_rhs``).  The main process saves the final amplitude.
"""

import sys

import numpy as np


def build():
    import pde

    from shearband.tdgl import HybridTDGL3, TDGLCoefficients, default_grid

    coeffs = TDGLCoefficients(
        sigma_c=1.0, D=0.05, beta_bar=-1.0, D1=0.03, D2=0.02, eps=2 / 189, source="user"
    )
    grid = default_grid((32, 32))
    rng = np.random.default_rng(0)
    data = 0.1 * (rng.standard_normal(grid.shape) + 1j * rng.standard_normal(grid.shape))
    state = pde.ScalarField(grid, data, dtype=complex)
    return HybridTDGL3(coeffs), state


def main(out: str, solver: str = "explicit_mpi") -> None:
    from pde.tools import mpi

    eq, state = build()
    result = eq.solve(state, t_range=0.5, dt=1e-3, solver=solver, tracker=None)
    if mpi.is_main:
        np.save(out, result.data)


if __name__ == "__main__":
    main(sys.argv[1], *(sys.argv[2:3]))
