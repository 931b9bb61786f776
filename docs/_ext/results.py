"""Sphinx extension: render the repository's result files into the pages at build time.

``{results-table} PATH`` (a MyST directive) renders a CSV (or a JSON list of records) of the
repository as a table, with the command that regenerates it and the date it was made under it
(the file's ``# command:`` and ``# date:`` comment lines, or the JSON's ``"command"`` and ``"date"``
keys; a file without them is an error).
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import Directive, directives

REPO = Path(__file__).resolve().parents[2]


def _records(path: Path) -> tuple[list[str], list[list[str]], dict]:
    meta = {}
    if path.suffix == ".json":
        doc = json.loads(path.read_text())
        rows = doc["rows"] if isinstance(doc, dict) else doc
        meta = {k: v for k, v in doc.items() if k != "rows"} if isinstance(doc, dict) else {}
        cols = list(rows[0])
        return cols, [[_cell(r.get(c)) for c in cols] for r in rows], meta
    lines = path.read_text().splitlines()
    for line in lines:
        if line.startswith("# ") and ":" in line:
            k, _, v = line[2:].partition(":")
            meta[k.strip()] = v.strip()
    body = [line for line in lines if not line.startswith("#")]
    table = list(csv.reader(body))
    return table[0], [[_cell(x) for x in row] for row in table[1:]], meta


def _cell(x) -> str:
    if x is None:
        return "-"
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    if v != v:
        return "-"
    return f"{v:.4g}" if not float(v).is_integer() or abs(v) >= 1e6 else str(int(v))


class ResultsTable(Directive):
    required_arguments = 1
    option_spec = {"command": directives.unchanged, "columns": directives.unchanged}

    def run(self):
        path = REPO / self.arguments[0]
        if not path.is_file():
            raise self.error(f"results-table: no result file {self.arguments[0]}")
        self.state.document.settings.record_dependencies.add(str(path))
        cols, rows, meta = _records(path)
        if "columns" in self.options:
            keep = [c.strip() for c in self.options["columns"].split(",")]
            idx = [cols.index(c) for c in keep]
            cols, rows = keep, [[r[i] for i in idx] for r in rows]
        table = nodes.table()
        group = nodes.tgroup(cols=len(cols))
        table += group
        group += [nodes.colspec(colwidth=1) for _ in cols]
        head = nodes.thead()
        group += head
        head += self._row(cols)
        body = nodes.tbody()
        group += body
        for r in rows:
            body += self._row(r)
        command = self.options.get("command") or meta.get("command")
        date = meta.get("date")
        if not command or not date:
            raise self.error(f"results-table: {self.arguments[0]} names no command and date (a '# command:' and a "
                             "'# date:' line, or JSON keys)")
        note = nodes.paragraph(text=f"From {self.arguments[0]}, made by {command} ({date}).")
        return [table, note]

    @staticmethod
    def _row(cells):
        row = nodes.row()
        for c in cells:
            entry = nodes.entry()
            entry += nodes.paragraph(text=str(c))
            row += entry
        return row


def setup(app):
    app.add_directive("results-table", ResultsTable)
    return {"version": "1", "parallel_read_safe": True}
