"""The claims report as a reader sees it: the HTML page's visible text and its table structure."""

from __future__ import annotations

from html.parser import HTMLParser

from forcespace.claims.report import _cell, html_table, markdown
from forcespace.claims.settings import Settings
from forcespace.claims.verdict import NOT_REPRODUCED, NOT_RESOLVED, REPRODUCED, Row

#: a statistics summary with the characters HTML must escape, as Inputs.summary can carry
SUMMARY = "N = 500 & 2 seeds, strain < 6, sigma > 0.5"


class _Page(HTMLParser):
    """What a browser shows: the text outside tags, and the rows of each table."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.text, self.tables, self._cells = [], [], None

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self._cells = []

    def handle_endtag(self, tag):
        if tag in ("td", "th"):
            self.tables[-1][-1].append("".join(self._cells))
            self._cells = None

    def handle_data(self, data):
        self.text.append(data)
        if self._cells is not None:
            self._cells.append(data)


def _rows():
    return [
        Row("a", "a1", "beta rises with phi", "dbeta/dphi", "1", ">", 1.0, 3.0, 0.5, 2.0, 4.0, REPRODUCED),
        Row("b", "b1", "PDFs <wider> at phi_dst", "d & S", "1", ">", 0.5, 0.2, 0.1, 0.0, 0.4, NOT_REPRODUCED),
        Row("g", "g1", "T_cl differ", "T_dst - T_cst", "1", "|x| >", 0.1, 0.1, 0.2, -0.3, 0.5, NOT_RESOLVED,
            cause="error too large", note="3 < 4 replicas"),
    ]  # fmt: skip


def _page():
    page = _Page()
    page.feed(html_table(_rows(), Settings(tier="quick"), SUMMARY))
    page.close()
    return page


def test_the_claims_page_shows_no_markup_as_text():
    """The page's visible text holds no tag or entity: markup printed as text (an escaped table row
    in the opening paragraph) is what a browser would show the reader."""
    text = "".join(_page().text)
    for markup in ("<tr", "<td", "</", "&lt;", "&gt;", "&amp;", "&quot;", "style="):
        assert markup not in text, (markup, text[:300])


def test_the_opening_paragraph_says_what_the_statistics_rest_on():
    text = " ".join("".join(_page().text).split())
    assert f"The statistics: {SUMMARY}." in text


def test_the_claims_page_has_one_row_per_claim_and_per_part():
    """Claims table: a header and one row per claim; parts table: a header and one row per part, its
    cells the markdown table's, so the two reports say the same."""
    claims, parts = _page().tables
    assert claims[0] == ["claim", "statement", "verdict"]
    assert [r[0] for r in claims[1:]] == ["(a)", "(b)", "(g)"]
    assert [r[2] for r in claims[1:]] == ["reproduced", "not reproduced", "not resolved"]
    assert parts[0] == ["part", "claim", "statistic", "value", "test", "verdict", "note"]
    assert [r[0] for r in parts[1:]] == ["a1", "b1", "g1"]
    assert parts[2][1] == "PDFs <wider> at phi_dst" and parts[2][2] == "d & S"
    md = markdown(_rows(), Settings(tier="quick"), {"flowcurve": ["x.nc"]}, SUMMARY)
    for row in parts[1:]:
        assert "| " + " | ".join(map(_cell, row)) + " |" in md, row


def test_the_l_bin_table_says_on_the_page_what_claims_md_says():
    """The l_bin table of claims e and f: the same cells on the page as in claims.md, a cause
    included, and no markup among them."""

    def e1(value, verdict, cause=""):
        return Row("e", "e1", "shoulder", "V* - V*_null", "1", ">", 0.1, value, 0.05, 0, 0, verdict, cause)

    table = {1.1: [e1(0.3, REPRODUCED)], 0.5: [e1(0.12, NOT_RESOLVED, "error too large")]}
    page = _Page()
    page.feed(html_table(_rows(), Settings(), SUMMARY, table))
    head, *body = page.tables[2]
    assert head == ["part", "l_bin = 1.1", "l_bin = 0.5"]
    assert body == [["e1", "0.3 ± 0.05: reproduced", "0.12 ± 0.05: not resolved (error too large)"]]
    md = markdown(_rows(), Settings(), {}, SUMMARY, table)
    assert "| e1 | " + " | ".join(body[0][1:]) + " |" in md
