"""Generate the fixed benchmark split ``sim-val`` (and others like it) from house seeds.

Run ``python -m openfmnav.envs.sim.make_split --version 3 --out
src/openfmnav/envs/sim/data/sim-val-v3.json`` (or ``--version 1 ... sim-val-v1.json``, ``2``)
to regenerate a shipped file; the same code and seeds give a byte-identical file.

Per house, episodes mix three kinds (see :mod:`openfmnav.envs.sim.episodes`):

* ObjectNav episodes over the HM3D six categories (chair, couch, plant, bed, toilet, tv);
* demand-style instructions ("I need to wash my hands.") whose targets are all instances of the
  categories that satisfy the need;
* attribute-style instructions ("Find the blue bed.") naming a colour that singles out some
  instances of a category while others of a different colour exist (distractors);
* v3 only: demand and attribute instructions in user phrasings from ``phrasings_v3.json``, and
  "where is it" questions ("where can I find a fork?") whose targets are the furniture the
  thing is kept in or on.

Starts are drawn like HM3D's: on the reachable floor, at least 1 m (geodesic) from the nearest
view point of any target, preferring 4–18 m, a room that contains no target (so the goal is
usually not in sight at the start) and open floor (0.5 m from any obstacle).
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from openfmnav.envs.sim.catalog import HM3D_CATEGORIES, check_category
from openfmnav.envs.sim.episodes import Episode, episodes_json
from openfmnav.envs.sim.house import House, generate_house, size_entropy
from openfmnav.envs.sim.navigation import NavGrid, build_nav_grid

#: Demand-style instructions and the categories that satisfy each.
DEMANDS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("I need to wash my hands.", ("sink",)),
    ("I want to take a bath.", ("bathtub",)),
    ("I want to take a shower.", ("shower",)),
    ("I need to dry my hands.", ("towel",)),
    ("I need to use the toilet.", ("toilet",)),
    ("I want to watch the news.", ("tv",)),
    ("I am tired and want to lie down and sleep.", ("bed",)),
    ("I need to keep my milk cold.", ("refrigerator",)),
    ("I want to cook some pasta.", ("stove",)),
    ("I want to warm up my leftovers quickly.", ("microwave",)),
    ("I need to wash my dirty clothes.", ("washing machine",)),
    ("My wet clothes need drying.", ("dryer",)),
    ("I would like to play some music.", ("piano", "guitar")),
    ("I want to go for a run indoors.", ("treadmill",)),
    ("I want to do some exercise.", ("treadmill", "exercise bike")),
    ("I want to look at the fish.", ("aquarium",)),
    ("I want to warm myself by a fire.", ("fireplace",)),
    ("I want to read a book.", ("bookshelf",)),
    ("I need to throw this wrapper away.", ("trashcan",)),
    ("I want to check how my hair looks.", ("mirror",)),
    ("I need to check my email.", ("computer",)),
    ("I want to sit down and have dinner.", ("dining table",)),
    ("I need to iron my shirt.", ("ironing board",)),
    ("Where can I hang my coat?", ("coat rack",)),
    ("I want to know what time it is.", ("clock",)),
    ("I need to water the plants.", ("plant",)),
    ("I need to load the dirty dishes.", ("dishwasher",)),
    ("I want to make some toast.", ("toaster",)),
    ("I need to print a document.", ("printer",)),
    ("I want to go upstairs.", ("stairs",)),
    ("I want to sit on the sofa and relax.", ("couch",)),
    ("The baby needs to take a nap.", ("crib",)),
    ("I need to put my shoes away.", ("shoe rack",)),
    ("I want to hang up my clothes.", ("wardrobe",)),
)

#: Categories attribute episodes may use (several instances of varied colour are common).
ATTRIBUTE_CATEGORIES: tuple[str, ...] = (
    "bed",
    "chair",
    "couch",
    "armchair",
    "tv",
    "toilet",
    "sink",
    "bathtub",
    "towel",
    "lamp",
    "trashcan",
    "rug",
    "wardrobe",
    "dresser",
    "nightstand",
    "bookshelf",
    "desk",
    "cabinet",
    "laundry basket",
    "refrigerator",
    "painting",
    "mirror",
)

#: Starts prefer points at least this far from any obstacle (metres).
OPEN_START_CLEARANCE_M = 0.5

DEFAULT_SEEDS: tuple[int, ...] = tuple(range(100, 124))  # 24 houses
EPISODES_PER_HOUSE = 5


def _valid_targets(house: House, nav: NavGrid, categories: Sequence[str]) -> list[int]:
    return [
        o.instance_id
        for o in house.objects
        if o.category in categories and nav.has_view_points(o.instance_id)
    ]


def _sample_start(
    rng: np.random.Generator,
    house: House,
    nav: NavGrid,
    targets: Sequence[int],
    max_start_m: float = 18.0,
) -> tuple[float, float, float, float] | None:
    """(x, y, yaw, geodesic) of a start for ``targets``, or None if none fits."""
    field = nav.target_field(targets)
    rr, cc = np.nonzero(nav.reachable)
    d = field[rr, cc]
    target_rooms = {house.object(t).room_id for t in targets}
    xs, ys = nav.grid.cell_to_world(rr, cc)
    room_ok = np.array(
        [
            (r := house.room_at(float(x), float(y))) is not None and r.room_id not in target_rooms
            for x, y in zip(xs[::7], ys[::7], strict=True)
        ]
    )
    # Subsample every 7th cell (5 cm cells are much denser than needed) for speed.
    rr, cc, d, xs, ys = rr[::7], cc[::7], d[::7], xs[::7], ys[::7]
    finite = np.isfinite(d)
    # (cells, minimum clearance): open floor first, so that the agent can turn and move at the
    # start as in Habitat's episodes, then tighter spots only if nothing else fits.
    tiers = [
        (finite & (d >= 4.0) & (d <= max_start_m) & room_ok, OPEN_START_CLEARANCE_M),
        (finite & (d >= 3.0) & room_ok, OPEN_START_CLEARANCE_M),
        (finite & (d >= 2.0) & room_ok, OPEN_START_CLEARANCE_M),
        (finite & (d >= 1.5), OPEN_START_CLEARANCE_M),
        (finite & (d >= 1.0), 0.0),
    ]
    for mask, min_clear in tiers:
        idx = np.nonzero(mask)[0]
        rng.shuffle(idx)
        for i in idx[:60]:
            x, y = float(xs[i]), float(ys[i])
            x, y = round(x, 3), round(y, 3)
            if not nav.is_free(x, y) or nav.clearance(x, y) < min_clear:
                continue
            geo = nav.lookup(field, x, y)
            if not (math.isfinite(geo) and geo >= 1.0):
                continue
            yaw = round(float(rng.uniform(-math.pi, math.pi)), 6)
            return x, y, yaw, geo
    return None


def _episode(
    rng: np.random.Generator,
    house: House,
    nav: NavGrid,
    episode_id: str,
    kind: str,
    instruction: str,
    object_category: str | None,
    targets: Sequence[int],
    cats: tuple[str, ...],
    max_start_m: float,
) -> Episode | None:
    """One episode with a sampled start for ``targets``, or None if no start fits."""
    start = _sample_start(rng, house, nav, targets, max_start_m)
    if start is None:
        return None
    x, y, yaw, geo = start
    vps = np.concatenate([nav.view_points(t) for t in targets])
    vx, vy = nav.grid.cell_to_world(vps[:, 0], vps[:, 1])
    euclid = float(np.hypot(vx - x, vy - y).min())
    return Episode(
        episode_id=episode_id,
        scene_id=house.scene_id,
        house_seed=house.seed,
        start_position=(x, y, 0.0),
        start_yaw_rad=yaw,
        object_category=object_category,
        instruction=instruction,
        targets=tuple(sorted(targets)),
        target_categories=cats,
        kind=kind,
        info={"geodesic_distance": round(geo, 3), "euclidean_distance": round(euclid, 3)},
        house_size=house.size,
    )


#: Public names of the start picker and the episode builder, so that other generators
#: (:mod:`openfmnav.envs.sim.make_dev_episodes`) reuse them rather than copy them.
sample_start = _sample_start
episode_with_start = _episode


def house_episodes(
    seed: int,
    n: int,
    rng: np.random.Generator,
    prefix: str,
    start_index: int,
    house_size: str = "standard",
) -> list[Episode]:
    """Up to ``n`` episodes in the house of ``seed``: about 3 ObjectNav, 1 demand, 1 attribute."""
    house = generate_house(seed, house_size)
    max_start_m = 18.0 if house_size == "standard" else 25.0
    nav = build_nav_grid(house)
    out: list[Episode] = []

    def add(
        kind: str,
        instruction: str,
        object_category: str | None,
        targets: list[int],
        cats: tuple[str, ...],
    ) -> bool:
        ep = _episode(
            rng,
            house,
            nav,
            f"{prefix}-{start_index + len(out):04d}",
            kind,
            instruction,
            object_category,
            targets,
            cats,
            max_start_m,
        )
        if ep is not None:
            out.append(ep)
        return ep is not None

    # ObjectNav over the HM3D six present in this house.
    present = [c for c in HM3D_CATEGORIES if _valid_targets(house, nav, [c])]
    order = [present[int(i)] for i in rng.permutation(len(present))]
    n_obj = min(len(order), max(1, n - 2))
    for cat in order[:n_obj]:
        add("objectnav", f"Find a {cat}.", cat, _valid_targets(house, nav, [cat]), (cat,))

    # Demand-style.
    demands = [(text, cats) for text, cats in DEMANDS if _valid_targets(house, nav, cats)]
    # Prefer needs served by few rooms' worth of objects (not "the plants" everywhere).
    if demands:
        text, cats = demands[int(rng.integers(len(demands)))]
        present_cats = tuple(c for c in cats if _valid_targets(house, nav, [c]))
        add("demand", text, None, _valid_targets(house, nav, cats), present_cats)

    # Attribute-style: a colour singling out some instances of a category with distractors.
    options = []
    for cat in ATTRIBUTE_CATEGORIES:
        objs = [
            o for o in house.objects if o.category == cat and nav.has_view_points(o.instance_id)
        ]
        colors = sorted({o.color for o in objs})
        if len(colors) >= 2:
            for col in colors:
                options.append((cat, col, [o.instance_id for o in objs if o.color == col]))
    if options:
        cat, col, targets = options[int(rng.integers(len(options)))]
        add("attribute", f"Find the {col} {cat}.", None, targets, (cat,))

    # Top up with more demands if the house lacked some kind.
    tries = 0
    while len(out) < n and demands and tries < 10:
        tries += 1
        text, cats = demands[int(rng.integers(len(demands)))]
        if any(e.instruction == text for e in out):
            continue
        present_cats = tuple(c for c in cats if _valid_targets(house, nav, [c]))
        add("demand", text, None, _valid_targets(house, nav, cats), present_cats)
    return out[:n]


def make_split(
    seeds: Sequence[int] = DEFAULT_SEEDS,
    *,
    per_house: int = EPISODES_PER_HOUSE,
    prefix: str = "sim-val",
    split_seed: int = 2024,
    house_size: str = "standard",
) -> list[Episode]:
    """Episodes over the houses of ``seeds`` (deterministic in all arguments)."""
    entropy = [split_seed, len(seeds), per_house, *size_entropy(house_size)]
    rng = np.random.default_rng(np.random.SeedSequence(entropy))
    episodes: list[Episode] = []
    for s in seeds:
        episodes += house_episodes(int(s), per_house, rng, prefix, len(episodes), house_size)
    return episodes


# ----------------------------------------------------------------------------------------------
# sim-val v3: user phrasings from the devset engineer's own tables (``phrasings_v3.json``)

#: Where v3's phrasing tables live (written independently of :data:`DEMANDS` and the v1/v2
#: attribute template, before either was read).
PHRASINGS_V3_PATH: Path = Path(__file__).parent / "phrasings_v3.json"

#: v3 episodes per house by kind: 2 ObjectNav, 1 attribute, 1 demand, and a fifth that is a
#: "where is it" episode in every other house (odd house index) and a second demand otherwise:
#: 48 / 24 / 36 / 12 over 24 houses.
V3_OBJECTNAV_PER_HOUSE = 2


def load_phrasings_v3(path: str | Path | None = None) -> dict[str, Any]:
    """The v3 phrasing tables, checked against the catalog.

    Returns
    -------
    dict
        ``demand``: ``[{"need", "targets", "phrasings", "rooms"?}]``; ``where``: ``[{"thing",
        "kept_in", "phrasings", "rooms"?}]``; ``names``: category -> what users call it;
        ``attribute``: ``{"prenominal": [...], "postnominal": [...]}`` templates with
        ``{color}`` and ``{name}``.

    Raises
    ------
    ValueError
        If a table names a category the catalog lacks or a template lacks a placeholder.
    """
    data = json.loads(Path(path or PHRASINGS_V3_PATH).read_text(encoding="utf-8"))
    for entry in data["demand"]:
        for c in entry["targets"]:
            check_category(c)
    for entry in data["where"]:
        for c in entry["kept_in"]:
            check_category(c)
    for c in data["names"]:
        check_category(c)
    for form in ("prenominal", "postnominal"):
        for t in data["attribute"][form]:
            if "{color}" not in t or "{name}" not in t:
                raise ValueError(f"attribute template {t!r} needs {{color}} and {{name}}")
    return data


def _pick(rng: np.random.Generator, options: Sequence[Any]) -> Any:
    return options[int(rng.integers(len(options)))]


def house_episodes_v3(
    seed: int,
    house_index: int,
    rng: np.random.Generator,
    prefix: str,
    start_index: int,
    phrasings: dict[str, Any],
    house_size: str = "large",
    said: set[str] | None = None,
) -> list[Episode]:
    """The five v3 episodes of one house (see :data:`V3_OBJECTNAV_PER_HOUSE`).

    Demand targets are every reachable instance of the need's categories (in the listed room
    kinds, where the table gives some); a "where is it" episode asks for a small thing the
    simulator does not model (a fork) and its targets are the furniture it is kept in or on
    that the house has; attribute episodes name a colour that singles out some instances of a
    category while others of another colour exist, in a pre-nominal form in even houses and a
    post-nominal one in odd houses. ``said`` (shared over the split, updated) holds the
    phrasings used so far: a need's unused phrasings are preferred, so repeats are rare.
    """
    house = generate_house(seed, house_size)
    max_start_m = 18.0 if house_size == "standard" else 25.0
    nav = build_nav_grid(house)
    room_kind = {r.room_id: r.kind for r in house.rooms}
    out: list[Episode] = []

    def targets_of(cats: Sequence[str], rooms: Sequence[str] | None) -> list[int]:
        return [
            o.instance_id
            for o in house.objects
            if o.category in cats
            and nav.has_view_points(o.instance_id)
            and (not rooms or room_kind.get(o.room_id) in rooms)
        ]

    def add(kind: str, text: str, category: str | None, targets: list[int]) -> bool:
        cats = tuple(sorted({house.object(t).category for t in targets}))
        ep = _episode(
            rng,
            house,
            nav,
            f"{prefix}-{start_index + len(out):04d}",
            kind,
            text,
            category,
            targets,
            cats,
            max_start_m,
        )
        if ep is not None:
            out.append(ep)
        return ep is not None

    present = [c for c in HM3D_CATEGORIES if _valid_targets(house, nav, [c])]
    order = [present[int(i)] for i in rng.permutation(len(present))]
    for cat in order[:V3_OBJECTNAV_PER_HOUSE]:
        add("objectnav", f"Find a {cat}.", cat, _valid_targets(house, nav, [cat]))

    # Attribute: a colour with distractors, named as a user would name the category.
    options = []
    for cat in ATTRIBUTE_CATEGORIES:
        if cat not in phrasings["names"]:
            continue
        objs = [
            o for o in house.objects if o.category == cat and nav.has_view_points(o.instance_id)
        ]
        colors = sorted({o.color for o in objs})
        if len(colors) >= 2:
            for col in colors:
                options.append((cat, col, [o.instance_id for o in objs if o.color == col]))
    if options:
        cat, col, targets = _pick(rng, options)
        form = "prenominal" if house_index % 2 == 0 else "postnominal"
        template = _pick(rng, phrasings["attribute"][form])
        name = _pick(rng, phrasings["names"][cat])
        add("attribute", template.format(color=col, name=name), None, targets)

    demands = [
        (e, t) for e in phrasings["demand"] if (t := targets_of(e["targets"], e.get("rooms")))
    ]
    wheres = [(e, t) for e in phrasings["where"] if (t := targets_of(e["kept_in"], e.get("rooms")))]
    used: set[str] = set()
    spoken = said if said is not None else set()

    def add_from(kind: str, pool: list[tuple[dict[str, Any], list[int]]]) -> bool:
        fresh = [(e, t) for e, t in pool if json.dumps(e, sort_keys=True) not in used]
        if not fresh:
            return False
        entry, targets = _pick(rng, fresh)
        used.add(json.dumps(entry, sort_keys=True))
        unsaid = [p for p in entry["phrasings"] if p not in spoken]
        text = _pick(rng, unsaid or entry["phrasings"])
        spoken.add(text)
        return add(kind, text, None, targets)

    add_from("demand", demands)
    if house_index % 2 == 1:
        add_from("where", wheres)
    # Top up with demands (the second demand of even houses, or whatever a house lacked).
    tries = 0
    while len(out) < EPISODES_PER_HOUSE and tries < 10:
        tries += 1
        add_from("demand", demands)
    return out[:EPISODES_PER_HOUSE]


def make_split_v3(
    seeds: Sequence[int],
    *,
    prefix: str = "sim-val-v3",
    split_seed: int = 2026,
    house_size: str = "large",
    phrasings: dict[str, Any] | None = None,
) -> list[Episode]:
    """sim-val v3 episodes over the houses of ``seeds`` (deterministic in all arguments)."""
    table = phrasings if phrasings is not None else load_phrasings_v3()
    entropy = [split_seed, len(seeds), EPISODES_PER_HOUSE, 3, *size_entropy(house_size)]
    rng = np.random.default_rng(np.random.SeedSequence(entropy))
    episodes: list[Episode] = []
    said: set[str] = set()
    for i, s in enumerate(seeds):
        episodes += house_episodes_v3(
            int(s), i, rng, prefix, len(episodes), table, house_size, said
        )
    return episodes


#: Versions of the shipped ``sim-val`` split: house seeds, house size and episode id prefix.
#: v1: 24 standard houses (4-9 rooms). v2: 24 large houses (10-14 rooms, about 200 m²), with
#: farther starts (up to 25 m geodesic) and more rooms for the search to choose among.
#: v3: 24 new large houses (seeds 400-423; v1 used 100-123, v2 200-223, benches 300-309) with
#: user phrasings of demands, attributes and "where is it" questions (:func:`make_split_v3`).
VERSIONS: dict[int, dict[str, Any]] = {
    1: {"seeds": DEFAULT_SEEDS, "house_size": "standard", "prefix": "sim-val"},
    2: {"seeds": tuple(range(200, 224)), "house_size": "large", "prefix": "sim-val-v2"},
    3: {
        "seeds": tuple(range(400, 424)),
        "house_size": "large",
        "prefix": "sim-val-v3",
        "generator": "v3",
    },
}
NEWEST_VERSION: int = max(VERSIONS)


def split_version(version: int) -> list[Episode]:
    """The episodes of ``sim-val`` version ``version`` (see :data:`VERSIONS`)."""
    if version not in VERSIONS:
        raise ValueError(f"unknown sim-val version {version!r} (known: {sorted(VERSIONS)})")
    v = VERSIONS[version]
    if v.get("generator") == "v3":
        return make_split_v3(v["seeds"], prefix=v["prefix"], house_size=v["house_size"])
    return make_split(v["seeds"], prefix=v["prefix"], house_size=v["house_size"])


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, help="output JSON path")
    p.add_argument("--name", default="sim-val")
    p.add_argument("--version", type=int, default=NEWEST_VERSION, choices=sorted(VERSIONS))
    args = p.parse_args(argv)
    eps = split_version(args.version)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(
        episodes_json(eps, name=args.name, version=args.version), encoding="utf-8"
    )
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
