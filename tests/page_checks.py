"""What a reader would see as broken on a page of the built book, decided from its HTML.

The browser test (tests/test_browser.py) hands these functions each page as Chromium
shows it, after MathJax has typeset the math and every collapsed block has been opened;
tests/test_page_checks.py runs them on small synthetic pages, each built to be flagged,
so the rules are tested without a browser.  Each function returns a list of problems,
one sentence each, naming where the reader would see it.

The rules:

* raw TeX: a ``$`` or a backslash macro (``\\theta``) in the text a reader sees, outside
  code, outputs, scripts and the typeset math;
* tables: a row whose number of cells (colspans counted) differs from its header's, or
  a cell that shows raw TeX (math that met the Markdown table's ``|``); in Markdown
  source, a row with more unescaped ``|`` than its header;
* dead links: an internal ``href`` to a page that is not there, or to an ``#anchor``
  that the target page does not define;
* figures: an ``<img>`` in the content needs a description: alt text that is not a
  file name, or a ``<figcaption>``.  A notebook figure (an image in a cell's output,
  whose alt text myst-nb sets to the file name) counts as captioned when the reader
  sees text naming it next to it: a title drawn into the figure by the cell's code
  (``suptitle``, ``set_title`` or a ``title=`` argument, directly or through a function
  of the same notebook whose code does), a ``<figcaption>``, or a paragraph of text
  right after the cell;
* wide blocks: a ``pre`` (code or output) wider than the column it sits in, measured in
  the browser as ``scrollWidth > clientWidth``;
* the landing page (:func:`landing_problems`) answers first: a verdict table whose rows
  each link to their evidence, and a figure, both before the list of chapters.
"""

from __future__ import annotations

import ast
import functools
import re
from collections.abc import Callable, Iterable
from pathlib import PurePosixPath
from urllib.parse import unquote, urljoin, urlparse

from bs4 import BeautifulSoup, NavigableString, Tag

#: A dollar sign, or a backslash followed by letters (a TeX macro such as ``\theta``).
RAW_TEX = re.compile(r"\$|\\[A-Za-z]+")
#: Elements whose text is not prose: code, outputs, scripts, and math (typeset or not;
#: untypeset math is the browser test's own "not typeset" check).
NOT_PROSE_TAGS = {"pre", "code", "kbd", "samp", "script", "style", "noscript", "template",
                  "textarea", "svg", "math", "mjx-container", "mjx-assistive-mml"}
NOT_PROSE_CLASSES = {"cell_output", "output", "math", "highlight", "MathJax"}
#: The words by which a figure's code draws a title into it.
TITLE_CALLS = ("suptitle(", "set_title(", "title=")
IMAGE_NAME = re.compile(r"^\S*\.(png|jpe?g|svg|gif|webp)$", re.I)


@functools.lru_cache(maxsize=4)
def soup_of(html: str) -> BeautifulSoup:
    """The parsed page, parsed once for all the checks of a page: every check only reads
    it (none may change it).  The browser test's pages are up to 0.7 MB of HTML, and
    parsing one takes about half a second."""
    return BeautifulSoup(html, "html.parser")


def _content(soup: BeautifulSoup) -> Tag:
    """The page's content column (the article), or the whole body of a bare page."""
    return (soup.select_one("article.bd-article") or soup.select_one("main")
            or soup.body or soup)


def _is_prose(node) -> bool:
    for el in node.parents:
        if el.name in NOT_PROSE_TAGS:
            return False
        if NOT_PROSE_CLASSES.intersection(el.get("class") or ()):
            return False
    return True


def _squash(text: str, width: int = 70) -> str:
    """``text`` on one line, cut to ``width``, in quotes (backslashes kept as they are)."""
    text = " ".join(text.split())
    return "'" + (text if len(text) <= width else text[:width - 1] + "…") + "'"


def _block_of(node) -> Tag | None:
    for el in node.parents:
        if el.name in ("p", "li", "td", "th", "dt", "dd", "h1", "h2", "h3", "h4", "h5",
                       "h6", "caption", "figcaption", "div"):
            return el
    return None


def _row_name(tr: Tag) -> str:
    first = tr.find(["td", "th"])
    return _squash(first.get_text(" ") if first else "", 50)


def raw_tex(html: str) -> list[str]:
    """TeX left raw in the prose a reader sees (table cells are :func:`table_problems`'s).

    Parameters
    ----------
    html : str
        The page, with its math typeset.

    Returns
    -------
    list of str
        One problem per block (paragraph, list item, heading) that shows raw TeX.
    """
    problems, seen = [], set()
    for node in _content(soup_of(html)).find_all(string=True):
        if not isinstance(node, NavigableString) or not RAW_TEX.search(node):
            continue
        if not _is_prose(node) or node.find_parent(["td", "th"]):
            continue
        block = _block_of(node)
        if id(block) in seen:
            continue
        seen.add(id(block))
        tex = ", ".join(sorted(set(RAW_TEX.findall(str(node)))))
        text = block.get_text(" ") if block is not None else str(node)
        problems.append(f"raw TeX ({tex}) in: {_squash(text)}")
    return problems


def _width(cells: Iterable[Tag]) -> int:
    return sum(int(c.get("colspan", 1) or 1) for c in cells)


def table_problems(html: str) -> list[str]:
    """Table rows split by math: a cell count that differs from the header's, or a cell
    showing raw TeX.

    Parameters
    ----------
    html : str
        The page, with its math typeset.

    Returns
    -------
    list of str
        One problem per broken row, named by the text of its first cell.
    """
    problems = []
    for table in _content(soup_of(html)).find_all("table"):
        if not _is_prose(table):
            continue                        # a DataFrame in an output is not prose
        rows = [tr for tr in table.find_all("tr") if tr.find_parent("table") is table]
        if not rows:
            continue
        header = _width(rows[0].find_all(["td", "th"], recursive=False))
        for tr in rows[1:]:
            cells = tr.find_all(["td", "th"], recursive=False)
            if _width(cells) != header:
                problems.append(f"table row {_row_name(tr)}: {_width(cells)} cells, "
                                f"its header has {header}")
            raw = []
            for k, cell in enumerate(cells, 1):
                texts = [s for s in cell.find_all(string=True)
                         if RAW_TEX.search(s) and _is_prose(s)]
                if texts:
                    raw.append(f"cell {k} shows {_squash(' '.join(texts), 30)}")
            if raw:
                problems.append(f"table row {_row_name(tr)}: raw TeX, " + "; ".join(raw))
    return problems


_PIPE = re.compile(r"(?<!\\)\|")
_CODE_SPAN = re.compile(r"`[^`]*`")


def split_markdown_rows(markdown: str) -> list[str]:
    """Rows of the Markdown tables in ``markdown`` with more cells than their header.

    A ``|`` that math or text carries unescaped splits its cell; the Markdown parser
    then drops the excess cells silently, so the rendered table keeps its width and the
    split shows only as stray TeX.  (A ``|`` inside a code span is counted too, as the
    GFM table syntax does.)

    Parameters
    ----------
    markdown : str

    Returns
    -------
    list of str
        One problem per split row, named by its first cell.
    """
    def cells(line):
        line = line.strip()
        line = line[1:] if line.startswith("|") else line
        line = line[:-1] if line.endswith("|") and not line.endswith("\\|") else line
        return _PIPE.split(line)

    problems, lines = [], markdown.splitlines()
    for i in range(len(lines) - 1):
        if "|" in lines[i] and re.fullmatch(r"\s*\|?\s*:?-+:?\s*(\|\s*:?-+:?\s*)*\|?\s*",
                                            lines[i + 1]):
            width = len(cells(lines[i]))
            for row in lines[i + 2:]:
                if "|" not in row:
                    break
                if len(cells(row)) > width:
                    problems.append(f"Markdown table row {_squash(cells(row)[0], 50)}: "
                                    f"{len(cells(row))} cells, its header has {width}")
    return problems


def internal_target(page: str, href: str) -> tuple[str, str] | None:
    """The page (relative to the book's root) and anchor an internal ``href`` on
    ``page`` leads to, or None for an external link, a bare ``#`` or a script.

    Examples
    --------
    >>> internal_target("book/a.html", "b.html#x")
    ('book/b.html', 'x')
    >>> internal_target("book/a.html", "#")
    >>> internal_target("book/a.html", "https://doi.org/10.1/2")
    """
    if not href or href == "#" or href.startswith(("mailto:", "javascript:", "data:")):
        return None
    url = urlparse(urljoin("http://book/" + page, href))
    if url.hostname != "book":
        return None
    path = unquote(url.path).lstrip("/")
    if path == "" or path.endswith("/"):
        path += "index.html"
    return str(PurePosixPath(path)), unquote(url.fragment)


@functools.lru_cache(maxsize=256)
def _anchors(html: str) -> frozenset[str]:
    """The ids and anchor names a page defines; each page is read once however many
    pages link to it (every chapter links every other one in the navigation)."""
    soup = BeautifulSoup(html, "html.parser")
    return frozenset({el["id"] for el in soup.find_all(id=True)}
                     | {el["name"] for el in soup.find_all("a", attrs={"name": True})})


def dead_links(html: str, page: str, read: Callable[[str], str | None]) -> list[str]:
    """Internal links on ``page`` that lead nowhere: to a file that is not there, or to
    an anchor that the target does not define.

    Parameters
    ----------
    html : str
        The page.
    page : str
        Its path relative to the book's root, e.g. ``"book/01_introduction.html"``.
    read : callable
        Path relative to the root -> that file's text (``""`` for a file that is not
        HTML), or None when there is no such file.

    Returns
    -------
    list of str
        One problem per dead link, with its text.
    """
    problems, anchors = [], {page: _anchors(html)}
    for a in soup_of(html).find_all("a", href=True):
        target = internal_target(page, a["href"])
        if target is None:
            continue
        path, fragment = target
        if path not in anchors:
            text = read(path)
            anchors[path] = None if text is None else _anchors(text)
        label = _squash(a.get_text(" ") or a.get("title", ""), 40)
        if anchors[path] is None:
            problems.append(f"link {label} -> {a['href']}: no page {path}")
        elif fragment and path.endswith(".html") and fragment not in anchors[path]:
            problems.append(f"link {label} -> {a['href']}: no #{fragment} in {path}")
    return problems


def titling_functions(code: str) -> set[str]:
    """Names of the functions defined in ``code`` (a notebook's code, cells joined)
    whose bodies draw a title into a figure, or call one that does.

    Examples
    --------
    >>> sorted(titling_functions('''
    ... def show(fig):
    ...     fig.suptitle("x")
    ... def both(fig):
    ...     show(fig)
    ... def bare(fig):
    ...     pass
    ... '''))
    ['both', 'show']
    """
    defs = {}
    for cell in code.split("\n\n# %%\n"):
        try:
            tree = ast.parse(cell)
        except SyntaxError:
            continue                        # IPython magics: not Python
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef):
                defs[node.name] = ast.get_source_segment(cell, node) or ""
    titled = {n for n, src in defs.items() if any(w in src for w in TITLE_CALLS)}
    grew = True
    while grew:
        new = {n for n, src in defs.items() if n not in titled
               and any(re.search(rf"\b{t}\(", src) for t in titled)}
        titled |= new
        grew = bool(new)
    return titled


def _described(img: Tag) -> bool:
    alt = (img.get("alt") or "").strip()
    if alt and not IMAGE_NAME.match(alt):
        return True
    figure = img.find_parent("figure")
    caption = figure.find("figcaption") if figure is not None else None
    return caption is not None and bool(caption.get_text(strip=True))


def _next_block(el: Tag) -> Tag | None:
    for sib in el.next_siblings:
        if isinstance(sib, Tag):
            return sib
    return None


def uncaptioned_figures(html: str, titled: Iterable[str] = ()) -> list[str]:
    """Figures in the content that a reader gets no description of.

    Parameters
    ----------
    html : str
        The page.
    titled : iterable of str
        Names of the page's notebook functions that draw a title into a figure
        (:func:`titling_functions`); a cell calling one draws a titled figure.

    Returns
    -------
    list of str
        One problem per figure, naming the code of its cell (or its source).
    """
    titled = set(titled)
    problems = []
    for img in _content(soup_of(html)).find_all("img"):
        if _described(img):
            continue
        cell = img.find_parent("div", class_="cell")
        if cell is None or img.find_parent(class_="cell_output") is None:
            problems.append(f"image {img.get('src', '')!r}: no alt text or caption")
            continue
        code_el = cell.find(class_="cell_input")
        code = code_el.get_text() if code_el is not None else ""
        if any(w in code for w in TITLE_CALLS) or any(
                re.search(rf"\b{re.escape(t)}\(", code) for t in titled):
            continue
        after = _next_block(cell)
        if after is not None and after.name == "p" and after.get_text(strip=True):
            continue
        first = next((ln for ln in code.splitlines() if ln.strip()), "(input removed)")
        problems.append(f"figure of the cell {_squash(first, 50)}: no title, caption "
                        "or text after it")
    return problems


def wide_blocks(measures: Iterable[dict], slack: int = 1) -> list[str]:
    """Code and output blocks wider than their column.

    Parameters
    ----------
    measures : iterable of dict
        One per ``pre``, measured in the browser: ``scrollWidth``, ``clientWidth`` and
        ``text``.
    slack : int
        Pixels of rounding allowed.

    Returns
    -------
    list of str
        One problem per block, naming its longest line.

    Examples
    --------
    >>> wide_blocks([{"scrollWidth": 700, "clientWidth": 700, "text": "ok"},
    ...              {"scrollWidth": 900, "clientWidth": 700, "text": "x = 1\\nlong"}])
    ["block 200 px wider than its column (700 px): longest line 'x = 1'"]
    """
    problems = []
    for m in measures:
        if m["scrollWidth"] > m["clientWidth"] + slack:
            longest = max(m["text"].splitlines() or [""], key=len)
            problems.append(f"block {m['scrollWidth'] - m['clientWidth']} px wider than "
                            f"its column ({m['clientWidth']} px): longest line "
                            f"{_squash(longest, 120)}")
    return problems


def _verdict_table(content: Tag) -> Tag | None:
    """The first prose table whose header row names a verdict column."""
    for table in content.find_all("table"):
        head = table.find("tr")
        if _is_prose(table) and head is not None and any(
                "verdict" in c.get_text().lower() for c in head.find_all(["th", "td"])):
            return table
    return None


def _before(a: Tag, b: Tag) -> bool:
    """Whether ``a`` comes before ``b`` in the document."""
    return any(el is b for el in a.find_all_next())


def landing_problems(html: str) -> list[str]:
    """What the landing page lacks of "the answer first": a verdict table (a table in
    the prose whose header names a verdict column, with at least one row, each row
    filled and linking to its evidence) and a figure, both before the list of chapters
    when there is one.

    Parameters
    ----------
    html : str
        The landing page.

    Returns
    -------
    list of str
        One problem per missing or misplaced part.

    Examples
    --------
    >>> good = ("<article class='bd-article'><table><tr><th>claim</th><th>verdict</th>"
    ...         "</tr><tr><td>x</td><td><a href='a.html#e'>holds</a></td></tr></table>"
    ...         "<img src='f.png' alt='the maps'></article>")
    >>> landing_problems(good)
    []
    >>> landing_problems(good.replace("verdict", "outcome").replace("<img", "<br"))
    ['no verdict table (a table whose header names a verdict column)', 'no figure']
    """
    content = _content(soup_of(html))
    problems = []
    table = _verdict_table(content)
    if table is None:
        problems.append("no verdict table (a table whose header names a verdict column)")
    else:
        rows = [tr for tr in table.find_all("tr") if tr.find_parent("table") is table][1:]
        if not rows:
            problems.append("the verdict table has no rows")
        for tr in rows:
            cells = tr.find_all(["td", "th"], recursive=False)
            if not all(c.get_text(strip=True) for c in cells):
                problems.append(f"verdict row {_row_name(tr)}: an empty cell")
            if tr.find("a", href=True) is None:
                problems.append(f"verdict row {_row_name(tr)}: no link to its evidence")
    figures = content.find_all("img")
    if not figures:
        problems.append("no figure")
    chapters = content.select_one(".toctree-wrapper")
    if chapters is not None:
        if table is not None and not _before(table, chapters):
            problems.append("the verdict table comes after the list of chapters")
        if figures and not _before(figures[0], chapters):
            problems.append("the figure comes after the list of chapters")
    return problems
