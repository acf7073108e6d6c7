"""The ledger's Markdown table keeps its four columns whatever math its text carries
(a ``|`` in ``$|\\theta_e|$`` used to end a cell, so the row lost its evidence link)."""

from myst_parser.config.main import MdParserConfig
from myst_parser.parsers.mdit import create_md_parser
from markdown_it.renderer import RendererHTML

import page_checks
from polarsmc.studies.claims import Checks, Claim, ledger_table

CLAIMS = [
    Claim("a", "for $v_r \\ge 0$: $|\\theta_e| \\to 0$", "sec-a",
          Checks(one=("final $|\\theta_e| < 0.02$ rad", True),
                 two=("the law's $|u|$ stays bounded | or so", False)),
          "holds where $|s| > w$"),
    Claim("b", "no pipes here", "sec-b", Checks(one=("plain", True)), "fails"),
]


def render(markdown):
    """HTML as the book's MyST parser (with dollar math) makes it."""
    config = MdParserConfig(enable_extensions={"dollarmath", "amsmath"})
    return create_md_parser(config, RendererHTML).render(markdown)


def test_every_row_keeps_its_cells_and_its_evidence_link():
    md = ledger_table(CLAIMS)
    assert page_checks.split_markdown_rows(md) == []
    html = render(md)
    assert page_checks.table_problems(html) == []
    assert html.count("<tr>") == 3 and html.count("<td>") == 8
    # the evidence cell of each row holds its section's reference, not a stray fragment
    assert "sec-a" in html and "sec-b" in html
    # the math survives whole, with its bars
    assert html.count('class="math inline"') == 5
    assert "bounded | or so" in html          # a bar in prose is shown as one


def test_the_unescaped_table_would_be_split():
    """The foil: the same rows written without escaping are flagged, so the check above
    can fail."""
    naive = "\n".join(["| claim | verdict | checks | evidence |", "|---|---|---|---|"]
                      + [f"| {c.claim} | {c.verdict} | {'<br>'.join(c.checks)} "
                         f"| {{ref}}`{c.section}` |" for c in CLAIMS])
    assert len(page_checks.split_markdown_rows(naive)) == 1
    assert page_checks.table_problems(render(naive))
