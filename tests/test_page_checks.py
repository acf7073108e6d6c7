"""The browser test's page rules (tests/page_checks.py) on synthetic pages: each broken
page is flagged, naming what is broken, and its repaired twin is not."""

import page_checks as pc


def page(body):
    return ("<html><body><nav><a href='#'>menu</a></nav><article class='bd-article'>"
            f"{body}</article></body></html>")


TYPESET = "<span class='math'><mjx-container>θ</mjx-container></span>"


def test_raw_tex_is_flagged_and_typeset_math_is_not():
    broken = page(r"<p>the error $\theta_e$ is bounded</p><p>a \rho left over</p>")
    found = pc.raw_tex(broken)
    assert len(found) == 2
    assert "the error $\\theta_e$" in found[0] and "\\rho" in found[1]
    fine = page(f"<p>the error {TYPESET} is bounded</p>"
                r"<pre>print('$\theta')</pre><p><code>$x</code></p>"
                r"<div class='cell_output'><p>$ \alpha</p></div>")
    assert pc.raw_tex(fine) == []


def test_a_row_split_by_math_is_flagged_by_name():
    split = page("<table><thead><tr><th>claim</th><th>verdict</th><th>evidence</th></tr>"
                 "</thead><tbody>"
                 "<tr><td>heading</td><td>✓ final $</td><td>\\theta_e</td></tr>"
                 "<tr><td>short</td><td>holds</td></tr>"
                 "<tr><td>fine</td><td>holds</td><td><a href='#x'>x</a></td></tr>"
                 "<tr><td colspan='2'>wide</td><td>ok</td></tr>"
                 "</tbody></table>")
    found = pc.table_problems(split)
    assert len(found) == 2, found
    assert "'heading'" in found[0] and "cell 2" in found[0] and "cell 3" in found[0]
    assert "'short'" in found[1] and "2 cells" in found[1]
    # raw TeX in a cell is the table check's, not reported twice
    assert pc.raw_tex(split) == []


def test_markdown_rows_with_unescaped_pipes_are_split():
    table = ("| claim | verdict |\n|---|---|\n"
             "| $|\\theta_e| < 1$ | holds |\n"
             "| $\\|\\theta_e\\| < 1$ | holds |\n"
             "| $\\lvert\\theta_e\\rvert$ | holds |\n\nafter | the table\n")
    found = pc.split_markdown_rows(table)
    assert len(found) == 1 and "$" in found[0] and "4 cells" in found[0]


def test_dead_links_and_missing_anchors_are_flagged():
    files = {"book/b.html": "<h2 id='there'>b</h2>", "book/data.csv": ""}
    html = page("<a href='b.html#there'>ok</a> <a href='b.html#gone'>anchor</a>"
                "<a href='c.html'>page</a> <a href='#top'>self</a><span id='top'></span>"
                "<a href='#nowhere'>self-missing</a> <a href='data.csv'>data</a>"
                "<a href='https://doi.org/10.1/2'>external</a>")
    found = pc.dead_links(html, "book/a.html", files.get)
    assert len(found) == 3, found
    assert "no #gone in book/b.html" in found[0]
    assert "no page book/c.html" in found[1]
    assert "no #nowhere in book/a.html" in found[2]


def test_each_linked_page_is_parsed_once_and_a_changed_one_again(monkeypatch):
    """Every chapter links every other one (the navigation), so the browser test read
    each target again for each page that links it: 577 parses of up to 0.7 MB for 22
    pages.  The anchors are kept by the page's text, so a page that changed is read
    anew and its new anchors count."""
    parsed = []
    real = pc.BeautifulSoup
    monkeypatch.setattr(pc, "BeautifulSoup", lambda html, *a: parsed.append(html)
                        or real(html, *a))
    pc.soup_of.cache_clear(), pc._anchors.cache_clear()
    files = {f"book/{k}.html": page(f"<h2 id='s{k}'>{k}</h2>" + "".join(
        f"<a href='{j}.html#s{j}'>{j}</a>" for j in range(4))) for k in range(4)}
    for name, html in files.items():
        assert pc.dead_links(html, name, files.get) == []
    # once for the page's own checks (soup_of), once for its anchors (_anchors)
    assert len(parsed) == 8 and all(parsed.count(h) == 2 for h in files.values())
    files["book/3.html"] = page("<h2 id='moved'>3</h2>")
    found = pc.dead_links(files["book/0.html"], "book/0.html", files.get)
    assert found == ["link '3' -> 3.html#s3: no #s3 in book/3.html"], found


def test_figures_need_a_title_a_caption_or_text_after_them():
    def cell(code, alt="../_images/x.png"):
        return (f"<div class='cell'><div class='cell_input'><pre>{code}</pre></div>"
                f"<div class='cell_output'><img src='x.png' alt='{alt}'></div></div>")

    html = page(cell("fig, ax = plt.subplots()\nax.plot(t, x)") + "<h2>next</h2>"
                + cell("ax.set_title('x(t)')") + "<h2>next</h2>"
                + cell("show(0)") + "<h2>next</h2>"
                + cell("ax.plot(t, y)") + "<p>The error decays.</p>"
                + cell("ax.plot(t, z)", alt="error against time") + "<h2>next</h2>"
                + "<img src='y.png' alt='y.png'>"
                + "<figure><img src='z.png'><figcaption>Fig. 1</figcaption></figure>")
    found = pc.uncaptioned_figures(html, titled={"show"})
    assert len(found) == 2, found
    assert "fig, ax = plt.subplots()" in found[0] and "'y.png'" in found[1]
    # without knowing that show() draws a title, its figure is flagged too
    assert len(pc.uncaptioned_figures(html)) == 3


def test_wide_blocks_are_flagged():
    found = pc.wide_blocks([{"scrollWidth": 640, "clientWidth": 640, "text": "a"},
                            {"scrollWidth": 641, "clientWidth": 640, "text": "a"},
                            {"scrollWidth": 700, "clientWidth": 640,
                             "text": "short\n" + "x" * 90}])
    assert len(found) == 1 and "60 px" in found[0] and "xxxx" in found[0]
