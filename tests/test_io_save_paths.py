"""Saving to a path that cannot hold the file (a directory, a missing folder, a file
where the C export wants a folder) is a clear error that names the path, writes
nothing and leaves no temporary file behind; a good path is written whole."""

import pytest

import fuzzyjax as fj
from fuzzyjax.io import load_fis, load_fll, save_c, save_fis, save_fll

SAVES = {"fis": (save_fis, load_fis), "fll": (save_fll, load_fll)}


@pytest.fixture(scope="module")
def controller():
    return fj.presets.paper_controller(optimised=True)


@pytest.mark.parametrize("fmt", SAVES)
def test_a_directory_is_refused_and_nothing_is_left(tmp_path, controller, fmt):
    save, _ = SAVES[fmt]
    target = tmp_path / "folder"
    target.mkdir()
    with pytest.raises(IsADirectoryError, match="is a directory"):
        save(*controller, target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder"]
    assert list(target.iterdir()) == []


@pytest.mark.parametrize("fmt", SAVES)
def test_a_missing_folder_is_named(tmp_path, controller, fmt):
    save, _ = SAVES[fmt]
    target = tmp_path / "missing" / f"paper.{fmt}"
    with pytest.raises(FileNotFoundError, match="no folder .*missing"):
        save(*controller, target)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("fmt", SAVES)
def test_an_existing_file_is_replaced_whole(tmp_path, controller, fmt):
    save, load = SAVES[fmt]
    target = tmp_path / f"paper.{fmt}"
    target.write_text("not a controller")
    save(*controller, target)
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]
    system, _ = load(target)
    assert system.n_rules == controller[0].n_rules


def test_c_export_refuses_a_file_as_its_folder(tmp_path, controller):
    blocker = tmp_path / "out"
    blocker.write_text("a file")
    with pytest.raises(NotADirectoryError, match="it is a file"):
        save_c(*controller, blocker)
    assert blocker.read_text() == "a file"
    header, source = save_c(*controller, tmp_path / "gen" / "flc.c")
    assert header.name == "flc.h" and source.read_text().startswith("/*")
    assert sorted(p.name for p in header.parent.iterdir()) == ["flc.c", "flc.h"]
