"""Goal sequences: several goals in a row in one house, and the shipped split ``sim-seq``.

A sequence is what a person asks a home robot over a while: "find a bed", then "I'm thirsty",
then "where is the blue towel?", then the bed again. The agent keeps its map between goals
(:meth:`openfmnav.agent.OpenFMNavAgent.new_task`), so later goals may be found faster in the
parts of the house it has already seen. The file format::

    {"format": "openfmnav-sequences-v1", "name": "sim-seq", "version": 1,
     "sequences": [{"sequence_id": "sim-seq-v1-000", "scene_id": "house-l00600",
                    "house_seed": 600, "house_size": "large",
                    "start_position": [x, y, 0.0], "start_yaw_rad": ...,
                    "info": {"geodesic_distance": ...},
                    "goals": [{"instruction": ..., "kind": ..., "object_category": ...,
                               "targets": [...], "target_categories": [...],
                               "repeat_of": null, "seen_before_likely": false}, ...]}]}

Each goal has an ordinary episode's fields (:class:`~openfmnav.envs.sim.episodes.Episode`) but
no start of its own: the first goal starts at the sequence's start pose, every later goal where
the agent stopped for the previous one (the runner, ``openfmnav session``, continues from
there; :meth:`SequenceEpisode.goal_episode` makes the episode once that pose is known).
``info.geodesic_distance`` (metres) is for the first goal only; the later ones depend on where
the agent stopped.

The shipped split ``sim-seq`` (v1, ``data/sim-seq-v1.json``, :func:`load_sequences`): 40
sequences, two in each of 20 large houses (seeds 600-619, used by no other split or dev set:
sim-val used 100-123, 200-223 and 400-423, the benches 300-309, the dev sets 800-823, 830-853
and 900-923), 5-10 goals each. Regenerate it byte-identically with ``python -m
openfmnav.envs.sim.sequences --version 1``.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from openfmnav.envs.sim.episodes import EPISODE_KINDS, Episode
from openfmnav.envs.sim.house import House, check_seed, check_size, generate_house, size_entropy
from openfmnav.envs.sim.make_split import (
    ATTRIBUTE_CATEGORIES,
    HM3D_CATEGORIES,
    _sample_start,
    load_phrasings_v3,
)
from openfmnav.envs.sim.navigation import NavGrid, build_nav_grid

SEQUENCES_FORMAT = "openfmnav-sequences-v1"

#: Goals per sequence of the shipped split (inclusive bounds).
MIN_GOALS, MAX_GOALS = 5, 10

#: Versions of ``sim-seq``: house seeds (20 large houses no other split or dev set uses),
#: sequences per house, house size, id prefix and the seed of the split's generator.
VERSIONS: dict[int, dict[str, Any]] = {
    1: {
        "seeds": tuple(range(600, 620)),
        "per_house": 2,
        "house_size": "large",
        "prefix": "sim-seq-v1",
        "rng_seed": 2027,
    },
}
NEWEST_VERSION: int = max(VERSIONS)

#: Shipped sequence splits: name → file in ``openfmnav/envs/sim/data`` (``sim-seq`` = newest).
SEQUENCE_SPLITS: dict[str, str] = {
    "sim-seq": f"sim-seq-v{NEWEST_VERSION}.json",
    **{f"sim-seq-v{v}": f"sim-seq-v{v}.json" for v in VERSIONS},
}


@dataclass(frozen=True)
class SequenceGoal:
    """One goal of a sequence: an episode's goal fields, without a start.

    Attributes
    ----------
    instruction, kind, object_category, targets, target_categories
        As in :class:`~openfmnav.envs.sim.episodes.Episode`.
    repeat_of : int or None
        Index of the earlier goal of the sequence with the same targets (asked again, maybe in
        other words), or None.
    seen_before_likely : bool
        A stand-in for "the target was glimpsed during an earlier goal", which only running an
        agent could tell: True when the goal is not a repeat and one of its targets stands in a
        room that holds a target of an earlier goal (an agent that reached that earlier target
        has probably had this one in view).
    """

    instruction: str
    kind: str
    object_category: str | None
    targets: tuple[int, ...]
    target_categories: tuple[str, ...]
    repeat_of: int | None = None
    seen_before_likely: bool = False

    def to_dict(self) -> dict[str, Any]:
        return {
            "instruction": self.instruction,
            "kind": self.kind,
            "object_category": self.object_category,
            "targets": [int(t) for t in self.targets],
            "target_categories": list(self.target_categories),
            "repeat_of": self.repeat_of,
            "seen_before_likely": bool(self.seen_before_likely),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SequenceGoal:
        if not isinstance(data, Mapping):
            raise ValueError(f"goal must be an object, got {type(data).__name__}")
        targets = data["targets"]
        if not isinstance(targets, list) or not all(
            isinstance(t, int) and not isinstance(t, bool) for t in targets
        ):
            raise ValueError(f"targets must be a list of instance ids, got {targets!r}")
        rep = data.get("repeat_of")
        if rep is not None and (not isinstance(rep, int) or isinstance(rep, bool)):
            raise ValueError(f"repeat_of must be a goal index or null, got {rep!r}")
        oc = data.get("object_category")
        return cls(
            instruction=str(data["instruction"]),
            kind=str(data["kind"]),
            object_category=None if oc is None else str(oc),
            targets=tuple(targets),
            target_categories=tuple(str(c) for c in data["target_categories"]),
            repeat_of=rep,
            seen_before_likely=bool(data.get("seen_before_likely", False)),
        )


@dataclass(frozen=True)
class SequenceEpisode:
    """Goals in order in one house, from one start pose (see the module docstring).

    Attributes
    ----------
    sequence_id : str
    scene_id : str
        The house of ``house_seed`` and ``house_size``.
    house_seed : int
    house_size : str
    start_position : tuple of float
        (x, y, z) start of the first goal, metres, world frame, z = 0.
    start_yaw_rad : float
        Heading at the start, counter-clockwise from +x.
    goals : tuple of SequenceGoal
    info : Mapping
        ``{"geodesic_distance": metres from the start to the first goal's nearest view point}``.
    """

    sequence_id: str
    scene_id: str
    house_seed: int
    house_size: str
    start_position: tuple[float, float, float]
    start_yaw_rad: float
    goals: tuple[SequenceGoal, ...]
    info: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.goals:
            raise ValueError(f"sequence {self.sequence_id!r}: no goals")
        check_seed(self.house_seed)
        check_size(self.house_size)
        for i, g in enumerate(self.goals):
            if g.repeat_of is not None and not 0 <= g.repeat_of < i:
                raise ValueError(
                    f"sequence {self.sequence_id!r} goal {i}: repeat_of {g.repeat_of} is not "
                    "an earlier goal"
                )
            # Every other check (kind, categories, targets, start) is the episode's own.
            self.goal_episode(i, (*self.start_position[:2], self.start_yaw_rad))

    def __hash__(self) -> int:
        return hash((self.sequence_id, self.scene_id, self.goals))

    def goal_episode(self, index: int, start: tuple[float, float, float] | None = None) -> Episode:
        """Goal ``index`` as an ordinary episode starting at ``start`` = (x_m, y_m, yaw_rad).

        ``start`` defaults to the sequence's start for the first goal and is required for a
        later one (where the agent stopped for the goal before).

        Raises
        ------
        ValueError
            For an index out of range, a later goal without ``start``, or bad goal fields.
        """
        if not 0 <= index < len(self.goals):
            raise ValueError(
                f"sequence {self.sequence_id!r} has goals 0-{len(self.goals) - 1}, not {index}"
            )
        if start is None:
            if index > 0:
                raise ValueError(
                    f"sequence {self.sequence_id!r} goal {index}: the start is where the agent "
                    "stopped for the goal before; give it"
                )
            start = (self.start_position[0], self.start_position[1], self.start_yaw_rad)
        g = self.goals[index]
        return Episode(
            episode_id=f"{self.sequence_id}-g{index:02d}",
            scene_id=self.scene_id,
            house_seed=self.house_seed,
            house_size=self.house_size,
            start_position=(float(start[0]), float(start[1]), 0.0),
            start_yaw_rad=float(start[2]),
            object_category=g.object_category,
            instruction=g.instruction,
            targets=g.targets,
            target_categories=g.target_categories,
            kind=g.kind,
            info=dict(self.info) if index == 0 else {},
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "sequence_id": self.sequence_id,
            "scene_id": self.scene_id,
            "house_seed": self.house_seed,
            "house_size": self.house_size,
            "start_position": [round(float(v), 3) + 0.0 for v in self.start_position],
            "start_yaw_rad": round(float(self.start_yaw_rad), 6),
            "info": {k: round(float(v), 3) for k, v in sorted(self.info.items())},
            "goals": [g.to_dict() for g in self.goals],
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SequenceEpisode:
        """Parse one record; ``ValueError`` naming the sequence and what is wrong."""
        if not isinstance(data, Mapping):
            raise ValueError(f"sequence record must be an object, got {type(data).__name__}")
        sid = data.get("sequence_id", "?")
        try:
            pos = data["start_position"]
            if not isinstance(pos, list) or len(pos) != 3:
                raise ValueError(f"start_position must be [x, y, z], got {pos!r}")
            goals = data["goals"]
            if not isinstance(goals, list):
                raise ValueError(f"goals must be a list, got {type(goals).__name__}")
            seq = cls(
                sequence_id=str(data["sequence_id"]),
                scene_id=str(data["scene_id"]),
                house_seed=data["house_seed"],
                house_size=str(data.get("house_size", "standard")),
                start_position=(float(pos[0]), float(pos[1]), float(pos[2])),
                start_yaw_rad=float(data["start_yaw_rad"]),
                goals=tuple(SequenceGoal.from_dict(g) for g in goals),
                info={str(k): float(v) for k, v in dict(data.get("info") or {}).items()},
            )
        except KeyError as exc:
            raise ValueError(f"sequence {sid!r}: missing field {exc.args[0]!r}") from None
        except (TypeError, IndexError) as exc:
            raise ValueError(f"sequence {sid!r}: malformed field ({exc})") from None
        except ValueError as exc:
            msg = str(exc)
            raise ValueError(
                msg if msg.startswith("sequence") else f"sequence {sid!r}: {msg}"
            ) from None
        return seq


def sequences_json(sequences: Sequence[SequenceEpisode], *, name: str, version: int) -> str:
    """Canonical JSON text of a sequence set (sorted keys, trailing newline)."""
    doc = {
        "format": SEQUENCES_FORMAT,
        "name": name,
        "version": version,
        "sequences": [s.to_dict() for s in sequences],
    }
    return json.dumps(doc, sort_keys=True, indent=1) + "\n"


def split_path(name: str) -> Path:
    """Path of a shipped sequence split (``"sim-seq"`` → ``.../data/sim-seq-v1.json``)."""
    if name not in SEQUENCE_SPLITS:
        raise ValueError(f"unknown sequence split {name!r} (shipped: {', '.join(SEQUENCE_SPLITS)})")
    return Path(str(resources.files("openfmnav.envs.sim") / "data" / SEQUENCE_SPLITS[name]))


def load_sequences(name_or_path: str | Path) -> list[SequenceEpisode]:
    """Sequences of a shipped split (``"sim-seq"``) or a JSON file.

    Raises
    ------
    ValueError
        Unknown split name, not JSON, another format, a malformed record or duplicate ids
        (the message names the file).
    FileNotFoundError
        If a path does not exist.
    """
    is_name = isinstance(name_or_path, str) and name_or_path in SEQUENCE_SPLITS
    path = split_path(str(name_or_path)) if is_name else Path(name_or_path)
    if not path.exists():
        raise FileNotFoundError(f"sequence file not found: {str(path)!r}")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(data, Mapping) or data.get("format") != SEQUENCES_FORMAT:
        got = data.get("format") if isinstance(data, Mapping) else type(data).__name__
        raise ValueError(f"{path}: not a sequence file (format {got!r}, not {SEQUENCES_FORMAT!r})")
    records = data.get("sequences")
    if not isinstance(records, list):
        raise ValueError(f"{path}: expected a list of sequences under 'sequences'")
    try:
        out = [SequenceEpisode.from_dict(r) for r in records]
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    ids = [s.sequence_id for s in out]
    if len(set(ids)) != len(ids):
        raise ValueError(f"{path}: duplicate sequence ids")
    return out


# ----------------------------------------------------------------------------------------------
# Generation


@dataclass(frozen=True)
class _Candidate:
    """A goal the house allows, with every phrasing it may be asked in."""

    kind: str
    object_category: str | None
    targets: tuple[int, ...]
    phrasings: tuple[str, ...]


def _candidates(house: House, nav: NavGrid, table: dict[str, Any]) -> dict[str, list[_Candidate]]:
    """Goals of each kind in ``house``, picked as :func:`make_split.house_episodes_v3` does."""
    room_kind = {r.room_id: r.kind for r in house.rooms}

    def targets_of(cats: Sequence[str], rooms: Sequence[str] | None = None) -> tuple[int, ...]:
        return tuple(
            sorted(
                o.instance_id
                for o in house.objects
                if o.category in cats
                and nav.has_view_points(o.instance_id)
                and (not rooms or room_kind.get(o.room_id) in rooms)
            )
        )

    pools: dict[str, list[_Candidate]] = {k: [] for k in EPISODE_KINDS}
    for cat in HM3D_CATEGORIES:
        if t := targets_of([cat]):
            pools["objectnav"].append(_Candidate("objectnav", cat, t, (f"Find a {cat}.",)))
    for e in table["demand"]:
        if t := targets_of(e["targets"], e.get("rooms")):
            pools["demand"].append(_Candidate("demand", None, t, tuple(e["phrasings"])))
    for e in table["where"]:
        if t := targets_of(e["kept_in"], e.get("rooms")):
            pools["where"].append(_Candidate("where", None, t, tuple(e["phrasings"])))
    templates = [*table["attribute"]["prenominal"], *table["attribute"]["postnominal"]]
    for cat in ATTRIBUTE_CATEGORIES:
        if cat not in table["names"]:
            continue
        objs = [
            o for o in house.objects if o.category == cat and nav.has_view_points(o.instance_id)
        ]
        colors = sorted({o.color for o in objs})
        if len(colors) < 2:  # a colour singles out some instances only with distractors
            continue
        name = table["names"][cat][0]
        for col in colors:
            t = tuple(sorted(o.instance_id for o in objs if o.color == col))
            texts = tuple(tp.format(color=col, name=name) for tp in templates)
            pools["attribute"].append(_Candidate("attribute", None, t, texts))
    return pools


def _say(rng: np.random.Generator, c: _Candidate, said: set[str], avoid: str = "") -> str:
    """A phrasing of ``c``, preferring one not said yet in the split (and not ``avoid``)."""
    options = [p for p in c.phrasings if p not in said and p != avoid]
    options = options or [p for p in c.phrasings if p != avoid] or list(c.phrasings)
    text = options[int(rng.integers(len(options)))]
    said.add(text)
    return text


def _take(
    rng: np.random.Generator, pool: Sequence[_Candidate], used: set[tuple[int, ...]]
) -> _Candidate | None:
    """A random candidate of ``pool`` whose targets no goal of the sequence has yet (noted)."""
    fresh = [c for c in pool if c.targets not in used]
    if not fresh:
        return None
    c = fresh[int(rng.integers(len(fresh)))]
    used.add(c.targets)
    return c


def _goal(house: House, c: _Candidate, text: str, repeat_of: int | None = None) -> SequenceGoal:
    cats = tuple(sorted({house.object(t).category for t in c.targets}))
    return SequenceGoal(text, c.kind, c.object_category, c.targets, cats, repeat_of)


def _rooms(house: House, targets: Sequence[int]) -> set[int]:
    return {house.object(t).room_id for t in targets}


def annotate_goals(house: House, goals: Sequence[SequenceGoal]) -> list[SequenceGoal]:
    """``goals`` with :attr:`~SequenceGoal.repeat_of` set where a goal has the targets of an
    earlier one (and none was given) and :attr:`~SequenceGoal.seen_before_likely` computed."""
    out: list[SequenceGoal] = []
    earlier: set[int] = set()
    for g in goals:
        if g.repeat_of is None:
            same = [j for j, e in enumerate(out) if e.targets == g.targets]
            g = replace(g, repeat_of=same[0] if same else None)
        seen = g.repeat_of is None and bool(_rooms(house, g.targets) & earlier)
        out.append(replace(g, seen_before_likely=seen))
        earlier |= _rooms(house, g.targets)
    return out


def house_sequences(
    seed: int,
    n: int,
    rng: np.random.Generator,
    prefix: str,
    start_index: int,
    table: dict[str, Any],
    house_size: str = "large",
    said: set[str] | None = None,
) -> list[SequenceEpisode]:
    """``n`` sequences in the house of ``seed``, each of 5-10 goals.

    Each sequence has every kind the house allows once (ObjectNav, demand, attribute, where),
    more goals of random kinds (distinct targets), one repeat of an earlier goal's targets
    (another phrasing where the table has one) and one goal placed in a room of an earlier
    goal's target, so that :attr:`SequenceGoal.seen_before_likely` holds for at least one goal.
    """
    house = generate_house(seed, house_size)
    nav = build_nav_grid(house)
    pools = _candidates(house, nav, table)
    kinds = [k for k in EPISODE_KINDS if pools[k]]
    spoken = said if said is not None else set()
    out: list[SequenceEpisode] = []
    for _ in range(n):
        n_goals = int(rng.integers(MIN_GOALS, MAX_GOALS + 1))
        used: set[tuple[int, ...]] = set()
        chosen: list[_Candidate] = []
        order = [kinds[int(i)] for i in rng.permutation(len(kinds))]
        while len(order) < n_goals - 2:
            order.append(kinds[int(rng.integers(len(kinds)))])
        for k in order:
            if (c := _take(rng, pools[k], used)) is not None:
                chosen.append(c)
        goals = [_goal(house, c, _say(rng, c, spoken)) for c in chosen]
        # A goal in a room of an earlier goal's target, at position 2 or later.
        pos = int(rng.integers(2, len(goals) + 1))
        near = _rooms(house, [t for g in goals[:pos] for t in g.targets])
        every = [c for k in kinds for c in pools[k]]
        if (
            c := _take(rng, [c for c in every if _rooms(house, c.targets) & near], used)
        ) is not None:
            goals.insert(pos, _goal(house, c, _say(rng, c, spoken)))
            chosen.insert(pos, c)
        # A repeat of an earlier goal (its targets), at position 2 or later.
        pos = int(rng.integers(2, len(goals) + 1))
        j = int(rng.integers(pos))
        c = chosen[j]
        goals.insert(pos, _goal(house, c, _say(rng, c, spoken, goals[j].instruction), j))
        goals = annotate_goals(house, goals)
        start = _sample_start(rng, house, nav, goals[0].targets, 25.0)
        if start is None:
            raise ValueError(f"{house.scene_id}: no start for {goals[0].instruction!r}")
        x, y, yaw, geo = start
        for g in goals:  # every goal must be reachable from where the session begins
            if not math.isfinite(nav.lookup(nav.target_field(g.targets), x, y)):
                raise ValueError(f"{house.scene_id}: {g.instruction!r} is not reachable")
        out.append(
            SequenceEpisode(
                sequence_id=f"{prefix}-{start_index + len(out):03d}",
                scene_id=house.scene_id,
                house_seed=house.seed,
                house_size=house.size,
                start_position=(x, y, 0.0),
                start_yaw_rad=yaw,
                goals=tuple(goals),
                info={"geodesic_distance": round(geo, 3)},
            )
        )
    return out


def make_sequence_split(
    seeds: Sequence[int],
    per_house: int,
    rng_seed: int,
    *,
    prefix: str = "sim-seq",
    house_size: str = "large",
    phrasings: dict[str, Any] | None = None,
) -> list[SequenceEpisode]:
    """Sequences over the houses of ``seeds`` (deterministic in all arguments).

    Phrasings of demands, "where is it" questions and attributes are sim-val v3's
    (:func:`~openfmnav.envs.sim.make_split.load_phrasings_v3`); unused ones are preferred, so
    a phrasing comes back rarely within the split.
    """
    if per_house < 1:
        raise ValueError(f"per_house must be at least 1, got {per_house!r}")
    table = phrasings if phrasings is not None else load_phrasings_v3()
    entropy = [rng_seed, len(seeds), per_house, *size_entropy(house_size)]
    rng = np.random.default_rng(np.random.SeedSequence(entropy))
    out: list[SequenceEpisode] = []
    said: set[str] = set()
    for s in seeds:
        out += house_sequences(int(s), per_house, rng, prefix, len(out), table, house_size, said)
    return out


def split_version(version: int) -> list[SequenceEpisode]:
    """The sequences of ``sim-seq`` version ``version`` (see :data:`VERSIONS`)."""
    if version not in VERSIONS:
        raise ValueError(f"unknown sim-seq version {version!r} (known: {sorted(VERSIONS)})")
    v = VERSIONS[version]
    return make_sequence_split(
        v["seeds"], v["per_house"], v["rng_seed"], prefix=v["prefix"], house_size=v["house_size"]
    )


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="Write the shipped sequence split sim-seq.")
    p.add_argument("--version", type=int, default=NEWEST_VERSION, choices=sorted(VERSIONS))
    p.add_argument("--out", help="output JSON path (default: the shipped file of the version)")
    args = p.parse_args(argv)
    default = Path(__file__).parent / "data" / f"sim-seq-v{args.version}.json"
    out = Path(args.out) if args.out else default
    out.parent.mkdir(parents=True, exist_ok=True)
    text = sequences_json(split_version(args.version), name="sim-seq", version=args.version)
    out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
