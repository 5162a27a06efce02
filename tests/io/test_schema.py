"""venosus.io.schema directly: suggest, check_number, Section (typed reads, strict unknown keys, missing
required keys), printable; properties with hypothesis where they are laws rather than examples."""

from __future__ import annotations

import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from venosus.errors import InputError
from venosus.io.schema import Section, check_number, printable, suggest

SUGGESTION = re.compile(r"\(did you mean '(.*)'\?\)")
names = st.text(alphabet="abcdefghijklmnopqrstuvwxyz_ABC0123456789", min_size=1, max_size=10)


# -- suggest ------------------------------------------------------------------------------------------

def test_suggest_prefers_the_key_with_a_missing_unit_suffix():
    # the docstring's example: D_DVout -> D_DVout_mm, over the closer spelling D_DVin_mm
    assert suggest("D_DVout", ["D_DVin_mm", "D_DVout_mm"]) == " (did you mean 'D_DVout_mm'?)"
    # the shortest such extension wins
    assert suggest("D", ["D_DVout_mm", "D_mm"]) == " (did you mean 'D_mm'?)"


def test_suggest_closest_spelling_normalised_form_or_nothing():
    assert suggest("gird", ["grid", "monte_carlo"]) == " (did you mean 'grid'?)"
    # never the word given (issue 9): a key refused here is not "meant" as itself
    assert suggest("Ccfl", ["Ccfl", "cycles"]) == ""
    # no close spelling, but equal once case, '_' and ' ' are dropped
    assert suggest("G_A_M_M_A_P_R_O_F_I_L_E", ["gamma_profile", "x"]) == " (did you mean 'gamma_profile'?)"
    assert suggest("zzz", ["grid", "monte_carlo"]) == ""
    assert suggest("grid", []) == ""
    assert suggest("", ["a_b"]) == ""  # an empty key extends nothing


@given(key=names, valid=st.lists(names, max_size=6))
def test_suggest_names_a_valid_key_or_nothing(key, valid):
    text = suggest(key, valid)
    m = SUGGESTION.fullmatch(text.strip()) if text else None
    assert text == "" or (m and m.group(1) in valid and m.group(1) != key), (key, valid, text)


# -- check_number --------------------------------------------------------------------------------------

@pytest.mark.parametrize("value, expected", [(3, 3.0), (2.5, 2.5), ("1e3", 1000.0), ("-0.25", -0.25), (0, 0.0)])
def test_check_number_accepts_numbers_and_numeric_strings(value, expected):
    out = check_number(value, "f.yaml: k")
    assert out == expected and type(out) is float


@pytest.mark.parametrize("value, match", [
    (True, r"^f\.yaml: k: expected a number \[mmHg\], got bool True$"),
    (None, r"expected a number \[mmHg\], got NoneType None$"),
    ([1.0], r"expected a number \[mmHg\], got list \[1\.0\]$"),
    ("6o", r"expected a number \[mmHg\], got str '6o'$"),
    (float("nan"), r"expected a finite number \[mmHg\], got nan$"),
    (float("-inf"), r"expected a finite number \[mmHg\], got -inf$"),
    ("inf", r"expected a finite number \[mmHg\], got inf$"),
    (10 ** 400, r"expected a finite number \[mmHg\], got an integer of 401 digits$"),
])
def test_check_number_rejects_what_is_not_a_finite_number(value, match):
    with pytest.raises(InputError, match=match):
        check_number(value, "f.yaml: k", unit="mmHg")


def test_check_number_bounds_open_and_closed():
    assert check_number(0.0, "k", lo=0.0) == 0.0 and check_number(1.0, "k", hi=1.0) == 1.0
    with pytest.raises(InputError, match=r"^k: 0 is out of range \(expected > 0\)$"):
        check_number(0.0, "k", lo=0.0, lo_open=True)
    with pytest.raises(InputError, match=r"^k: -1 \[Pa\] is out of range \(expected >= 0\)$"):
        check_number(-1, "k", lo=0.0, unit="Pa")
    with pytest.raises(InputError, match=r"^k: 1 is out of range \(expected < 1\)$"):
        check_number(1.0, "k", hi=1.0, hi_open=True)
    with pytest.raises(InputError, match=r"^k: 2\.5 is out of range \(expected <= 1\)$"):
        check_number(2.5, "k", hi=1.0)


@given(x=st.floats(allow_nan=False, allow_infinity=False), lo=st.floats(-1e6, 1e6), width=st.floats(0, 1e6),
       lo_open=st.booleans(), hi_open=st.booleans())
def test_check_number_is_the_interval_test(x, lo, width, lo_open, hi_open):
    """Returned unchanged exactly when x lies in the (half-)open interval; otherwise an InputError."""
    hi = lo + width
    inside = (x > lo if lo_open else x >= lo) and (x < hi if hi_open else x <= hi)
    if inside:
        assert check_number(x, "k", lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open) == x
    else:
        with pytest.raises(InputError, match="out of range"):
            check_number(x, "k", lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open)


# -- Section: construction and location ----------------------------------------------------------------

def test_section_needs_a_mapping_with_string_keys():
    assert Section(None, "f.yaml").keys() == []  # an empty YAML section
    with pytest.raises(InputError, match=r"^f\.yaml: solver: expected a mapping of keys, got list \[1, 2\]$"):
        Section([1, 2], "f.yaml", "solver")
    with pytest.raises(InputError, match=r"^f\.yaml: key 3 is not a string$"):
        Section({3: "x"}, "f.yaml")


def test_nested_sections_carry_the_key_path():
    s = Section({"solver": {"limits": {"cfl": "x"}}}, "net.yaml")
    inner = s.section("solver").section("limits")
    with pytest.raises(InputError, match=r"^net\.yaml: solver\.limits\.cfl: expected a number, got str 'x'$"):
        inner.number("cfl")
    assert s.section("absent", default=None).keys() == []


# -- Section: missing required keys ---------------------------------------------------------------------

def test_missing_required_key_is_named_as_missing():
    s = Section({"dt": 1e-3}, "net.yaml", "solver")
    with pytest.raises(InputError, match=r"^net\.yaml: solver\.cfl: missing \(required\)$"):
        s.number("cfl")
    assert s.number("cfl", default=0.9) == 0.9  # a default is no error


def test_missing_key_names_the_unknown_key_that_looks_like_it():
    s = Section({"cfll": 0.9}, "net.yaml", "solver")
    with pytest.raises(InputError, match=r"^net\.yaml: solver\.cfl: missing \(required\); found unknown key "
                                         r"'cfll' \(did you mean 'cfl'\?\)$"):
        s.number("cfl")
    s = Section({"T_End": 1.0}, "net.yaml", "solver")  # equal once case and '_' are dropped
    with pytest.raises(InputError, match=r"found unknown key 'T_End' \(did you mean 'tend'\?\)"):
        s.number("tend")


# -- Section: typed reads ---------------------------------------------------------------------------------

def test_typed_reads_and_their_errors():
    s = Section({"n": "1e3", "f": 2.5, "b": True, "name": "v1", "flag": True, "seq": [1, 2], "tup": (3,),
                 "neg": -1.0, "zero": 0.0, "big": 12}, "f.yaml", "x")
    assert s.integer("n") == 1000 and type(s.integer("n")) is int  # PyYAML reads 1e3 as a string
    assert s.number("f", lo=0.0) == 2.5 and s.string("name") == "v1" and s.boolean("flag") is True
    assert s.sequence("seq") == [1, 2] and s.sequence("tup") == [3]
    with pytest.raises(InputError, match=r"^f\.yaml: x\.f: expected an integer, got float 2\.5$"):
        s.integer("f")
    with pytest.raises(InputError, match=r"x\.b: expected an integer, got bool True$"):
        s.integer("b")
    with pytest.raises(InputError, match=r"x\.big: 12 is too large \(expected <= 10\)$"):
        s.integer("big", hi=10)
    with pytest.raises(InputError, match=r"x\.neg: -1 is too small \(expected >= 0\)$"):
        s.integer("neg", lo=0)
    with pytest.raises(InputError, match=r"x\.zero: 0 \[m\] is out of range \(expected > 0\)$"):
        s.positive("zero", unit="m")
    with pytest.raises(InputError, match=r"x\.f: expected a string, got float 2\.5$"):
        s.string("f")
    with pytest.raises(InputError, match=r"x\.name: expected true or false, got str 'v1'$"):
        s.boolean("name")
    with pytest.raises(InputError, match=r"x\.name: expected a list, got str 'v1'$"):
        s.sequence("name")


def test_string_choices_suggest_the_nearest_choice():
    s = Section({"outlet": "wk33"}, "f.yaml")
    with pytest.raises(InputError, match=r"^f\.yaml: outlet: 'wk33' is not one of wk2, wk3, reflection "
                                         r"\(did you mean 'wk3'\?\)$"):
        s.string("outlet", choices=("wk2", "wk3", "reflection"))
    assert Section({"outlet": "wk3"}, "f.yaml").string("outlet", choices=("wk2", "wk3")) == "wk3"


def test_long_values_are_shortened_in_messages():
    s = Section({"a": "x" * 100}, "f.yaml")
    with pytest.raises(InputError) as exc:
        s.number("a")
    shown = str(exc.value).split("got str ")[1]
    assert len(shown) == 60 and shown.endswith("...") and shown.startswith("'xxx")


def test_one_of_needs_exactly_one_key():
    assert Section({"grid": {}}, "f.yaml").one_of(("grid", "monte_carlo")) == "grid"
    with pytest.raises(InputError, match=r"^f\.yaml: expected exactly one of grid, monte_carlo; found grid, "
                                         r"monte_carlo$"):
        Section({"grid": {}, "monte_carlo": {}}, "f.yaml").one_of(("grid", "monte_carlo"))
    with pytest.raises(InputError, match=r"found gird \(did you mean 'grid'\?\)$"):
        Section({"gird": {}}, "f.yaml").one_of(("grid", "monte_carlo"))
    with pytest.raises(InputError, match=r"found nothing$"):
        Section({}, "f.yaml").one_of(("grid", "monte_carlo"))


# -- Section: strict unknown keys --------------------------------------------------------------------------

def test_done_rejects_an_unread_key_with_the_nearest_valid_one():
    s = Section({"cfl": 0.9, "t_ned": 1.0}, "net.yaml", "solver")
    s.number("cfl")
    s.number("t_end", default=1.0)
    with pytest.raises(InputError, match=r"^net\.yaml: solver\.t_ned: unknown key 't_ned' \(did you mean "
                                         r"'t_end'\?\)$"):
        s.done()


def test_done_accepts_a_fully_read_section_and_names_meaningless_known_keys():
    s = Section({"cfl": 0.9}, "f.yaml")
    s.number("cfl")
    s.done()  # nothing left: no error
    s = Section({"R1": 1.0, "Rt": 0.5}, "f.yaml", "network[1]")
    s.number("Rt")
    s.has("R1")  # a valid key here, but not with the others given
    with pytest.raises(InputError, match=r"^f\.yaml: network\[1\]\.R1: 'R1' cannot be used together with the "
                                         r"other keys given here \(Rt\)$"):
        s.done()


def test_allow_declares_keys_for_suggestions_and_only_checks_first():
    s = Section({"t_ned": 1.0}, "f.yaml")
    s.allow("t_end", "cfl")
    with pytest.raises(InputError, match=r"unknown key 't_ned' \(did you mean 't_end'\?\)$"):
        s.done()
    s = Section({"cfl": 0.9, "Cfl": 0.9}, "f.yaml", "solver")
    with pytest.raises(InputError, match=r"^f\.yaml: solver\.Cfl: unknown key 'Cfl'$"):
        s.only("cfl", "dt")  # 'cfl' is given already: not suggested for the other spelling
    s = Section({"dtt": 1.0}, "f.yaml", "solver")
    with pytest.raises(InputError, match=r"solver\.dtt: unknown key 'dtt' \(did you mean 'dt'\?\)$"):
        s.only("cfl", "dt")
    assert Section({"dt": 1.0}, "f.yaml").only("cfl", "dt").number("dt") == 1.0


@settings(max_examples=200)
@given(data=st.dictionaries(names, st.integers(), min_size=1, max_size=6),
       asked=st.lists(names, max_size=8), read=st.lists(names, max_size=4))
def test_an_unknown_key_is_never_suggested_as_itself(data, asked, read):
    """Whatever the keys given, looked for and read: done() passes, or names an unread key as unknown
    with a suggestion (if any) that is a valid key, not given, and never the word itself -- or as
    known but meaningless here."""
    s = Section(data, "f.yaml")
    for k in asked:
        s.has(k)
    for k in read:
        s.raw(k, default=None)
    unread = [k for k in data if k not in read]
    if not unread:
        s.done()
        return
    with pytest.raises(InputError) as exc:
        s.done()
    text = str(exc.value)
    k = unread[0]
    assert text.startswith(f"f.yaml: {k}: ")
    if k in asked:
        assert "cannot be used together" in text
        return
    assert f"unknown key '{k}'" in text
    m = SUGGESTION.search(text)
    if m:
        looked_for = set(asked) | set(read)  # raw(key, default) looks for the key too
        assert m.group(1) != k and m.group(1) in looked_for and m.group(1) not in data


# -- printable ---------------------------------------------------------------------------------------------

def test_printable_escapes_control_characters():
    assert printable("a\nb\tc\x00d") == "a\\nb\\tc\\x00d"
    assert printable("ordinary text, é ok") == "ordinary text, é ok"
    assert printable(12) == "12"


@given(text=st.text(max_size=30))
def test_printable_is_one_printable_line_and_identity_on_printable_text(text):
    out = printable(text)
    assert out.isprintable() and "\n" not in out
    if text.isprintable():
        assert out == text
    assert len(out) >= len(text)  # escaping only ever lengthens
