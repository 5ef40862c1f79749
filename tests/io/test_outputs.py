"""Output guards: existing outputs need --force; an input is never an output."""

import os

import pytest

from shearband.io import OutputError, check_input, check_output, same_file


def test_existing_output_needs_force(tmp_path):
    out = tmp_path / "a.h5"
    assert check_output(out) == out
    out.write_text("x")
    with pytest.raises(OutputError, match=r"--out .*a.h5 exists; pass --force"):
        check_output(out)
    assert check_output(out, force=True) == out


def test_output_equal_to_an_input_is_refused_even_with_force(tmp_path):
    src = tmp_path / "traj.h5"
    src.write_text("data")
    for alias in (src, tmp_path / "." / "traj.h5"):
        with pytest.raises(OutputError, match="also an input"):
            check_output(alias, inputs=[src], force=True)
    link = tmp_path / "hard.h5"
    os.link(src, link)
    assert same_file(link, src)
    with pytest.raises(OutputError, match="also an input"):
        check_output(link, inputs=[None, src], force=True, option="--checkpoint")


def test_directories(tmp_path):
    with pytest.raises(OutputError, match="is a directory"):
        check_output(tmp_path)
    f = tmp_path / "file"
    f.write_text("")
    with pytest.raises(OutputError, match="not a directory"):
        check_output(f, directory=True)
    assert check_output(tmp_path / "new", directory=True) == tmp_path / "new"


def test_check_input_returns_an_existing_file_as_a_path(tmp_path):
    f = tmp_path / "a.json"
    f.write_text("{}")
    assert check_input(str(f), "JSON file") == f


def test_check_input_names_a_missing_file_and_refuses_a_directory(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"^checkpoint .*nope\.npz does not exist$"):
        check_input(tmp_path / "nope.npz", "checkpoint")
    with pytest.raises(ValueError, match=r"^--coeffs file .* is not a file$"):
        check_input(tmp_path, "--coeffs file")
    with pytest.raises(OutputError, match="is not a file"):
        check_input(tmp_path, "x", error=OutputError)
