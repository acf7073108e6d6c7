"""Where a build of the book came from: the git commit and the state of the working tree."""

from __future__ import annotations

import shutil
import subprocess

__all__ = ["git", "source_state"]


def git(*args, cwd=None, exe: str = "git"):
    """stdout of ``git *args``; None if git is missing or the command fails.

    Parameters
    ----------
    *args : str
        The git command and its arguments.
    cwd : path, optional
        Directory to run in (default: the current one).
    exe : str
        Name of the git program.

    Returns
    -------
    str or None

    Examples
    --------
    >>> git("--version", exe="no-such-git-program") is None
    True
    """
    path = shutil.which(exe)
    if path is None:
        return None
    try:
        done = subprocess.run([path, *args], cwd=cwd, capture_output=True,
                              text=True, timeout=60, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout


def source_state(cwd=None, exe: str = "git") -> tuple[str, str]:
    """The commit checked out and whether the working tree is clean.

    Parameters
    ----------
    cwd : path, optional
        Directory inside the repository.
    exe : str
        Name of the git program.

    Returns
    -------
    (str, str)
        The commit's hash or ``"unknown"``; ``"clean"``, ``"dirty: n changed path(s)"``
        or ``"unknown"``.
    """
    head = git("rev-parse", "HEAD", cwd=cwd, exe=exe)
    porcelain = git("status", "--porcelain", cwd=cwd, exe=exe)
    commit = head.strip() if head else "unknown"
    changed = porcelain.splitlines() if porcelain is not None else None
    if changed is None or commit == "unknown":
        return commit, "unknown"
    n = len(changed)
    plural = "s" if n != 1 else ""
    return commit, f"dirty: {n} changed path{plural}" if n else "clean"
