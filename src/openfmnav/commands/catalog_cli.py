"""``openfmnav catalog [--json] [--sample N]``: what the house generator can produce.

Prints every object category of the embedded simulator with the colours its ``color``
attribute may take, and which categories come in several colours (so that attribute
instructions such as "the blue bed" can have distractors) or in one only. ``--sample N``
also generates ``N`` large houses (seeds 0 .. N-1) and reports, per category, how many
instances they held, in which room kinds and in which colours: what the generator actually
places, not only what the catalog allows.

Examples::

    openfmnav catalog
    openfmnav catalog --json
    openfmnav catalog --sample 10 --json
"""

from __future__ import annotations

import argparse
import json
from collections import Counter, defaultdict
from typing import Any


def register(sub: Any) -> None:
    p = sub.add_parser(
        "catalog",
        help="list the simulator's object categories and the colours the generator produces",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    p.add_argument("--json", action="store_true", help="print the catalog as JSON")
    p.add_argument(
        "--sample",
        type=int,
        default=0,
        metavar="N",
        help="also generate N large houses and count what they hold (default 0: catalog only)",
    )
    p.set_defaults(func=run)


def catalog_record(sample: int = 0) -> dict[str, Any]:
    """The catalog as a JSON-serialisable dict.

    Parameters
    ----------
    sample : int
        Number of large houses (seeds ``0 .. sample - 1``) to generate and count; 0 for none.

    Returns
    -------
    dict
        ``colors`` (the named colours), ``categories`` (per category: ``name``, ``colors``,
        ``multi_colored``, ``placement``, ``hm3d``, ``attribute_episodes``, and with
        ``sample``: ``instances``, ``rooms``, ``colors_seen``), ``multi_colored`` and
        ``single_colored`` (category names), ``sampled_houses``.

    Raises
    ------
    ValueError
        If ``sample`` is negative.
    """
    from openfmnav.envs.sim import catalog
    from openfmnav.envs.sim.make_split import ATTRIBUTE_CATEGORIES

    if sample < 0:
        raise ValueError(f"--sample must be >= 0, got {sample}")
    counts: dict[str, Counter[str]] = defaultdict(Counter)
    rooms: dict[str, Counter[str]] = defaultdict(Counter)
    if sample:
        from openfmnav.envs.sim.house import generate_house

        for seed in range(sample):
            house = generate_house(seed, "large")
            kind = {r.room_id: r.kind for r in house.rooms}
            for o in house.objects:
                counts[o.category][o.color] += 1
                rooms[o.category][kind.get(o.room_id, "?")] += 1
    cats = []
    for spec in catalog.SPECS.values():
        rec: dict[str, Any] = {
            "name": spec.name,
            "colors": list(spec.colors),
            "multi_colored": len(spec.colors) > 1,
            "placement": spec.placement,
            "hm3d": spec.name in catalog.HM3D_CATEGORIES,
            "attribute_episodes": spec.name in ATTRIBUTE_CATEGORIES,
        }
        if sample:
            rec["instances"] = sum(counts[spec.name].values())
            rec["rooms"] = dict(sorted(rooms[spec.name].items()))
            rec["colors_seen"] = dict(sorted(counts[spec.name].items()))
        cats.append(rec)
    return {
        "colors": list(catalog.COLORS),
        "categories": cats,
        "multi_colored": [c["name"] for c in cats if c["multi_colored"]],
        "single_colored": [c["name"] for c in cats if not c["multi_colored"]],
        "sampled_houses": sample,
    }


def format_catalog(rec: dict[str, Any]) -> str:
    """A human-readable table of :func:`catalog_record`'s result."""
    sampled = rec["sampled_houses"] > 0
    lines = [
        f"{len(rec['categories'])} categories; colours: {', '.join(rec['colors'])}",
        f"several colours ({len(rec['multi_colored'])}): {', '.join(rec['multi_colored'])}",
        f"one colour ({len(rec['single_colored'])}): {', '.join(rec['single_colored'])}",
        "",
        f"{'category':<16}{'placement':<14}{'notes':<11}"
        + (f"{'seen':>5}  " if sampled else "")
        + "colours"
        + ("  | rooms (instances)" if sampled else ""),
    ]
    for c in rec["categories"]:
        notes = " ".join(
            n for n, on in (("HM3D", c["hm3d"]), ("attr", c["attribute_episodes"])) if on
        )
        row = f"{c['name']:<16}{c['placement']:<14}{notes:<11}"
        if sampled:
            row += f"{c['instances']:>5}  "
        row += ", ".join(c["colors"])
        if sampled:
            row += "  | " + (", ".join(f"{k} {v}" for k, v in c["rooms"].items()) or "-")
        lines.append(row)
    lines.append("(HM3D: an ObjectNav goal category; attr: used by attribute episodes)")
    if sampled:
        lines.append(f"(seen: instances in {rec['sampled_houses']} large houses, seeds 0..)")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    rec = catalog_record(args.sample)
    if args.json:
        print(json.dumps(rec, indent=2))
    else:
        print(format_catalog(rec))
    return 0
