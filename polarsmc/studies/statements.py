"""A chapter's statements about the paper's figures, each with what was measured and
its verdict: the ledger that :doc:`06_scenarios` fills as it checks the text of the
paper's Section V, one scenario at a time.
"""

from __future__ import annotations

__all__ = ["Statements"]


class Statements:
    """Statements of a text, each recorded with its measurement and verdict.

    Examples
    --------
    >>> ledger = Statements()
    >>> ledger.check("1", "the errors vanish", "final distance", "0.001 m", 0.001 < 0.01)
    True
    >>> ledger.table()["verdict"].tolist()
    ['holds']
    """

    def __init__(self):
        self.rows: list[dict] = []

    def check(self, scenario: str, statement: str, measure: str, value: str,
              holds) -> bool:
        """Record one statement and return whether it holds.

        Parameters
        ----------
        scenario : str
            Which scenario (or variant) it is about.
        statement : str
            What the text says, in our words.
        measure : str
            What is measured to check it.
        value : str
            The measured value, with its unit.
        holds : bool
            The verdict.

        Returns
        -------
        bool
            ``holds``, so that ``assert ledger.check(...)`` both records and checks.
        """
        self.rows.append({"scenario": scenario, "the text says": statement,
                          "we measure": measure, "measured (with unit)": value,
                          "verdict": "holds" if holds else "fails"})
        return bool(holds)

    def table(self):
        """The statements so far, indexed by ``scenario`` and ``the text says``.

        Returns
        -------
        DataFrame
            Columns ``we measure``, ``measured (with unit)`` and ``verdict`` (``"holds"``
            or ``"fails"``).
        """
        import pandas as pd

        columns = ["scenario", "the text says", "we measure", "measured (with unit)",
                   "verdict"]
        return pd.DataFrame(self.rows, columns=columns).set_index(
            ["scenario", "the text says"])
