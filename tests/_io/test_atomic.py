"""Atomic files and whole-run output folders: nothing half-written, nothing mixed, nothing lost."""
import hashlib
import json
import os

import pytest

from redkin._io import MANIFEST, OutputDir, atomic_file


def test_atomic_file_replaces_whole(tmp_path):
    f = tmp_path / "q.csv"
    f.write_text("old")
    with atomic_file(f) as fh:
        fh.write("new content")
        assert f.read_text() == "old"                    # not visible until the block ends
    assert f.read_text() == "new content"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["q.csv"]


@pytest.mark.parametrize("exc", [OSError("disk full"), KeyboardInterrupt()])
def test_atomic_file_failure_keeps_the_old_file(tmp_path, exc):
    f = tmp_path / "q.csv"
    f.write_text("old")
    with pytest.raises(type(exc)):
        with atomic_file(f) as fh:
            fh.write("half of a file")
            raise exc
    assert f.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["q.csv"]   # no temporary left


def test_atomic_file_refuses_a_folder_and_an_empty_name(tmp_path):
    with pytest.raises(ValueError, match="folder"):
        with atomic_file(tmp_path):
            pass
    with pytest.raises(ValueError, match="empty"):
        with atomic_file(""):
            pass


def _run(out, files, fail=None):
    with OutputDir(out, "redkin test", "9.9") as d:
        for name, text in files.items():
            (d / name).write_text(text)
            if fail is not None:
                raise fail


def test_output_dir_manifest_lists_every_file_with_its_hash(tmp_path):
    out = tmp_path / "run"
    _run(out, {"a.txt": "alpha", "b.csv": "t,q1\n0,1\n"})
    man = json.loads((out / MANIFEST).read_text())
    assert man["command"] == "redkin test" and man["version"] == "9.9"
    by_name = {f["name"]: f for f in man["files"]}
    assert set(by_name) == {"a.txt", "b.csv"}
    for name, f in by_name.items():
        data = (out / name).read_bytes()
        assert f["bytes"] == len(data) and f["sha256"] == hashlib.sha256(data).hexdigest()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]      # no staging folder left


@pytest.mark.parametrize("exc", [RuntimeError("late failure"), KeyboardInterrupt()])
def test_failed_run_leaves_the_previous_run_intact(tmp_path, exc):
    out = tmp_path / "run"
    _run(out, {"a.txt": "first"})
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    with pytest.raises(type(exc)):
        _run(out, {"a.txt": "second", "b.txt": "x"}, fail=exc)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_a_new_run_replaces_the_old_one_whole(tmp_path):
    out = tmp_path / "run"
    _run(out, {"a.txt": "first", "old_only.png": "x"})
    _run(out, {"a.txt": "second"})
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", MANIFEST]   # nothing of the old run is mixed in
    assert (out / "a.txt").read_text() == "second"


def test_foreign_folders_files_and_the_current_folder_are_refused(tmp_path, monkeypatch):
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("precious")
    with pytest.raises(ValueError, match="did not write"):
        _run(foreign, {"a.txt": "x"})
    assert (foreign / "thesis.tex").read_text() == "precious"
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ValueError, match="is a file"):
        _run(f, {"a.txt": "x"})
    for empty in ("", "  ", None):
        with pytest.raises(ValueError, match="empty"):
            OutputDir(empty, "c", "v")
    monkeypatch.chdir(foreign)
    for here in (".", str(foreign), str(tmp_path)):
        with pytest.raises(ValueError, match="current folder"):
            OutputDir(here, "c", "v")


def test_an_interrupted_swap_is_recovered(tmp_path):
    out = tmp_path / "run"
    _run(out, {"a.txt": "first"})
    os.replace(out, tmp_path / "run.previous")           # as if killed between the two renames
    _run(out, {"b.txt": "second"})
    assert sorted(p.name for p in out.iterdir()) == ["b.txt", MANIFEST]
    assert not (tmp_path / "run.previous").exists()


def test_atomic_temporary_keeps_the_suffix_and_errors_name_the_real_file(tmp_path):
    with atomic_file(tmp_path / "anim.gif", "wb") as fh:
        assert fh.name.endswith(".gif") and os.path.dirname(fh.name) == str(tmp_path)
        with open(fh.name, "wb") as by_name:               # a writer that wants a file name
            by_name.write(b"GIF89a")
    assert (tmp_path / "anim.gif").read_bytes() == b"GIF89a"
    with pytest.raises(FileNotFoundError) as e:
        with atomic_file(tmp_path / "no" / "x.png", "wb"):
            pass
    assert e.value.filename == str(tmp_path / "no" / "x.png")


def test_output_dir_refuses_a_path_through_a_file_and_read_only_folders(tmp_path, monkeypatch):
    (tmp_path / "afile").write_text("x")
    with pytest.raises(ValueError, match="is a file, not a folder"):
        _run(tmp_path / "afile" / "sub" / "run", {"a.txt": "x"})
    import redkin._io.atomic as atomic
    ro = tmp_path / "ro"
    ro.mkdir()
    real = atomic.os.access
    monkeypatch.setattr(atomic.os, "access", lambda p, m: False if str(p) == str(ro) else real(p, m))
    for out in (ro, ro / "run"):
        with pytest.raises(PermissionError, match="not writable"):
            _run(out, {"a.txt": "x"})
    assert list(ro.iterdir()) == []


@pytest.mark.parametrize("exc", [RuntimeError("late failure"), KeyboardInterrupt()])
def test_a_failed_run_removes_the_folders_it_created(tmp_path, exc):
    with pytest.raises(type(exc)):
        _run(tmp_path / "a" / "b" / "run", {"x.txt": "1"}, fail=exc)
    assert list(tmp_path.iterdir()) == []


def test_an_interrupt_between_the_two_renames_puts_the_old_run_back(tmp_path, monkeypatch):
    out = tmp_path / "run"
    _run(out, {"a.txt": "first"})
    import redkin._io.atomic as atomic
    real, calls = atomic.os.replace, []

    def replace(a, b):
        calls.append((a, b))
        if len(calls) == 3:                                 # manifest, out -> previous, then Ctrl-C
            raise KeyboardInterrupt
        return real(a, b)
    monkeypatch.setattr(atomic.os, "replace", replace)
    with pytest.raises(KeyboardInterrupt):
        _run(out, {"a.txt": "second"})
    assert (out / "a.txt").read_text() == "first" and sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_stale_staging_folders_of_dead_processes_are_removed(tmp_path):
    dead = tmp_path / ".run.staging-999999999"
    dead.mkdir()
    (dead / "half.png").write_bytes(b"\x89PNG")
    _run(tmp_path / "run", {"a.txt": "x"})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
