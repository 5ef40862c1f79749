"""The hybrid TDGL in Lees-Edwards (sheared) coordinates: operators, scheme, frames."""

import numpy as np
import pde
import pytest

from shearband.params import ContactLaw
from shearband.tdgl import (
    HybridTDGL3,
    HybridTDGL5,
    TDGLCoefficients,
    default_grid,
    to_dem_grid,
    to_lab_frame,
    to_sheared_frame,
    to_slow_grid,
)

E_DEM = ContactLaw.from_u_units().restitution


def _plane_wave(grid, m, n, amp=1.0):
    xi, ze = np.meshgrid(*grid.axes_coords, indexing="ij")
    return pde.ScalarField(grid, amp * np.exp(1j * np.pi * (m * xi + n * ze)), dtype=complex)


def _label(data, m, n):
    hat = np.fft.fftn(data) / data.size
    return hat[m % data.shape[0], n % data.shape[1]]


@pytest.mark.parametrize(("m", "n"), [(1, 2), (-2, 1), (3, -3)])
def test_single_kelvin_mode_follows_the_quadratic_integrating_factor_to_1e_8(m, n):
    eps, sigma, D = 2 / 189, -0.15, 0.0393
    c = TDGLCoefficients(sigma_c=sigma, D=D, beta_bar=-1.0, eps=eps, kelvin="quadratic")
    grid = default_grid((16, 16))
    state = _plane_wave(grid, m, n, 1e-3)  # amplitude small: the cubic term is < 1e-6
    c0 = _label(state.data, m, n)
    storage = pde.MemoryStorage()
    HybridTDGL3(c.replace(beta_bar=0.0)).solve(
        state,
        t_range=1.0,
        dt=0.01,
        solver="etdrk4",
        tracker=[storage.tracker([0.02, 0.1, 0.3, 1.0])],
    )
    k, p = np.pi * m, np.pi * n
    for t, f in zip(storage.times, storage, strict=True):
        lam = sigma * t - D * (p**2 * t - p * k * t**2 / eps + k**2 * t**3 / (3 * eps**2))
        got = _label(f.data, m, n) / c0
        # relative 1e-8 while the mode is above the FFT round-off of the interrupts
        if lam > -25:
            assert abs(got / np.exp(lam) - 1) < 1e-8, (t, got, np.exp(lam))
        else:
            assert abs(got) < 1e-10


@pytest.mark.parametrize(("nu0", "box"), [(0.18, 189.0), (0.30, 60.0)])
def test_single_kelvin_mode_follows_the_theory_kelvin_amplitude_with_the_exact_operator(nu0, box):
    from shearband.theory import BaseState, compute_coefficients
    from shearband.theory.kelvin import kelvin_log_amplitude

    rec = compute_coefficients(nu0, E_DEM, 2 / box, kelvin=False)
    c = TDGLCoefficients.from_theory(rec).replace(kelvin="exact", beta_bar=0.0)
    grid = default_grid((8, 8))
    base = BaseState(nu0, E_DEM, 2 / box)
    taus = [0.01, 0.05, 0.1, 0.3, 0.6, 1.0]
    for m, n in [(1, 0), (-1, 2), (2, -1)]:
        state = _plane_wave(grid, m, n)
        c0 = _label(state.data, m, n)
        storage = pde.MemoryStorage()
        HybridTDGL3(c).solve(
            state, t_range=1.0, dt=0.01, solver="etdrk4", tracker=[storage.tracker(taus)]
        )
        lam, _ = kelvin_log_amplitude(base, np.pi * m, rec.q_c + np.pi * n, np.array(taus))
        got = np.array([abs(_label(f.data, m, n) / c0) for f in storage])
        alive = lam > -25  # above the FFT round-off of the interrupts
        assert np.all(np.abs(got[alive] / np.exp(lam[alive]) - 1) < 1e-6), (got, np.exp(lam))
        assert np.all(got[~alive] < 1e-10)


def test_k0_sector_reproduces_the_1d_tdgl_exactly():
    c = TDGLCoefficients(
        sigma_c=0.8, D=0.05, beta_bar=-1.0, gamma_bar=-0.5, eps=0.02, kelvin="none"
    )
    q = c.replace(kelvin="quadratic")
    g1, g2 = default_grid((32,)), default_grid((8, 32))
    z = g1.axes_coords[0]
    a1 = pde.ScalarField(
        g1, 0.3 * np.exp(1j * np.pi * z) + 0.1 * np.cos(2 * np.pi * z), dtype=complex
    )
    a2 = pde.ScalarField(g2, np.broadcast_to(a1.data, (8, 32)).copy(), dtype=complex)
    kw = {"t_range": 2.0, "dt": 0.01, "solver": "etdrk4", "tracker": None}
    r1 = HybridTDGL5(c).solve(a1, **kw)
    r2 = HybridTDGL5(q).solve(a2, **kw)
    assert np.max(np.abs(r2.data.mean(axis=0) - r1.data)) < 1e-12
    assert np.max(np.abs(r2.data - r2.data.mean(axis=0))) < 1e-12


def _order(errors, dts):
    return np.polyfit(np.log(dts), np.log(errors), 1)[0]


def _start(grid):
    xi, ze = np.meshgrid(*grid.axes_coords, indexing="ij")
    a = 0.4 * np.exp(1j * np.pi * ze) * (1 + 0.3 * np.cos(np.pi * xi) + 0.2j * np.sin(np.pi * xi))
    return pde.ScalarField(grid, a, dtype=complex)


def test_etdrk4_is_fourth_order_in_dt_with_the_quadratic_lees_edwards_operator():
    c = TDGLCoefficients(sigma_c=2.0, D=0.05, beta_bar=-3.0, eps=0.2, kelvin="quadratic")
    grid = default_grid((16, 16))
    state = _start(grid)
    eq = HybridTDGL3(c)
    kw = {"t_range": 0.4, "solver": "etdrk4", "tracker": None}
    ref = eq.solve(state, dt=0.4 / 512, **kw).data
    dts = np.array([0.4 / 8, 0.4 / 16, 0.4 / 32])
    err = [np.max(np.abs(eq.solve(state, dt=d, **kw).data - ref)) for d in dts]
    assert abs(_order(err, dts) - 4) < 0.3, err


def test_etdrk4_is_fourth_order_in_dt_with_the_exact_kelvin_operator():
    from shearband.theory import compute_coefficients

    rec = compute_coefficients(0.30, E_DEM, 2 / 60, kelvin=False)
    c = TDGLCoefficients.from_theory(rec).replace(kelvin="exact", beta_bar=-20.0)
    grid = default_grid((8, 8))
    state = _start(grid)
    eq = HybridTDGL3(c)
    kw = {"t_range": 0.08, "solver": "etdrk4", "tracker": None}
    ref = eq.solve(state, dt=0.08 / 256, **kw).data
    dts = np.array([0.08 / 4, 0.08 / 8, 0.08 / 16])
    err = [np.max(np.abs(eq.solve(state, dt=d, **kw).data - ref)) for d in dts]
    assert abs(_order(err, dts) - 4) < 0.3, err


def test_far_sheared_modes_give_finite_weights_and_no_nan_late():
    from shearband.tdgl.kelvin_weights import kelvin_step_weights
    from shearband.tdgl.operators import QuadraticKelvinOperator

    grid = default_grid((32, 32))
    op = QuadraticKelvinOperator(0.5, 0.04, 2 / 189, grid)
    for t in (0.0, 1.0, 20.0, 200.0):
        w = kelvin_step_weights(op.kernel_args(), t, 0.05, 32 * 32)
        for x in w:
            assert np.all(np.isfinite(x))
        _e, _e2, _e3, q1, q2, f1, f2, f3 = (x.reshape(32, 32) for x in w)
        # bounded by the weights of an undamped mode (the rates are <= sigma_c)
        bound = 0.05 * np.exp(0.5 * 0.05)
        assert np.all(np.abs(f1) + np.abs(f2) + np.abs(f3) <= 2 * bound)
        assert np.all(np.abs(q1) <= bound)
        assert np.all(np.abs(q2) <= bound)
    # the k = 0 labels keep their layering rate at any tau
    lf = op.log_factor(200.0, 200.05)
    p = 2 * np.pi * np.fft.fftfreq(32, d=2 / 32)
    assert np.allclose(lf[0], 0.05 * (0.5 - 0.04 * p**2), rtol=1e-12)


def test_quadratic_weights_match_the_constant_operator_weights_when_nothing_is_sheared():
    # k = 0 labels have a constant rate: the weights must equal Kassam-Trefethen's
    from shearband.tdgl.etdrk4 import etdrk4_weights
    from shearband.tdgl.kelvin_weights import kelvin_step_weights
    from shearband.tdgl.operators import QuadraticKelvinOperator

    grid = default_grid((16,))
    op = QuadraticKelvinOperator(0.5, 0.3, 0.01, grid)
    p = 2 * np.pi * np.fft.fftfreq(16, d=2 / 16)
    lin = 0.5 - 0.3 * p**2
    for h in (0.01, 0.3):
        e, e2, e3, q1, q2, f1, f2, f3 = kelvin_step_weights(op.kernel_args(), 3.0, h, 16)
        E, E2, Q, F1, F2, F3 = etdrk4_weights(lin.astype(complex), h)
        for a, b in ((e, E), (e2, E2), (e3, E2), (q1, Q), (q2, Q), (f1, F1), (f2, F2), (f3, F3)):
            assert np.allclose(a, b, rtol=1e-12, atol=1e-15 * h)


def _weight_errors(w, ref):
    """Errors of the weights relative to their natural scales (|E|, |Q|, |Q1 E3| + |Q2|)."""
    e_scale = [np.abs(ref[j]) for j in range(3)]
    q1, q2 = np.abs(ref[3]), np.abs(ref[4])
    f_scale = q1 * np.abs(ref[2]) + q2
    scales = [*e_scale, q1, q2, f_scale, f_scale, f_scale]
    out = []
    for x, y, sc in zip(w, ref, scales, strict=True):
        ok = sc > 1e-250
        out.append(float(np.max(np.abs(x - y)[ok] / sc[ok])))
    return out


@pytest.mark.parametrize(
    ("sigma", "D", "h", "symbols"),
    [
        (12.0, 1.0, 0.01, "spectral"),
        (-0.15, 0.0393, 0.05, "finite-difference"),
        (0.5 + 0.3j, 0.04 + 0.02j, 0.05, "spectral"),
    ],
)
def test_quadratic_weights_agree_with_a_refined_quadrature_to_1e_10(sigma, D, h, symbols):
    from shearband.tdgl.kelvin_weights import kelvin_step_weights
    from shearband.tdgl.operators import QuadraticKelvinOperator

    grid = default_grid((64, 64))
    op = QuadraticKelvinOperator(sigma, D, 2 / 189, grid, symbols)
    for t in (0.0, 0.1, 1.0, 20.0):
        w = kelvin_step_weights(op.kernel_args(), t, h, 64 * 64)
        ref = kelvin_step_weights(op.kernel_args(), t, h, 64 * 64, refine=6)
        assert max(_weight_errors(w, ref)) < 1e-10, (t, _weight_errors(w, ref))


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
def test_quadratic_weights_agree_with_scipy_quad_of_the_closed_form_exponent():
    from scipy.integrate import quad

    from shearband.tdgl.kelvin_weights import kelvin_step_weights
    from shearband.tdgl.operators import QuadraticKelvinOperator

    sigma, D, eps, h = 12.0, 1.0, 2 / 189, 0.01
    grid = default_grid((64, 64))
    op = QuadraticKelvinOperator(sigma, D, eps, grid)
    rng = np.random.default_rng(3)
    for t in (0.0, 0.07, 1.0):
        w = kelvin_step_weights(op.kernel_args(), t, h, 64 * 64)
        for i in rng.choice(64 * 64, size=12, replace=False):
            k, p = op.k[i], op.p[i]

            def lam(v, te, k=k, p=p):  # int_{te - v}^{te} (sigma - D (p - k u/eps)^2) du
                qe, kap = p - k * te / eps, k / eps
                return (sigma - D * qe**2) * v - D * qe * kap * v**2 - D * kap**2 * v**3 / 3

            def integral(g, te, lam=lam, t=t):  # over [te - h/2, te], in v = te - s
                pts = np.geomspace(1e-12, h / 2, 30)[:-1]
                f = lambda v: np.exp(lam(v, te)) * g((te - v - t) / h)  # noqa: E731
                return quad(f, 0, h / 2, points=pts, limit=500, epsabs=0, epsrel=1e-11)[0]

            one = lambda x: 1.0  # noqa: E731
            l3 = lambda x: x * (2 * x - 1)  # noqa: E731
            q1 = integral(one, t + h / 2)
            q2 = integral(one, t + h)
            f3 = integral(l3, t + h / 2) * np.exp(lam(h / 2, t + h)) + integral(l3, t + h)
            assert abs(w[3][i] - q1) < 1e-9 * q1, (t, k, p)
            assert abs(w[4][i] - q2) < 1e-9 * q2, (t, k, p)
            assert abs(w[7][i] - f3) < 1e-9 * (q1 + q2), (t, k, p)


def test_lab_and_sheared_frames_round_trip_to_roundoff_and_keep_the_xi_mean():
    grid = default_grid((32, 16))
    rng = np.random.default_rng(1)
    a = pde.ScalarField(grid, rng.normal(size=(32, 16)) + 1j * rng.normal(size=(32, 16)))
    tau, eps = 0.37, 2 / 189
    lab = to_lab_frame(a, tau, eps)
    back = to_sheared_frame(lab, tau, eps)
    assert np.max(np.abs(back.data - a.data)) < 1e-12
    assert np.allclose(lab.data.mean(axis=0), a.data.mean(axis=0), atol=1e-13)
    # a sheared label (k, p) is the lab wave (k, p - k tau/eps) (exact for a grid wave)
    m, n = 1, 3
    e2 = 0.37 / 2  # k tau/eps = 2 pi for k = pi: the lab label is an integer one
    w = _plane_wave(grid, m, n)
    lab_w = to_lab_frame(w, 0.37, e2)
    assert np.max(np.abs(lab_w.data - _plane_wave(grid, m, n - 2).data)) < 1e-12


def test_dem_and_slow_grids_relabel_the_same_cells():
    L = 60.0
    eps = 2 / L
    dem = pde.CartesianGrid([(0, L), (0, L)], [12, 12], periodic=True)
    f = pde.ScalarField.random_uniform(dem, rng=np.random.default_rng(0))
    s = to_slow_grid(f, eps)
    assert s.grid.axes_bounds == ((-1.0, 1.0), (-1.0, 1.0))
    assert np.allclose(s.grid.axes_coords[0], eps * (dem.axes_coords[0] - L / 2))
    back = to_dem_grid(s, eps)
    assert np.array_equal(back.data, f.data)
    assert back.grid.axes_bounds == dem.axes_bounds
    fine = to_dem_grid(s, eps, shape=(24, 24))
    assert np.allclose(to_slow_grid(fine, eps, shape=(12, 12)).data, f.data, atol=1e-12)
    with pytest.raises(ValueError, match="expected"):
        to_slow_grid(f, 2 / 50)


@pytest.mark.parametrize("nu0", [0.18, 0.30, 0.35])
def test_theory_record_runs_by_default_with_the_lees_edwards_operator(nu0, tmp_path):
    import json

    from shearband.io import dumps
    from shearband.tdgl.run import initial_state, run_tdgl
    from shearband.theory import compute_coefficients

    rec = compute_coefficients(nu0, E_DEM, 2 / 189)
    c = TDGLCoefficients.from_theory(rec)
    assert c.kelvin == "quadratic"
    assert c.D1.is_zero
    assert "taylor_D1_table" in c.extra
    path = tmp_path / "c.json"
    path.write_text(dumps(rec.to_dict(), indent=2))  # what `shearband coeffs --json` prints
    c2 = TDGLCoefficients.from_json(path)
    assert c2.kelvin == "quadratic"
    order = 3 if c.beta_bar < 0 else 5
    state = initial_state(default_grid((16, 16)), "noise", 0.01, 0)
    res = run_tdgl(c2, state, t_range=0.5, dt=0.01, order=order, out=tmp_path / "a.h5")
    assert res.ok
    assert np.all(np.isfinite(res.state.data))
    info = pde.FileStorage(tmp_path / "a.h5", write_mode="readonly").info
    assert info["frame"] == "sheared"
    assert info["kelvin"] == "quadratic"
    json.loads(json.dumps(c2.to_dict()))


def test_scene_start_from_a_2d_dem_density_keeps_its_streamwise_structure():
    from shearband.compare.amplitude import density_scale
    from shearband.compare.start import start_amplitude

    L, nu0, eps = 60.0, 0.3, 2 / 60.0
    c = TDGLCoefficients(
        sigma_c=-0.3,
        D=0.02,
        beta_bar=-1.0,
        eps=eps,
        q_c=np.pi,
        nu0=nu0,
        kelvin="quadratic",
        eigenvector={"nu": [np.sqrt(eps), 0], "u": [0, 0], "w": [0, 0], "theta": [0, 0]},
    )
    dem = pde.CartesianGrid([(0, L), (0, L)], [16, 16], periodic=True)
    x, y = np.meshgrid(*dem.axes_coords, indexing="ij")
    a = 0.1 * (1 + 0.5 * np.cos(2 * np.pi * x / L))  # a layer modulated along x
    nu = pde.ScalarField(dem, nu0 * (1 + a * np.cos(2 * np.pi * (y - L / 2) / L)))
    grid = default_grid((16, 16))
    scale = density_scale(c)
    st = start_amplitude(nu, c, shape=(16, 16), tau=0.0, modes=4)
    xi = grid.axes_coords[0]
    # envelope magnitude follows the streamwise modulation: |A| ~ a(xi) / (2 |scale|)
    want = 0.1 * (1 - 0.5 * np.cos(np.pi * xi)) / (2 * abs(scale))  # x = L (xi + 1)/2
    assert np.allclose(np.abs(st.data).mean(axis=1), want, rtol=1e-10)
    # at tau0 > 0 the state is the sheared-frame field of the same lab envelope
    st2 = start_amplitude(nu, c, shape=(16, 16), tau=0.2, modes=4)
    assert np.allclose(to_lab_frame(st2, 0.2, eps).data, st.data, atol=1e-12)


def test_numpy_and_numba_backends_agree_with_the_lees_edwards_operator():
    # both take the weights from the compiled kelvin_weights kernels (docs/tdgl.md); the
    # stage arithmetic and the nonlinearity are numpy expressions on the numpy backend
    c = TDGLCoefficients(sigma_c=2.0, D=0.05, beta_bar=-3.0, gamma_bar=-1.0, eps=0.2, kelvin="none")
    grid = default_grid((16, 16))
    state = _start(grid)
    kw = {"t_range": 0.2, "dt": 0.02, "solver": "etdrk4", "tracker": None}
    eq = HybridTDGL5(c.replace(kelvin="quadratic"))
    a = eq.solve(state, backend="numba", **kw).data
    b = eq.solve(state, backend="numpy", **kw).data
    assert np.max(np.abs(a - b)) < 1e-12


def _exact_problem():
    from shearband.theory import compute_coefficients

    rec = compute_coefficients(0.30, E_DEM, 2 / 60, kelvin=False)
    c = TDGLCoefficients.from_theory(rec).replace(kelvin="exact", beta_bar=-20.0)
    return c, _start(default_grid((8, 8)))


def test_one_equation_solved_twice_gives_what_two_fresh_equations_give():
    from shearband.tdgl import GuardTracker

    c, state = _exact_problem()

    def run(eq, t_end):
        guard = GuardTracker(interrupts=0.02)
        kw = {"dt": 0.01, "solver": "etdrk4", "tracker": [guard]}
        return eq.solve(state, t_range=t_end, **kw).data, guard.history

    eq = HybridTDGL3(c)
    attrs = {k: v for k, v in vars(eq).items() if k != "diagnostics"}  # py-pde's own record
    long_run, short_run = run(eq, 0.16), run(eq, 0.08)
    for got, t_end in ((long_run, 0.16), (short_run, 0.08)):
        fresh = run(HybridTDGL3(c), t_end)
        assert np.array_equal(got[0], fresh[0])
        assert got[1] == fresh[1]  # the guard's checks (its allowed growth) too
    assert {k: v for k, v in vars(eq).items() if k != "diagnostics"} == attrs


def test_the_exact_operators_tables_end_at_the_horizon_the_solve_passes():
    from shearband.tdgl.spectral import ETDRK4Solver

    c, state = _exact_problem()
    eq = HybridTDGL3(c)
    kw = {"t_range": 0.08, "dt": 0.01, "tracker": None}
    by_name = eq.solve(state, solver="etdrk4", **kw).data
    explicit = eq.solve(state, solver=ETDRK4Solver, horizon=0.08, **kw).data
    assert np.array_equal(by_name, explicit)
    longer = eq.solve(state, solver=ETDRK4Solver, horizon=0.5, **kw).data
    assert not np.array_equal(by_name, longer)  # the horizon is seen (tables of other steps)
    # the operator is built for the horizon it is given, nothing else
    grid = state.grid
    assert eq.kelvin_operator(grid, horizon=0.08).horizon == 0.08
    assert np.max(eq.kelvin_operator(grid, horizon=0.5).table_horizon) > 0.08
    with pytest.raises(NotImplementedError, match="etdrk4"):
        eq.evolution_rate(state, 0.0)
