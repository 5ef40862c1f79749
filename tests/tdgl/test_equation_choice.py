"""The choice of equation (cubic or quintic) by boundedness and regime, and the record's
coefficients (D1/D2 tables dropped only where they alone are ill-posed)."""

import logging
import math

import pytest

from shearband.tdgl import TDGLCoefficients
from shearband.tdgl.pdes import bounded_order
from shearband.tdgl.records import coefficients_of_record
from shearband.tdgl.run import SOLVER_LOGGER, collect_solver_warnings


@pytest.mark.parametrize(
    ("beta", "gamma", "order", "expect"),
    [
        (-1.0, None, 3, 3),
        (-1.0, -5.0, 5, 5),
        (0.5, -5.0, 3, 5),
        (-1.0, 5.0, 5, 3),
        (-1.0, None, 5, 3),
        (0.5, 5.0, 3, None),
        (0.5, None, 5, None),
    ],
)
def test_bounded_order_runs_only_bounded_equations(beta, gamma, order, expect):
    c = TDGLCoefficients(sigma_c=-0.1, D=0.1, beta_bar=beta, gamma_bar=gamma, eps=0.05)
    got, why = bounded_order(c, order)
    assert got == expect
    assert (why is None) == (got == order)


def test_bounded_order_says_why_it_runs_the_other_equation():
    c = TDGLCoefficients(sigma_c=-0.1, D=0.1, beta_bar=0.5, gamma_bar=-5.0, eps=0.05)
    assert "subcritical" in bounded_order(c, 3)[1]
    c = TDGLCoefficients(sigma_c=-0.1, D=0.1, beta_bar=0.5, gamma_bar=5.0, eps=0.05)
    assert "no bounded equation" in bounded_order(c, 5)[1]


RECORD = {
    "sigma_c": -0.4,
    "q_c": math.pi,
    "D": 0.1,
    "beta_bar": -1.0,
    "gamma_bar": None,
    "eps": 0.04,
    "nu0": 0.3,
    "restitution": 0.9,
    "regime": "supercritical",
    "tau_table": [],
    "D1_table": [],
    "D2_table": [],
    "source": "user",
}


def test_a_valid_record_keeps_its_tables_and_has_no_note():
    ok = dict(RECORD, tau_table=[0.0, 1.0], D1_table=[0.1, 0.2], D2_table=[0.0, 0.0])
    coeffs, rec, note = coefficients_of_record(ok)
    assert note is None
    assert rec == ok
    assert rec is not ok
    assert not coeffs.D1.is_zero


def test_ill_posed_lab_frame_tables_are_dropped_with_a_note():
    # D1 < 0 at tau = 0 makes the kelvin = "none" operator ill-posed; the record without the
    # tables is a valid layering record (an xi-independent state never feels D1, D2)
    bad = dict(RECORD, kelvin="none", tau_table=[0.0, 1.0], D1_table=[-0.1, 0.2],
               D2_table=[0.0, 0.0])  # fmt: skip
    with pytest.raises(ValueError):  # noqa: PT011
        TDGLCoefficients.from_dict(bad)
    coeffs, rec, note = coefficients_of_record(bad)
    assert note is not None
    assert note.startswith("D1/D2 tables dropped")
    assert rec["D1_table"] == rec["D2_table"] == rec["tau_table"] == []
    assert coeffs.D1.is_zero
    assert coeffs.D2.is_zero


def test_a_record_bad_without_its_tables_is_refused():
    with pytest.raises(ValueError):  # noqa: PT011
        coefficients_of_record(dict(RECORD, D=-1.0))


def test_solver_warnings_are_collected_and_not_printed(caplog):
    from pde.solvers import controller

    log = controller._logger  # py-pde's own logger of that name
    assert log.name == SOLVER_LOGGER
    with caplog.at_level(logging.INFO), collect_solver_warnings() as got:
        log.warning("Simulation aborted at t = %g", 1.5)
        log.info("a progress line")
    assert got == ["Simulation aborted at t = 1.5"]
    assert not [r for r in caplog.records if r.name == SOLVER_LOGGER]
    assert log.propagate
    assert not log.handlers
