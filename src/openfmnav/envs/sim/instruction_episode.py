"""Which episode ``openfmnav run "INSTRUCTION"`` runs: house, start and ground-truth targets.

A free-form instruction has no ground truth by itself, so:

1. If the shipped ``sim-val`` split has episodes with this instruction (case and final
   punctuation ignored), the seed picks one of them (the one in house ``seed`` if any, else
   ``matches[seed % len(matches)]``): its house, start and targets are used, so the metrics
   are the benchmark's.
2. Otherwise house ``seed`` (of ``--size``) is generated and the start is a navigable point
   drawn with the seed. The targets are the house's objects of the categories given with
   ``--targets bed,couch`` (ground truth chosen by the user, independent of the agent); without
   ``--targets``, of the categories the proposer proposed for the instruction. The metrics then
   measure only whether the agent reached something *it* judged to satisfy the instruction
   (said in the summary as "targets from the proposals").
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Callable, Sequence
from typing import Any

from openfmnav.types import TargetObject

log = logging.getLogger(__name__)


def same_text(text: str) -> str:
    """``text`` as instructions are compared: case, spacing and final punctuation ignored."""
    return " ".join(text.lower().replace("’", "'").split()).rstrip(" .!?")


def parse_targets(text: str | None) -> list[str] | None:
    """``"bed, couch"`` → ``["bed", "couch"]`` (catalog categories); None for None."""
    if text is None:
        return None
    from openfmnav.envs.sim import catalog

    names = [t.strip().lower() for t in text.split(",") if t.strip()]
    if not names:
        raise ValueError("--targets is empty (give categories such as bed,couch)")
    for n in names:
        catalog.check_category(n)
    return list(dict.fromkeys(names))


def pick_episode(
    instruction: str,
    seed: int,
    env: Any,
    propose: Callable[[str], Sequence[TargetObject]],
    episodes_source: str = "sim-val",
    *,
    targets: list[str] | None = None,
    size: str = "standard",
) -> tuple[Any, str]:
    """The episode to run for ``instruction`` (see the module docstring) and how it was chosen.

    ``env`` is the simulator (:class:`openfmnav.envs.sim.SimEnv`: ``load_house``, ``nav``);
    ``propose(instruction)`` gives the agent's proposals, asked only when the targets come from
    them (neither a split episode nor ``targets`` decides).
    """
    import numpy as np

    from openfmnav.envs.sim.episodes import Episode, load_episodes

    want = same_text(instruction)
    matches = [e for e in load_episodes(episodes_source) if same_text(e.instruction) == want]
    if matches and targets is None:
        same_house = [e for e in matches if e.house_seed == seed]
        ep = same_house[0] if same_house else matches[seed % len(matches)]
        return ep, f"{episodes_source} episode {ep.episode_id} (same instruction)"
    house = env.load_house(seed, size)
    if targets is not None:
        wanted, source = set(targets), "given with --targets"
        objs = [o for o in house.objects if o.category in wanted]
    else:
        proposals = list(propose(instruction))
        check_simulable(instruction, proposals)
        wanted = {p.category for p in proposals}
        source = "from the proposals"
        # A red chair is not any chair: an object counts when it has every attribute asked for.
        objs = [o for o in house.objects if any(target_matches(o, p) for p in proposals)]
    if not objs:
        raise ValueError(
            f"{house.scene_id} has no object of the categories {source} "
            f"({', '.join(sorted(wanted)) or 'none'}); try another --seed"
        )
    rng = np.random.default_rng(seed)
    points = np.asarray(env.nav.reachable_points())
    field = env.nav.target_field([o.instance_id for o in objs])
    order = rng.permutation(len(points))
    start = None
    for i in order[:2000]:
        x, y = (float(v) for v in points[i][:2])
        d = env.nav.lookup(field, x, y)
        if math.isfinite(d) and d >= 2.0:
            start = (x, y, d)
            break
    if start is None:
        raise ValueError(f"no start at least 2 m from a target in {house.scene_id}")
    ep = Episode(
        episode_id=f"run-{seed}",
        scene_id=house.scene_id,
        house_seed=seed,
        house_size=house.size,
        start_position=(start[0], start[1], 0.0),
        start_yaw_rad=float(rng.uniform(-math.pi, math.pi)),
        object_category=None,
        instruction=instruction,
        targets=tuple(o.instance_id for o in objs),
        target_categories=tuple(sorted({o.category for o in objs})),
        kind="demand",
        info={"geodesic_distance": start[2]},
    )
    return ep, f"{house.scene_id}, targets {source} ({', '.join(sorted(wanted))})"


def target_matches(obj: Any, target: Any) -> bool:
    """Whether simulator object ``obj`` is ``target``: same category, and every attribute it asks
    for that the simulator models (colour) the same; unmodelled ones (material, size) pass."""
    if obj.category != target.category:
        return False
    have = dict(getattr(obj, "attributes", {}) or {})
    return all(have[k] == v for k, v in dict(target.attributes).items() if k in have)


def check_simulable(instruction: str, proposals: list[Any]) -> None:
    """Refuse an instruction none of whose proposals the simulator can ever contain.

    Raises
    ------
    ValueError
        Naming what the simulator can contain (``catalog.CATEGORIES`` and ``COLORS``).
    """
    from openfmnav.envs.sim import catalog

    def possible(p: Any) -> bool:
        colour = dict(p.attributes).get("color")
        return p.category in catalog.CATEGORIES and (colour is None or colour in catalog.COLORS)

    if proposals and any(possible(p) for p in proposals):
        return
    asked = ", ".join(getattr(p, "text", p.category) for p in proposals) or "nothing"
    raise ValueError(
        f"the simulator can never contain what {instruction!r} asks for ({asked}); it has "
        f"the categories {', '.join(catalog.CATEGORIES)} in the colours "
        f"{', '.join(catalog.COLORS)}"
    )


def with_instruction(episode: Any, instruction: str) -> Any:
    """``--episode`` keeps its own instruction unless a different one was given."""
    if same_text(instruction) in ("", same_text(episode.instruction)):
        return episode
    log.warning(
        "running episode %s with the instruction given on the command line", episode.episode_id
    )
    return dataclasses.replace(episode, instruction=instruction)
