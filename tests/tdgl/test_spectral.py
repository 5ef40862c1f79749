"""ETDRK4 solver: exact solutions, convergence orders, py-pde integration."""

import numpy as np
import pde
import pytest
from scipy.integrate import solve_ivp

from shearband.tdgl import (
    AmplitudeStatisticsTracker,
    HybridTDGL3,
    HybridTDGL5,
    TDGLCoefficients,
    default_grid,
    etdrk4_weights,
    etdrk4_weights_contour,
)


def test_weights_match_contour_integral_and_high_precision_values():
    import mpmath as mp

    lin = np.concatenate([-np.logspace(-9, 4, 60), np.logspace(-9, 1, 30)])
    lin = np.concatenate([lin, lin * np.exp(0.3j)])
    for h in (1e-3, 0.1, 1.0):
        for ours, ref in zip(etdrk4_weights(lin, h), etdrk4_weights_contour(lin, h), strict=True):
            np.testing.assert_allclose(ours, ref, rtol=1e-10, atol=1e-300)
    mp.mp.dps = 50
    for z in lin[::7]:
        zm = mp.mpc(z)
        ez = mp.exp(zm)
        exact = [
            (-4 - zm + ez * (4 - 3 * zm + zm**2)) / zm**3,
            (2 + zm + ez * (-2 + zm)) / zm**3,
            (-4 - 3 * zm - zm**2 + ez * (4 - zm)) / zm**3,
        ]
        got = etdrk4_weights(np.array([z]), 1.0)[3:]
        for g, e in zip(got, exact, strict=True):
            assert abs(complex(g[0]) - complex(e)) <= 1e-13 * abs(complex(e))


def test_linear_modes_follow_the_exact_time_dependent_exponential():
    c = TDGLCoefficients(
        sigma_c=0.7,
        D=0.01,
        beta_bar=0.0,
        D1="0.005 + 0.02*exp(-2*tau)",
        D2={"tau": [0.0, 0.05, 0.15], "values": [0.01, 0.004, 0.0]},
        eps=2.0 / 189.0,
        kelvin="none",
    )
    grid = default_grid((16, 12))
    rng = np.random.default_rng(3)
    a0 = rng.normal(size=grid.shape) + 1j * rng.normal(size=grid.shape)
    a0_hat = np.fft.fftn(a0)
    state = pde.ScalarField(grid, a0, dtype=complex)
    tau = 0.2  # short enough that every mode stays far above round-off
    res = HybridTDGL3(c).solve(state, t_range=tau, dt=0.02, solver="etdrk4", tracker=None)
    kx = 2 * np.pi * np.fft.fftfreq(16, d=grid.discretization[0])
    kz = 2 * np.pi * np.fft.fftfreq(12, d=grid.discretization[1])
    KX, KZ = np.meshgrid(kx, kz, indexing="ij")
    i1 = 0.005 * tau + 0.01 * (1 - np.exp(-2 * tau))  # int D1
    i2 = 0.5 * 0.05 * (0.01 + 0.004) + 0.5 * 0.1 * 0.004  # int of the D2 table (0 after 0.15)
    ok = (np.abs(KX) < np.pi / grid.discretization[0] - 1e-9) & (
        np.abs(KZ) < np.pi / grid.discretization[1] - 1e-9
    )  # the odd first derivative has no Nyquist mode
    expo = 0.7 * tau - (i1 * KX**2 + i2 * KX * KZ + 0.01 * tau * KZ**2)
    exact = np.exp(expo) * a0_hat
    got = np.fft.fftn(res.data)
    assert np.abs(exact[ok]).min() > 1e-3 * np.abs(a0_hat).max()
    rel = np.abs(got - exact)[ok] / np.abs(exact)[ok]
    assert rel.max() < 1e-10
    nyq = ~ok  # Nyquist modes: no mixed term, D1/D terms as for the other modes
    expo_n = 0.7 * tau - (i1 * KX**2 + 0.01 * tau * KZ**2)
    np.testing.assert_allclose(got[nyq], np.exp(expo_n[nyq]) * a0_hat[nyq], rtol=1e-10)


def test_uniform_cubic_matches_closed_form_stuart_landau():
    sigma, beta = 1.3, -0.8
    c = TDGLCoefficients(
        sigma_c=sigma, D=0.1, beta_bar=beta, D1=0.2, D2=0.05, eps=2.0 / 189.0, kelvin="none"
    )
    grid = default_grid((4, 4))
    a0 = 0.05 * np.exp(0.4j)
    state = pde.ScalarField(grid, a0, dtype=complex)
    tau = 3.0
    res = HybridTDGL3(c).solve(state, t_range=tau, dt=0.01, solver="etdrk4", tracker=None)
    r0 = abs(a0) ** 2
    g = np.exp(2 * sigma * tau)
    r = r0 * g / (1 - beta / sigma * r0 * (g - 1))
    exact = a0 * np.sqrt(r / r0)
    assert np.max(np.abs(res.data - exact)) / abs(exact) < 1e-8


def test_uniform_quintic_matches_high_accuracy_ode_solution():
    sigma, beta, gamma, eps = 0.5, 1.0, -2.0, 0.5  # subcritical: beta > 0, gamma < 0
    c = TDGLCoefficients(
        sigma_c=sigma, D=0.1, beta_bar=beta, gamma_bar=gamma, eps=eps, kelvin="none"
    )
    grid = default_grid(4)
    a0 = 0.1 + 0.05j
    tau = 4.0
    res = HybridTDGL5(c).solve(
        pde.ScalarField(grid, a0, dtype=complex),
        t_range=tau,
        dt=0.005,
        solver="etdrk4",
        tracker=None,
    )

    def f(t, y):
        a = y[0] + 1j * y[1]
        r = sigma * a + beta * a * abs(a) ** 2 + eps * gamma * a * abs(a) ** 4
        return [r.real, r.imag]

    sol = solve_ivp(f, (0, tau), [a0.real, a0.imag], method="DOP853", rtol=1e-13, atol=1e-15)
    ref = sol.y[0, -1] + 1j * sol.y[1, -1]
    assert abs(ref) > 0.5  # it reached the large-amplitude branch
    assert np.max(np.abs(res.data - ref)) / abs(ref) < 1e-8


def test_fourth_order_in_dt_on_a_nonlinear_2d_problem(coeffs, smooth):
    state = smooth(default_grid((16, 16)), amp=0.6)
    eq = HybridTDGL5(coeffs)
    kw = dict(t_range=1.0, solver="etdrk4", tracker=None, symbols="finite-difference")
    ref = eq.solve(state, dt=1 / 640, **kw).data
    dts = np.array([1 / 5, 1 / 10, 1 / 20, 1 / 40])
    errs = [np.linalg.norm(eq.solve(state, dt=dt, **kw).data - ref) for dt in dts]
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert abs(slope - 4) < 0.3, (slope, errs)


def test_spatial_error_decays_spectrally_for_a_smooth_solution():
    c = TDGLCoefficients(sigma_c=1.0, D=0.05, beta_bar=-1.0, eps=2.0 / 189.0, kelvin="none")
    kw = dict(t_range=0.5, dt=0.01, solver="etdrk4", tracker=None)

    def run(n):
        grid = default_grid(n)
        z = grid.axes_coords[0]
        a = 0.5 * np.exp(1j * np.pi * z) / (1.2 - np.cos(np.pi * z))  # analytic, all modes
        return HybridTDGL3(c).solve(pde.ScalarField(grid, a, dtype=complex), **kw)

    def modes(field, kmax):
        # Fourier coefficients c_k = <A e^{-i k pi zeta}> using the cell-centre coordinates
        z = field.grid.axes_coords[0]
        ks = np.arange(-kmax, kmax + 1)
        return np.exp(-1j * np.pi * np.outer(ks, z)) @ field.data / z.size

    ref = modes(run(128), 40)
    errs = []
    for n in (8, 16, 32):
        kmax = n // 2 - 1
        got = modes(run(n), kmax)
        diff = ref.copy()
        diff[40 - kmax : 40 + kmax + 1] -= got
        errs.append(np.linalg.norm(diff))
    # exponential convergence: the error exponent doubles with n (algebraic would be 2^-p)
    assert errs[1] < 1e-2 * errs[0] and errs[2] < 1e-4 * errs[1], errs  # noqa: PT018


def test_matches_builtin_runge_kutta_on_the_same_discretisation(coeffs, smooth):
    state = smooth(default_grid((12, 12)), amp=0.5)
    eq = HybridTDGL5(coeffs)
    ours = eq.solve(
        state, t_range=0.5, dt=0.01, solver="etdrk4", tracker=None, symbols="finite-difference"
    )
    rk = eq.solve(state, t_range=0.5, dt=1e-3, solver="runge-kutta", backend="numpy", tracker=None)
    assert np.linalg.norm(ours.data - rk.data) / np.linalg.norm(rk.data) < 1e-8


def test_adaptive_steps_keep_the_error_near_the_tolerance(coeffs, smooth):
    state = smooth(default_grid((16, 16)), amp=0.6)
    eq = HybridTDGL3(coeffs)
    ref = eq.solve(state, t_range=1.0, dt=1e-3, solver="etdrk4", tracker=None)
    res, info = eq.solve(
        state,
        t_range=1.0,
        dt=0.5,
        solver="etdrk4",
        adaptive=True,
        tolerance=1e-7,
        tracker=None,
        ret_info=True,
    )
    err = np.max(np.abs(res.data - ref.data))
    assert err < 1e-6
    assert info["solver"]["steps"] < 100  # it did take large steps


def test_pypde_trackers_and_storage_work_with_the_solver(coeffs, tmp_path, smooth):
    state = smooth(default_grid((8, 8)))
    eq = HybridTDGL3(coeffs)
    storage = pde.FileStorage(tmp_path / "a.h5")
    stats = AmplitudeStatisticsTracker(0.1, projection_times=[0.25])
    eq.solve(state, t_range=0.5, dt=0.01, solver="etdrk4", tracker=[stats, storage.tracker(0.1)])
    read = pde.FileStorage(tmp_path / "a.h5", write_mode="readonly")
    assert len(read) == 6
    assert np.iscomplexobj(read[-1].data)
    np.testing.assert_allclose(read.times, np.arange(6) * 0.1, atol=1e-9)
    assert stats.table["tau"].size == 7  # 6 regular + the projection time
    assert stats.projections["tau"] == pytest.approx([0.25], abs=1e-9)


def test_solver_follows_pypde_conventions(coeffs, smooth):
    from pde.solvers import Controller

    from shearband.tdgl import ETDRK4Solver

    state = smooth(default_grid((8, 8)))
    eq = HybridTDGL3(coeffs)
    solver = ETDRK4Solver(eq)
    # py-pde's defaults (issue 15: they were 1e-6 and 1)
    assert (solver.tolerance, solver.dt_min, solver.dt_max) == (1e-4, 1e-10, 1e10)
    assert solver.dt_default == 1e-3
    res = Controller(solver, t_range=0.1, tracker=None).run(state, dt=0.01)
    # the backend is py-pde's: "auto" picked numba, info holds its info dict
    assert solver.backend.name == "numba"
    assert solver.info["backend"] == solver.backend.info
    assert solver.info["post_step_data"] is None
    assert solver.info["steps"] == 10
    assert not solver.info["stochastic"]
    # the numpy backend runs the same arithmetic
    s_np = ETDRK4Solver(eq, backend="numpy")
    res_np = Controller(s_np, t_range=0.1, tracker=None).run(state, dt=0.01)
    assert s_np.info["backend"]["name"] == "numpy"
    np.testing.assert_allclose(res_np.data, res.data, rtol=0, atol=1e-14)
    # adaptive runs report py-pde's dt statistics
    _, info = eq.solve(
        state, t_range=0.5, dt=0.01, solver="etdrk4", adaptive=True, tracker=None, ret_info=True
    )
    assert info["solver"]["dt_adaptive"]
    assert info["solver"]["dt_statistics"]["count"] > 0


def test_solver_refuses_pypdes_numba_mpi_backend(coeffs, smooth):
    """py-pde's numba_mpi backend (the ``mpi`` extra) is refused, naming the two it offers."""
    pytest.importorskip("numba_mpi")  # py-pde loads its numba_mpi backend from it
    from pde.solvers import Controller

    from shearband.tdgl import ETDRK4Solver

    state = smooth(default_grid((8, 8)))
    eq = HybridTDGL3(coeffs)
    with pytest.raises(NotImplementedError, match="numba and numpy backends"):
        Controller(ETDRK4Solver(eq, backend="numba_mpi"), t_range=0.1, tracker=None).run(state)


def test_a_post_step_hook_runs_py_pdes_loop_with_the_same_steps(coeffs, smooth):
    class Hooked(HybridTDGL3):
        def make_post_step_hook(self, state, backend="numpy"):
            def hook(state_data, t, n):
                return state_data, n + 1

            return hook, 0

    state = smooth(default_grid((8, 8)))
    kw = dict(t_range=0.3, dt=0.01, solver="etdrk4", tracker=None, ret_info=True)
    plain, _ = HybridTDGL3(coeffs).solve(state, **kw)
    hooked, info = Hooked(coeffs).solve(state, **kw)
    assert info["solver"]["post_step_data"] == 30  # called after every step
    np.testing.assert_allclose(hooked.data, plain.data, rtol=0, atol=1e-14)


class _InnerStepperProbe(pde.solvers.EulerSolver):
    """py-pde's Euler solver that records the backends its ``_make_inner_stepper`` ran on."""

    name = "_inner_stepper_probe"

    def _make_inner_stepper(self, state):
        self.calls = [*getattr(self, "calls", []), self.backend.name]
        return super()._make_inner_stepper(state)


@pytest.mark.parametrize(("backend", "hook_called"), [("numba", False), ("numpy", True)])
def test_py_pdes_numba_backend_bypasses_the_inner_stepper_hook(backend, hook_called):
    """Why ``ETDRK4Solver.make_stepper`` is overridden (its docstring): py-pde's numba backend
    compiles its own loop around ``_make_single_step_fixed_dt`` and never calls
    ``_make_inner_stepper``.  If this fails for numba, py-pde now calls the hook there: drop the
    override and let py-pde's ``SolverBase.make_stepper`` run.
    """
    state = pde.ScalarField.random_uniform(pde.CartesianGrid([[0, 1]], 8, periodic=True), rng=1)
    solver = _InnerStepperProbe(pde.DiffusionPDE(), backend=backend, adaptive=False)
    solver.make_stepper(state, dt=1e-3)(state, 0.0, 1e-3)
    assert solver.backend.name == backend
    calls = getattr(solver, "calls", [])
    assert bool(calls) is hook_called, (pde.__version__, calls)
