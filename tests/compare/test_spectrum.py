"""Measured spectrum vs theory: branch names, records, table, eigenvector starts, onsets."""

import math

import numpy as np
import pytest

from shearband.compare.spectrum import (
    amplitude_prediction,
    dispersion_table,
    eigenvector_profile,
    finite_box_onset,
    slowest_rate,
    spectrum_records,
    theory_branches,
    theory_curves,
)
from shearband.modes.fluctuation import BranchEstimate
from shearband.params import ContactLaw

E = ContactLaw().restitution


@pytest.mark.parametrize(
    ("nu", "diss", "slow", "acoustic", "fourth"),
    [
        (0.18, "paper", -1.35e-3, -6.0e-3 + 3.68e-2j, -1.08e-2),
        (0.18, "enskog", -7.2e-4, -5.5e-3 + 2.51e-2j, -1.16e-2),
        (0.30, "paper", -3.4e-4, -4.6e-3 + 3.0e-2j, None),
        (0.30, "enskog", -1.5e-4, -4.3e-3 + 2.0e-2j, None),
    ],
)
def test_theory_branches_at_l60_match_the_layering_spectrum(nu, diss, slow, acoustic, fourth):
    br = theory_branches(nu, E, 60.0, 1, diss)
    assert set(br) == {"slow", "acoustic", "fourth"}
    assert br["slow"].real == pytest.approx(slow, rel=0.03)
    assert br["acoustic"].real == pytest.approx(acoustic.real, rel=0.03)
    assert br["acoustic"].imag == pytest.approx(acoustic.imag, rel=0.03)
    if fourth is not None:
        assert br["fourth"].real == pytest.approx(fourth, rel=0.03)


def test_slowest_rate_is_the_smaller_slow_rate_of_both_options():
    assert slowest_rate(0.3, E, 60.0) == pytest.approx(1.52e-4, rel=0.02)


def test_records_carry_the_issue_keys_and_the_matched_theory_branch():
    est = [
        (1, BranchEstimate.from_eigenvalue("slow", -2e-4 + 0j, 1e-5, 0.0, "seeded")),
        (
            2,
            BranchEstimate.from_eigenvalue(
                "acoustic", -1e-2 + 0.04j, 1e-3, 2e-3, "fluctuation", lag=5.0
            ),
        ),
    ]
    recs = spectrum_records(est, 0.3, E, 60.0)
    keys = {
        "mode", "k", "method", "rate_re", "rate_re_err", "rate_im", "rate_im_err",
        "theory_paper_re", "theory_paper_im", "theory_enskog_re", "theory_enskog_im",
        "area_fraction", "box_length", "restitution", "branch",
    }  # fmt: skip
    assert keys <= set(recs[0])
    r2 = next(r for r in recs if r["mode"] == 2)
    assert r2["k"] == pytest.approx(2 * math.pi * 2 / 60)
    th = theory_branches(0.3, E, 60.0, 2, "enskog")["acoustic"]
    assert r2["theory_enskog_re"] == pytest.approx(th.real)
    assert r2["rate_im"] >= 0
    table = dispersion_table(recs)
    assert table.count("\n") == 2 + len(recs)
    assert "acoustic" in table


def test_eigenvector_profile_has_the_requested_density_and_the_eigenvector_ratios():
    from shearband.theory import BaseState
    from shearband.theory.linear import critical_mode

    base = BaseState(0.3, E, 2 / 60, "enskog")
    prof = eigenvector_profile(0.3, E, 60.0, 1, "slow", "enskog", 0.2, base.theta0 / 2)
    m = critical_mode(base, math.pi)  # the slow branch is the leading one here
    assert prof.density == 0.2
    # temperature relative modulation = (2 A theta_q) / theta_0 with 2 A = a nu_0
    assert prof.temperature.real == pytest.approx(0.2 * 0.3 * m.phi[3].real / base.theta0)
    assert prof.velocity_x == pytest.approx(0.2 * 0.3 * m.phi[1])  # theory temperature: factor 1
    with pytest.raises(ValueError, match="branch"):
        eigenvector_profile(0.3, E, 60.0, 1, "nonsense", "enskog", 0.2, 0.005)


def _mode_one_growth(nu, restitution, box_length, dissipation):
    """Largest Re of the eigenvalues of mode 1's layering matrix, computed here directly
    (``numpy.linalg.eigvals`` of ``layering_matrix`` at ``q = pi``, ``eps = 2/L``), not
    through :func:`finite_box_onset`'s scan."""
    from shearband.theory import BaseState
    from shearband.theory.linear import layering_matrix

    base = BaseState(nu, restitution, 2.0 / box_length, dissipation)
    return float(np.max(np.linalg.eigvals(layering_matrix(base, math.pi)).real))


@pytest.mark.parametrize(("restitution", "dissipation"), [(E, "enskog"), (0.7, "paper")])
def test_finite_box_onset_is_where_mode_one_first_turns_unstable(restitution, dissipation):
    """Derived check: mode 1 is stable on a fine grid below the onset and unstable just above
    it, and its leading rate vanishes there (to brentq's xtol = 1e-6 times the slope)."""
    on = finite_box_onset(restitution, 60.0, dissipation)
    assert on is not None
    assert 0.02 < on < 0.68
    below = np.linspace(0.02, on - 1e-4, 200)
    assert max(_mode_one_growth(v, restitution, 60.0, dissipation) for v in below) < 0
    assert _mode_one_growth(on + 1e-4, restitution, 60.0, dissipation) > 0
    slope = (
        _mode_one_growth(on + 1e-4, restitution, 60.0, dissipation)
        - _mode_one_growth(on - 1e-4, restitution, 60.0, dissipation)
    ) / 2e-4
    assert abs(_mode_one_growth(on, restitution, 60.0, dissipation)) <= 2e-6 * abs(slope)


def test_finite_box_onset_is_none_where_mode_one_stays_stable():
    """Derived check: with the printed dissipation mode 1 is stable over the whole scan."""
    assert finite_box_onset(E, 60.0, "paper") is None
    grid = np.linspace(0.02, 0.68, 331)
    assert max(_mode_one_growth(v, E, 60.0, "paper") for v in grid) < 0


def test_finite_box_onsets_of_the_first_mode_are_unchanged():
    """Change detector, not a derivation: the values the package itself gave when this test
    was written (a move needs a reason); the two tests above check what an onset is."""
    assert finite_box_onset(E, 60.0, "enskog") == pytest.approx(0.51, abs=0.01)
    assert finite_box_onset(0.7, 60.0, "paper") == pytest.approx(0.361, abs=0.005)


def test_amplitude_prediction_reduces_to_the_linear_rate_at_small_amplitude():
    t = np.linspace(0, 4000, 100)
    small = amplitude_prediction(0.3, E, 60.0, "enskog", 1e-6, t)
    assert small["fitted_rate"] == pytest.approx(small["linear_rate"], rel=1e-6)
    big = amplitude_prediction(0.3, E, 60.0, "enskog", 0.09, t)
    # beta_t < 0 here: a large layer decays faster
    assert big["beta_t"] < 0
    assert big["shift"] < 0


def test_theory_curves_hold_every_branch_on_the_grid():
    cur = theory_curves(0.3, E, 60.0, 0.5, points=20)
    assert set(cur) == {"paper", "enskog"}
    k, lam = cur["enskog"]["slow"]
    assert k.shape == lam.shape == (20,)
    assert np.all(lam.real < 0)
