"""The command line's argument types (shearband.cli_types)."""

import argparse

import pytest

from shearband.cli import build_parser
from shearband.cli_types import add_command, comma_floats


def test_comma_floats_reads_the_numbers_in_order_and_skips_empty_items():
    assert comma_floats("0,4.8, 1e-3") == [0.0, 4.8, 1e-3]
    assert comma_floats("1,,2,") == [1.0, 2.0]
    assert comma_floats("") == []


def test_comma_floats_names_the_text_that_is_not_a_number():
    with pytest.raises(argparse.ArgumentTypeError, match=r"comma-separated numbers, got 'a,b'"):
        comma_floats("a,b")


@pytest.mark.parametrize(
    "argv",
    [
        ["dem", "--snapshots", "0,x"],
        ["coarse", "run.h5", "--taus", "0,x"],
        ["spectrum", "--amplitudes", "0,x"],
        ["stability-map", "--restitutions", "0,x"],
    ],
)
def test_every_comma_list_option_reports_a_bad_number_as_one_usage_line(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        build_parser().parse_args(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {argv[-2]}: expected comma-separated numbers, got '0,x'" in err


def test_add_command_takes_help_from_the_first_paragraph_and_description_from_the_rest():
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers()
    p = add_command(sub, "demo", "  one-line\n  help\n\n  First paragraph\n  text.\n\n  Second.\n")
    assert sub._choices_actions[0].help == "one-line help"
    assert p.description == "First paragraph\ntext.\n\nSecond."
    bare = add_command(sub, "bare", "only a help line")
    assert bare.description is None
