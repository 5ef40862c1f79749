"""One JSON policy: complex as [re, im], non-finite as null, standard JSON always."""

import json
import math

import numpy as np
import pytest

from shearband.io import dumps, read_json, to_jsonable, write_json


def test_policy_complex_nonfinite_numpy_and_paths(tmp_path):
    obj = {
        "z": 1 + 2j,
        "nan": float("nan"),
        "inf": -math.inf,
        "arr": np.array([1.0, np.nan]),
        "i": np.int64(3),
        "b": np.bool_(True),
        "p": tmp_path,
        "t": (1, 2),
    }
    out = to_jsonable(obj)
    assert out == {
        "z": [1.0, 2.0],
        "nan": None,
        "inf": None,
        "arr": [1.0, None],
        "i": 3,
        "b": True,
        "p": str(tmp_path),
        "t": [1, 2],
    }
    json.loads(dumps(obj))  # standard JSON (no NaN tokens)
    assert "NaN" not in dumps(obj)


def test_unknown_objects_are_refused_not_stringified():
    with pytest.raises(TypeError, match="cannot write"):
        to_jsonable({"f": object()})


def test_round_trip_and_one_line_errors_naming_the_file(tmp_path):
    p = write_json(tmp_path / "a.json", {"x": 1.5})
    assert read_json(p) == {"x": 1.5}
    with pytest.raises(FileNotFoundError, match=r"coeffs file .*missing.json"):
        read_json(tmp_path / "missing.json", "coeffs file")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match=r"bad.json is not valid JSON \(line 1"):
        read_json(bad)
    binary = tmp_path / "b.h5"
    binary.write_bytes(b"\x89HDF\r\n\x1a\n\xff\xfe")
    with pytest.raises(ValueError, match="not a text"):
        read_json(binary)
    with pytest.raises(ValueError, match="not a file"):
        read_json(tmp_path)
