from __future__ import annotations

import textwrap

import pytest

from lgts.domain import Domain, list_domains, load_domain
from lgts.errors import InputError, UnknownNameError
from lgts.logic import atoms, holds, parse_file
from lgts.resources import specs_dir

SHIPPED = ["doorkey", "doorkey_distractors", "doorkey_synonyms", "search_rescue"]

#: The atoms the environments' labellers report (agreed with the envs' author).
DOORKEY_ENV_ATOMS = {
    "At(OutsideRoom)", "Holding(Key_1)", "Holding(Key_2)", "Unlocked(Door)", "At(Door)",
    "At(Green_Goal)", "At(Lava)",
}
ENV_ATOMS = {
    "doorkey": DOORKEY_ENV_ATOMS,
    "doorkey_distractors": DOORKEY_ENV_ATOMS
    | {"Holding(Apple)", "Holding(Plate)", "Holding(Fruit)"},
    "doorkey_synonyms": DOORKEY_ENV_ATOMS,
    "search_rescue": {
        "At(OutsideRoom)", "Holding(Key)", "Unlocked(Door)", "Holding(Extinguisher)",
        "Extinguished(Fire)", "Rescued(Survivor_1)", "Rescued(Survivor_2)", "At(Fire)",
    },
}


def test_list_domains_has_the_shipped_ones():
    assert set(SHIPPED) <= set(list_domains())


@pytest.mark.parametrize("name", SHIPPED, ids=SHIPPED)
def test_shipped_domain_speaks_the_environment_atoms(name):
    domain = load_domain(name)
    assert domain.name == name
    assert ENV_ATOMS[name] <= domain.atom_names()
    assert str(domain.start) == "At(OutsideRoom)"
    oracle = parse_file(domain.oracle_path)
    assert atoms(oracle) <= domain.atom_names()
    assert atoms(domain.goal) <= atoms(oracle)
    assert atoms(domain.avoid) <= atoms(oracle)


def test_doorkey_fields():
    d = load_domain("doorkey")
    assert d.entities == ("Key_1", "Key_2", "Door", "OutsideRoom", "Green_Goal", "Lava")
    assert d.predicates == ("Holding", "At", "Unlocked")
    assert (str(d.goal), str(d.avoid), d.n) == ("At(Green_Goal)", "At(Lava)", 4)
    assert len(d.atoms()) == 18  # untyped: every predicate takes every entity
    assert d.oracle_path == specs_dir() / "doorkey" / "oracle.ltlf"
    assert d.synonyms == {} and d.types == {}


def test_distractors_add_kitchen_items():
    d = load_domain("doorkey_distractors")
    assert {"Apple", "Plate", "Fruit"} <= set(d.entities)
    assert parse_file(d.oracle_path) == parse_file(load_domain("doorkey").oracle_path)


def test_synonyms_show_and_read_back():
    d = load_domain("doorkey_synonyms")
    assert d.synonyms == {"Code": "Key", "Gate": "Door"}
    assert [d.shown(e) for e in d.entities] == [
        "Code_1", "Code_2", "Gate", "OutsideRoom", "Green_Goal", "Lava"]
    assert d.canonical("Code_2") == "Key_2" and d.canonical("Gate") == "Door"
    assert d.canonical("Green_Goal") == "Green_Goal"
    assert d.show(parse_file(d.oracle_path)).count("Code_") == 2
    # the canonical vocabulary is unchanged, so the environment's atoms still apply
    assert d.atom_names() == load_domain("doorkey").atom_names()


def test_search_rescue_types_give_exactly_the_environment_atoms():
    d = load_domain("search_rescue")
    assert d.atom_names() == ENV_ATOMS["search_rescue"]
    assert d.n == 7
    assert str(d.goal) == "Extinguished(Fire) & Rescued(Survivor_1) & Rescued(Survivor_2)"
    assert d.takes("Rescued") == ("Survivor_1", "Survivor_2")
    assert d.type_entries["Holding"] == ("tool",)


def _trace(*letters):
    return [set(letter) for letter in letters]


DOORKEY_TRACES = [
    (_trace({"At(OutsideRoom)"}, {"Holding(Key_1)"}, {"Unlocked(Door)"}, {"At(Green_Goal)"}),
     True),
    (_trace({"At(OutsideRoom)"}, {"Holding(Key_2)", "At(Door)"}, {"Unlocked(Door)"},
            {"At(Green_Goal)"}), True),
    (_trace({"At(OutsideRoom)"}, {"Holding(Key_1)"}, {"At(Lava)"}, {"Unlocked(Door)"},
            {"At(Green_Goal)"}), False),
    (_trace({"At(OutsideRoom)"}, {"Holding(Key_1)"}, {"At(Green_Goal)"}), False),
    (_trace({"At(OutsideRoom)"}, {"Unlocked(Door)"}, {"Holding(Key_2)"}, {"At(Green_Goal)"}),
     False),
]


@pytest.mark.parametrize("name", ["doorkey", "doorkey_distractors", "doorkey_synonyms"])
@pytest.mark.parametrize("trace,expected", DOORKEY_TRACES,
                         ids=["key1", "key2-at-door", "lava", "no-door", "door-before-key"])
def test_doorkey_oracle_on_hand_traces(name, trace, expected):
    assert holds(parse_file(load_domain(name).oracle_path), trace) is expected


_SR_PREFIX = [{"At(OutsideRoom)"}, {"Holding(Key)"}, {"Unlocked(Door)"}, {"Holding(Extinguisher)"},
              {"Extinguished(Fire)"}]
SR_TRACES = [
    (_SR_PREFIX + [{"Rescued(Survivor_1)"}, {"Rescued(Survivor_2)"}], True),
    (_SR_PREFIX + [{"Rescued(Survivor_2)"}, {"Rescued(Survivor_1)"}], True),
    (_SR_PREFIX + [{"Rescued(Survivor_1)", "Rescued(Survivor_2)"}], True),
    (_SR_PREFIX + [{"Rescued(Survivor_1)"}], False),
    (_SR_PREFIX[:4] + [{"Rescued(Survivor_1)"}, {"Extinguished(Fire)"}, {"Rescued(Survivor_2)"}],
     False),
    (_SR_PREFIX[:3] + [{"Extinguished(Fire)"}, {"Rescued(Survivor_1)"}, {"Rescued(Survivor_2)"}],
     False),
    (_SR_PREFIX[:2] + [{"At(Fire)"}] + _SR_PREFIX[2:]
     + [{"Rescued(Survivor_1)"}, {"Rescued(Survivor_2)"}], False),
    ([{"At(OutsideRoom)"}, {"Holding(Extinguisher)"}, {"Holding(Key)"}, {"Unlocked(Door)"},
      {"Extinguished(Fire)"}, {"Rescued(Survivor_1)"}, {"Rescued(Survivor_2)"}], False),
]


@pytest.mark.parametrize("trace,expected", SR_TRACES, ids=[
    "s1-then-s2", "s2-then-s1", "both-at-once", "one-survivor", "rescue-before-fire-out",
    "no-extinguisher", "stepped-into-fire", "extinguisher-before-key"])
def test_search_rescue_oracle_on_hand_traces(trace, expected):
    assert holds(parse_file(load_domain("search_rescue").oracle_path), trace) is expected


def test_load_by_path_file_or_folder(tmp_path):
    folder = specs_dir() / "doorkey"
    assert load_domain(folder) == load_domain("doorkey")
    assert load_domain(folder / "domain.toml") == load_domain("doorkey")
    assert load_domain(load_domain("doorkey")).name == "doorkey"
    with pytest.raises(InputError, match="no domain.toml"):
        load_domain(tmp_path)
    with pytest.raises(InputError, match="no such domain file"):
        load_domain(str(tmp_path / "nothere" / "domain.toml"))


def test_unknown_domain_name_suggests():
    with pytest.raises(UnknownNameError, match="unknown domain 'doorky'; did you mean 'doorkey'"):
        load_domain("doorky")


GOOD = """\
sentence = "Get the key."
entities = ["Key", "Room"]
predicates = ["Holding", "At"]
start = "At(Room)"
goal = "Holding(Key)"
n = 2
"""


def _write(tmp_path, text, name="dom"):
    folder = tmp_path / name
    folder.mkdir(exist_ok=True)
    path = folder / "domain.toml"
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def test_minimal_domain_defaults(tmp_path):
    d = load_domain(_write(tmp_path, GOOD))
    assert isinstance(d, Domain)
    assert d.name == "dom" and str(d.avoid) == "false" and d.oracle_path is None
    assert [a.name for a in d.atoms()] == [
        "Holding(Key)", "Holding(Room)", "At(Key)", "At(Room)"]


BAD = [
    (GOOD + 'sentense = "x"\n', UnknownNameError,
     r"domain.toml:7: unknown key 'sentense'; did you mean 'sentence'\?"),
    (GOOD.replace('n = 2\n', ''), InputError, "missing key 'n'"),
    (GOOD.replace('"At(Room)"', '"At(Rom)"'), UnknownNameError,
     r"domain.toml:4: key 'start': unknown atom 'At\(Rom\)'; did you mean 'At\(Room\)'\?"),
    (GOOD.replace('"At(Room)"', '"At(Room) | Holding(Key)"'), InputError,
     "key 'start': must be a conjunction of atoms"),
    (GOOD.replace('"At(Room)"', '"F At(Room)"'), InputError, "must be propositional"),
    (GOOD.replace('"At(Room)"', '"At(Room) &"'), InputError,
     r"key 'start'.*unexpected end of input"),
    (GOOD.replace("n = 2", "n = 0"), InputError,
     r"domain.toml:6: key 'n': must be an integer in \[1, 1000\], got 0"),
    (GOOD.replace("n = 2", 'n = "2"'), InputError, "key 'n': must be an integer in"),
    (GOOD.replace("n = 2", "n = 99999999999999999999999"), InputError,
     "key 'n': must be an integer in .*, got an integer of 23 digits"),
    (GOOD.replace('"Key", "Room"', '"Key", "F"'), InputError, "'F' is a reserved word"),
    (GOOD.replace('"Key", "Room"', '"Key", "Key"'), InputError, "'Key' is listed twice"),
    (GOOD.replace('"Key", "Room"', '"Key", "my room"'), InputError, "is not a name"),
    (GOOD.replace('"Holding", "At"', '"Holding", "Key"'), InputError,
     "'Key' is both an entity and a predicate"),
    (GOOD + '[types]\nHold = ["Key"]\n', UnknownNameError,
     r"key 'types.Hold': unknown predicate 'Hold'; did you mean 'Holding'\?"),
    (GOOD + '[types]\nHolding = ["Kye"]\n', UnknownNameError,
     r"unknown entity or entity type 'Kye'; did you mean 'Key'\?"),
    (GOOD + '[entity_types]\nthing = ["Keys"]\n', UnknownNameError,
     r"unknown entity 'Keys'; did you mean 'Key'\?"),
    (GOOD + '[synonyms]\nCode = "Kye"\n', UnknownNameError,
     r"key 'synonyms.Code': unknown word of an entity or predicate name 'Kye'"),
    (GOOD + '[synonyms]\nRoom = "Key"\n', InputError, "already a word of a canonical name"),
    (GOOD + 'types = 3\n', InputError, r"key 'types': must be a table"),
    (GOOD + 'n = 3\n', InputError, "invalid TOML"),
    (GOOD.replace('goal = "Holding(Key)"', 'goal = "Holding(Key)"\navoid = "At(Lava)"'),
     UnknownNameError, r"key 'avoid': unknown atom 'At\(Lava\)'"),
    (GOOD.replace('goal = "Holding(Key)"', 'goal = "At(Room)"'), InputError,
     r"domain.toml:5: key 'goal': is the start At\(Room\): no path leads anywhere"),
    (GOOD.replace('goal = "Holding(Key)"', 'goal = "Holding(Key)"\navoid = "Holding(Key)"'),
     InputError, r"key 'avoid': is the goal Holding\(Key\): every path would have to avoid"),
    (GOOD.replace('goal = "Holding(Key)"', 'goal = "Holding(Key)"\navoid = "At(Room)"'),
     InputError, r"key 'avoid': is the start At\(Room\)"),
]


@pytest.mark.parametrize("text,error,message", BAD, ids=[
    "unknown-key", "missing-key", "unknown-atom", "start-not-conjunction", "temporal-start",
    "syntax", "n-zero", "n-string", "n-huge", "reserved", "twice", "not-a-name",
    "entity-and-predicate",
    "types-unknown-predicate", "types-unknown-entity", "entity-types-unknown",
    "synonym-unknown-word", "synonym-clash", "types-not-table", "toml-syntax",
    "avoid-unknown-atom", "goal-is-start", "avoid-is-goal", "avoid-is-start"])
def test_bad_domain_files_say_where(tmp_path, text, error, message):
    path = _write(tmp_path, text)
    with pytest.raises(error, match=message) as info:
        load_domain(path)
    assert str(path) in str(info.value)


def test_types_with_entity_types_and_names(tmp_path):
    text = GOOD.replace('"Key", "Room"', '"Key", "Room", "Box"') + (
        '[entity_types]\nitem = ["Key", "Box"]\n[types]\nHolding = ["item"]\nAt = ["Room"]\n')
    d = load_domain(_write(tmp_path, text))
    assert [a.name for a in d.atoms()] == ["Holding(Key)", "Holding(Box)", "At(Room)"]
    assert d.type_entries == {"Holding": ("item",), "At": ("Room",)}


def test_name_key_overrides_folder(tmp_path):
    d = load_domain(_write(tmp_path, 'name = "other"\n' + GOOD))
    assert d.name == "other"
