"""polarsmc.studies.provenance: the commit and tree state of a build."""

import shutil
import subprocess

import pytest

from polarsmc.studies.provenance import git, source_state


def test_missing_git_and_empty_repository_are_unknown(tmp_path):
    assert git("--version", exe="no-such-git-program") is None
    assert source_state(tmp_path, exe="no-such-git-program") == ("unknown", "unknown")
    if shutil.which("git") is None:
        pytest.skip("git not installed")
    git("init", "--quiet", cwd=tmp_path)                # no commit yet
    assert git("rev-parse", "HEAD", cwd=tmp_path) is None
    assert source_state(tmp_path) == ("unknown", "unknown")


@pytest.mark.skipif(shutil.which("git") is None, reason="git not installed")
def test_clean_then_dirty_tree(tmp_path):
    run = dict(cwd=tmp_path, check=True, capture_output=True)
    subprocess.run(["git", "init", "--quiet"], **run)
    (tmp_path / "a").write_text("1")
    subprocess.run(["git", "add", "a"], **run)
    subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", "commit",
                    "--quiet", "-m", "a"], **run)
    commit, tree = source_state(tmp_path)
    assert len(commit) in (40, 64) and tree == "clean"
    (tmp_path / "a").write_text("2")
    (tmp_path / "b").write_text("3")
    assert source_state(tmp_path) == (commit, "dirty: 2 changed paths")
    (tmp_path / "b").unlink()
    assert source_state(tmp_path)[1] == "dirty: 1 changed path"
