"""The identifier mapping: legal, injective, keyword-free, stable for names that are already legal."""
import re

import pytest
from hypothesis import given, strategies as st

from lts2smv.exporting.identifiers import NUSMV_KEYWORDS, PRISM_KEYWORDS, identifier_map

LEGAL = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


def test_hand_cases():
    ids = identifier_map(["r1_cw", "robot A_cw", "1st", "MODULE", "deadlock", "a-b", "a_b", "a b"], "nusmv")
    assert ids["r1_cw"] == "r1_cw"
    assert ids["robot A_cw"] == "robot_A_cw"
    assert ids["1st"] == "n_1st"
    assert ids["MODULE"] == "MODULE_"
    assert ids["deadlock"] == "deadlock"  # not a NuSMV keyword
    assert ids["a_b"] == "a_b"  # already legal: keeps its name even though it comes later
    assert ids["a-b"] == "a_b_2" and ids["a b"] == "a_b_3"


def test_prism_reserves_builtin_labels():
    ids = identifier_map(["deadlock", "init", "covering"], "prism")
    assert (ids["deadlock"], ids["init"], ids["covering"]) == ("deadlock_", "init_", "covering")


def test_internal_names_are_reserved():
    ids = identifier_map(["state", "move", "s"], "any")
    assert [ids[n] for n in ("state", "move", "s")] == ["state_", "move_", "s_"]


def test_duplicates_are_refused():
    with pytest.raises(ValueError, match="duplicate"):
        identifier_map(["a", "a"])


@given(st.lists(st.text(min_size=0, max_size=8), unique=True, max_size=12), st.sampled_from(["nusmv", "prism", "any"]))
def test_map_is_legal_injective_and_keyword_free(names, dialect):
    ids = identifier_map(names, dialect)
    out = [ids[n] for n in names]
    assert len(set(x.lower() for x in out)) == len(out) or len(set(out)) == len(out)
    assert len(set(out)) == len(out)
    keywords = {w.lower() for w in (NUSMV_KEYWORDS if dialect == "nusmv" else PRISM_KEYWORDS if dialect == "prism" else NUSMV_KEYWORDS | PRISM_KEYWORDS)}
    for name, ident in zip(names, out):
        assert LEGAL.fullmatch(ident) and ident.isascii()
        assert ident.lower() not in keywords
        assert ids.name_of(ident) == name
