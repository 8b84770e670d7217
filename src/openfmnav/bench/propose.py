"""``openfmnav bench propose``: how often ProposeLLM names an acceptable object on the dev set.

For each instruction of the dev set (:mod:`openfmnav.eval.devset`, or ``--file``) the proposer
is asked once and its first ``--top-k`` objects are compared with the item's acceptable answers:

* names are compared canonicalised (``load_vocabulary().canonical`` on both sides; a proposal
  whose category itself carries a colour or material word, ``"red chair"``, is also read as
  that word plus ``"chair"``);
* where the item has ``attributes``, an object counts only if they match: ``color`` and
  ``material`` must be carried by the proposal (its attributes or its words), a ``not_color``
  must not be;
* an ``unreadable`` item (other language, emoji, gibberish) is a hit when the proposal's
  confidence is low: ``getattr(proposal, "confidence", 1.0) < 0.5`` (a proposal without a
  confidence field counts as confident, so as a miss).

``hit`` is "any acceptable object among the top k", ``top1`` "the first object is acceptable".
Rates come per half and per kind with Wilson 95% intervals. ``seconds`` times all proposals after
the model is loaded (one warm-up call first, untimed); the target is ≤ 30 s for 300 instructions.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from openfmnav.eval.devset import HALVES, KINDS, DevItem, load_dev_set
from openfmnav.eval.summary import wilson_interval

# Reading confidence below which a proposal counts as "could not read it" (an unreadable item's
# hit) and `openfmnav propose` warns. Hand-set with the bench (46e8c90), not swept: the parser's
# confidence is the share of readable words, so below 0.5 most words are not English. It is a
# reporting threshold, not the proposer's (foundation.propose.min_confidence 0.3 decides that).
LOW_CONFIDENCE: float = 0.5
TARGET_S_PER_300: float = 30.0
_MATERIAL_WORDS: dict[str, str] = {
    "wooden": "wood",
    "metallic": "metal",
    "steel": "metal",
    "glassy": "glass",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--half", choices=("tune", "frozen", "both"), default="both", help="dev-set half (both)"
    )
    parser.add_argument(
        "--file", type=Path, help="a dev-set JSONL file instead of the packaged dev set"
    )
    parser.add_argument(
        "--backend",
        choices=("embedding", "openai"),
        help="ProposeLLM backend (default: the config's, embedding)",
    )
    parser.add_argument("--model", help="model name for the openai backend")
    parser.add_argument("--base-url", help="OpenAI-compatible server URL")
    parser.add_argument("--top-k", type=int, default=5, help="proposals compared per item (5)")
    parser.add_argument(
        "--show-misses", action="store_true", help="list the missed items with their proposals"
    )


def _words(text: str) -> list[str]:
    from openfmnav.language.vocabulary import normalize

    return normalize(text).split()


def _material(word: str) -> str:
    return _MATERIAL_WORDS.get(word, word)


def object_matches(
    category: str,
    attributes: Mapping[str, str],
    acceptable: Iterable[str],
    wanted: Mapping[str, str],
    canonical: Callable[[str], str],
) -> bool:
    """Whether one proposed object satisfies an item.

    Parameters
    ----------
    category, attributes
        The proposed object (``TargetObject.category``, ``.attributes``).
    acceptable
        The item's acceptable object type names.
    wanted
        The item's attributes: ``color``, ``not_color``, ``material`` (any subset).
    canonical
        Name canonicaliser, applied to both sides.
    """
    accept = {canonical(a) for a in acceptable}
    words = _words(category)
    # The category itself may carry modifiers ("red chair"): try dropping leading words.
    heads = [" ".join(words[i:]) for i in range(len(words))]
    if not any(canonical(h) in accept for h in heads if h):
        return False
    carried = set(words)
    for v in attributes.values():
        carried.update(_words(str(v)))
    carried |= {_material(w) for w in carried}
    if "color" in wanted and _words(wanted["color"])[-1] not in carried:
        return False
    if "not_color" in wanted and _words(wanted["not_color"])[-1] in carried:
        return False
    return not ("material" in wanted and _material(_words(wanted["material"])[-1]) not in carried)


def judge(item: DevItem, proposal: Any, top_k: int, canonical: Callable[[str], str]) -> dict:
    """``{"hit", "top1", "proposed", "confidence"}`` for one item and its proposal."""
    objects = list(proposal.objects)[:top_k]
    confidence = float(getattr(proposal, "confidence", 1.0))
    if item.kind == "unreadable":
        hit = top1 = confidence < LOW_CONFIDENCE
    else:
        ok = [
            object_matches(o.category, o.attributes, item.acceptable, item.attributes, canonical)
            for o in objects
        ]
        hit, top1 = any(ok), bool(ok and ok[0])
    return {
        "hit": hit,
        "top1": top1,
        "proposed": [o.text for o in objects],
        "confidence": confidence,
    }


def _rate(rows: Sequence[Mapping[str, Any]], key: str) -> dict[str, Any]:
    k, n = sum(bool(r[key]) for r in rows), len(rows)
    lo, hi = wilson_interval(k, n)
    return {"k": k, "n": n, "rate": k / n if n else None, "ci95": [lo, hi] if n else None}


def evaluate(
    items: Sequence[DevItem],
    propose: Callable[[str], Any],
    top_k: int = 5,
    canonical: Callable[[str], str] | None = None,
) -> dict[str, Any]:
    """Run ``propose`` on every item and aggregate hit and top-1 rates.

    Parameters
    ----------
    items
        Dev-set items.
    propose
        ``instruction -> Proposal`` (anything with ``objects`` of ``TargetObject``).
    top_k
        How many of the proposed objects are compared.
    canonical
        Name canonicaliser (default: the packaged vocabulary's).

    Returns
    -------
    dict
        ``overall``, ``by_half``, ``by_kind`` (each ``{"hit": rate, "top1": rate}`` with ``k``,
        ``n``, ``rate``, ``ci95``), ``items`` (per-item results), ``seconds`` (wall time of all
        proposals), ``ms_per_item_median``.
    """
    if top_k < 1:
        raise ValueError(f"top_k must be >= 1, got {top_k}")
    if canonical is None:
        from openfmnav.language.vocabulary import load_vocabulary

        canonical = load_vocabulary().canonical
    rows: list[dict[str, Any]] = []
    times: list[float] = []
    start = time.perf_counter()
    for it in items:
        t0 = time.perf_counter()
        proposal = propose(it.instruction)
        times.append(time.perf_counter() - t0)
        r = judge(it, proposal, top_k, canonical)
        rows.append(
            {"id": it.id, "half": it.half, "kind": it.kind, "instruction": it.instruction, **r}
        )
    seconds = time.perf_counter() - start

    def both(sel: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
        return {"hit": _rate(sel, "hit"), "top1": _rate(sel, "top1")}

    halves = [h for h in HALVES if any(r["half"] == h for r in rows)]
    kinds = [k for k in KINDS if any(r["kind"] == k for r in rows)]
    return {
        "n": len(rows),
        "top_k": top_k,
        "overall": both(rows),
        "by_half": {h: both([r for r in rows if r["half"] == h]) for h in halves},
        "by_kind": {
            k: {h: both([r for r in rows if r["kind"] == k and r["half"] == h]) for h in halves}
            | {"all": both([r for r in rows if r["kind"] == k])}
            for k in kinds
        },
        "items": rows,
        "seconds": seconds,
        "ms_per_item_median": 1000 * statistics.median(times) if times else None,
    }


def _build_proposer(args: argparse.Namespace) -> tuple[Callable[[str], Any], Callable[[], None]]:
    """The configured proposer with the CLI's backend/model/URL; returns (propose, close)."""
    import dataclasses

    from openfmnav.config import load_config, replace_role
    from openfmnav.foundation import build_roles

    cfg = load_config()
    changes: dict[str, Any] = {}
    if args.backend:
        changes["backend"] = args.backend
    if args.model:
        changes["model"] = args.model
    if args.base_url:
        changes["base_url"] = args.base_url
    propose_cfg = replace_role(cfg.foundation.propose, "propose", **changes)
    roles = build_roles(dataclasses.replace(cfg.foundation, propose=propose_cfg))
    return roles.proposer.propose, roles.close


def run(args: argparse.Namespace) -> dict[str, Any]:
    items = load_dev_set(args.file, half=args.half)
    if not items:
        raise ValueError(f"no dev-set items in half {args.half!r}")
    t0 = time.perf_counter()
    propose, close = _build_proposer(args)
    try:
        propose("warm up")  # loads the model; not timed with the items
        load_s = time.perf_counter() - t0
        result = evaluate(items, propose, top_k=args.top_k)
    finally:
        close()
    result.update(
        {
            "backend": args.backend or "config",
            "file": str(args.file) if args.file else "packaged dev set",
            "half": args.half,
            "load_s": load_s,
            "seconds_per_300": result["seconds"] * 300 / len(items),
            "target_s_per_300": TARGET_S_PER_300,
            "show_misses": bool(args.show_misses),
        }
    )
    return result


def _fmt_rate(r: Mapping[str, Any]) -> str:
    if not r["n"]:
        return "-"
    lo, hi = r["ci95"]
    return f"{100 * r['rate']:5.1f}% [{100 * lo:4.1f}, {100 * hi:5.1f}]"


def format(result: dict[str, Any]) -> str:  # noqa: A001 - the bench module contract
    halves = list(result["by_half"])
    lines = [
        f"bench propose: {result['n']} instructions ({result['file']}, half {result['half']}), "
        f"backend {result['backend']}, top-{result['top_k']}; hit = an acceptable object among "
        "the proposals (unreadable: confidence < 0.5); 95% Wilson intervals",
        f"{'':<12}{'n':>5}  {'hit':<24}{'top-1':<24}",
    ]

    def row(name: str, s: Mapping[str, Any]) -> str:
        return f"{name:<12}{s['hit']['n']:>5}  {_fmt_rate(s['hit']):<24}{_fmt_rate(s['top1']):<24}"

    lines.append(row("all", result["overall"]))
    for h in halves:
        lines.append(row(h, result["by_half"][h]))
    for h in halves:
        lines.append(f"-- {h} half, per kind")
        for k, s in result["by_kind"].items():
            if s[h]["hit"]["n"]:
                lines.append(row(k, s[h]))
    lines.append(
        f"time: {result['seconds']:.1f} s for {result['n']} instructions after model load "
        f"({result['load_s']:.1f} s), {result['ms_per_item_median']:.1f} ms median; "
        f"{result['seconds_per_300']:.1f} s per 300 (target <= {result['target_s_per_300']:.0f} s)"
    )
    if result.get("show_misses"):
        lines.append("-- misses")
        for r in result["items"]:
            if not r["hit"]:
                got = ", ".join(r["proposed"]) or "(none)"
                lines.append(f"{r['id']} {r['kind']:<10} {r['instruction']!r} -> {got}")
    return "\n".join(lines)
