"""Binary collisions reproduce the exact linear spring-dashpot values (paper Eq. (e))."""

import math

import pytest

from shearband.dem.collision import head_on_collision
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
