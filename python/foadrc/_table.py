"""The rows of ``sweep`` and ``grid``: a dict of equal-length numpy columns that turns into a
pandas or polars DataFrame and shows itself as a table in a notebook."""

import html
from typing import Any, Dict

import numpy as np

#: The verdicts' colours in a notebook.
_COLOURS = {"stable": "#1a7f37", "unstable": "#cf222e", "marginal": "#9a6700", "error": "#6e7781",
            "robustly stable": "#1a7f37", "not robustly stable": "#cf222e"}


class Table(Dict[str, np.ndarray]):
    """Columns of one length, in the order of the command's table (``foadrc sweep``): a ``dict``
    of numpy arrays (``table["verdict"]``), with ``to_pandas()``, ``to_polars()``, ``rows`` and
    a compact HTML view in Jupyter (the verdicts coloured).

    >>> import foadrc
    >>> t = foadrc.grid("ifadrc", k=[50.0, 150.0], omega_o=400.0)
    >>> t.rows, list(t["verdict"])
    (2, ['stable', 'stable'])
    """

    @property
    def rows(self) -> int:
        """The number of rows (0 for no column)."""
        return len(next(iter(self.values()))) if self else 0

    def to_pandas(self) -> Any:
        """A ``pandas.DataFrame`` of the columns (text columns as categoricals; pandas must be
        installed: ``pip install pandas``)."""
        try:
            import pandas as pd
        except ImportError as e:
            raise ImportError("to_pandas needs pandas: pip install pandas") from e
        return pd.DataFrame({name: (pd.Categorical(c) if _is_text(c) else c)
                             for name, c in self.items()})

    def to_polars(self) -> Any:
        """A ``polars.DataFrame`` of the columns (text columns as categoricals; polars must be
        installed: ``pip install polars``)."""
        try:
            import polars as pl
        except ImportError as e:
            raise ImportError("to_polars needs polars: pip install polars") from e
        return pl.DataFrame([pl.Series(name, c.tolist(), dtype=pl.Categorical) if _is_text(c)
                             else pl.Series(name, c) for name, c in self.items()])

    def plot(self, x: str, y: str, column: str = "verdict", ax: Any = None, log: bool = True) -> Any:
        """A map of the rows: each at ``(x, y)`` (column names, e.g. ``"K"``, ``"omega_o"``)
        coloured by ``column`` (verdicts by their meaning: a stability or robust map; numbers by a
        colour map), log axes where the values are positive (matplotlib); returns the axes."""
        from . import _plot

        return _plot.stability_map(self, x, y, column, ax, log)

    def __repr__(self) -> str:
        return f"Table({self.rows} rows: {', '.join(self)})"

    def _repr_html_(self, limit: int = 12) -> str:
        head = "".join(f"<th>{html.escape(n)}</th>" for n in self)
        body = []
        for i in range(min(self.rows, limit)):
            cells = []
            for c in self.values():
                v = c[i]
                text = html.escape(_cell(v))
                colour = _COLOURS.get(str(v)) if _is_text(c) else None
                style = f' style="color:{colour};font-weight:bold"' if colour else ""
                cells.append(f"<td{style}>{text}</td>")
            body.append("<tr>" + "".join(cells) + "</tr>")
        more = (f"<tr><td colspan={len(self)}>... {self.rows - limit} more rows</td></tr>"
                if self.rows > limit else "")
        return (f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}{more}</tbody>"
                f"</table><p>{self.rows} rows</p>")


def _is_text(column: np.ndarray) -> bool:
    return column.dtype.kind in "UO"


def _cell(v: Any) -> str:
    if isinstance(v, (float, np.floating)):
        return "" if np.isnan(v) else f"{float(v):.6g}"
    return str(v)
