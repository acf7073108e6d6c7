"""The ledger of a text's statements."""

from polarsmc.studies.statements import Statements


def test_the_ledger_records_each_statement_with_its_verdict():
    ledger = Statements()
    assert ledger.table().empty and list(ledger.table().index.names) == \
        ["scenario", "the text says"]
    assert ledger.check("1", "it converges", "final distance", "0.001 m", True) is True
    assert ledger.check("5", "it comes close", "final rho_c", "900 m", 900 < 1) is False
    t = ledger.table()
    assert list(t["verdict"]) == ["holds", "fails"]
    assert t.loc[("5", "it comes close"), "measured (with unit)"] == "900 m"
    assert list(t.columns) == ["we measure", "measured (with unit)", "verdict"]
