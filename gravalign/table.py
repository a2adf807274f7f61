"""The one table type: headers, rows of values and a per-column format, shown as Markdown.

Every table of the book is a :class:`Table`, and so is every result's table (the ``markdown()``
of :class:`~gravalign.realins.AidTable`, :class:`~gravalign.realins.Sensitivity`, ...): one
Markdown renderer.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Table"]


@dataclass(frozen=True)
class Table:
    """Rows of values under headers; a notebook shows it as a Markdown table.

    Parameters
    ----------
    headers : tuple of str
        Column headers.
    rows : tuple of tuples
        One value per header; strings are shown as they are, numbers through ``formats``.
    formats : tuple of str, optional
        A format spec per column (e.g. ``".3g"``), "" for ``str``.

    Attributes
    ----------
    headers, rows, formats
        As given (rows as tuples).

    Examples
    --------
    >>> print(Table(("x", "y"), ((1, 0.5),), ("d", ".2f")).markdown())
    | x | y |
    |---|---|
    | 1 | 0.50 |
    """

    headers: tuple
    rows: tuple
    formats: tuple = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "rows", tuple(tuple(r) for r in self.rows))
        for r in self.rows:
            if len(r) != len(self.headers):
                raise ValueError(f"each row needs {len(self.headers)} values, got {len(r)}")

    def cell(self, i: int, j: int) -> str:
        """Row i, column j as shown.

        Parameters
        ----------
        i, j : int
            Row and column indices.

        Returns
        -------
        str
            Formatted by ``formats[j]``.
        """
        v = self.rows[i][j]
        fmt = self.formats[j] if j < len(self.formats) else ""
        if isinstance(v, str) or not fmt:
            return str(v)
        return format(v, fmt)

    def markdown(self) -> str:
        """The table as GitHub/MyST Markdown.

        Returns
        -------
        str
            Header line, separator, one line per row; a ``|`` inside a header or cell is escaped.
        """

        def esc(text) -> str:  # a '|' inside a cell would end it: |g_h| broke the tide tables
            return str(text).replace("|", "\\|")

        lines = ["| " + " | ".join(esc(h) for h in self.headers) + " |", "|" + "---|" * len(self.headers)]
        lines += [
            "| " + " | ".join(esc(self.cell(i, j)) for j in range(len(self.headers))) + " |"
            for i in range(len(self.rows))
        ]
        return "\n".join(lines)

    def _repr_markdown_(self) -> str:
        return self.markdown()

    def column(self, header: str) -> list:
        """The raw values of one column.

        Parameters
        ----------
        header : str
            One of ``headers``.

        Returns
        -------
        list
            One value per row.
        """
        j = self.headers.index(header)
        return [r[j] for r in self.rows]

    def as_dict(self) -> dict:
        """Headers and rows (JSON-ready when the values are).

        Returns
        -------
        dict
            ``{"headers": [...], "rows": [[...], ...]}``.
        """
        return {"headers": list(self.headers), "rows": [list(r) for r in self.rows]}
