"""The whole book as one PDF, built offline: ``make pdf``.

Jupyter Book's own PDF builders need the network (pdfhtml fetches a Chromium through
pyppeteer) or a TeX distribution (pdflatex).  This builds the single-page HTML
(``jupyter-book build --builder singlehtml``, sharing ``_build/.doctrees`` with
``make book``: after a book build nothing is read or executed again, and the PDF shows the
same results as the HTML; on a clean tree it executes the notebooks itself), serves it on
loopback and prints it with Debian's headless Chromium through Playwright, after checking
what ``tests/test_browser.py`` checks of a page: no request leaves loopback, none fails,
MathJax typeset every formula without an error, every image loaded.  Animations print as
their last frame.  The PDF is written whole or not at all (``polarsmc.outputs.files.atomic_file``)
to ``_build/pdf/polarsmc.pdf``.

Not a Sphinx extension: it sits in ``book/_ext`` with the book's other build tooling and
runs as ``python book/_ext/pdf.py [--no-build]``.
"""

from __future__ import annotations

import argparse
import functools
import http.server
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path
from urllib.parse import urlparse

from polarsmc.outputs.files import atomic_file

ROOT = Path(__file__).resolve().parents[2]
FOOTER = ('<div style="width:100%;font-size:8px;text-align:center;color:#555">'
          '<span class="pageNumber"></span> / <span class="totalPages"></span></div>')


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def build_single_html(output: Path, extra=()):
    """``jupyter-book build --builder singlehtml`` into ``output/_build/singlehtml``."""
    jb = Path(sys.executable).with_name("jupyter-book")
    shutil.rmtree(output / "_build" / "singlehtml", ignore_errors=True)
    subprocess.run([str(jb), "build", str(ROOT), "--path-output", str(output),
                    "--builder", "singlehtml", "-W", "-n", "--keep-going", *extra],
                   check=True)


def _chromium():
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found
    sys.exit("make pdf: chromium not found (apt-get install chromium)")


def print_pdf(site: Path, page: str, out: Path) -> None:
    """Print ``page`` of the HTML in ``site`` to ``out``, failing on what a reader
    would see as broken."""
    from playwright.sync_api import sync_playwright

    handler = functools.partial(_Quiet, directory=str(site))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    problems = []
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(
                executable_path=_chromium(), headless=True,
                args=["--no-sandbox", "--disable-gpu", "--no-first-run",
                      "--disable-background-networking", "--disable-component-update",
                      "--disable-sync"])
            pg = browser.new_page()

            def on_request(req):
                if not req.url.startswith(("data:", "blob:", "about:")) and \
                        urlparse(req.url).hostname not in ("127.0.0.1", "localhost"):
                    problems.append(f"external request: {req.url}")

            pg.on("request", on_request)
            pg.on("requestfailed", lambda r: problems.append(f"failed: {r.url}"))
            pg.on("response", lambda r: r.status >= 400 and problems.append(
                f"HTTP {r.status}: {r.url}"))
            pg.on("pageerror", lambda e: problems.append(f"page error: {e}"))
            pg.goto(f"http://127.0.0.1:{httpd.server_address[1]}/{page}",
                    wait_until="networkidle", timeout=120_000)
            pg.wait_for_function("() => window.MathJax && MathJax.startup "
                                 "&& MathJax.startup.promise", timeout=60_000)
            pg.evaluate("() => MathJax.startup.promise")
            counts = pg.evaluate(r"""() => ({
                math: document.querySelectorAll('.math').length,
                raw: Array.from(document.querySelectorAll('.math'))
                    .filter(e => !e.querySelector('mjx-container')).length,
                errors: document.querySelectorAll('mjx-merror').length,
                broken: Array.from(document.images)
                    .filter(i => !(i.complete && i.naturalWidth > 0)).length,
                images: document.images.length})""")
            if counts["raw"] or counts["errors"] or counts["broken"]:
                problems.append(f"page not ready to print: {counts}")
            # an animation prints as its last frame, the paths drawn whole
            pg.evaluate(r"""() => document.querySelectorAll('img[id^="_anim_img"]')
                .forEach(img => {
                    const a = window['anim' + img.id.slice('_anim_img'.length)];
                    if (a) { a.pause_animation(); a.last_frame(); }
                })""")
            pg.emulate_media(media="print")
            if problems:
                raise SystemExit("make pdf: " + "\n".join(problems))
            with atomic_file(out) as tmp:
                pg.pdf(path=str(tmp), format="A4", print_background=True,
                       display_header_footer=True, header_template="<span></span>",
                       footer_template=FOOTER,
                       margin={"top": "16mm", "bottom": "16mm",
                               "left": "14mm", "right": "14mm"})
            browser.close()
    finally:
        httpd.shutdown()
        httpd.server_close()
    print(f"make pdf: {counts['math']} formulas, {counts['images']} images")


def page_count(path: Path) -> int:
    """Pages of a PDF that Chromium wrote (its page objects are not compressed)."""
    return len(re.findall(rb"/Type\s*/Page\b", path.read_bytes()))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-build", action="store_true",
                        help="print the existing _build/singlehtml")
    parser.add_argument("--path-output", type=Path, default=ROOT,
                        help="as jupyter-book's (default: the repository)")
    parser.add_argument("--config", help="as jupyter-book's (default _config.yml)")
    parser.add_argument("--toc", help="as jupyter-book's (default _toc.yml)")
    args = parser.parse_args(argv)
    output = args.path_output.resolve()
    single, out = output / "_build" / "singlehtml", output / "_build" / "pdf" / "polarsmc.pdf"
    extra = [*(["--config", args.config] if args.config else []),
             *(["--toc", args.toc] if args.toc else [])]
    start = time.perf_counter()
    if not args.no_build:
        build_single_html(output, extra)
    built = time.perf_counter()
    page = single / "book" / "index.html"
    if not page.is_file():
        sys.exit(f"make pdf: {page} is missing")
    # Sphinx writes the root document's links relative to the build's top (_static/,
    # _images/), though the root document is book/index: read from the top, they resolve
    shutil.copyfile(page, single / "polarsmc.html")
    index = single / "searchindex.js"           # the theme loads it; singlehtml has none
    if not index.exists():
        index.write_text("/* the printed book has no search */\n")
    out.parent.mkdir(parents=True, exist_ok=True)
    print_pdf(single, "polarsmc.html", out)
    done = time.perf_counter()
    print(f"make pdf: {out}, {page_count(out)} pages, {out.stat().st_size / 1e6:.1f} MB; "
          f"single-page HTML {built - start:.0f} s, printing {done - built:.0f} s")


if __name__ == "__main__":
    main()
