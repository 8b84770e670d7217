"""Episodes from the blind-written dev7 instructions, in houses no split has used.

Run ``python -m openfmnav.envs.sim.make_dev_episodes --out src/openfmnav/eval/data/dev7`` to
regenerate ``episodes_tune.json`` and ``episodes_frozen.json`` there; the same code and seeds
give byte-identical files. It prints how many instructions of each kind were kept and why the
others were skipped.

Each kept instruction of ``eval/data/dev7/instructions.jsonl`` becomes one episode in one large
house of seeds 1000-1023. Targets come from the writer's fields only (never from the agent):

* the categories: the instruction's ``acceptable`` names that are simulator categories through
  the vocabulary's names and synonyms (``Vocabulary.canonical``: "settee" -> couch); a
  ``where`` question whose writer named no such furniture takes, in this order, the furniture
  that holds the container places the writer named ("kitchen drawer" -> counter, kitchen
  island, cabinet: the container's ``kept_in`` in the vocabulary) or the ``kept_in`` furniture
  of sim-val v3's "where" table for the thing; an anchor's category is never a target;
* ``color``: only instances of that colour, and the house has one of another colour (a
  distractor, as sim-val's attribute episodes);
* ``not_colors``: never those colours, and the house has an instance of an excluded colour;
* ``anchor``/``relation``: only instances related to an anchor instance (:func:`related`:
  within :data:`NEAR_M` footprint to footprint, or for "across from", "opposite" and "facing"
  in the anchor's room with the anchor ahead of the object's front), and the house has an
  instance of the category related to no anchor.

The house of an instruction is the first of the seeds, in an order fixed by a hash of the
instruction id and the seed, that holds it with a start; the start is drawn as sim-val's
(:func:`openfmnav.envs.sim.make_split.episode_with_start`) from a random stream seeded by the
split seed, the house seed and the id, so one episode can be regenerated on its own.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from openfmnav.envs.sim.catalog import SPECS
from openfmnav.envs.sim.episodes import Episode, episodes_json
from openfmnav.envs.sim.house import HOUSE_SIZES, House, SceneObject, generate_house
from openfmnav.envs.sim.make_split import episode_with_start, load_phrasings_v3
from openfmnav.envs.sim.navigation import NavGrid, build_nav_grid, object_rect, rect_distance
from openfmnav.language.vocabulary import Vocabulary, load_vocabulary

#: Where dev7 lives: ``instructions.jsonl`` in, the episode files out.
DEV7_DIR: Path = Path(__file__).parents[2] / "eval" / "data" / "dev7"
INSTRUCTIONS_PATH: Path = DEV7_DIR / "instructions.jsonl"

#: New houses: 1000-1023 (splits use 100-923; 5000-9999 are reserved for outside checks).
SEEDS: tuple[int, ...] = tuple(range(1000, 1024))
#: The size with the most rooms (10-14, as sim-val v2 and v3).
HOUSE_SIZE: str = max(HOUSE_SIZES, key=lambda s: max(HOUSE_SIZES[s][0]))
SPLIT_SEED = 2027
#: Starts at most this far (geodesic, metres) from the nearest target view point, as v3's.
MAX_START_M = 25.0

#: A target is "near" an anchor within this footprint-to-footprint distance (metres): an
#: object on, under, beside, in front of or above another is within it in these houses, one
#: across the room is not. Left/right of, behind, by, at the end of: near.
NEAR_M = 1.5
#: Relations that say the object faces the anchor from across the room.
FACING_RELATIONS: frozenset[str] = frozenset({"across from", "opposite", "facing"})
#: Facing: the anchor's centre within this angle of the object's front direction (degrees)...
FACING_HALF_ANGLE_DEG = 45.0
#: ... and within this distance of the object's centre (metres), in the same room.
FACING_MAX_M = 8.0

#: Episode kind of each dev7 kind (the same names).
KINDS: tuple[str, ...] = ("objectnav", "demand", "where", "attribute", "relation", "multi")


@dataclass(frozen=True)
class Dev7Item:
    """One line of ``instructions.jsonl`` (the writer's fields as given)."""

    id: str
    half: str
    kind: str
    instruction: str
    acceptable: tuple[str, ...]
    constraints: Mapping[str, Any]

    @property
    def color(self) -> str | None:
        c = self.constraints.get("color")
        return str(c) if c else None

    @property
    def not_colors(self) -> tuple[str, ...]:
        return tuple(str(c) for c in self.constraints.get("not_colors") or ())

    @property
    def anchor(self) -> str | None:
        a = self.constraints.get("anchor")
        return str(a) if a else None

    @property
    def relation(self) -> str | None:
        r = self.constraints.get("relation")
        return str(r) if r else None


@dataclass(frozen=True)
class Goal:
    """What one instruction asks for, in simulator categories.

    ``rooms`` (room kinds) restricts the targets only where v3's "where" table gives some;
    ``anchor`` is a catalog category.
    """

    categories: tuple[str, ...]
    color: str | None = None
    not_colors: tuple[str, ...] = ()
    anchor: str | None = None
    relation: str | None = None
    rooms: tuple[str, ...] = ()


def load_items(path: str | Path | None = None) -> list[Dev7Item]:
    """The dev7 instructions (``instructions.jsonl`` by default), in file order.

    Raises
    ------
    ValueError
        For a line that is not JSON or lacks a field, naming the line.
    """
    p = Path(path) if path is not None else INSTRUCTIONS_PATH
    out: list[Dev7Item] = []
    for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip():
            continue
        try:
            obj = json.loads(line)
            out.append(
                Dev7Item(
                    id=str(obj["id"]),
                    half=str(obj["half"]),
                    kind=str(obj["kind"]),
                    instruction=str(obj["instruction"]),
                    acceptable=tuple(str(a) for a in obj["acceptable"]),
                    constraints=dict(obj.get("constraints") or {}),
                )
            )
        except json.JSONDecodeError as exc:
            raise ValueError(f"{p}:{n}: not JSON ({exc.msg})") from None
        except KeyError as exc:
            raise ValueError(f"{p}:{n}: missing field {exc.args[0]!r}") from None
        if out[-1].kind not in KINDS:
            raise ValueError(f"{p}:{n}: kind {out[-1].kind!r} is not one of {KINDS}")
    return out


def _category(vocab: Vocabulary, name: str) -> str | None:
    """The simulator category a vocabulary name names, or None."""
    c = vocab.canonical(name)
    return c if c in SPECS else None


def _where_table(vocab: Vocabulary) -> dict[str, tuple[tuple[str, ...], tuple[str, ...]]]:
    """v3's "where" table: canonical thing -> (kept_in furniture, room kinds)."""
    table = load_phrasings_v3()["where"]
    return {
        vocab.canonical(e["thing"]): (tuple(e["kept_in"]), tuple(e.get("rooms") or ()))
        for e in table
    }


def resolve_goal(item: Dev7Item, vocab: Vocabulary | None = None) -> Goal | str:
    """The :class:`Goal` of ``item`` (see the module docstring), or why no house can hold it."""
    vocab = vocab or load_vocabulary()
    anchor = _category(vocab, item.anchor) if item.anchor else None
    if item.anchor and anchor is None:
        return f"anchor {item.anchor!r} is no house category"
    cats = [c for a in item.acceptable if (c := _category(vocab, a)) and c != anchor]
    rooms: tuple[str, ...] = ()
    if not cats and item.kind == "where":
        for a in item.acceptable:
            entry = vocab.get(a)
            if entry is not None and entry.kind == "container":
                cats += [c for p in entry.kept_in if (c := _category(vocab, p))]
        if not cats and (kept := _where_table(vocab).get(vocab.canonical(item.acceptable[0]))):
            cats, rooms = list(kept[0]), kept[1]
    if not cats:
        return "no acceptable name is a house category"
    categories = tuple(sorted(set(cats)))
    for col in (item.color, *item.not_colors):
        if col is not None and not any(col in SPECS[c].colors for c in categories):
            return f"no {'/'.join(categories)} comes in {col}"
    return Goal(categories, item.color, item.not_colors, anchor, item.relation, rooms)


def footprint_distance(a: SceneObject, b: SceneObject) -> float:
    """Smallest distance between the footprints of ``a`` and ``b`` (metres; 0 if they overlap).

    Two convex footprints that do not overlap are closest at a corner of one of them; they
    overlap when no edge normal of either separates them (separating axis theorem).
    """
    ca, cb = a.footprint_corners(), b.footprint_corners()
    if not _separated(ca, cb):
        return 0.0
    ra = np.asarray([object_rect(a)])
    rb = np.asarray([object_rect(b)])
    return float(
        min(
            rect_distance(cb[:, 0], cb[:, 1], ra).min(), rect_distance(ca[:, 0], ca[:, 1], rb).min()
        )
    )


def _separated(ca: np.ndarray, cb: np.ndarray) -> bool:
    for poly in (ca, cb):
        for i in range(len(poly)):
            edge = poly[(i + 1) % len(poly)] - poly[i]
            normal = np.array([-edge[1], edge[0]])
            pa, pb = ca @ normal, cb @ normal
            if pa.max() < pb.min() or pb.max() < pa.min():
                return True
    return False


def related(obj: SceneObject, anchor: SceneObject, relation: str | None) -> bool:
    """Whether ``obj`` stands in ``relation`` to ``anchor`` (see :data:`NEAR_M`,
    :data:`FACING_RELATIONS`)."""
    if relation in FACING_RELATIONS:
        dx, dy = anchor.x_m - obj.x_m, anchor.y_m - obj.y_m
        dist = math.hypot(dx, dy)
        if obj.room_id != anchor.room_id or dist > FACING_MAX_M or dist == 0.0:
            return False
        cos = (dx * math.cos(obj.yaw_rad) + dy * math.sin(obj.yaw_rad)) / dist
        return cos >= math.cos(math.radians(FACING_HALF_ANGLE_DEG))
    return footprint_distance(obj, anchor) <= NEAR_M


# Stages a house can fail at, in order: the skip reason of an instruction is the latest stage
# any house reached (the closest a house came to holding it).
_STAGES = (
    "no reachable instance",
    "no instance of an allowed colour",
    "no other-colour distractor",
    "no excluded-colour distractor",
    "no anchor",
    "no instance related to an anchor",
    "no unrelated distractor",
    "no start",
)


def house_targets(goal: Goal, house: House, nav: NavGrid) -> list[int] | str:
    """Target instance ids of ``goal`` in ``house``, or the stage (:data:`_STAGES`) it fails."""
    room_kind = {r.room_id: r.kind for r in house.rooms}
    cands = [
        o
        for o in house.objects
        if o.category in goal.categories
        and nav.has_view_points(o.instance_id)
        and (not goal.rooms or room_kind.get(o.room_id) in goal.rooms)
    ]
    if not cands:
        return _STAGES[0]
    keep = cands
    if goal.color is not None:
        keep = [o for o in keep if o.color == goal.color]
        if not keep:
            return _STAGES[1]
        if all(o.color == goal.color for o in cands):
            return _STAGES[2]
    if goal.not_colors:
        if not any(o.color in goal.not_colors for o in cands):
            return _STAGES[3]
        keep = [o for o in keep if o.color not in goal.not_colors]
        if not keep:
            return _STAGES[1]
    if goal.anchor is not None:
        anchors = house.objects_of(goal.anchor)
        if not anchors:
            return _STAGES[4]
        near = {o.instance_id for o in cands if any(related(o, a, goal.relation) for a in anchors)}
        keep = [o for o in keep if o.instance_id in near]
        if not keep:
            return _STAGES[5]
        if len(near) == len(cands):
            return _STAGES[6]
    return sorted(o.instance_id for o in keep)


def episode_id(item: Dev7Item) -> str:
    """``dev7-<half>-<writer><number>``: ``"dev7-tune-a002"`` for item ``dev7a002``."""
    return f"dev7-{item.half}-{item.id.removeprefix('dev7')}"


def _hash(*parts: object) -> int:
    return int(hashlib.sha1(":".join(map(str, parts)).encode()).hexdigest()[:12], 16)


def house_order(item_id: str, seeds: Sequence[int] = SEEDS) -> list[int]:
    """The order in which the houses are tried for an instruction (a hash of id and seed)."""
    return sorted(seeds, key=lambda s: (_hash(item_id, s), s))


class Houses:
    """Houses and their nav grids, each built once."""

    def __init__(self, size: str = HOUSE_SIZE) -> None:
        self.size = size
        self._built: dict[int, tuple[House, NavGrid]] = {}

    def get(self, seed: int) -> tuple[House, NavGrid]:
        if seed not in self._built:
            house = generate_house(seed, self.size)
            self._built[seed] = (house, build_nav_grid(house))
        return self._built[seed]


def item_episode(
    item: Dev7Item,
    houses: Houses,
    *,
    seeds: Sequence[int] = SEEDS,
    split_seed: int = SPLIT_SEED,
    vocab: Vocabulary | None = None,
) -> Episode | str:
    """The episode of one instruction, or why it was skipped (deterministic in all arguments)."""
    goal = resolve_goal(item, vocab)
    if isinstance(goal, str):
        return goal
    worst = -1
    for seed in house_order(item.id, seeds):
        house, nav = houses.get(seed)
        targets = house_targets(goal, house, nav)
        if isinstance(targets, str):
            worst = max(worst, _STAGES.index(targets))
            continue
        rng = np.random.default_rng(np.random.SeedSequence([split_seed, seed, _hash(item.id)]))
        cats = tuple(sorted({house.object(t).category for t in targets}))
        category = cats[0] if item.kind == "objectnav" and len(cats) == 1 else None
        ep = episode_with_start(
            rng,
            house,
            nav,
            episode_id(item),
            item.kind,
            item.instruction,
            category,
            targets,
            cats,
            MAX_START_M,
        )
        if ep is not None:
            return ep
        worst = max(worst, _STAGES.index("no start"))
    return f"{_STAGES[worst]} in any house"


def make_dev7_episodes(
    items: Sequence[Dev7Item],
    *,
    seeds: Sequence[int] = SEEDS,
    split_seed: int = SPLIT_SEED,
    house_size: str = HOUSE_SIZE,
) -> tuple[list[Episode], dict[str, Counter[str]]]:
    """Episodes of ``items`` in file order, and per kind a count of ``"kept"`` and of each
    skip reason."""
    houses = Houses(house_size)
    vocab = load_vocabulary()
    episodes: list[Episode] = []
    report: dict[str, Counter[str]] = {k: Counter() for k in KINDS}
    for item in items:
        got = item_episode(item, houses, seeds=seeds, split_seed=split_seed, vocab=vocab)
        if isinstance(got, str):
            report[item.kind][f"skipped: {got}"] += 1
        else:
            episodes.append(got)
            report[item.kind]["kept"] += 1
    return episodes, report


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, help="output folder (episodes_<half>.json)")
    p.add_argument("--instructions", default=str(INSTRUCTIONS_PATH), help="dev7 JSONL file")
    args = p.parse_args(argv)
    items = load_items(args.instructions)
    episodes, report = make_dev7_episodes(items)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for half in ("tune", "frozen"):
        eps = [e for e in episodes if e.episode_id.startswith(f"dev7-{half}-")]
        text = episodes_json(eps, name=f"dev7-{half}", version=1)
        (out / f"episodes_{half}.json").write_text(text, encoding="utf-8")
        print(f"{out / f'episodes_{half}.json'}: {len(eps)} episodes")
    for kind, counts in report.items():
        total = sum(counts.values())
        print(f"{kind}: {counts['kept']} of {total} kept")
        for reason, n in sorted(counts.items()):
            if reason != "kept":
                print(f"  {n:3d} {reason}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
