"""Binary collisions reproduce the exact linear spring-dashpot values (paper Eq. (e))."""

import math

import pytest

from shearband.dem.collision import head_on_collision, oblique_loss
from shearband.params import ContactLaw


@pytest.mark.parametrize("contact", [ContactLaw(), ContactLaw.from_restitution(0.5)])
@pytest.mark.parametrize("gap", [0.0123, 0.0171])
def test_restitution_matches_spring_dashpot_formula(contact, gap):
    exact = math.exp(-math.pi / math.sqrt(2 * contact.mass * contact.k_n / contact.eta_n**2 - 1))
    r = head_on_collision(contact, contact.contact_time / 100, gap=gap)
    assert abs(r.restitution / exact - 1) < 2e-3


@pytest.mark.parametrize("contact", [ContactLaw(), ContactLaw.from_restitution(0.5)])
def test_contact_duration_matches_t_c(contact):
    tc = math.pi / math.sqrt(2 * contact.k_n / contact.mass - (contact.eta_n / contact.mass) ** 2)
    r = head_on_collision(contact, contact.contact_time / 100)
    assert abs(r.contact_duration / tc - 1) < 1e-2


def test_restitution_error_shrinks_with_the_time_step():
    c = ContactLaw()
    errs = [
        abs(head_on_collision(c, c.contact_time / k).restitution / c.restitution - 1)
        for k in (10, 100)
    ]
    assert errs[1] < errs[0]


def test_dashpot_corrector_makes_the_default_step_accurate_for_oblique_collisions():
    """Mean energy loss over impact parameters (what a sheared gas dissipates): at the
    default dt = t_c/20 the corrected dashpot is within 0.3 % of the converged value
    (t_c/400), the bare predictor over-dissipates by ~1 % (measured +1.0 %), which made the
    steady sheared temperature ~1.5 % low."""
    c = ContactLaw()
    ref = oblique_loss(c, c.contact_time / 400, samples=100)
    with_corr = oblique_loss(c, c.contact_time / 20, samples=100)
    without = oblique_loss(c, c.contact_time / 20, samples=100, corrector=False)
    assert abs(with_corr / ref - 1) < 3e-3
    assert without / ref - 1 > 5e-3
    # the head-on restitution at t_c/20 is 20x closer to Eq. (e) with the corrector
    e_corr = head_on_collision(c, c.contact_time / 20).restitution
    assert abs(e_corr / c.restitution - 1) < 2e-4


def test_oblique_loss_refuses_bad_samples():
    with pytest.raises(ValueError, match="samples"):
        oblique_loss(ContactLaw(), 0.001, samples=0)
