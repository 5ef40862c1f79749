"""py-pde's own solver, tracker and storage tests, ported to the hybrid TDGL.

Each test below is one of py-pde 0.59's tests (``tests/solvers``, ``tests/trackers``,
``tests/storage``, the hook tests of ``tests/pdes/test_pde_class.py`` and
``tests/test_integration.py``; named ``test_<py-pde name>``) with py-pde's PDE replaced by a
hybrid TDGL equation that does the same thing (``c' = c`` is ``sigma_c = 1``, the diffusion
equation is ``D = 1``, ...) on a periodic grid, and the same assertions.  Every test runs
with py-pde's ``runge-kutta`` and with ``etdrk4``; both must pass.  Where an assertion
cannot apply to an exponential integrator it says so next to it.  The table of the port is
in ``docs/tdgl.md`` ("py-pde's test suite on the TDGL").
"""

from __future__ import annotations

import os
import pickle

import numpy as np
import pde
import pytest
from pde import FieldCollection, FileStorage, MemoryStorage, ScalarField
from pde.solvers import Controller, RungeKuttaSolver, registered_solvers
from pde.trackers import registered_trackers, trackers
from pde.trackers.base import TrackerBase
from pde.trackers.interrupts import ConstantInterrupts
from pde.visualization.movies import Movie
from scipy.special import erf

from shearband.tdgl import ETDRK4Solver, HybridTDGL3, TDGLCoefficients, default_grid

SOLVERS = ["runge-kutta", "etdrk4"]
BACKENDS = ["numpy", "numba"]


def tdgl(cls=HybridTDGL3, *, allow_unbounded=False, **coeffs):
    """A hybrid TDGL equation with the given coefficients (zero by default)."""
    c = {"sigma_c": 0.0, "D": 0.0, "beta_bar": 0.0, "eps": 2.0 / 189.0, "kelvin": "none", **coeffs}
    return cls(TDGLCoefficients(**c), allow_unbounded=allow_unbounded)


def field(grid, data):
    return ScalarField(grid, data, dtype=complex)


def solver_class(name):
    return RungeKuttaSolver if name == "runge-kutta" else ETDRK4Solver


def fd(solver):
    """etdrk4 on py-pde's finite-difference discretisation (compared with exact FD results)."""
    return {"symbols": "finite-difference"} if solver == "etdrk4" else {}


class HookedTDGL(HybridTDGL3):
    """A hybrid TDGL with a post-step hook (``hook(state_data, t, data) -> (state, data)``)."""

    def __init__(self, hook, data0, **coeffs):
        c = {
            "sigma_c": 0.0,
            "D": 0.0,
            "beta_bar": 0.0,
            "eps": 2.0 / 189.0,
            "kelvin": "none",
            **coeffs,
        }
        super().__init__(TDGLCoefficients(**c))
        self._hook, self._data0 = hook, data0

    def make_post_step_hook(self, state, backend="numpy"):
        data0 = self._data0(state) if callable(self._data0) else self._data0
        return self._hook, data0


class StochasticTDGL(HybridTDGL3):
    """A TDGL that says it is stochastic (py-pde's deterministic solvers must refuse it)."""

    @property
    def is_sde(self):
        return True


# ======================================================================================
# tests/solvers/test_explicit_solvers.py
# ======================================================================================
@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("backend", BACKENDS)
def test_solvers_simple_fixed(solver, backend):
    grid = default_grid(4)
    xs = grid.axes_coords[0]
    state = field(grid, xs)
    eq = tdgl(sigma_c=1.0)  # c' = c
    dt = 0.001
    s = solver_class(solver)(eq, backend=backend, adaptive=False)
    res = Controller(s, t_range=10.0, tracker=None).run(state, dt=dt)
    np.testing.assert_allclose(res.data, xs * np.exp(10), rtol=0.1)
    assert s.info["steps"] == pytest.approx(10 / dt, abs=1)
    assert not s.info.get("dt_adaptive", False)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("backend", BACKENDS)
def test_solvers_simple_adaptive(solver, backend):
    grid = default_grid(4)
    y0 = np.array([1e-3, 1e-3, 1e3, 1e3])
    eq = tdgl(sigma_c=1.0)
    dt = 0.1
    s = solver_class(solver)(eq, backend=backend, adaptive=True, tolerance=1e-1)
    storage = MemoryStorage()
    res = Controller(s, t_range=10.1, tracker=storage.tracker(1.0)).run(field(grid, y0), dt=dt)
    np.testing.assert_allclose(res.data, y0 * np.exp(10.1), rtol=0.02)
    assert s.info["steps"] != pytest.approx(10.1 / dt, abs=1)
    assert s.info["dt_adaptive"]
    # py-pde asserts min dt < 5e-4 for euler (0.05 for runge-kutta, see
    # test_basic_adaptive_solver): a property of an explicit scheme's error on c' = c.
    # ETDRK4 integrates this linear equation exactly (error estimate 0): not applicable;
    # instead its steps grow to the tracker interval (one step per interrupt, and the first
    # from dt = 0.1 up)
    if solver == "runge-kutta":
        assert s.info["dt_statistics"]["min"] < 0.05
    else:
        assert s.info["steps"] <= 13
    assert np.allclose(storage.times, np.arange(11))


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("adaptive", [True, False])
def test_solvers_time_dependent(solver, adaptive):
    # py-pde: y' = 2 sin(t) - y.  TDGL: the longest xi-mode exp(i k xi) of a box of length
    # 20 under D1(tau) = 1 + sin(tau): A = exp(S (tau + 1 - cos tau)) A0, with S the
    # finite-difference symbol of the mode (solved on that discretisation)
    grid = default_grid((8, 2), length=20.0)
    k = 2 * np.pi / 20.0
    s_xx = tdgl().fourier_symbols(grid, "finite-difference")[0][1, 0]
    eq = tdgl(D1="1 + sin(tau)")
    xi = grid.cell_coords[..., 0]
    state = field(grid, np.exp(1j * k * xi))
    dt = 1e-2
    storage = MemoryStorage()
    s = solver_class(solver)(eq, adaptive=adaptive, backend="numpy", **fd(solver))
    Controller(s, t_range=20.0, tracker=storage.tracker(1)).run(state, dt=dt)
    ts = np.ravel(storage.times)
    expect = np.exp(s_xx * (ts + 1 - np.cos(ts)))
    amp = np.array([np.mean(f.data * np.exp(-1j * k * xi)) for f in storage])
    np.testing.assert_allclose(amp, expect, atol=0.05)
    if adaptive:
        assert s.info["steps"] < 20 / dt
    else:
        assert s.info["steps"] == pytest.approx(20 / dt, abs=1)
    assert s.info.get("dt_adaptive", False) == adaptive


@pytest.mark.parametrize("solver", SOLVERS)
def test_stochastic_adaptive_solver(solver):
    state = field(default_grid(16), 0.1)
    s = solver_class(solver)(
        StochasticTDGL(TDGLCoefficients(1, 1, -1, eps=2.0 / 189.0, kelvin="none")), adaptive=True
    )
    with pytest.raises(RuntimeError):
        Controller(s, t_range=1, tracker=None).run(state, dt=1e-2)


@pytest.mark.parametrize("solver", SOLVERS)
def test_unsupported_stochastic_solvers(solver):
    state = field(default_grid(16), 0.1)
    eq = StochasticTDGL(TDGLCoefficients(1, 1, -1, eps=2.0 / 189.0, kelvin="none"))
    with pytest.raises(RuntimeError):
        eq.solve(state, 1, dt=1e-3, solver=solver, tracker=None)


@pytest.mark.parametrize("solver", SOLVERS)
def test_adaptive_solver_nan(solver):
    class MockTDGL(HybridTDGL3):
        """A TDGL whose nonlinearity returns NaN on its second evaluation."""

        evaluations = 0

        def nonlinear_term(self, data):
            MockTDGL.evaluations += 1
            if MockTDGL.evaluations == 2:
                return np.full_like(data, np.nan)
            return super().nonlinear_term(data)

    eq = MockTDGL(
        TDGLCoefficients(sigma_c=1.0, D=0.0, beta_bar=-1.0, eps=2.0 / 189.0, kelvin="none")
    )
    state = field(default_grid(2), 0.0)
    with np.errstate(invalid="ignore"):
        sol, info = eq.solve(
            state,
            1,
            dt=0.1,
            solver=solver,
            backend="numpy",
            tracker=None,
            adaptive=True,
            ret_info=True,
        )
    np.testing.assert_allclose(sol.data, 0)
    assert info["solver"]["dt_statistics"]["max"] > 0.1
    assert info["solver"]["dt_adaptive"]


# ======================================================================================
# tests/solvers/test_generic_solvers.py
# ======================================================================================
def test_solver_registration():
    solvers = registered_solvers()
    assert "etdrk4" in solvers
    assert "runge-kutta" in solvers


@pytest.mark.parametrize("solver", SOLVERS)
def test_solver_in_pde_class(solver):
    state = field(default_grid((16, 16)), np.random.default_rng(0).uniform(-1, 1, (16, 16)))
    tdgl(D=0.01).solve(state, t_range=1, dt=0.01, solver=solver_class(solver), tracker=None)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("backend", BACKENDS)
def test_solvers_complex(solver, backend):
    # py-pde: c' = -i laplace(c) against the real pair (a, b); here D = -i
    grid = default_grid(3)
    r = FieldCollection.scalar_random_uniform(2, grid, labels=["a", "b"])
    c = r["a"] + 1j * r["b"]
    assert c.is_complex
    eq_r = pde.PDE({"a": "laplace(b)", "b": "-laplace(a)"}, bc="periodic")
    res_r = eq_r.solve(r, t_range=1e-2, dt=1e-3, backend="numpy", tracker=None)
    exp_c = res_r[0].data + 1j * res_r[1].data
    eq_c = tdgl(D=complex(0, -1))
    s = solver_class(solver)(eq_c, backend=backend, **fd(solver))
    res_c = Controller(s, t_range=1e-2, tracker=None).run(c, dt=1e-3)
    np.testing.assert_allclose(res_c.data, exp_c, rtol=1e-3, atol=1e-3)


@pytest.mark.parametrize("solver", SOLVERS)
def test_basic_adaptive_solver(solver):
    grid = default_grid(4)
    y0 = np.array([1e-3, 1e-3, 1e3, 1e3])
    dt = 0.1
    s = solver_class(solver)(tdgl(sigma_c=1.0), adaptive=True, tolerance=1e-1)
    storage = MemoryStorage()
    res = Controller(s, t_range=10.1, tracker=storage.tracker(1.0)).run(field(grid, y0), dt=dt)
    np.testing.assert_allclose(res.data, y0 * np.exp(10.1), rtol=0.02)
    assert s.info["steps"] != pytest.approx(10.1 / dt, abs=1)
    assert s.info["dt_adaptive"]
    if solver == "runge-kutta":  # not applicable to etdrk4 (see test_solvers_simple_adaptive)
        assert s.info["dt_statistics"]["min"] < 0.05
    assert np.allclose(storage.times, np.arange(11))


def _periodic_step_solution(x, t=1.0, length=12.0):
    """Diffusion (D = 1) of the periodic step: 1 on (0, L/2), 0 on (-L/2, 0)."""
    w = 2 * np.sqrt(t)
    out = np.zeros_like(x)
    for n in range(-3, 4):
        out += 0.5 * (erf((x - n * length) / w) - erf((x - length / 2 - n * length) / w))
    return out


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("backend", BACKENDS)
def test_deterministic_solver_backend_support(solver, backend):
    # py-pde: heaviside(x) on [-6, 6] diffuses into 0.5 + 0.5 erf(x/2); on the periodic grid
    # the step has a second, falling edge at +-6 (the expected solution includes it)
    eq = tdgl(D=1.0)
    grid = pde.CartesianGrid([[-6, 6]], 32, periodic=True)
    x = grid.axes_coords[0]
    state = field(grid, (x > 0).astype(float))
    result = eq.solve(state, t_range=1, dt=1e-3, solver=solver, backend=backend, tracker=None)
    np.testing.assert_allclose(result.data, _periodic_step_solution(x), atol=1e-2, rtol=1e-2)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("backend", BACKENDS)
def test_adaptive_solver_backend_support(solver, backend):
    eq = tdgl(D=1.0)
    grid = pde.CartesianGrid([[-6, 6]], 32, periodic=True)
    x = grid.axes_coords[0]
    state = field(grid, (x > 0).astype(float))
    result = eq.solve(state, t_range=1, adaptive=True, solver=solver, backend=backend, tracker=None)
    np.testing.assert_allclose(result.data, _periodic_step_solution(x), atol=1e-2, rtol=1e-2)


# ======================================================================================
# tests/solvers/test_controller.py
# ======================================================================================
@pytest.mark.parametrize("solver", SOLVERS)
def test_controller_abort(solver):
    class ErrorException(RuntimeError): ...

    class ErrorTDGL(HybridTDGL3):
        """Its nonlinearity raises after a number of evaluations (t >= 1 in py-pde)."""

        calls = 0

        def nonlinear_term(self, data):
            ErrorTDGL.calls += 1
            if ErrorTDGL.calls > 20:  # 4 per step: at t = 1
                raise ErrorException
            return super().nonlinear_term(data)

    state = field(default_grid(16), 0.0)
    eq = ErrorTDGL(
        TDGLCoefficients(sigma_c=0.0, D=0.0, beta_bar=-1.0, eps=2.0 / 189.0, kelvin="none")
    )
    with pytest.raises(ErrorException):
        eq.solve(state, t_range=2, dt=0.2, solver=solver, backend="numpy", tracker=None)
    assert eq.diagnostics["last_tracker_time"] >= 0
    assert eq.diagnostics["last_state"] == state


# ======================================================================================
# tests/pdes/test_pde_class.py and tests/test_integration.py: post-step hooks
# ======================================================================================
def _set_rows(state_data, t, post_step_data):
    state_data[:5, :] = 1
    return state_data, post_step_data


def _set_rows_stop(state_data, t, post_step_data):
    state_data[:5, :] = 1
    if t > 1:
        raise StopIteration
    return state_data, post_step_data


@pytest.mark.parametrize("solver", SOLVERS)
def test_post_step_hook(solver):
    eq = HookedTDGL(_set_rows, 0.0, D=0.05, D1=0.05)
    state = field(default_grid((10, 10)), 0.0)
    result = eq.solve(state, dt=0.1, t_range=1, solver=solver, backend="numba", tracker=None)
    np.testing.assert_allclose(result.data[:5, :], 1)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("backend", BACKENDS)
def test_post_step_hook_stopiteration(solver, backend):
    eq = HookedTDGL(_set_rows_stop, 0.0, D=0.05, D1=0.05)
    state = field(default_grid((10, 10)), 0.0)
    result = eq.solve(state, dt=0.1, t_range=10, solver=solver, backend=backend, tracker=None)
    np.testing.assert_allclose(result.data[:5, :], 1)
    assert np.all(result.data[5:, :].real > 0)
    assert np.all(result.data[5:, :].real < 1)
    # the hook raises inside the stepper: the controller's clock never advanced
    assert eq.diagnostics["controller"]["t_final"] == 0
    assert eq.diagnostics["solver"]["backend"]["name"] == backend


def _stop_when_large(state_data, t, post_step_data):
    if state_data.real.mean() > 0.7:
        raise StopIteration
    post_step_data += 1
    return state_data, post_step_data


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("backend", BACKENDS)
def test_stop_iteration_hook(solver, backend):
    # py-pde: rate 1 from 0; here c' = c from 0.3 (mean exceeds 0.7 at t = 0.85)
    eq = HookedTDGL(_stop_when_large, 0, sigma_c=1.0)
    storage = MemoryStorage()
    state = field(default_grid(16), 0.3)
    res, info = eq.solve(
        state,
        t_range=1,
        dt=0.01,
        adaptive=False,
        solver=solver,
        backend=backend,
        tracker=[storage.tracker(0.5), trackers.CallbackTracker(lambda s, t: None, 0.1)],
        ret_info=True,
    )
    np.testing.assert_array_less(storage.data[-1].real, res.data.real)
    assert info["controller"]["stop_reason"] == "Tracker raised StopIteration"


def _mean_hook(state_data, t, post_step_data):
    post_step_data = state_data.real.mean()
    return state_data, post_step_data


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("adaptive", [True, False])
def test_custom_data_hook(solver, backend, adaptive):
    eq = HookedTDGL(_mean_hook, 0.0, sigma_c=1.0)  # py-pde: rate 1 from 0; here c' = c from 1
    state = field(default_grid(16), 1.0)
    res, info = eq.solve(
        state,
        t_range=1,
        dt=0.1,
        tracker=None,
        ret_info=True,
        adaptive=adaptive,
        solver=solver,
        backend=backend,
    )
    # py-pde's rate-1 problem is integrated exactly by any scheme (rtol 1e-5); exponential
    # growth is not, by runge-kutta at py-pde's adaptive tolerance 1e-4: rtol 1e-3 here
    np.testing.assert_allclose(res.data, np.e, rtol=1e-3)
    assert info["solver"]["post_step_data"] == pytest.approx(res.data.real.mean())


def _sum_hook(state_data, t, post_step_data):
    post_step_data += state_data
    return state_data, post_step_data


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("backend", BACKENDS)
def test_array_data_hook(solver, backend):
    eq = HookedTDGL(_sum_hook, lambda s: np.zeros_like(s.data), sigma_c=1.0)
    state = field(default_grid(16), 1.0)
    res, info = eq.solve(
        state, t_range=1, dt=0.1, tracker=None, ret_info=True, solver=solver, backend=backend
    )
    np.testing.assert_allclose(res.data, np.e, rtol=1e-5)
    value = np.exp(np.linspace(0.1, 1, 10)).sum()  # the state after each of the 10 steps
    np.testing.assert_allclose(info["solver"]["post_step_data"], value, rtol=1e-5)


# ======================================================================================
# tests/trackers/test_trackers.py
# ======================================================================================
def _random_state(shape, lo=0.2, hi=0.3, seed=0):
    grid = default_grid(shape)
    return field(grid, np.random.default_rng(seed).uniform(lo, hi, grid.shape))


def _abs(state, t=None):
    """py-pde's plot trackers draw real fields: plot |A| of the complex amplitude."""
    return ScalarField(state.grid, np.abs(state.data))


@pytest.mark.parametrize("solver", SOLVERS)
def test_plot_tracker(solver, tmp_path):
    output_file = tmp_path / "img.png"

    def get_title(state, t):
        return f"{state.integral:g} at {t:g}"

    tracker = trackers.PlotTracker(
        output_file=output_file,
        title=get_title,
        interrupts=0.1,
        show=False,
        tight_layout=True,
        transformation=_abs,
    )
    eq = tdgl(D=0.05, D1=0.05)
    eq.solve(
        _random_state((4, 4)),
        t_range=0.5,
        dt=0.005,
        tracker=tracker,
        solver=solver,
        backend="numpy",
    )
    assert output_file.stat().st_size > 0


@pytest.mark.skipif(not Movie.is_available(), reason="no ffmpeg")
@pytest.mark.parametrize("solver", SOLVERS)
def test_plot_movie_tracker(solver, tmp_path):
    output_file = tmp_path / "movie.mov"
    tracker = trackers.PlotTracker(
        movie=output_file, interrupts=0.1, show=False, tight_layout=True, transformation=_abs
    )
    tdgl(D=0.05, D1=0.05).solve(
        _random_state((4, 4)),
        t_range=0.5,
        dt=0.005,
        tracker=tracker,
        solver=solver,
        backend="numpy",
    )
    assert output_file.stat().st_size > 0


@pytest.mark.parametrize("solver", SOLVERS)
def test_trackers(solver):
    times = []

    def store_time(state, t):
        times.append(t)

    def get_sparse_matrix_data(state):
        return {"integral": state.integral}

    with open(os.devnull, "w") as devnull:
        data = trackers.DataTracker(get_sparse_matrix_data, interrupts=0.1)
        tracker_list = [
            trackers.PrintTracker(interrupts=0.1, stream=devnull),
            trackers.CallbackTracker(store_time, interrupts=0.1),
            None,  # should be ignored
            data,
            trackers.PlotTracker(interrupts=0.1, show=False, transformation=_abs),
        ]
        state = _random_state((16, 16))
        tdgl(D=0.01, D1=0.01).solve(
            state, t_range=1, dt=0.005, tracker=tracker_list, solver=solver, backend="numpy"
        )
    assert times == data.times


@pytest.mark.parametrize("solver", SOLVERS)
def test_callback_tracker(solver):
    data = []

    def store_mean_data(state):
        data.append(state.average)

    def get_mean_data(state):
        return state.average

    eq = tdgl(D=0.05, D1=0.05)
    kw = {"t_range": 0.5, "dt": 0.005, "backend": "numpy", "solver": solver}
    data_tracker = trackers.DataTracker(get_mean_data, interrupts=0.1)
    callback_tracker = trackers.CallbackTracker(store_mean_data, interrupts=0.1)
    eq.solve(_random_state((4, 4)), tracker=[data_tracker, callback_tracker], **kw)
    np.testing.assert_array_equal(data, data_tracker.data)

    data = []

    def store_time(state, t):
        data.append(t)

    def get_time(state, t):
        return t

    data_tracker = trackers.DataTracker(get_time, interrupts=0.1)
    tracker_list = [trackers.CallbackTracker(store_time, interrupts=0.1), data_tracker]
    eq.solve(_random_state((4, 4)), tracker=tracker_list, **kw)
    ts = np.arange(0, 0.55, 0.1)
    np.testing.assert_allclose(data, ts, atol=1e-2)
    np.testing.assert_allclose(data_tracker.data, ts, atol=1e-2)


@pytest.mark.parametrize("solver", SOLVERS)
def test_data_tracker(solver, tmp_path):
    state = field(default_grid((4, 4)), 0.0)
    path = tmp_path / "test_data_tracker.pickle"
    data1 = trackers.DataTracker(lambda f: f.average, filename=path)
    data2 = trackers.DataTracker(lambda f: {"avg": f.average, "int": f.integral})
    tdgl(D=0.05).solve(state, 10, dt=0.01, tracker=[data1, data2], solver=solver)
    with path.open("br") as fp:  # the file this test just wrote
        time, data = pickle.load(fp)
    np.testing.assert_allclose(time, np.arange(11))
    assert isinstance(data, list)
    assert len(data) == 11
    assert path.stat().st_size > 0


@pytest.mark.parametrize("solver", SOLVERS)
def test_steady_state_tracker(solver):
    storage = MemoryStorage()
    grid = default_grid(5)
    c0 = field(grid, np.sin(np.pi * grid.axes_coords[0]))
    eq = tdgl(D=0.1)
    kw = {"dt": 0.1, "solver": solver, "backend": "numpy"}
    tracker = trackers.SteadyStateTracker(atol=0.05, rtol=0.05, progress=True)
    eq.solve(c0, 1e4, tracker=[tracker, storage.tracker(interrupts=1e2)], **kw)
    assert len(storage) < 20  # finished early
    tracker = trackers.SteadyStateTracker(
        atol=0.05, rtol=0.05, progress=True, evolution_rate=eq.make_pde_rhs(c0, backend="numpy")
    )
    eq.solve(c0, 1e4, tracker=[tracker, storage.tracker(interrupts=1e2)], **kw)
    assert len(storage) < 20  # finished early


@pytest.mark.parametrize("solver", SOLVERS)
def test_small_tracker_dt(solver):
    storage = MemoryStorage()
    c0 = _random_state((4, 4), 0.1, 0.2)
    tdgl(D=0.05, D1=0.05).solve(
        c0, 1e-2, dt=1e-3, solver=solver, backend="numpy", tracker=storage.tracker(1e-4)
    )
    assert len(storage) == 11


@pytest.mark.parametrize("solver", SOLVERS)
def test_maxruntime_tracker(solver):
    s = _random_state(128, 0, 1)
    tracker = trackers.MaxRuntimeTracker("0:01")
    con = Controller(solver_class(solver)(tdgl(D=1e-4), backend="numpy"), 1e4, tracker=tracker)
    con.run(s, dt=1e-3)
    assert con.info["t_final"] < 1e4


@pytest.mark.parametrize("solver", SOLVERS)
def test_walltime_tracker(solver):
    tracker = trackers.WalltimeTracker(2)
    tdgl(D=0.05).solve(
        _random_state(16, 0, 1),
        t_range=11,
        dt=0.01,
        tracker=tracker,
        solver=solver,
        backend="numpy",
    )
    data = np.asarray(tracker.data)
    np.testing.assert_allclose(data[:, 0], np.arange(0, 11, 2))
    assert all(np.diff(data[:, 1]) > 0)


@pytest.mark.parametrize("solver", SOLVERS)
def test_consistency_tracker(solver):
    # py-pde makes euler unstable (dt = 1 on a stiff diffusion) to produce NaN; ETDRK4 has
    # no such instability, so the NaN comes from a finite-time blow-up the equation has
    # (A' = A|A|^2 from A = 1 blows up at t = 1/2) for both solvers
    eq = tdgl(beta_bar=1.0, allow_unbounded=True)
    con = Controller(
        solver_class(solver)(eq, backend="numpy"), t_range=1e5, tracker=["consistency"]
    )
    with np.errstate(all="ignore"):
        con.run(field(default_grid(16), 1.0), dt=1e-3)
    assert con.info["t_final"] < con.info["t_end"]


@pytest.mark.parametrize("solver", SOLVERS)
def test_material_conservation_tracker(solver):
    state = _random_state((8, 8), 0, 1)
    s = solver_class(solver)(tdgl(D=0.01, D1=0.01), backend="numpy")  # diffusion: conserved
    controller = Controller(s, t_range=1, tracker=["material_conservation"])
    controller.run(state, dt=1e-3)
    assert controller.info["t_final"] >= 1
    s = solver_class(solver)(tdgl(sigma_c=1.0, D=0.01), backend="numpy")  # growth: not
    controller = Controller(s, t_range=1, tracker=["material_conservation"])
    controller.run(state, dt=1e-3)
    assert controller.info["t_final"] <= 1


def test_registered_trackers():
    # py-pde constructs every registered tracker from its name: the package's too
    names = registered_trackers()
    assert {"amplitude_statistics", "tdgl_guard"} <= set(names)
    for name, cls in names.items():
        assert isinstance(TrackerBase.from_data(name), cls)


@pytest.mark.parametrize("solver", SOLVERS)
def test_double_tracker(solver):
    interrupts = ConstantInterrupts(1)
    times1, times2 = [], []
    t1 = trackers.CallbackTracker(lambda s, t: times1.append(t), interrupts=interrupts)
    t2 = trackers.CallbackTracker(lambda s, t: times2.append(t), interrupts=interrupts)
    tdgl(D=0.05).solve(
        _random_state(3, 0, 1), t_range=4, dt=0.1, tracker=[t1, t2], solver=solver, backend="numpy"
    )
    np.testing.assert_allclose(times1, np.arange(5))
    np.testing.assert_allclose(times2, np.arange(5))


@pytest.mark.parametrize("solver", SOLVERS)
def test_plot_tracker_transformation(solver, tmp_path):
    output_file = tmp_path / "img.png"

    def get_title(state, t):
        return f"{state.integrals} at {t:g}"

    def add_square(state, t):
        a = _abs(state)
        return FieldCollection([a + t, a**2])

    tracker = trackers.PlotTracker(
        output_file=output_file,
        title=get_title,
        interrupts=0.1,
        show=False,
        transformation=add_square,
    )
    tdgl(D=0.05, D1=0.05).solve(
        _random_state((4, 4)),
        t_range=0.5,
        dt=0.005,
        tracker=tracker,
        solver=solver,
        backend="numpy",
    )
    assert output_file.stat().st_size > 0


@pytest.mark.parametrize("solver", SOLVERS)
def test_plot_tracker_transformation_warning(solver):
    tracker = trackers.PlotTracker(interrupts=0.1, transformation=lambda state: None)
    with (
        pytest.raises(RuntimeError),
        pytest.warns(UserWarning, match="did not return a field"),
    ):
        tdgl(D=0.05).solve(
            _random_state((4, 4)),
            t_range=0.5,
            dt=0.005,
            tracker=tracker,
            solver=solver,
            backend="numpy",
        )


# ======================================================================================
# tests/storage/test_generic_storages.py and test_file_storages.py
# ======================================================================================
@pytest.mark.parametrize("solver", SOLVERS)
def test_storage_truncation(solver, tmp_path):
    file = tmp_path / "test_storage_truncation.hdf5"
    for truncate in [True, False]:
        storages = [MemoryStorage(), FileStorage(file)]
        tracker_list = [s.tracker(interrupts=0.01) for s in storages]
        state = _random_state((8, 8))
        eq = tdgl(D=0.05, D1=0.05)
        kw = {"dt": 0.001, "backend": "numpy", "solver": solver, "tracker": tracker_list}
        eq.solve(state, t_range=0.1, **kw)
        if truncate:
            for storage in storages:
                storage.clear()
        eq.solve(state, t_range=[0.1, 0.2], **kw)
        times = np.arange(0.1, 0.201, 0.01)
        if not truncate:
            times = np.r_[np.arange(0, 0.101, 0.01), times]
        for storage in storages:
            msg = f"truncate={truncate}, storage={storage}"
            np.testing.assert_allclose(storage.times, times, err_msg=msg)
        assert not storage.has_collection


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("storage_class", [MemoryStorage, FileStorage])
def test_storing_transformation_collection(solver, storage_class, tmp_path):
    state = _random_state(8, 0, 1)

    def trans1(f, t):
        return FieldCollection([f, 2 * f + t])

    storage = storage_class(tmp_path / "s.h5") if storage_class is FileStorage else MemoryStorage()
    tdgl(D=0.05).solve(
        state,
        t_range=0.1,
        dt=0.001,
        backend="numpy",
        solver=solver,
        tracker=[storage.tracker(0.01, transformation=trans1)],
    )
    assert storage.has_collection
    for t, sol in storage.items():
        a, a2 = sol
        np.testing.assert_allclose(a2.data, 2 * a.data + t)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("storage_class", [MemoryStorage, FileStorage])
def test_storing_transformation_scalar(solver, storage_class, tmp_path):
    state = _random_state(8, 0, 1)
    storage = storage_class(tmp_path / "s.h5") if storage_class is FileStorage else MemoryStorage()
    tdgl(D=0.0).solve(
        state,
        t_range=0.1,
        dt=0.001,
        backend="numpy",
        solver=solver,
        tracker=[storage.tracker(0.01, transformation=lambda f: f**2)],
    )
    assert not storage.has_collection
    for sol in storage:
        np.testing.assert_allclose(sol.data, state.data**2)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("compression", [True, False])
def test_simulation_persistence(solver, compression, tmp_path):
    path = tmp_path / "test_simulation_persistence.hdf5"
    storage = FileStorage(path, compression=compression)
    state = _random_state((16, 16))
    tdgl(D=0.01, D1=0.01).solve(
        state, t_range=0.11, dt=0.001, solver=solver, tracker=storage.tracker(interrupts=0.05)
    )
    storage.close()
    storage = FileStorage(path)
    np.testing.assert_almost_equal(storage.times, [0, 0.05, 0.1])
    data = np.array(storage.data)
    assert data.shape == (3, *state.data.shape)
    assert storage.grid == state.grid
