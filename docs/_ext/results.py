"""Sphinx extension: render the repository's result files into the pages at build time.

``{results-table} PATH`` (a MyST directive) renders a result file of the repository as a table,
with the command that regenerates it and the date it was made under it. A file without both is
an error.

- CSV: the header row and the rows; ``# command:`` and ``# date:`` comment lines name the command
  and the date.
- JSON: ``"command"`` and ``"date"`` are top-level keys; the rows are ``doc["rows"]`` (or the
  document itself, if it is a list), or ``doc[KEY]`` with ``:rows: KEY``.

Options:

``:rows: KEY``
    JSON only. A dotted path (``cycle.stages``) to the rows: a list of dicts is one row per dict;
    a dict whose values are all dicts is one row per key, the key in the first column; any other
    dict is one row. Nested dicts inside a row become dotted columns (``1.seconds``).
``:key-column: NAME``
    The name of that first column (default ``case``).
``:columns: a,b,c``
    The columns to show, in this order (default: all); consecutive rows that are then identical
    are shown once.
``:command: COMMAND``
    The command, for a file that names none (bench/run.py's JSON); the file's own date is still
    required.
``:digits: N``
    Significant digits of non-integer numbers (default 4).
``:filter: COLUMN=VALUE``
    Only the rows whose COLUMN is VALUE.
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import Directive, directives

REPO = Path(__file__).resolve().parents[2]


def _flatten(record: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in record.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _json_rows(doc, key: str | None, key_column: str) -> list[dict]:
    if key is None:
        node = doc["rows"] if isinstance(doc, dict) and "rows" in doc else doc
    else:
        node = doc
        for part in key.split("."):
            if not isinstance(node, dict) or part not in node:
                raise ValueError(f"no key {key!r} (at {part!r})")
            node = node[part]
    if isinstance(node, list) and all(isinstance(r, dict) for r in node):
        return [_flatten(r) for r in node]
    if isinstance(node, dict) and node and all(isinstance(v, dict) for v in node.values()):
        return [{key_column: k, **_flatten(v)} for k, v in node.items()]
    if isinstance(node, dict):
        return [_flatten(node)]
    raise ValueError(f"{key or 'the document'} is neither a list of records nor a dict")


def _records(path: Path, key: str | None, key_column: str) -> tuple[list[str], list[dict], dict]:
    """(columns, rows as dicts, the file's metadata: command, date, ...)."""
    if path.suffix == ".json":
        doc = json.loads(path.read_text())
        meta = {k: v for k, v in doc.items() if not isinstance(v, (dict, list))} if isinstance(doc, dict) else {}
        rows = _json_rows(doc, key, key_column)
        return list(dict.fromkeys(c for r in rows for c in r)), rows, meta
    if key is not None:
        raise ValueError(":rows: applies to JSON files only")
    meta, body = {}, []
    for line in path.read_text().splitlines():
        if line.startswith("#"):
            k, sep, v = line.lstrip("#").partition(":")
            if sep:
                meta[k.strip()] = v.strip()
        else:
            body.append(line)
    table = list(csv.reader(body))
    return table[0], [dict(zip(table[0], row)) for row in table[1:]], meta


def _cell(x, digits: int = 4) -> str:
    if x is None or x == "":
        return "-"
    if isinstance(x, (bool, list)):
        return str(x)
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    if v != v:
        return "-"
    return f"{v:.{digits}g}" if not v.is_integer() or abs(v) >= 1e6 else str(int(v))


class ResultsTable(Directive):
    required_arguments = 1
    option_spec = {"command": directives.unchanged, "columns": directives.unchanged, "rows": directives.unchanged,
                   "key-column": directives.unchanged, "digits": directives.positive_int,
                   "filter": directives.unchanged}

    def run(self):
        name = self.arguments[0]
        path = REPO / name
        if not path.is_file():
            raise self.error(f"results-table: no result file {name}")
        self.state.document.settings.record_dependencies.add(str(path))
        try:
            cols, rows, meta = _records(path, self.options.get("rows"), self.options.get("key-column", "case"))
        except (ValueError, KeyError, IndexError, json.JSONDecodeError) as e:
            raise self.error(f"results-table: {name}: {e}")
        if "filter" in self.options:
            col, _, value = self.options["filter"].partition("=")
            if col.strip() not in cols:
                raise self.error(f"results-table: {name} has no column {col.strip()} to filter on")
            rows = [r for r in rows if str(r.get(col.strip())) == value.strip()]
            if not rows:
                raise self.error(f"results-table: {name}: no row has {col.strip()} = {value.strip()}")
        if "columns" in self.options:
            keep = [c.strip() for c in self.options["columns"].split(",")]
            missing = [c for c in keep if c not in cols]
            if missing:
                raise self.error(f"results-table: {name} has no column {', '.join(missing)} (it has: {', '.join(cols)})")
            cols = keep
        if meta.get("command") and "command" in self.options:
            raise self.error(f"results-table: {name} names its own command; drop :command:")
        command = meta.get("command") or self.options.get("command")
        date = meta.get("date")
        if not command or not date:
            raise self.error(f"results-table: {name} names no command and date (a '# command:' and a "
                             "'# date:' line, or JSON keys; :command: for a JSON file that names none)")
        digits = self.options.get("digits", 4)
        cells = [[_cell(r.get(c), digits) for c in cols] for r in rows]
        if "columns" in self.options:     # rows that only differed in the columns left out: once
            cells = [r for k, r in enumerate(cells) if k == 0 or r != cells[k - 1]]
        table = nodes.table()
        group = nodes.tgroup(cols=len(cols))
        table += group
        group += [nodes.colspec(colwidth=max(len(x) for x in column)) for column in zip(cols, *cells)]
        head = nodes.thead()
        group += head
        head += self._row(cols)
        body = nodes.tbody()
        group += body
        for r in cells:
            body += self._row(r)
        note = nodes.paragraph()
        note += [nodes.Text("From "), nodes.literal(text=name), nodes.Text(", made by "),
                 nodes.literal(text=command), nodes.Text(f" ({date}).")]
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
