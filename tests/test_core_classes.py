"""The class list keeps the codes and names of INTERFACE.md."""

from faultmanager.classes import CLASSES, DIRECT_CLASSES, INDEX, PAPER_TABLE, TABLE_CLASSES

INTERFACE = [
    "fault_free",
    "supply_line_congestion",
    "return_line_congestion",
    "internal_leakage",
    "p_A_offset_pos",
    "p_A_offset_neg",
    "p_B_offset_pos",
    "p_B_offset_neg",
    "p_P_offset_pos",
    "p_P_offset_neg",
    "p_S_offset_pos",
    "p_S_offset_neg",
    "y_offset_pos",
    "y_offset_neg",
]


def test_codes_and_names():
    assert [n for _, n in CLASSES[:14]] == INTERFACE
    assert [c for c, _ in CLASSES[:14]] == list(range(14))
    # appended after unknown: value references and output order stay
    assert CLASSES[23:] == [(99, "unknown"), (98, "model_not_valid"), (23, "y_suspect_pos"), (24, "y_suspect_neg")]
    codes = [c for c, _ in CLASSES]
    assert len(set(codes)) == len(codes)
    names = [n for _, n in CLASSES]
    assert all(n.isidentifier() for n in names)


def test_paper_table_rows():
    assert set(PAPER_TABLE) == set(INTERFACE)
    assert TABLE_CLASSES == INTERFACE[1:]
    # the paper's two indistinguishable rows
    assert PAPER_TABLE["supply_line_congestion"] == PAPER_TABLE["internal_leakage"]


def test_directly_diagnosed_classes_are_consecutive():
    """Diagnoser zeroes their degrees in one slice store every sample."""
    idx = [INDEX[n] for n in DIRECT_CLASSES]
    assert idx == list(range(idx[0], idx[0] + len(idx)))
    assert {n for n in DIRECT_CLASSES} == {
        n for _, n in CLASSES if n.endswith("_invalid") or n.startswith("y_V_offset_")
    }
