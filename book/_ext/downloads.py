"""Sphinx extension: each notebook page offers its executed notebook for download.

The book's notebooks are kept without outputs, so the theme's download button, which
serves the *source*, would hand out empty notebooks.  myst-nb writes each notebook as
executed by the build to ``<outdir>/../jupyter_execute/<docname>.ipynb``; this copies those
into the HTML as ``_downloads_executed/<docname>.ipynb`` and adds a first entry to the
theme's download menu pointing there (a relative link: the book works from disk or any
server, offline).  The source stays in the menu, named as such.  A notebook whose
executed copy is missing is a warning (an error under -W); tests/test_browser.py follows
every page's link and reads the notebook it gets.

It also keys the jupyter-cache those executed notebooks come from (`notebook_keys`,
`prepare_cache`, run by `make book`; see the section at the end).
"""

import hashlib
import json
import shutil
import subprocess
from pathlib import Path

from sphinx.util import logging

LOGGER = logging.getLogger(__name__)
FOLDER = "_downloads_executed"


def _executed_dir(app) -> Path:
    cfg = getattr(app.env, "mystnb_config", None)
    folder = getattr(cfg, "output_folder", None)
    return Path(folder) if folder else Path(app.outdir).parent / "jupyter_execute"


def _is_notebook(app, docname) -> bool:
    return docname in app.env.found_docs and \
        Path(app.env.doc2path(docname)).suffix == ".ipynb"


def _add_button(app, pagename, templatename, context, doctree):
    if app.builder.name != "html":
        return
    notebook = _is_notebook(app, pagename)
    for group in context.get("header_buttons", []):
        if group.get("label") != "download-buttons":
            continue
        for button in group["buttons"]:
            if button.get("label") == "download-source-button" and notebook:
                button["text"] = ".ipynb (source, no outputs)"
                button["tooltip"] = "Download the notebook as written, without outputs"
            elif button.get("label") == "download-pdf-button":
                button["text"] = ".pdf (print this page)"
        if notebook:
            group["buttons"].insert(0, {
                "type": "link",
                "url": context["pathto"](f"{FOLDER}/{pagename}.ipynb", 1),
                "text": ".ipynb (executed)",
                "tooltip": "Download the notebook as this build ran it, with outputs",
                "icon": "fas fa-code",
                "label": "download-executed-button",
            })


def _restore_outputs(app, source, notebooks):
    """Write each executed notebook from the jupyter-cache the build read.

    In ``execute_notebooks: cache`` mode myst-nb 1.4 renders the cached outputs but
    writes ``jupyter_execute/<docname>.ipynb`` from the notebook it read, without
    them; the cache's match, merged into the source, is the notebook the page shows.
    """
    cfg = getattr(app.env, "mystnb_config", None)
    if getattr(cfg, "execution_mode", None) != "cache":
        return
    import nbformat
    from jupyter_cache import get_cache

    cache = get_cache(cfg.execution_cache_path or ".jupyter_cache")
    for docname in notebooks:
        nb = nbformat.read(app.env.doc2path(docname), as_version=4)
        try:
            _, merged = cache.merge_match_into_notebook(nb)
        except KeyError:
            LOGGER.warning("downloads: %s is not in the cache %s", docname,
                           cfg.execution_cache_path)
            continue
        out = source.joinpath(*f"{docname}.ipynb".split("/"))
        out.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(merged, out)


def _copy_executed(app, exception):
    if exception is not None or app.builder.name != "html":
        return
    source = _executed_dir(app)
    target = Path(app.outdir) / FOLDER
    notebooks = sorted(d for d in app.env.found_docs if _is_notebook(app, d))
    _restore_outputs(app, source, notebooks)
    for docname in notebooks:
        executed = source.joinpath(*f"{docname}.ipynb".split("/"))
        if not executed.is_file():
            LOGGER.warning("downloads: no executed notebook for %s at %s",
                           docname, executed)
            continue
        dest = target.joinpath(*f"{docname}.ipynb".split("/"))
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(executed, dest)
    LOGGER.info("downloads: %d executed notebooks copied to %s", len(notebooks), target)


def setup(app):
    app.connect("html-page-context", _add_button, priority=502)
    app.connect("build-finished", _copy_executed)
    return {"parallel_read_safe": True, "parallel_write_safe": False}


# ---- the notebook cache's key ------------------------------------------------------
# jupyter-cache matches a notebook by its code cells only, so on its own it would serve
# the outputs of an older package.  `make book` therefore keys every notebook on what its
# execution reads besides its code: the package's tracked sources, the lock and the
# project files the notebooks open.  Before executing, the cache drops the record of each
# notebook whose key differs from the one the cache was filled with (all of them when the
# package changed, one when only its code did) and keeps the others; a markdown cell is
# not part of any key.  CLI: python book/_ext/downloads.py prepare CACHE NOTEBOOK...
#                            python book/_ext/downloads.py keys NOTEBOOK...

ROOT = Path(__file__).resolve().parents[2]
# what every execution reads or installs besides polarsmc/
INPUTS = ("environment.lock", "pyproject.toml")
# project files a notebook may open; one enters a notebook's key when its code names it
# (09_region reads benchmarks/continuous.json, 17_tables _toc.yml, the landing page the
# Makefile), so `make bench`
# rewriting benchmarks/book.json re-executes nothing
READ_FILES = ("_toc.yml", "Makefile", "benchmarks/*.json")
KEYS_FILE = "polarsmc-keys.json"


def _git(root, *args):
    try:
        # --no-optional-locks: reading the status must not rewrite the index, which
        # the Makefile watches
        done = subprocess.run(["git", "--no-optional-locks", *args], cwd=root,
                              capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return done.stdout


def package_files(root=ROOT):
    """The files whose contents every notebook's key covers, sorted.

    Parameters
    ----------
    root : pathlib.Path
        The repository.

    Returns
    -------
    list of pathlib.Path
        Every file git tracks under ``polarsmc/`` (outside a git checkout, every
        file there but compiled bytecode), environment.lock and pyproject.toml.
    """
    root = Path(root)
    tracked = _git(root, "ls-files", "-z", "polarsmc")
    if tracked is None:
        files = [f for f in root.glob("polarsmc/**/*")
                 if "__pycache__" not in f.parts]
    else:
        files = [root / p for p in tracked.split("\0") if p]
    files += [root / p for p in INPUTS]
    return sorted({f for f in files if f.is_file()})


def _digest(root, files) -> str:
    h = hashlib.sha256()
    for f in files:
        h.update(f.relative_to(root).as_posix().encode() + b"\0")
        h.update(hashlib.sha256(f.read_bytes()).digest())
    return h.hexdigest()


def package_key(root=ROOT) -> str:
    """SHA-256 of the package's sources, the lock and pyproject.toml (`package_files`)."""
    return _digest(Path(root), package_files(root))


def _code(data) -> list:
    return [{"source": "".join(c["source"]) if isinstance(c["source"], list)
             else c["source"], "metadata": c.get("metadata", {})}
            for c in data["cells"] if c["cell_type"] == "code"]


def code_key(notebook) -> str:
    """SHA-256 of what jupyter-cache matches a notebook on: its code cells and kernel.

    Markdown and raw cells, outputs and execution counts do not enter it.
    """
    data = json.loads(Path(notebook).read_text(encoding="utf-8"))
    kernel = data.get("metadata", {}).get("kernelspec", {})
    text = json.dumps({"kernelspec": kernel, "cells": _code(data)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def notebook_keys(notebooks, root=ROOT) -> dict:
    """Each notebook's cache key: its code, the package and the project files it reads.

    Parameters
    ----------
    notebooks : iterable of str or pathlib.Path
        The notebooks, relative to `root` or absolute.
    root : pathlib.Path
        The repository.

    Returns
    -------
    dict
        ``{path relative to root: hex key}``; a key changes when a file of
        `package_files` or a code cell of that notebook changes, or a file of
        `READ_FILES` its code names, and not when a markdown cell does.  A notebook
        that prints the source state (``source_state(``) also keys on the commit and
        the working tree's status.

    Examples
    --------
    >>> keys = notebook_keys(["book/01_introduction.ipynb"])
    >>> len(keys["book/01_introduction.ipynb"])
    64
    """
    root = Path(root)
    shared = package_key(root)
    readable = sorted({f for pattern in READ_FILES for f in root.glob(pattern)
                       if f.is_file()})
    keys = {}
    for nb in notebooks:
        path = Path(nb) if Path(nb).is_absolute() else root / nb
        code = "\n".join(c["source"] for c in
                         _code(json.loads(path.read_text(encoding="utf-8"))))
        read = [f for f in readable if f.name in code]
        parts = [shared, code_key(path), _digest(root, read)]
        if "source_state(" in code:
            parts += [_git(root, "rev-parse", "HEAD") or "",
                      _git(root, "status", "--porcelain") or ""]
        keys[path.relative_to(root).as_posix()] = \
            hashlib.sha256("\n".join(parts).encode()).hexdigest()
    return keys


def prepare_cache(cache_path, notebooks, root=ROOT) -> list:
    """Drop from the cache every notebook whose key changed; record the new keys.

    A cache without a keys file (one a build left half-filled, or of an older
    Makefile) is wiped whole.  The keys are written before the notebooks execute,
    so a build stopped half-way leaves no record under a key it does not hold.

    Parameters
    ----------
    cache_path : str or pathlib.Path
        The jupyter-cache folder.
    notebooks : iterable of str or pathlib.Path
        The book's notebooks.
    root : pathlib.Path
        The repository.

    Returns
    -------
    list of str
        The notebooks that will be executed again.
    """
    from jupyter_cache import get_cache

    cache_path = Path(cache_path)
    keys = notebook_keys(notebooks, root)
    keys_file = cache_path / KEYS_FILE
    old = json.loads(keys_file.read_text()) if keys_file.is_file() else None
    if old is None and cache_path.exists():
        shutil.rmtree(cache_path)
    stale = [nb for nb in keys if (old or {}).get(nb) != keys[nb]]
    if cache_path.exists():
        import nbformat

        cache = get_cache(cache_path)
        for nb in stale:
            try:
                record = cache.match_cache_notebook(
                    nbformat.read(Path(root) / nb, as_version=4))
            except KeyError:
                continue
            cache.remove_cache(record.pk)
    cache_path.mkdir(parents=True, exist_ok=True)
    keys_file.write_text(json.dumps(keys, indent=1, sort_keys=True) + "\n")
    return stale


if __name__ == "__main__":
    import sys

    command, args = sys.argv[1], sys.argv[2:]
    if command == "prepare":
        again = prepare_cache(args[0], args[1:])
        print(f"notebook cache {args[0]}: {len(args) - 1 - len(again)} notebooks reused, "
              f"{len(again)} to execute" + (f" ({', '.join(again)})" if again else ""))
    elif command == "keys":
        print(json.dumps(notebook_keys(args), indent=1, sort_keys=True))
    else:
        sys.exit(f"unknown command {command!r}: prepare CACHE NB... | keys NB...")
