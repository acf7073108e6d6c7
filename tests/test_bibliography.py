"""The bibliography as the text uses it: every entry of book/references.bib is cited
somewhere in the book ({cite}, {cite:t}, {cite:p}, ... in a notebook's markdown or a
.md page), and every key the book cites is in the .bib."""

import re
from pathlib import Path

import nbformat

BOOK = Path(__file__).resolve().parents[1] / "book"

#: a citation role, {cite}`a` or {cite:t}`a,b`, and the keys between its backticks
CITE = re.compile(r"\{cite(?::[a-z]+)?\}`([^`]*)`")
ENTRY = re.compile(r"^\s*@\s*(\w+)\s*\{\s*([^,\s]+)\s*,", re.M)


def bib_keys(bib: str) -> set[str]:
    """The keys of the entries of a BibTeX file (not @string, @comment, @preamble)."""
    return {key for kind, key in ENTRY.findall(bib)
            if kind.lower() not in ("string", "comment", "preamble")}


def cited_keys(text: str) -> set[str]:
    """The keys that the citation roles in ``text`` cite."""
    return {k.strip() for keys in CITE.findall(text) for k in keys.split(",") if k.strip()}


def bibliography_problems(bib: str, texts: dict[str, str]) -> list[str]:
    """Entries that no text cites, and cited keys that are not entries."""
    entries = bib_keys(bib)
    cited = {}
    for name, text in texts.items():
        for key in cited_keys(text):
            cited.setdefault(key, []).append(name)
    return ([f"{k}: in references.bib but cited nowhere" for k in sorted(entries - set(cited))]
            + [f"{k}: cited in {', '.join(sorted(cited[k]))} but not in references.bib"
               for k in sorted(set(cited) - entries)])


def book_texts() -> dict[str, str]:
    """The book's prose: the markdown cells of every notebook and every .md page."""
    texts = {p.name: p.read_text() for p in sorted(BOOK.glob("*.md"))}
    for p in sorted(BOOK.glob("*.ipynb")):
        nb = nbformat.read(p, as_version=4)
        texts[p.name] = "\n\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    return texts


BIB = """
@string{ieee = "IEEE"}
@book{used, title = {A}}
@article{ alsoused ,
  title = {B}}
@article{unused, title = {C}}
"""


def test_the_rules_on_a_synthetic_book():
    assert bib_keys(BIB) == {"used", "alsoused", "unused"}
    text = "As {cite:t}`used` shows ({cite:p}`alsoused, missing`), and {cite}`used`."
    assert cited_keys(text) == {"used", "alsoused", "missing"}
    # a key in a code span is not a citation role
    assert cited_keys("`used` and {ref}`unused`") == set()
    assert bibliography_problems(BIB, {"a.md": text, "b.ipynb": "{cite:ps}`used`"}) == [
        "unused: in references.bib but cited nowhere",
        "missing: cited in a.md but not in references.bib"]
    assert bibliography_problems(BIB, {"a.md": text + " {cite}`unused`"}) == [
        "missing: cited in a.md but not in references.bib"]


def test_every_entry_is_cited_and_every_citation_is_an_entry():
    texts = book_texts()
    assert "01_introduction.ipynb" in texts and "index.ipynb" in texts
    bib = (BOOK / "references.bib").read_text()
    assert len(bib_keys(bib)) >= 5
    assert bibliography_problems(bib, texts) == []
