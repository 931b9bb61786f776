"""Contact states and per-contact history slots of ``pair_style gran model sinter``, read from the
one table ``data/contact_layout.json`` that also generates the C++ header (cmake/ContactLayout.cmake).

``compute pair/gran/local id [force] history`` writes, per contact, the ``id`` columns, then the
``force`` columns (when asked), then every history value in slot order: the sinter slots, then the
tangential model's shear history. :func:`local_columns` names them.
"""
from __future__ import annotations

import json
from importlib import resources

__all__ = ["LAYOUT", "STATE_CODES", "STATE_LABELS", "HISTORY_NAMES", "HISTORY_COLUMNS", "INT_COLUMNS", "BOND_RANGE_FACTOR",
           "local_columns"]

LAYOUT: dict = json.loads(resources.files(__package__).joinpath("data/contact_layout.json").read_text())

STATE_CODES: dict[str, int] = {s["name"]: s["code"] for s in LAYOUT["states"]}      # {"COMPACTION": 0, ...}
STATE_LABELS: dict[int, str] = {s["code"]: s["label"] for s in LAYOUT["states"]}    # {0: "compaction", ...}
HISTORY_NAMES: list[str] = [h["name"] for h in LAYOUT["history"]]                   # LIGGGHTS history names
HISTORY_COLUMNS: list[str] = [h["column"] for h in LAYOUT["history"]]               # our column names
INT_COLUMNS: list[str] = ["id1", "id2", "periodic", "state", "pair"]                 # integer-valued columns
BOND_RANGE_FACTOR: float = LAYOUT["bond_range_factor"]   # history kept, bonds act, up to this x (r_i + r_j)


def local_columns(force: bool = False, tangential: bool = False) -> list[str]:
    """Column names of ``compute pair/gran/local id [force] history`` for model sinter, in order."""
    cols = list(LAYOUT["local_columns"]["id"])
    if force:
        cols += LAYOUT["local_columns"]["force"]
    cols += HISTORY_COLUMNS
    if tangential:
        cols += LAYOUT["local_columns"]["tangential_history"]
    return cols
