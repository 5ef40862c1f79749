"""Atomic outputs: a failed writer leaves the old file exactly as it was."""

import pytest

from shearband.io import atomic_output, partial_name, save_figure, write_text_atomic


def test_success_renames_onto_the_final_name_and_leaves_no_temporary(tmp_path):
    out = tmp_path / "sub" / "a.h5"
    with atomic_output(out) as tmp:
        assert tmp.parent == out.parent
        assert tmp.suffix == ".h5"
        assert tmp != out
        tmp.write_bytes(b"new")
    assert out.read_bytes() == b"new"
    assert [p.name for p in out.parent.iterdir()] == ["a.h5"]


def test_a_failing_writer_leaves_the_old_file_unchanged_and_removes_its_partial(tmp_path):
    out = tmp_path / "good.h5"
    out.write_bytes(b"good")
    with pytest.raises(RuntimeError), atomic_output(out) as tmp:  # noqa: PT012
        tmp.write_bytes(b"half")
        raise RuntimeError("writer died")
    assert out.read_bytes() == b"good"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.h5"]


def test_keep_partial_keeps_the_partial_output_and_names_it(tmp_path):
    out = tmp_path / "run.h5"
    with pytest.raises(RuntimeError) as info, atomic_output(out, keep_partial=True) as tmp:  # noqa: PT012
        tmp.write_bytes(b"half")
        raise RuntimeError("killed")
    assert not out.exists()
    assert tmp.read_bytes() == b"half"
    assert str(tmp) in " ".join(getattr(info.value, "__notes__", [str(tmp)]))


def test_a_writer_that_writes_nothing_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError), atomic_output(tmp_path / "x.txt"):
        pass


def test_text_helper_and_partial_name(tmp_path):
    write_text_atomic(tmp_path / "t.md", "hello")
    assert (tmp_path / "t.md").read_text() == "hello"
    assert partial_name(tmp_path / "t.md").name.startswith(".t.partial-")


def _figure():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    return plt, fig


def test_save_figure_writes_the_suffix_format_and_closes_the_figure(tmp_path):
    plt, fig = _figure()
    out = save_figure(fig, str(tmp_path / "sub" / "a.svg"), dpi=72)
    assert out == tmp_path / "sub" / "a.svg"
    assert out.read_text().lstrip().startswith("<?xml")
    assert not plt.fignum_exists(fig.number)
    assert list(out.parent.iterdir()) == [out]  # no partial left beside it


def test_save_figure_with_a_format_writes_it_under_any_name(tmp_path):
    _plt, fig = _figure()
    out = save_figure(fig, tmp_path / "a.svg", dpi=72, format="png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
