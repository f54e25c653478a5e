"""Property parser and translations: hand-written cases, errors with columns, a hypothesis round trip."""
import pytest
from hypothesis import given, strategies as st

from lts2smv.errors import PropertyError
from lts2smv.exporting.identifiers import identifier_map
from lts2smv.exporting.formulas import to_nusmv, to_prism, to_storm
from lts2smv.properties import Bin, Const, Ctl, CtlUntil, Not, Prop, Temporal, Until, display, parse_property, parse_spec_file

PROPS = ("connectivity", "covering", "deadlock", "see_r1_r2", "odd name")
NUSMV = identifier_map(PROPS, "nusmv")
PRISM = identifier_map(PROPS, "prism")


def p(text, kind="ltl"):
    return parse_property(text, kind, PROPS)


@pytest.mark.parametrize("text, tree", [
    ("covering", Prop("covering")),
    ("!covering & deadlock", Bin("&", Not(Prop("covering")), Prop("deadlock"))),
    ("covering | deadlock & connectivity", Bin("|", Prop("covering"), Bin("&", Prop("deadlock"), Prop("connectivity")))),
    ("covering -> deadlock -> connectivity", Bin("->", Prop("covering"), Bin("->", Prop("deadlock"), Prop("connectivity")))),
    ("covering <-> deadlock", Bin("<->", Prop("covering"), Prop("deadlock"))),
    ("G F covering", Temporal("G", Temporal("F", Prop("covering")))),
    ("covering U deadlock U connectivity", Until(Prop("covering"), Until(Prop("deadlock"), Prop("connectivity")))),
    ("X covering & deadlock", Bin("&", Temporal("X", Prop("covering")), Prop("deadlock"))),
    ("covering & deadlock U connectivity", Bin("&", Prop("covering"), Until(Prop("deadlock"), Prop("connectivity")))),
    ('"odd name" | true', Bin("|", Prop("odd name"), Const(True))),
    ("G(covering)", Temporal("G", Prop("covering"))),
])
def test_ltl_trees_by_hand(text, tree):
    assert p(text).formula == tree


@pytest.mark.parametrize("text, tree", [
    ("AG EF covering", Ctl("AG", Ctl("EF", Prop("covering")))),
    ("E[ covering & deadlock U connectivity ]", CtlUntil("E", Bin("&", Prop("covering"), Prop("deadlock")), Prop("connectivity"))),
    ("A [covering U false]", CtlUntil("A", Prop("covering"), Const(False))),
    ("EX !covering | AX covering", Bin("|", Ctl("EX", Not(Prop("covering"))), Ctl("AX", Prop("covering")))),
])
def test_ctl_trees_by_hand(text, tree):
    assert p(text, "ctl").formula == tree


@pytest.mark.parametrize("text, kind, column, words", [
    ("G (covering &", "ltl", 14, "ends too early"),
    ("G coverin", "ltl", 3, "unknown proposition 'coverin'"),
    ("covering $ deadlock", "ltl", 10, "unexpected character '$'"),
    ("covering deadlock", "ltl", 10, "unexpected 'deadlock'"),
    ("", "ltl", 1, "ends too early"),
    ("EF (covering | nope)", "ctl", 16, "unknown proposition 'nope'"),
])
def test_errors_name_the_column(text, kind, column, words):
    with pytest.raises(PropertyError) as info:
        p(text, kind)
    message = str(info.value)
    assert f"column {column}" in message and words in message and "\n" not in message


@pytest.mark.parametrize("text, kind, words", [
    ("EF covering", "ltl", "cannot use the path quantifiers"),
    ("G covering", "ctl", "needs a path quantifier"),
    ("AG F covering", "ctl", "needs a path quantifier"),
    ("F covering", "invar", "without temporal operators"),
])
def test_kind_mismatch(text, kind, words):
    with pytest.raises(PropertyError, match=words):
        p(text, kind)


@pytest.mark.parametrize("text, kind, expected", [
    ("G covering", "ltl", ("INVARSPEC", "covering")),
    ("F covering", "ltl", ("CTLSPEC", "AF covering")),
    ("G F covering", "ltl", ("CTLSPEC", "AG (AF covering)")),
    ("G (covering -> F deadlock)", "ltl", ("CTLSPEC", "AG (covering -> (AF deadlock))")),
    ("F G covering", "ltl", ("LTLSPEC", "F (G covering)")),
    ("G (covering -> X deadlock)", "ltl", ("LTLSPEC", "G (covering -> (X deadlock))")),
    ("AG (covering | deadlock)", "ctl", ("INVARSPEC", "covering | deadlock")),
    ("E[ covering U !deadlock ]", "ctl", ("CTLSPEC", "E [ covering U !deadlock ]")),
    ('"odd name" <-> covering', "invar", ("INVARSPEC", "odd_name <-> covering")),
])
def test_nusmv_translation(text, kind, expected):
    assert to_nusmv(p(text, kind), NUSMV) == expected


def test_nusmv_translation_can_be_disabled():
    assert to_nusmv(p("G F covering"), NUSMV, translate=False) == ("LTLSPEC", "G (F covering)")


@pytest.mark.parametrize("text, kind, prism, storm", [
    ("G F covering", "ltl", 'A [ G F "covering" ]', 'Pmin>=1 [ G F "covering" ]'),
    ("EF deadlock", "ctl", 'E [ F "deadlock_" ]', 'Pmax>0 [ F "deadlock_" ]'),
    ("AG (covering -> EX deadlock)", "ctl", 'A [ G ("covering" => (E [ X "deadlock_" ])) ]',
     'Pmin>=1 [ G (!"covering" | (Pmax>0 [ X "deadlock_" ])) ]'),
    ("covering", "invar", 'A [ G "covering" ]', 'Pmin>=1 [ G "covering" ]'),
    ("A[ covering U deadlock ]", "ctl", 'A [ "covering" U "deadlock_" ]', 'Pmin>=1 [ "covering" U "deadlock_" ]'),
])
def test_prism_and_storm_translation(text, kind, prism, storm):
    prop = p(text, kind)
    assert to_prism(prop, PRISM) == prism
    assert to_storm(prop, PRISM) == storm


def test_spec_file_lines_and_errors():
    props = parse_spec_file("# comment\nltl: G covering\n\nctl: EF deadlock  # why\ninvar: covering\n", PROPS, "s.txt")
    assert [(q.kind, display(q.formula)) for q in props] == [("ltl", "G covering"), ("ctl", "EF deadlock"), ("invar", "covering")]
    with pytest.raises(PropertyError, match=r"^s.txt:2: expected 'ltl: …'"):
        parse_spec_file("ltl: covering\nfoo covering\n", PROPS, "s.txt")
    with pytest.raises(PropertyError, match=r"^s.txt:1: unknown proposition 'nope' at column 3"):
        parse_spec_file("ltl: G nope\n", PROPS, "s.txt")


def test_property_text_cannot_inject_model_code():
    for text in ["covering; MODULE evil", "covering -- comment", 'covering & "x\\";TRANS"', "covering\nINVARSPEC FALSE"]:
        with pytest.raises(PropertyError):
            p(text)


_names = st.sampled_from(["connectivity", "covering", "deadlock", "see_r1_r2", "odd name"]).map(Prop)


def _formulas(depth):
    if depth == 0:
        return _names | st.booleans().map(Const)
    sub = _formulas(depth - 1)
    return st.one_of(
        sub,
        sub.map(Not),
        st.tuples(st.sampled_from(["&", "|", "->", "<->"]), sub, sub).map(lambda t: Bin(*t)),
        st.tuples(st.sampled_from("XFG"), sub).map(lambda t: Temporal(*t)),
        st.tuples(sub, sub).map(lambda t: Until(*t)),
    )


@given(_formulas(3))
def test_display_parses_back_to_the_same_tree(formula):
    assert p(display(formula)).formula == formula
