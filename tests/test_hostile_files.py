"""Issue 22, the files a hostile user points the command line at: a directory that only
looks like an output, read-only files, symbolic links, paths that cannot be written."""

import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from polarsmc.outputs.cli import main
from polarsmc.outputs.files import atomic_directory, atomic_file, is_output_directory

ROOT = Path(__file__).resolve().parents[1]
RECORD = {"command": "polarsmc reproduce", "seed": 0}


def _cli(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def _one_line_error(code, out, err, status=2):
    assert code == status, (code, err)
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("polarsmc: "), err
    assert "Traceback" not in err


def _genuine(path: Path) -> Path:
    """A directory as ``reproduce`` leaves it (without running the simulation)."""
    with atomic_directory(path, RECORD) as tmp:
        (tmp / "summary.csv").write_text("a,b\n1,2\n")
    return path


def _tree(path: Path) -> dict:
    return {str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*"))
            if p.is_file()}


def test_is_output_directory_needs_this_programs_manifest_listing_exactly_what_is_there(
        tmp_path):
    good = _genuine(tmp_path / "good")
    assert is_output_directory(good)
    foreign = tmp_path / "webapp"                                   # foil: any manifest.json
    foreign.mkdir()
    (foreign / "manifest.json").write_text('{"name": "x"}')
    assert not is_output_directory(foreign)
    (foreign / "manifest.json").write_text("not json")
    assert not is_output_directory(foreign)
    (foreign / "manifest.json").write_text('["polarsmc reproduce"]')
    assert not is_output_directory(foreign)
    extra = _genuine(tmp_path / "extra")                            # foil: a user's file
    (extra / "notes.txt").write_text("mine")
    assert not is_output_directory(extra)
    edited = _genuine(tmp_path / "edited")                          # foil: an edited file
    (edited / "summary.csv").write_text("my own numbers\n")
    assert not is_output_directory(edited)
    missing = _genuine(tmp_path / "missing")
    (missing / "summary.csv").unlink()
    assert not is_output_directory(missing)
    sub = _genuine(tmp_path / "sub")
    (sub / "data").mkdir()
    assert not is_output_directory(sub)


@pytest.mark.parametrize("what", ["foreign manifest", "user file", "edited file"])
def test_reproduce_refuses_a_directory_it_did_not_write_exactly(what, tmp_path, capsys):
    """Before the fix a file named manifest.json was enough, and index.html was deleted."""
    out = tmp_path / "webapp"
    if what == "foreign manifest":
        out.mkdir()
        (out / "manifest.json").write_text('{"name": "x"}')
        (out / "index.html").write_text("precious")
    else:
        _genuine(out)
        if what == "user file":
            (out / "index.html").write_text("precious")
        else:
            (out / "summary.csv").write_text("precious")
    before = _tree(tmp_path)
    code, out_, err = _cli(["reproduce", "--out", str(out)], capsys)
    _one_line_error(code, out_, err)
    assert "manifest" in err and str(out) in err
    assert _tree(tmp_path) == before


def test_read_only_output_is_refused_before_the_work(tmp_path, capsys):
    csv = tmp_path / "x.csv"
    csv.write_text("mine\n")
    csv.chmod(0o444)
    code, out, err = _cli(["run", "--scenario", "1", "--duration", "0.1", "--csv", str(csv)],
                          capsys)
    _one_line_error(code, out, err)
    assert "read-only" in err and str(csv) in err
    assert csv.read_text() == "mine\n" and stat.S_IMODE(csv.stat().st_mode) == 0o444


def test_atomic_file_refuses_read_only_and_keeps_the_mode_of_a_writable_file(tmp_path):
    ro = tmp_path / "ro.txt"
    ro.write_text("old")
    ro.chmod(0o444)
    with pytest.raises(PermissionError, match="read-only"):
        with atomic_file(ro) as tmp:
            tmp.write_text("new")
    assert ro.read_text() == "old" and sorted(os.listdir(tmp_path)) == ["ro.txt"]
    private = tmp_path / "private.txt"
    private.write_text("old")
    private.chmod(0o600)
    with atomic_file(private) as tmp:
        tmp.write_text("new")
    assert private.read_text() == "new" and stat.S_IMODE(private.stat().st_mode) == 0o600


def test_csv_through_a_symlink_writes_the_target_and_keeps_the_link(tmp_path, capsys):
    target = tmp_path / "data" / "real.csv"
    target.parent.mkdir()
    target.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    code, out, err = _cli(["run", "--scenario", "1", "--duration", "0.05", "--csv",
                           str(link)], capsys)
    assert code == 0, err
    assert link.is_symlink() and link.resolve() == target.resolve()
    assert target.read_text().startswith("run,label,t,")
    assert sorted(os.listdir(target.parent)) == ["real.csv"]        # no temporary left
    dangling = tmp_path / "dangling.csv"                             # a link to nothing yet
    dangling.symlink_to(tmp_path / "data" / "new.csv")
    with atomic_file(dangling) as tmp:
        tmp.write_text("fresh")
    assert dangling.is_symlink() and (tmp_path / "data" / "new.csv").read_text() == "fresh"


def _fails_fast_naming(args, final, capsys, fragment=None):
    code, out, err = _cli(args, capsys)
    _one_line_error(code, out, err)
    assert str(final) in err, err
    assert ".tmp" not in err, err
    if fragment is not None:
        assert fragment in err, err
    return err


def test_a_name_too_long_is_refused_before_the_work(tmp_path, capsys, monkeypatch):
    """Before the fix the 30 s run went first, then failed on the temporary's name."""
    monkeypatch.chdir(tmp_path)
    import polarsmc.sim.simulate as module

    def never(*args, **kwargs):
        raise AssertionError("the simulation ran before the output path was checked")

    monkeypatch.setattr(module, "simulate", never)
    name = "a" * 250 + ".csv"
    _fails_fast_naming(["run", "--scenario", "1", "--csv", name], name, capsys, "too long")
    _fails_fast_naming(["sweep", "--map", "point", "--grid", "2", "--headings", "1",
                        "--out", "b" * 250 + ".csv"], "b" * 250, capsys, "too long")
    _fails_fast_naming(["reproduce", "--out", "c" * 250], "c" * 250, capsys, "too long")
    assert list(tmp_path.iterdir()) == []


def test_unwritable_places_are_named_by_the_final_path(tmp_path, capsys, monkeypatch):
    import polarsmc.sim.simulate as module

    def never(*args, **kwargs):
        raise AssertionError("the simulation ran before the output path was checked")

    monkeypatch.setattr(module, "simulate", never)
    _fails_fast_naming(["run", "--scenario", "1", "--csv", "/proc/version"],
                       "/proc/version", capsys)
    _fails_fast_naming(["reproduce", "--out", "/proc/xyz"], "/proc/xyz", capsys)
    afile = tmp_path / "afile"
    afile.write_text("x")
    err = _fails_fast_naming(["reproduce", "--out", str(afile / "sub")], afile / "sub",
                             capsys, "not a directory")
    assert "permission denied" not in err
    _fails_fast_naming(["run", "--scenario", "1", "--csv", str(afile / "x.csv")],
                       afile / "x.csv", capsys, "not a directory")
    assert sorted(os.listdir(tmp_path)) == ["afile"]


def test_closed_stdout_is_one_line_not_a_traceback():
    """``polarsmc run --scenario 1 >&-``: before the fix, AttributeError on sys.stdout."""
    r = subprocess.run([sys.executable, "-m", "polarsmc", "run", "--scenario", "1",
                        "--duration", "0.1"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                       text=True, cwd=ROOT, close_fds=True,
                       preexec_fn=lambda: os.close(1))
    assert r.returncode == 2, r.stderr
    assert r.stderr.count("\n") == 1 and r.stderr.startswith("polarsmc: "), r.stderr
    assert "stdout" in r.stderr or "standard output" in r.stderr
