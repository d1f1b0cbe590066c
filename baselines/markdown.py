"""Markdown tables as the project writes them (reproduction table, benchmark leaderboard)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence


def markdown_cell(text: object) -> str:
    """``text`` as one table cell: ``|`` escaped as ``\\|`` (so ``|y error|`` stays in its
    column), line breaks and runs of spaces as one space."""
    return " ".join(str(text).split()).replace("|", "\\|")


def markdown_table(header: Sequence[object], rows: Iterable[Sequence[object]]) -> list[str]:
    """The lines of a pipe table: the header, the ``|---|`` rule and one line per row.

    Every row must have as many cells as the header (ValueError otherwise), so no written
    table can shift its columns.
    """
    lines = ["| " + " | ".join(markdown_cell(cell) for cell in header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        if len(row) != len(header):
            raise ValueError(f"a table row must have {len(header)} cells like its header, got {len(row)}: {row!r}")
        lines.append("| " + " | ".join(markdown_cell(cell) for cell in row) + " |")
    return lines
