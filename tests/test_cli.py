"""The command line: help works and lists the benchmark group."""

import subprocess
import sys

from shearband.cli import main


def test_help_exits_cleanly(capsys):
    try:
        main(["--help"])
    except SystemExit as exc:
        assert exc.code == 0  # noqa: PT017
    out = capsys.readouterr().out
    assert "bench" in out


def test_module_entry_point_runs():
    r = subprocess.run(
        [sys.executable, "-m", "shearband", "--version"], capture_output=True, text=True
    )
    assert r.returncode == 0
    assert "shearband" in r.stdout


def test_every_command_module_registers_its_commands():
    """No command can go missing silently: each listed module imports and adds commands."""
    import argparse
    import importlib

    from shearband.cli import BENCH_MODULES, COMMAND_MODULES

    for name in COMMAND_MODULES + BENCH_MODULES:
        sub = argparse.ArgumentParser().add_subparsers()
        importlib.import_module(name).register(sub)
        assert sub.choices, f"{name} registered no command"


def test_every_commands_module_of_the_package_is_listed():
    from pathlib import Path

    import shearband
    from shearband.cli import BENCH_MODULES, COMMAND_MODULES

    root = Path(shearband.__file__).parent
    found = {
        "shearband." + ".".join(p.relative_to(root).with_suffix("").parts)
        for p in root.glob("*/commands.py")
    }
    assert found == set(COMMAND_MODULES)
    bench = {f"shearband.bench.{p.stem}" for p in (root / "bench").glob("*.py")}
    assert bench - {"shearband.bench.__init__"} == set(BENCH_MODULES)


def test_the_full_command_set_is_there(capsys):
    from shearband.cli import build_parser

    parser = build_parser()
    choices = next(a for a in parser._actions if a.dest == "command").choices
    want = {"dem", "coarse", "coeffs", "tdgl", "run", "scenes", "export-lammps", "sweep", "bench"}
    assert want <= set(choices)


def test_a_command_module_that_fails_to_import_is_an_error(monkeypatch):
    import pytest

    from shearband import cli

    monkeypatch.setattr(
        cli, "COMMAND_MODULES", cli.COMMAND_MODULES + ("shearband.nothing.commands",)
    )
    with pytest.raises(ModuleNotFoundError, match=r"shearband.nothing"):
        cli.build_parser()


def test_version_has_one_source():
    """``--version``, the installed metadata and the package attribute agree; pyproject.toml
    takes the version from the attribute instead of repeating it."""
    import importlib.metadata
    import sys
    from pathlib import Path

    import shearband

    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib

    assert importlib.metadata.version("shearband") == shearband.__version__
    project = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())
    assert "version" not in project["project"]
    assert "version" in project["project"]["dynamic"]
    attr = project["tool"]["setuptools"]["dynamic"]["version"]["attr"]
    assert attr == "shearband.__version__"
    r = subprocess.run(
        [sys.executable, "-m", "shearband", "--version"], capture_output=True, text=True
    )
    assert r.stdout.strip() == f"shearband {shearband.__version__}"


def _all_parsers():
    from shearband.cli import _parsers, build_parser

    return list(_parsers(build_parser()))


def test_every_command_has_a_plain_text_description():
    """``COMMAND --help`` starts with a description, with no reST markup left in it."""
    import re

    for p in _all_parsers():
        text = p.format_help()
        assert p.description, f"{p.prog} has no description"
        assert not re.search(r"``|:(func|mod|class|meth|data):`", text), f"{p.prog}:\n{text}"


def test_every_option_that_takes_a_value_shows_its_default():
    import argparse

    for p in _all_parsers():
        for a in p._actions:
            if not a.option_strings or a.nargs == 0 or a.default is argparse.SUPPRESS:
                continue
            entry = " ".join(p._get_formatter()._format_action(a).split())
            assert "default" in entry.lower() or "required" in entry, f"{p.prog}: {entry}"


#: Commands whose ``--json`` still takes a path, each with the reason it is not fixed here.
JSON_PATH_EXCEPTIONS: dict[str, str] = {}


def test_json_is_a_flag_printing_to_stdout_in_every_command():
    """``--json`` means one thing everywhere: a flag (no value), never a path."""
    found = []
    for p in _all_parsers():
        for a in p._actions:
            if "--json" in a.option_strings:
                found.append(p.prog)
                if p.prog in JSON_PATH_EXCEPTIONS:
                    assert a.nargs != 0, f"{p.prog} is fixed: drop it from JSON_PATH_EXCEPTIONS"
                    continue
                assert a.nargs == 0, f"{p.prog} --json takes a value"
    assert {"shearband bench tdgl", "shearband bench dem", "shearband coeffs"} <= set(found)


def test_plain_text_removes_rest_markup():
    from shearband.cli import plain_text

    assert plain_text("``a`` :mod:`shearband.x` :func:`~shearband.y.z`") == "a shearband.x z"
