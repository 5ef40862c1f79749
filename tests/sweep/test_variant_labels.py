"""Variant labels name directories inside the sweep directory: one plain path component."""

from __future__ import annotations

import pytest

from shearband.sweep.variants import Variant, expand_variants, parse_vary


def test_a_path_valued_override_gives_a_label_without_separators():
    key, values = parse_vary("theory.rheology=../../a.json,b/c.json")
    labels = [v.label for v in expand_variants([(key, values)])]
    assert labels == ["rheology=.._.._a.json", "rheology=b_c.json"]
    assert all("/" not in lab for lab in labels)


@pytest.mark.parametrize("label", ["a/b", "..", ".", "", "a\\b", "x\x00"])
def test_a_variant_refuses_a_label_that_is_not_a_plain_directory_name(label):
    with pytest.raises(ValueError, match="is not a plain directory name"):
        Variant(label, {})


def test_the_number_of_variants_is_bounded_before_they_are_listed():
    with pytest.raises(ValueError, match=r"1000 a\.b values x 1000 c\.d values x seeds = 2 gives "
                       r"2000000 variants, over the limit of 10000"):  # fmt: skip
        expand_variants([("a.b", range(1000)), ("c.d", range(1000))], seeds=2)
