"""Coefficient expressions: a whitelist parser, so that nothing read from a file runs as code.

The original failure (issue 11, section 1): ``TimeCoefficient`` handed D1/D2 strings of a
``--coeffs`` JSON to ``sympy.sympify``, which evaluates them; a D1 of
``"__import__('os').system('touch pwned') or tau"`` ran the command.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import sympy

from shearband.cli import main
from shearband.tdgl import TDGLCoefficients, TimeCoefficient
from shearband.tdgl.expression import MAX_LENGTH, ExpressionError, parse_expression, tau_symbol

#: Strings that try to run code, reach objects, or make the parser work without bound.
HOSTILE = [
    "__import__('os').system('touch pwned') or tau",
    "__import__('os').system('touch pwned')",
    "().__class__.__bases__[0].__subclasses__()",
    "tau.__class__",
    "exp.__globals__",
    "exp(tau).func",
    "(lambda: __import__('os').system('touch pwned'))()",
    "lambda: 1",
    "[c for c in ().__class__.__base__.__subclasses__()]",
    "sin(__import__('os').system('touch pwned'))",
    "exp(exp(exp(eval('1'))))",
    "exp(exec('import os'))",
    "getattr(tau, '__class__')",
    "open('pwned', 'w')",
    "Symbol('x')",
    "__builtins__",
    "tau[0]",
    "{'a': 1}",
    "'tau'",
    "f'{tau}'",
    "exp(x=1)",
    "max(*[tau, 1])",
    "tau if 1 else 0",
    "tau ^ 2",
    "9**9**9**9",
    "10**10**10",
    "1e999",
    "(" * 300 + "tau" + ")" * 300,
    "exp(" * 120 + "tau" + ")" * 120,
    "1+" * 600 + "tau",
]


@pytest.fixture
def no_sympify(monkeypatch):
    """Make sympy's string parsers fail loudly: no user text may reach them."""

    def refuse(*args, **kwargs):
        raise AssertionError(f"user text reached sympy's parser: {args[:1]!r}")

    monkeypatch.setattr(sympy, "sympify", refuse)
    monkeypatch.setattr(sympy, "parse_expr", refuse)
    import sympy.parsing.sympy_parser as sp

    monkeypatch.setattr(sp, "parse_expr", refuse)


@pytest.mark.parametrize("text", HOSTILE, ids=lambda t: t[:40])
def test_hostile_expressions_are_refused_by_every_entry_point_and_nothing_runs(
    text, tmp_path, monkeypatch, no_sympify
):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ExpressionError):
        parse_expression(text)
    with pytest.raises(ValueError, match="D1"):
        TimeCoefficient.expression(text, name="D1")
    with pytest.raises(ValueError, match="D2"):
        TimeCoefficient.from_spec({"expression": text}, name="D2")
    with pytest.raises(ValueError, match="D1"):
        TDGLCoefficients(sigma_c=1, D=1, beta_bar=-1, D1=text, eps=2.0 / 189.0, kelvin="none")
    record = {"sigma_c": 1.0, "D": 0.1, "beta_bar": -1.0, "D2": text}
    with pytest.raises(ValueError, match="D2"):
        TDGLCoefficients.from_dict(record)
    path = tmp_path / "c.json"
    path.write_text(json.dumps(record))
    with pytest.raises(ValueError, match=r"c\.json.*D2"):
        TDGLCoefficients.from_json(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.json"]  # nothing was created


def test_hostile_coefficient_file_is_refused_by_the_command_in_one_line(
    tmp_path, monkeypatch, capsys, no_sympify
):
    monkeypatch.chdir(tmp_path)
    text = "__import__('os').system('touch pwned') or tau"
    (tmp_path / "c.json").write_text(
        json.dumps({"sigma_c": 1.0, "D": 0.1, "beta_bar": -1.0, "D1": text})
    )
    argv = ["tdgl", "--coeffs", "c.json", "--grid", "8", "--until", "0.1", "--no-progress"]
    rc = main([*argv, "--out", "a.h5"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and len(err) == 1, err  # noqa: PT018
    assert "c.json" in err[0]
    assert "D1" in err[0]
    assert "not allowed" in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.json"]


def test_the_length_limit_is_stated_and_exact():
    term = "0.123456789*exp(-0.123456789*tau)"
    ok = "+".join([term] * (MAX_LENGTH // (len(term) + 1)))
    assert MAX_LENGTH - len(term) <= len(ok) <= MAX_LENGTH
    n = MAX_LENGTH // (len(term) + 1)
    assert float(parse_expression(ok).subs(tau_symbol(), 0)) == pytest.approx(0.123456789 * n)
    with pytest.raises(ExpressionError, match=f"{len(ok) + len(term) + 1} characters; at most"):
        parse_expression(ok + "+" + term)


def test_whitelisted_formulas_build_the_same_expression_sympy_would(no_sympify):
    tau = sympy.Symbol("tau", real=True)
    cases = {
        "0.5 + 0.5*exp(-4*tau)": 0.5 + 0.5 * sympy.exp(-4 * tau),
        "0.3*exp(-tau/2) + sin(tau)**2": sympy.Float(0.3) * sympy.exp(-tau / 2)
        + sympy.sin(tau) ** 2,
        "0.05 + 0.1*exp(-t)": sympy.Float(0.05) + sympy.Float(0.1) * sympy.exp(-tau),
        "1/3 + 2**-1": sympy.Rational(5, 6),
        "-tau + +tau": sympy.Integer(0),
        "sqrt(abs(cos(tau)))": sympy.sqrt(sympy.Abs(sympy.cos(tau))),
    }
    for text, expected in cases.items():
        assert parse_expression(text) == expected, text


def test_expression_coefficient_values_integrals_and_numba_agree():
    f = TimeCoefficient.expression("0.5 + 0.5*exp(-4*tau) + 0.1*tanh(tau)*erf(tau)")
    ts = np.linspace(0, 2, 7)

    def ref(s):
        return 0.5 + 0.5 * math.exp(-4 * s) + 0.1 * math.tanh(s) * math.erf(s)

    np.testing.assert_allclose(f(ts), [ref(s) for s in ts], rtol=1e-15)
    assert f.make_numba()(0.7) == pytest.approx(ref(0.7), rel=1e-15)
    from scipy.integrate import quad

    assert f.integral(0.1, 1.9) == pytest.approx(quad(ref, 0.1, 1.9, epsabs=1e-15)[0], rel=1e-13)


def test_an_expression_sympy_cannot_integrate_quickly_is_integrated_at_once():
    # sympy.integrate takes ~150 s on this one; the coefficient integrates numerically
    import time

    t0 = time.perf_counter()
    f = TimeCoefficient.expression("exp(-tau**2)*cos(3*tau)**5")
    value = f.integral(0.0, 1.0)
    assert time.perf_counter() - t0 < 2.0
    from scipy.integrate import quad

    ref = quad(lambda s: math.exp(-(s**2)) * math.cos(3 * s) ** 5, 0, 1, epsabs=1e-15)[0]
    assert value == pytest.approx(ref, rel=1e-12)
