"""The one field writer: py-pde FileStorage files with the same metadata block."""

from __future__ import annotations

import numpy as np
import pde
import pytest

from shearband.io.fields import (
    FIELD_METADATA_KEY,
    QUANTITY_UNITS,
    UNIT_SYSTEM,
    UNSTATED,
    FieldMetadata,
    open_field_storage,
    read_field_metadata,
    read_fields,
    write_fields,
)


def _collection(value: float = 1.0) -> pde.FieldCollection:
    g = pde.CartesianGrid([(0, 1), (0, 1)], 4, periodic=True)
    return pde.FieldCollection(
        [pde.ScalarField(g, value, label="nu"), pde.ScalarField(g, 2 * value, label="theta")]
    )


def test_written_fields_read_back_with_their_times_info_and_metadata(tmp_path):
    path = write_fields(
        tmp_path / "f.h5",
        [_collection(1.0), _collection(3.0)],
        [0.5, 1.5],
        {"scene": "unit", "quantity": "test"},
        coordinates="x, y in d",
    )
    s = read_fields(path)
    np.testing.assert_array_equal(s.times, [0.5, 1.5])
    np.testing.assert_array_equal(s.fields[1][1].data, 6.0)
    assert s.info["quantity"] == "test"
    assert s.info["units"] == UNIT_SYSTEM
    m = s.metadata
    assert m == read_field_metadata(path)
    assert m.quantities == ("nu", "theta")
    assert m.units == (QUANTITY_UNITS["nu"], QUANTITY_UNITS["theta"])
    assert m.source == "unit"
    assert m.coordinates == "x, y in d"
    assert m.time == "tau"


def test_the_writer_replaces_a_free_text_units_entry_by_the_one_statement(tmp_path):
    path = write_fields(tmp_path / "f.h5", [_collection()], [0.0], {"units": "lengths d"})
    assert read_fields(path).info["units"] == UNIT_SYSTEM


def test_metadata_round_trips_through_the_info_block():
    m = FieldMetadata(("A",), ("1",), source="s", coordinates="c")
    assert FieldMetadata.from_info(m.to_info()) == m


def test_a_quantity_without_a_known_unit_is_refused_or_marked_unstated():
    g = pde.CartesianGrid([(0, 1)], 4)
    f = pde.ScalarField(g, 0.0, label="mystery")
    with pytest.raises(ValueError, match="no unit known for the quantities \\['mystery'\\]"):
        FieldMetadata.for_field(f, "s")
    assert FieldMetadata.for_field(f, "s", strict=False).units == (UNSTATED,)
    assert FieldMetadata.for_field(f, "s", units={"mystery": "d"}).units == ("d",)


def test_metadata_needs_one_unit_per_quantity():
    with pytest.raises(ValueError, match="units has 1 entries for 2 quantities"):
        FieldMetadata(("a", "b"), ("1",), source="s")


def test_a_streaming_storage_carries_the_block(tmp_path):
    m = FieldMetadata.for_field(_collection(), "stream")
    st = open_field_storage(tmp_path / "s.h5", m, {"extra": 1})
    st.start_writing(_collection())
    st.append(_collection(), 0.0)
    st.end_writing()
    st.close()
    assert read_field_metadata(tmp_path / "s.h5") == m
    assert read_fields(tmp_path / "s.h5").info["extra"] == 1


def test_a_file_without_the_block_is_named_when_its_metadata_is_asked_for(tmp_path):
    st = pde.FileStorage(tmp_path / "plain.h5", write_mode="truncate")
    st.start_writing(_collection())
    st.append(_collection(), 0.0)
    st.end_writing()
    st.close()
    with pytest.raises(ValueError, match=f"plain.h5: the info has no '{FIELD_METADATA_KEY}'"):
        read_field_metadata(tmp_path / "plain.h5")


def test_info_may_not_set_the_metadata_block_itself(tmp_path):
    with pytest.raises(ValueError, match="must not hold"):
        write_fields(tmp_path / "f.h5", [_collection()], [0.0], {FIELD_METADATA_KEY: {}})
