"""The packaged household vocabulary as data: size, one meaning per key, places that resolve."""

from __future__ import annotations

import json
from importlib import resources

import pytest

from openfmnav.envs.sim.catalog import CATEGORIES
from openfmnav.language.vocabulary import load_vocabulary, normalize

KINDS = {
    "small",
    "appliance",
    "container",
    "furniture",
    "fixture",
    "structure",
    "textile",
    "device",
    "decor",
    "plant",
}
# The simulator's room kinds, then the extra rooms the data may name (docs/vocabulary.md);
# "study" and "entrance" are kept only by the first 75 entries, whose rooms stay unchanged.
ROOMS = {
    "living room",
    "kitchen",
    "dining room",
    "bedroom",
    "bathroom",
    "office",
    "hallway",
    "laundry room",
    "gym",
    "garage",
    "closet",
    "entryway",
    "balcony",
    "nursery",
    "playroom",
}
LEGACY_ROOMS = {"study", "entrance"}
# Rooms and uses of the first entries, as they were before the vocabulary grew: the embedding
# reasoner's measured behaviour depends on them.
PINNED = {
    "chair": (
        ("dining room", "office", "living room"),
        "sit down, rest your legs, sit at a table or desk",
    ),
    "sink": (
        ("bathroom", "kitchen"),
        "wash your hands, wash your face, wash the dishes, get water from the tap, "
        "brush your teeth",
    ),
    "refrigerator": (
        ("kitchen",),
        "get a cold drink, keep food cold, store milk and vegetables, find something to eat",
    ),
    "bookshelf": (("living room", "office", "study"), "find a book to read, store books"),
    "shoe rack": (("hallway", "entrance"), "put on shoes, take off shoes before going out"),
    "globe": (("office", "study"), "look at a map of the world, find a country"),
}


@pytest.fixture(scope="module")
def raw() -> dict:
    text = (
        resources.files("openfmnav.language")
        .joinpath("data", "vocabulary.json")
        .read_text(encoding="utf-8")
    )
    return json.loads(text)


@pytest.fixture(scope="module")
def vocab():
    return load_vocabulary()


def test_size_unique_names_and_provenance(raw, vocab):
    assert len(vocab.entries) >= 500
    names = [e.name for e in vocab.entries]
    assert len(names) == len(set(names))
    assert all(n == normalize(n) for n in names), "names are stored normalized"
    about = raw["about"]
    assert "hand-written" in about and "2026-12-16" in about and "not copied" in about


def test_no_key_is_shared_by_two_entries(vocab):
    owner: dict[str, str] = {}
    clashes = []
    for e in vocab.entries:
        for key in {normalize(k) for k in (e.name, *e.synonyms, *e.plurals)}:
            if owner.setdefault(key, e.name) != e.name:
                clashes.append((key, owner[key], e.name))
    assert not clashes


def test_every_plural_and_synonym_canonicalises_to_its_entry(vocab):
    wrong = [
        (key, e.name, vocab.canonical(key))
        for e in vocab.entries
        for key in (*e.plurals, *e.synonyms)
        if vocab.canonical(key) != e.name
    ]
    assert not wrong
    assert vocab.canonical("knives") == "knife"
    assert vocab.canonical("Cutting Boards") == "cutting board"
    assert vocab.canonical("chopping board") == "cutting board"


def test_kinds_rooms_and_uses(vocab):
    for e in vocab.entries:
        assert e.kind in KINDS, (e.name, e.kind)
        assert e.rooms and set(e.rooms) <= ROOMS | LEGACY_ROOMS, (e.name, e.rooms)
        assert len(e.rooms) == len(set(e.rooms)), e.name
        phrases = [p.strip() for p in e.uses.split(",")]
        assert phrases and all(phrases), e.name
    # Everyday things are described by several phrasings, not one word.
    new = [e for e in vocab.entries if e.name not in PINNED and len(e.uses.split(",")) < 2]
    assert len(new) < len(vocab.entries) // 10


def test_kept_in_names_resolve_and_reach_the_simulator(vocab):
    by_name = {e.name: e for e in vocab.entries}
    for e in vocab.entries:
        for place in e.kept_in:
            assert place in by_name, (e.name, place)
            assert place != e.name
        assert len(e.kept_in) == len(set(e.kept_in)), e.name
    # A small thing the simulator cannot show must say where to go for it: a simulator
    # category, or only built-in places (a curtain hangs on a window).
    sim = set(CATEGORIES)
    for e in vocab.entries:
        if e.kind not in {"small", "device", "textile", "container"} or e.name in sim:
            continue
        assert e.kept_in, e.name
        built_in = all(by_name[p].kind in {"structure", "fixture"} for p in e.kept_in)
        assert sim & set(e.kept_in) or built_in, (e.name, e.kept_in)
    assert by_name["knife"].kept_in[0] == "kitchen drawer"
    assert "counter" in by_name["knife"].kept_in


def test_every_simulator_category_is_an_entry_under_its_own_name(vocab):
    for cat in CATEGORIES:
        entry = vocab.get(cat)
        assert entry is not None and entry.name == cat, cat
        assert vocab.canonical(cat) == cat


def test_first_entries_keep_their_rooms_uses_and_synonyms(vocab):
    for name, (rooms, uses) in PINNED.items():
        e = vocab.get(name)
        # Rooms unchanged; use phrases may only be appended (issue 9): the original phrases
        # are kept, in order, as a prefix.
        assert e is not None and e.rooms == rooms, name
        assert e.uses == uses or e.uses.startswith(uses + ", "), name
    # Old synonyms still mean what they meant.
    for key, name in {
        "sofa": "couch",
        "television": "tv",
        "fridge": "refrigerator",
        "table": "dining table",
        "cupboard": "cabinet",
        "iron": "ironing board",
        "bin": "trashcan",
    }.items():
        assert vocab.canonical(key) == name, key


def test_new_keys_do_not_hijack_everyday_phrases(vocab):
    # Bare verbs and generic words are no keys: these sentences name no object.
    for text in [
        "I need to wash my hands",
        "I want to watch a movie",
        "My clothes are dirty",
        "I am thirsty and want a cold drink",
        "I saw something in the kitchen",
        "tie it with a ring",
        "I need something to cut food into smaller pieces",
    ]:
        assert vocab.mentions(text) == [], text
    got = [n for _s, _e, n in vocab.mentions("grab the cutting board and a knife")]
    assert got == ["cutting board", "knife"]


def test_a_possessive_names_the_key_of_several_words(vocab):
    # "the dog's lead" is the dog lead, not a lead; the span covers the possessive.
    text = "the dog's lead, where is it"
    ((start, end, name),) = vocab.mentions(text)
    assert name == "dog leash" and text[start:end] == "dog's lead"
    assert [n for _s, _e, n in vocab.mentions("fill the baby's bottle")] == ["baby bottle"]
    # A key that holds its own possessive still matches as written.
    assert [n for _s, _e, n in vocab.mentions("pass the chef's knife")] == ["knife"]
    # Sheets of paper are paper, not bed sheets.
    assert [n for _s, _e, n in vocab.mentions("a few sheets of paper")] == ["printer paper"]
    # A possessor that makes no key with the thing leaves the thing alone.
    assert [n for _s, _e, n in vocab.mentions("grandma's scissors")] == ["scissors"]


def test_everyday_entries_have_several_use_phrasings(raw, vocab):
    # The proposer matches an instruction against each use phrase, so an everyday object needs
    # 6-15 phrasings of the needs it serves. Exempt (docs/vocabulary.md): the first 75 entries,
    # whose uses are pinned because measured behaviour depends on them; they are the first 75
    # objects of the file.
    first = {o["name"] for o in raw["objects"][:75]}
    assert set(PINNED) <= first and "knife" not in first
    short = []
    for e in vocab.entries:
        if e.name in first:
            continue
        phrases = [p.strip() for p in e.uses.split(",")]
        if not 6 <= len(phrases) <= 15:
            short.append((e.name, len(phrases)))
        assert len({p.lower() for p in phrases}) == len(phrases), e.name
        assert all(" " in p for p in phrases), (e.name, "no bare one-word use phrases")
    assert not short


def test_mappable_objects_have_many_use_phrasings(raw, vocab):
    # What the agent can stop at (simulator categories) and what stays put in a house
    # (furniture, fixtures, appliances, structures) is described by many phrasings of the
    # needs it serves, uses and needs together (docs/vocabulary.md): at least 15 and 8.
    sim = set(CATEGORIES)
    few = []
    for e in vocab.entries:
        n = len(e.phrases)
        if (e.name in sim and n < 15) or (
            e.kind in {"furniture", "fixture", "appliance", "structure"} and n < 8
        ):
            few.append((e.name, n))
    assert not few
    # Needs are phrases like uses: several words, none repeated, none already a use.
    for o in raw["objects"]:
        if "needs" not in o:
            continue
        needs = [p.strip() for p in o["needs"].split(",")]
        uses = {p.strip().lower() for p in o["uses"].split(",")}
        assert all(" " in p for p in needs), o["name"]
        assert len({p.lower() for p in needs}) == len(needs), o["name"]
        assert not uses & {p.lower() for p in needs}, o["name"]
    board = vocab.get("ironing board")
    assert board.phrases[:2] == ("iron a shirt", "remove wrinkles from clothes")
    assert "my shirt is all creased" in board.phrases
    assert "creased" not in board.sentence


def test_every_entry_has_needs_or_also_needs(raw):
    # Since 2026-12-21 every entry without needs has ten also_needs (docs/vocabulary.md):
    # phrases of several words, none repeated, none already a use or a need.
    for o in raw["objects"]:
        also = [p.strip() for p in o.get("also_needs", "").split(",") if p.strip()]
        assert "needs" in o or len(also) >= 8, o["name"]
        taken = {p.strip().lower() for p in f"{o['uses']},{o.get('needs', '')}".split(",")}
        assert all(len(p.split()) >= 3 for p in also), o["name"]
        assert len({p.lower() for p in also}) == len(also), o["name"]
        assert not taken & {p.lower() for p in also}, o["name"]


def test_qualities_are_defined_and_given_to_known_entries(raw, vocab):
    table = raw["qualities"]
    assert set(vocab.qualities) == set(table) and "soft" in table
    for name, spec in table.items():
        assert spec["cues"] and spec["about"], name
        # A cue word is never an exception word, and both are single normalized words.
        assert not set(spec["cues"]) & set(spec.get("not_before", ()))
        assert all(w == normalize(w) and " " not in w for w in spec["cues"])
    given = {q for e in vocab.entries for q in e.qualities}
    assert given <= set(table)
    soft = {e.name for e in vocab.entries if "soft" in e.qualities}
    # Upholstered seats and beds, rugs and bedding; not hard furniture.
    assert {"couch", "armchair", "bed", "rug", "pillow", "blanket"} <= soft
    assert not {"chair", "bench", "stool", "dining table", "cabinet", "toilet"} & soft


def test_handheld_devices_are_kept_somewhere_and_stationary_ones_are_not_handheld(raw, vocab):
    hand = {e.name for e in vocab.entries if e.handheld}
    assert {"remote control", "cell phone", "charger", "headphones", "flashlight"} <= hand
    for e in vocab.entries:
        if e.handheld:
            # Only devices carry the flag, and a handheld one is looked for where it is kept.
            assert e.kind == "device" and e.kept_in and e.looked_for_in_places, e.name
    # Devices that stand where they are used are seen by themselves (the simulator's among them).
    assert not {"tv", "computer", "printer", "clock", "router", "soundbar"} & hand
    assert not vocab.get("tv").looked_for_in_places
    assert vocab.get("towel").looked_for_in_places  # a handled kind, no flag needed
    flagged = [o["name"] for o in raw["objects"] if "handheld" in o]
    assert all(o["handheld"] is True for o in raw["objects"] if "handheld" in o), flagged


def test_dirty_state_and_washed_in_places(raw, vocab):
    spec = raw["states"]["dirty"]
    assert spec["about"] and set(vocab.dirty_cues) == set(spec["cues"])
    assert {"dirty", "filthy", "muddy", "smelly"} <= set(vocab.dirty_cues)
    assert all(w == normalize(w) and " " not in w for w in (*spec["cues"], *spec["verbs_after"]))
    washers = {p for e in vocab.entries for p in e.washed_in}
    # Every place a dirty thing is taken to is an entry the simulator can show.
    assert washers == {"laundry basket", "washing machine", "dishwasher", "sink"}
    assert vocab.get("sock").washed_in[0] == "laundry basket"
    assert vocab.get("mug").washed_in[0] == "dishwasher"
    assert not vocab.get("couch").washed_in and not vocab.get("suit").washed_in  # dry-cleaned
