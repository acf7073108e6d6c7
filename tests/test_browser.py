"""Open every page of the built book in headless Chromium (Debian's) and check it.

Fails on a console error, a failed request, any request to a host other than loopback, a
MathJax error or untypeset math, and an image that did not load.  It also reads each page
as a reader sees it (tests/page_checks.py, whose rules tests/test_page_checks.py tests
without a browser) and fails on TeX left raw in the text, a table row split by math, a
link that leads nowhere, a figure without a caption or description, and a code or output
block wider than the column; :data:`KNOWN` lists the few it tolerates, each with why.
Every notebook page must offer its executed notebook in the download menu: the test
follows the link and reads a notebook with outputs, served from loopback.  The landing
page must answer first: a verdict table linked to its evidence and a figure, before the
list of chapters, the table starting within the first screen.  Outside CI the test skips (saying so) when
chromium or the built book is missing; with POLARSMC_REQUIRE_BROWSER=1 (set by .ci/run) it
fails instead.  POLARSMC_BOOK_HTML points it at another build (default _build/html).
"""

import functools
import http.server
import os
import re
import shutil
import threading
from pathlib import Path
from urllib.parse import urljoin, urlparse

import pytest

import page_checks

ROOT = Path(__file__).resolve().parents[1]
HTML = Path(os.environ.get("POLARSMC_BOOK_HTML", ROOT / "_build" / "html"))
REQUIRED = os.environ.get("POLARSMC_REQUIRE_BROWSER") == "1"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

pytestmark = pytest.mark.browser


def _need(condition, why):
    if not condition:
        if REQUIRED:
            pytest.fail(why + " (required in CI)")
        pytest.skip(why)


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def server():
    _need(HTML.joinpath("index.html").exists(), "book not built: run `make book` first")
    handler = functools.partial(_Quiet, directory=str(HTML))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


@pytest.fixture(scope="module")
def browser():
    _need(CHROMIUM is not None, "chromium not installed (apt-get install chromium)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(
            executable_path=CHROMIUM, headless=True,
            args=["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update",
                  "--disable-sync"])
        yield b
        b.close()


def _pages():
    if not HTML.exists():
        return []
    skip = {"search.html", "genindex.html"}
    return sorted(str(p.relative_to(HTML)) for p in HTML.rglob("*.html")
                  if p.name not in skip and "_static" not in p.parts and "_sources" not in p.parts)


PAGES = _pages()


def test_book_has_pages():
    _need(bool(PAGES), "book not built: run `make book` first")
    assert any(p.startswith("book/") for p in PAGES)


#: The window the reader's column is measured in: a laptop screen, where the theme shows
#: the navigation beside the text.
VIEWPORT = {"width": 1366, "height": 768}

#: Opens what the reader can open (hidden inputs, dropdowns) so that it is measured too.
_EXPAND = """() => {
    document.querySelectorAll('details').forEach(d => { d.open = true; });
    document.querySelectorAll('.toggle-hidden')
        .forEach(e => e.classList.remove('toggle-hidden'));
}"""
_MEASURE = """() => Array.from(document.querySelectorAll('article pre'))
    .filter(p => p.offsetParent !== null)
    .map(p => ({scrollWidth: p.scrollWidth, clientWidth: p.clientWidth, text: p.innerText}))"""
_LINKS = """() => ({
    executed: Array.from(document.querySelectorAll('a.btn-download-executed-button'))
        .map(a => a.getAttribute('href')),
    source: Array.from(document.querySelectorAll('a.btn-download-source-button'))
        .map(a => a.getAttribute('href')),
    title: (document.querySelector('h1') || {textContent: ''}).textContent})"""

#: Each page as one visit found it, for every test that reads it (the tests of this file
#: run in one process: ``--dist loadfile``); a page loads and typesets its math once.
_VISITS: dict = {}


def _visit(page, server, browser):
    """Open ``page`` once, as a reader would at :data:`VIEWPORT`, and keep what the
    tests check: the problems of loading it (console errors, failed or external
    requests, HTTP errors, MathJax errors or untypeset math, broken images), its download
    links and title, and, with every dropdown opened, its HTML, its code blocks' widths
    and the path it ended on."""
    if page in _VISITS:
        return _VISITS[page]
    problems = []
    ctx = browser.new_context(viewport=VIEWPORT)
    pg = ctx.new_page()
    pg.on("console", lambda m: m.type == "error" and problems.append(f"console: {m.text}"))
    pg.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    pg.on("requestfailed", lambda r: problems.append(f"failed: {r.url} {r.failure}"))

    def on_request(req):
        host = urlparse(req.url).hostname
        if req.url.startswith(("data:", "blob:", "about:")):
            return
        if host not in ("127.0.0.1", "localhost"):
            problems.append(f"external request: {req.url}")

    def on_response(resp):
        if resp.status >= 400:
            problems.append(f"HTTP {resp.status}: {resp.url}")

    pg.on("request", on_request)
    pg.on("response", on_response)
    try:
        pg.goto(f"{server}/{page}", wait_until="networkidle")
        links = pg.evaluate(_LINKS)
        if pg.evaluate("() => document.querySelector('.math') !== null"):
            pg.wait_for_function("() => window.MathJax && MathJax.startup "
                                 "&& MathJax.startup.promise", timeout=15000)
            pg.evaluate("() => MathJax.startup.promise")
            n_err = pg.evaluate(
                "() => document.querySelectorAll('mjx-merror, .MathJax_Error').length")
            if n_err:
                problems.append(f"{n_err} MathJax errors")
            raw = pg.evaluate(r"""() => Array.from(document.querySelectorAll('.math'))
                .filter(e => !e.querySelector('mjx-container')).length""")
            if raw:
                problems.append(f"{raw} math elements not typeset")
        broken = pg.evaluate("""() => Array.from(document.images)
            .filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src)""")
        problems += [f"broken image: {src}" for src in broken]
        pg.evaluate(_EXPAND)
        measures = pg.evaluate(_MEASURE)
        html = pg.content()
        shown = urlparse(pg.url).path.lstrip("/")    # index.html redirects to book/
    finally:
        ctx.close()
    _VISITS[page] = {"problems": problems, "links": links, "html": html,
                     "measures": measures, "shown": shown}
    return _VISITS[page]


@pytest.mark.parametrize("page", PAGES or ["(none)"])
def test_page_loads_cleanly(page, server, browser):
    _need(page != "(none)", "book not built")
    problems = _visit(page, server, browser)["problems"]
    assert not problems, "\n".join(problems)


def _source_of(page):
    """The book's source file of ``page`` (``book/x.html`` -> ``book/x.ipynb`` or .md)."""
    stem = ROOT / Path(page).with_suffix("")
    found = [stem.with_suffix(s) for s in (".ipynb", ".md") if stem.with_suffix(s).exists()]
    return found[0] if found else None


def _fetch(ctx, base, href):
    url = urljoin(base, href)
    assert urlparse(url).hostname in ("127.0.0.1", "localhost"), url
    resp = ctx.request.get(url)
    assert resp.status == 200, f"HTTP {resp.status}: {url}"
    return resp.text()


def _with_outputs(nb):
    return sum(1 for c in nb.cells if c.cell_type == "code" and c.get("outputs"))


@pytest.mark.parametrize("page", [p for p in PAGES if p.startswith("book/")] or ["(none)"])
def test_notebook_pages_offer_the_executed_notebook(page, server, browser):
    _need(page != "(none)", "book not built")
    import nbformat

    source = _source_of(page)
    assert source is not None, f"{page}: no source in book/"
    links = _visit(page, server, browser)["links"]
    executed, src, title = links["executed"], links["source"], links["title"]
    ctx = browser.new_context()
    base = f"{server}/{page}"
    try:
        assert len(src) == 1, f"{page}: {len(src)} source links"
        if source.suffix != ".ipynb":
            assert not executed, f"{page} is not a notebook but links an executed one"
            return
        assert len(executed) == 1, f"{page}: {len(executed)} executed-notebook links"
        href = executed[0]
        assert not urlparse(href).scheme, f"{page}: {href} is not a relative link"
        nb = nbformat.reads(_fetch(ctx, base, href), as_version=4)
        nbformat.validate(nb)
        raw = nbformat.reads(_fetch(ctx, base, src[0]), as_version=4)
        heading = next(c.source for c in nb.cells if c.cell_type == "markdown")
        heading = heading.splitlines()[0].lstrip("# ").strip()
        assert heading in title, f"{page}: the executed notebook is {heading!r}"
        assert len(nb.cells) == len(raw.cells), f"{page}: not the same notebook"
        assert _with_outputs(nb) > _with_outputs(raw), f"{page}: executed has no outputs"
    finally:
        ctx.close()


#: Problems the page checks find that this book tolerates for now, as (page, a piece of
#: the problem's text) -> why.  Each lies in a notebook's code, outside the pages this
#: test's author could edit; each is one line of output or one figure to fix there.  An
#: entry that matches nothing fails the test, so the list cannot outlive its reason.
KNOWN: dict[tuple[str, str], str] = {
    # lines that notebooks print longer than the column (about 86 characters fit at
    # 1366 px); the fix is to break the print() in two, in that notebook's code
    ("book/08_beyond.html", "'the polar controller tolerates"):
        "08's model-error sweep prints 97 characters",
    ("book/09_region.html", "converge with the bound at"):
        "09's divergence-bound check prints 91 characters",
    ("book/18_environment.html", "'built from commit"):
        "18's provenance line: a 40-digit hash and the tree's state (94 when dirty)",
    ("book/18_environment.html", "numba threads, numpy"):
        "18's platform line, as long as the machine's platform string (91 here)",
}
#: Of :data:`KNOWN`, the entries whose problem depends on the machine that builds the
#: book or the state of its tree (a clean tree's line is shorter), so that their absence
#: is not staleness.
MACHINE_DEPENDENT = {("book/18_environment.html", "numba threads, numpy"),
                     ("book/18_environment.html", "'built from commit")}

def _read_built(path):
    """The built book's file at ``path`` (text for HTML, "" otherwise), or None."""
    file = (HTML / path).resolve()
    if HTML.resolve() not in file.parents or not file.is_file():
        return None
    return file.read_text(errors="replace") if file.suffix == ".html" else ""


def _notebook_code(page):
    """The code of the page's notebook, cells joined as page_checks.titling_functions
    expects (empty for a page that is not a notebook)."""
    source = _source_of(page) if page.startswith("book/") else None
    if source is None or source.suffix != ".ipynb":
        return ""
    import nbformat

    nb = nbformat.read(source, as_version=4)
    return "\n\n# %%\n".join(c.source for c in nb.cells if c.cell_type == "code")


def reader_problems(page, html, measures):
    """Every page check's problems on ``page``: check name -> list of problems."""
    return {
        "raw TeX": page_checks.raw_tex(html),
        "tables": page_checks.table_problems(html),
        "dead links": page_checks.dead_links(html, page, _read_built),
        "figures": page_checks.uncaptioned_figures(
            html, page_checks.titling_functions(_notebook_code(page))),
        "wide blocks": page_checks.wide_blocks(measures),
    }


def _known(page, problem):
    return next((k for k in KNOWN if k[0] == page and k[1] in problem), None)


@pytest.mark.parametrize("page", PAGES or ["(none)"])
def test_page_reads_cleanly(page, server, browser):
    _need(page != "(none)", "book not built")
    seen = _visit(page, server, browser)
    shown, html, measures = seen["shown"], seen["html"], seen["measures"]
    found = reader_problems(shown, html, measures)
    used = {_known(shown, p) for probs in found.values() for p in probs}
    stale = [k for k in KNOWN if k[0] == shown and k not in used | MACHINE_DEPENDENT]
    report = []
    for check, problems in found.items():
        problems = [p for p in problems if _known(shown, p) is None]
        if problems:
            report.append(f"{check} ({len(problems)}):\n  " + "\n  ".join(problems))
    report += [f"KNOWN entry {k} matches nothing on the page" for k in stale]
    assert not report, f"{shown}:\n" + "\n".join(report)


def test_glued_tables_keep_their_columns():
    """The Markdown that notebooks glue into pages (the ledger) has no row that a ``|``
    inside math splits: the parser would drop the extra cells without a word."""
    executed = sorted((ROOT / "_build" / "jupyter_execute" / "book").glob("*.ipynb"))
    _need(bool(executed), "book not built: run `make book` first")
    import nbformat

    problems, tables = [], 0
    for path in executed:
        for cell in nbformat.read(path, as_version=4).cells:
            for out in cell.get("outputs", []):
                # a glue(..., display=False) output keeps its bundle under a prefix
                md = "".join(v for k, v in out.get("data", {}).items()
                             if k.endswith("text/markdown"))
                tables += "|---" in md
                problems += [f"{path.name}: {p}" for p in page_checks.split_markdown_rows(md)]
    assert tables, "no glued Markdown table found: is the ledger still glued?"
    assert not problems, "\n".join(problems)


#: The landing page's verdicts, as the browser finds them: the first table of the
#: article whose header row names a verdict column, and where its top is on the page.
_VERDICT_TOP = """() => {
    const t = Array.from(document.querySelectorAll('article table')).find(
        t => t.rows.length && /verdict/i.test(t.rows[0].textContent));
    return t ? t.getBoundingClientRect().top + window.scrollY : null;
}"""


def test_the_landing_page_answers_first(server, browser):
    """The page a reader lands on shows the verdicts and the figure before the chapters,
    and the verdicts within the first screen (page_checks.landing_problems)."""
    ctx = browser.new_context(viewport=VIEWPORT)
    pg = ctx.new_page()
    try:
        pg.goto(f"{server}/index.html", wait_until="networkidle")
        if pg.evaluate("() => document.querySelector('.math') !== null"):
            pg.wait_for_function("() => window.MathJax && MathJax.startup "
                                 "&& MathJax.startup.promise", timeout=15000)
            pg.evaluate("() => MathJax.startup.promise")
        html, top = pg.content(), pg.evaluate(_VERDICT_TOP)
        shown = urlparse(pg.url).path.lstrip("/")
    finally:
        ctx.close()
    problems = page_checks.landing_problems(html)
    if top is not None and top > VIEWPORT["height"]:
        problems.append(f"the verdict table starts {top:.0f} px down, below the first "
                        f"screen ({VIEWPORT['height']} px)")
    assert not problems, f"{shown}:\n" + "\n".join(problems)


def _landing(table=True, figure=True, chapters_first=False, links=True):
    verdicts = ("<table><thead><tr><th>the paper claims</th><th>verdict</th>"
                "<th>evidence</th></tr></thead><tbody><tr><td>Theorem 1</td>"
                "<td>holds</td><td>" + ("<a href='book/04.html#x'>proof</a>" if links
                                        else "proof") + "</td></tr></tbody></table>")
    body = ("<h1>polarsmc</h1>" + (verdicts if table else "<p>no table</p>")
            + ("<img src='_images/maps.png' alt='maps.png'>" if figure else ""))
    toc = "<div class='toctree-wrapper'><ul><li><a href='a.html'>1.</a></li></ul></div>"
    body = toc + body if chapters_first else body + toc
    return f"<html><body><article class='bd-article'>{body}</article></body></html>"


def test_the_landing_rules_flag_a_page_without_the_answer():
    """The rule the landing test applies, on synthetic pages: the complete page passes,
    and each page with one part missing or misplaced is flagged for that part."""
    assert page_checks.landing_problems(_landing()) == []
    cases = {"no verdict table": _landing(table=False),
             "no figure": _landing(figure=False),
             "no link to its evidence": _landing(links=False),
             "after the list of chapters": _landing(chapters_first=True)}
    for expected, html in cases.items():
        found = page_checks.landing_problems(html)
        assert found and all(expected in p for p in found), (expected, found)
    # a DataFrame in an output is not the verdict table, whatever its columns say
    output = _landing().replace("<table>", "<div class='cell_output'><table>").replace(
        "</table>", "</table></div>")
    assert "no verdict table" in " ".join(page_checks.landing_problems(output))


def test_the_reading_guide_names_every_chapter():
    """The introduction's "How to read this book" links every chapter of the toc."""
    import nbformat
    import yaml

    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    chapters = [Path(c["file"]).name for c in toc["chapters"]]
    intro = nbformat.read(ROOT / "book" / "01_introduction.ipynb", as_version=4)
    guide = next(c.source for c in intro.cells if c.cell_type == "markdown"
                 and c.source.startswith("## How to read this book"))
    linked = set(re.findall(r"\{doc\}`(?:[^`<]*<)?([\w.]+)>?`", guide))
    missing = [c for c in chapters if c != "01_introduction" and c not in linked]
    assert not missing, f"the reading guide does not name {missing}"
    assert "index" in linked
