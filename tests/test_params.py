"""Parameter validation: physical ranges are enforced with errors naming the parameter."""

import math

import pytest

from shearband.params import MAX_PACKING_FRACTION, ContactLaw, ShearBox


def test_default_contact_law_is_the_papers():
    c = ContactLaw()
    assert c.k_n == 2000.0
    assert c.eta_n == 2.0
    assert c.restitution == pytest.approx(math.exp(-math.pi / math.sqrt(999.0)), rel=1e-14)
    assert ContactLaw.from_u_units(500.0, 1.0) == c


def test_from_restitution_inverts_eq_e():
    for e in (0.3, 0.5, 0.9, 0.99):
        assert ContactLaw.from_restitution(e).restitution == pytest.approx(e, rel=1e-12)
    # docs/findings.md (section 4): e = 0.5 with k_n = 500 m U^2/d^2 needs eta_n = 6.81 m U/d
    c = ContactLaw.from_restitution(0.5)
    assert c.eta_n / 2.0 == pytest.approx(6.81, abs=0.01)
    assert ContactLaw.from_restitution(1.0).eta_n == 0.0


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"k_n": 0.0}, "k_n"),
        ({"k_n": -1.0}, "k_n"),
        ({"eta_n": -0.1}, "eta_n"),
        ({"k_n": 10.0, "eta_n": 5.0}, "overdamped"),
        ({"k_n": float("nan")}, "k_n"),
        ({"eta_n": float("inf")}, "eta_n"),
    ],
)
def test_invalid_contact_law_is_refused(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ContactLaw(**kwargs)


def test_time_step_must_be_positive_and_below_a_tenth_of_the_contact_time():
    c = ContactLaw()
    assert c.check_time_step(c.contact_time / 20) == c.contact_time / 20
    with pytest.raises(ValueError, match="dt"):
        c.check_time_step(c.contact_time / 9)
    with pytest.raises(ValueError, match="dt"):
        c.check_time_step(0.0)
    with pytest.raises(ValueError, match="dt"):
        c.check_time_step(-1e-3)
    with pytest.raises(ValueError, match="dt"):
        c.check_time_step(float("nan"))


def test_box_has_one_name_per_quantity():
    box = ShearBox(8192, box_length=155.0)
    assert not hasattr(box, "L")
    assert not hasattr(box, "nu0")


def test_box_from_area_fraction_and_length_agree():
    b = ShearBox(8192, area_fraction=0.18)
    assert b.area_fraction == 0.18
    assert b.box_length == pytest.approx(math.sqrt(8192 * math.pi / 4 / 0.18))
    b2 = ShearBox(8192, box_length=155.0)
    assert b2.area_fraction == pytest.approx(8192 * math.pi / 4 / 155**2)
    assert b2.area_fraction == pytest.approx(0.268, abs=1e-3)
    assert b2.eps == pytest.approx(2 / 155)


def test_box_from_area_fraction_rounds_the_number_of_disks():
    """N = round(nu_0 L^2 4 / pi): 0.2 * 30^2 * 4 / pi = 229.18 -> 229 disks, at least 2."""
    b = ShearBox.from_area_fraction(0.2, 30.0)
    assert (b.n, b.box_length) == (229, 30.0)
    assert b.area_fraction == 229 * math.pi / 4 / 30.0**2
    assert ShearBox.from_area_fraction(0.2, 30.0 + 1e-9).n == 229
    assert ShearBox.from_area_fraction(1e-3, 10.0).n == 2
    with pytest.raises(ValueError, match="box_length"):
        ShearBox.from_area_fraction(0.2, float("nan"))


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"n": 1, "box_length": 10.0}, "n"),
        ({"n": 100, "box_length": 5.0}, "box_length"),  # cannot hold 100 disks
        ({"n": 100, "area_fraction": MAX_PACKING_FRACTION}, "area_fraction"),
        ({"n": 100, "area_fraction": 0.0}, "area_fraction"),
        ({"n": 100, "area_fraction": float("nan")}, "area_fraction"),
        ({"n": 100, "box_length": float("inf")}, "box_length"),
        ({"n": 100}, "exactly one"),
        ({"n": 100, "box_length": 20.0, "area_fraction": 0.1}, "exactly one"),
    ],
)
def test_invalid_box_is_refused(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ShearBox(**kwargs)


def test_non_integer_particle_number_is_a_type_error():
    with pytest.raises(TypeError, match="n"):
        ShearBox(10.5, box_length=20.0)
