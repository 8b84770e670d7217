"""``openfmnav propose``: run ProposeLLM on instructions and print the proposed objects.

Examples::

    openfmnav propose "I need to wash my hands"
    openfmnav propose "find the red chair" --json
    openfmnav propose --file instructions.txt --json          # one JSON object per line
    openfmnav propose "I'm hungry" --backend openai --model gpt-4o-mini
    openfmnav propose "I am cold" --backend openai --base-url http://127.0.0.1:8080/v1 --model m
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any


def register(sub: Any) -> None:
    p = sub.add_parser(
        "propose",
        help="propose the objects that satisfy an instruction (ProposeLLM)",
        description="Run ProposeLLM on one instruction or on a file of them (one per line).",
    )
    p.add_argument("instruction", nargs="?", help="the instruction, in quotes")
    p.add_argument("--file", type=Path, help="read instructions from this file, one per line")
    p.add_argument(
        "--backend",
        choices=("embedding", "openai", "none"),
        help="ProposeLLM backend (default: the config's, embedding)",
    )
    p.add_argument("--config", type=Path, help="YAML config (its foundation.propose section)")
    p.add_argument("--model", help="model name for the openai backend")
    p.add_argument("--base-url", help="OpenAI-compatible server URL, e.g. http://127.0.0.1:8080/v1")
    p.add_argument("--no-cot", action="store_true", help="ask without chain-of-thought")
    p.add_argument("--json", action="store_true", help="one JSON object per instruction and line")
    p.set_defaults(func=run)


def _instructions(args: argparse.Namespace) -> list[str]:
    if (args.instruction is None) == (args.file is None):
        raise ValueError("give either an instruction or --file (one of them)")
    if args.file is not None:
        if not args.file.is_file():
            raise FileNotFoundError(f"no such instructions file: {args.file}")
        lines = args.file.read_text(encoding="utf-8").splitlines()
        items = [line for line in lines if line.strip()]
        if not items:
            raise ValueError(f"{args.file} holds no instruction")
        return items
    return [args.instruction]


def record(instruction: str, proposal: Any) -> dict[str, Any]:
    """The JSON record printed for one instruction."""
    out: dict[str, Any] = {
        "instruction": instruction,
        "objects": [
            {
                "category": o.category,
                "attributes": dict(o.attributes),
                "reason": o.reason,
                "score": float(getattr(o, "score", 1.0)),
            }
            for o in proposal.objects
        ],
        "thought": proposal.thought,
        "confidence": float(getattr(proposal, "confidence", 1.0)),
    }
    context = getattr(proposal, "context", ())
    if context:
        out["context"] = [
            {"target": r.target, "relation": r.relation, "anchor": r.anchor} for r in context
        ]
    if proposal.fallback:
        out["fallback"] = proposal.fallback
    return out


def run(args: argparse.Namespace) -> int:
    import dataclasses

    # Below this reading confidence the CLI warns (the text is mostly not English words): the
    # bench's threshold for an unreadable item, one number for both.
    from openfmnav.bench.propose import LOW_CONFIDENCE
    from openfmnav.config import load_config, replace_role
    from openfmnav.foundation import build_roles
    from openfmnav.foundation.errors import FoundationError
    from openfmnav.redact import terminal_safe

    cfg = load_config(args.config) if args.config else load_config()
    propose = cfg.foundation.propose
    changes: dict[str, Any] = {}
    if args.backend:
        changes["backend"] = args.backend
    if args.model:
        changes["model"] = args.model
    if args.base_url:
        changes["base_url"] = args.base_url
    if args.no_cot:
        changes["chain_of_thought"] = False
    # A new backend starts from its own keys (replace_role), keeping the ones both have.
    propose = replace_role(propose, "propose", **changes)
    # Only the proposer is used; the other roles stay offline so nothing else is configured.
    foundation = dataclasses.replace(cfg.foundation, propose=propose)
    items = _instructions(args)
    roles = build_roles(foundation)
    status = 0
    try:
        for text in items:
            try:
                proposal = roles.proposer.propose(text)
            except FoundationError as exc:
                print(f"openfmnav propose: error: {exc}", file=sys.stderr)
                return 1
            except ValueError as exc:
                if args.file is None:
                    raise
                shown = terminal_safe(text[:40])
                print(f"openfmnav propose: skipped {shown!r}: {exc}", file=sys.stderr)
                status = 2
                continue
            rec = record(text, proposal)
            if rec["confidence"] < LOW_CONFIDENCE:
                print(
                    f"openfmnav propose: warning: low confidence ({rec['confidence']:.2f}) "
                    f"reading {text[:40]!r}: the offline models read English only",
                    file=sys.stderr,
                )
            if args.json:
                print(json.dumps(rec, ensure_ascii=False))
            else:
                objs = ", ".join(
                    o.text + (f" ({o.reason})" if o.reason else "") for o in proposal.objects
                )
                print(f"{terminal_safe(text)}\n  objects: {terminal_safe(objs) or '(none)'}")
                if proposal.thought:
                    print(f"  thought: {proposal.thought}")
                if proposal.fallback:
                    print(f"  fallback: {proposal.fallback}")
    finally:
        roles.close()
    return status
