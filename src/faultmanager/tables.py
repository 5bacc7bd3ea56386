"""The fault-symptom tables the diagnosis reads (paper, Table 1, and the project's derived tables).

Direction-resolved: one pattern per spool direction ("pos": y_V > 0,
extending; "neg": y_V < 0, retracting), entries -1/0/+1, +-0.5 (weak) or
None (not used), columns r_1 ... r_5 (docs/core.md, "Direction-resolved
table"). Three sources:

* :func:`load_table`: the table derived by fault injection (``servoaxis
  symptom-table``, the core's ``data/symptom_table.json``), with the long
  window's table beside it;
* :func:`physics_table`: what the models of :mod:`.parity` predict, when no
  derived table is available;
* :func:`paper_table_undirected`: the paper's Table 1, the same row for both
  directions (reference and tests).
"""

import functools
import json
import os

from .classes import PAPER_TABLE, TABLE_CLASSES

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    from .params import Params

#: a row of one direction: per residual r_1 ... r_5 an entry -1/0/+1, +-0.5 (weak) or None (not used)
Row = tuple[float | None, ...]
#: a direction-resolved table: ``{class name: {"pos": row, "neg": row}}``
Table = dict[str, dict[str, Row]]


def physics_table() -> Table:
    """The direction-resolved table that the models of parity.py predict (see docs/core.md).

    Used when no derived table (servoaxis symptom-table) is available. Offsets follow
    from which model each sensor enters; process faults from the paper's row, split by
    the direction in which the faulty line carries flow.
    """
    t: Table = {}
    # residual order r1..r5; pos: r1 A/P->A(p_P) r2 A/P->A(p_S) r3,r4,r5 B/B->T
    #                        neg: r1,r2,r5 A/A->T r3 B/P->B(p_P) r4 B/P->B(p_S)
    t["supply_line_congestion"] = {"pos": (-1, -1, 0, 0, 0), "neg": (0, 0, 1, 1, 0)}
    t["return_line_congestion"] = {"pos": (0, 0, -1, -1, -1), "neg": (1, 1, 0, 0, 1)}
    # internal leakage: its sign depends on sign(p_A - p_B), i.e. on the load; no rule without data
    t["internal_leakage"] = {"pos": (None,) * 5, "neg": (None,) * 5}
    t["p_A_offset_pos"] = {"pos": (1, 1, 0, 0, 0), "neg": (1, 1, 0, 0, 1)}
    t["p_A_offset_neg"] = {"pos": (-1, -1, 0, 0, 0), "neg": (-1, -1, 0, 0, -1)}
    t["p_B_offset_pos"] = {"pos": (0, 0, -1, -1, -1), "neg": (0, 0, -1, -1, 0)}
    t["p_B_offset_neg"] = {"pos": (0, 0, 1, 1, 1), "neg": (0, 0, 1, 1, 0)}
    t["p_P_offset_pos"] = {"pos": (-1, 0, 0, 0, 0), "neg": (0, 0, 1, 0, 0)}
    t["p_P_offset_neg"] = {"pos": (1, 0, 0, 0, 0), "neg": (0, 0, -1, 0, 0)}
    t["p_S_offset_pos"] = {"pos": (0, -1, 0, 0, 0), "neg": (0, 0, 0, 1, 0)}
    t["p_S_offset_neg"] = {"pos": (0, 1, 0, 0, 0), "neg": (0, 0, 0, -1, 0)}
    t["y_offset_pos"] = {"pos": (1, 1, 1, 1, 1), "neg": (1, 1, 1, 1, 1)}
    t["y_offset_neg"] = {"pos": (-1, -1, -1, -1, -1), "neg": (-1, -1, -1, -1, -1)}
    return t


def paper_table_undirected() -> Table:
    """The paper's Table 1 as a direction-free table (the same row for both directions)."""
    return {c: {"pos": PAPER_TABLE[c], "neg": PAPER_TABLE[c]} for c in TABLE_CLASSES}


def load_table(path: str | os.PathLike[str]) -> tuple[Table, Table | None]:
    """(short-window table, long-window table or None) of a symptom-table file.

    Parsed once per process and file version (path, size, mtime): the file also carries the
    evidence behind the table (every injection run), 0.3 MB whose parse was most of a
    ``Manager()`` (about 15 ms of every campaign run). Each call returns new dicts of the
    cached, immutable rows, so a caller may change its copy.
    """
    st = os.stat(path)
    short, long = _parsed_table(os.path.abspath(path), st.st_size, st.st_mtime_ns)
    return _copy(short), (_copy(long) if long is not None else None)


def _copy(table: Table) -> Table:
    return {name: dict(row) for name, row in table.items()}


@functools.lru_cache(maxsize=16)
def _parsed_table(path: str, _size: int, _mtime_ns: int) -> tuple[Table, Table | None]:
    with open(path) as f:
        data = json.load(f)
    table = data.get("table", data)

    def rows(t: dict[str, dict[str, list[float | None]]]) -> Table:
        return {name: {"pos": tuple(row["pos"]), "neg": tuple(row["neg"])} for name, row in t.items()}

    long = data.get("table_long") if "table" in data else None
    return rows(table), (rows(long) if long else None)


def for_params(p: "Params") -> tuple[Table, Table | None]:
    """(table, long-window table or None) the diagnosis of ``Params`` p reads: its symptom-table
    file (or the packaged one), else the physics default ("paper": always the physics default)."""
    path = p.symptom_table_path()
    if path is not None:
        try:
            return load_table(path)
        except FileNotFoundError:
            if p.symptom_table_file:
                raise
    return physics_table(), None
