"""``openfmnav bench sim|step|episode|propose [--json]``: benchmarks that print numbers.

Each benchmark is a module ``openfmnav.bench.<name>`` with ``add_arguments(parser)`` and
``run(args) -> dict`` (the measured numbers, JSON-serialisable) and ``format(result) -> str``
(a human-readable table).
"""

from __future__ import annotations

import argparse
import importlib
import json
from typing import Any

BENCHES: dict[str, str] = {
    "sim": "simulator render and step rates at 640x480 and 320x240",
    "step": "per-step mapping, frontier and planning time",
    "episode": "a full 500-step episode with offline defaults",
    "propose": "ProposeLLM hit rate on the instruction dev set",
}


def register(sub: Any) -> None:
    p = sub.add_parser("bench", help="run a benchmark and print its numbers")
    bsub = p.add_subparsers(dest="bench", metavar="BENCH", required=True)
    for name, help_text in BENCHES.items():
        try:
            module = importlib.import_module(f"openfmnav.bench.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"openfmnav.bench.{name}":
                raise
            continue
        bp = bsub.add_parser(name, help=help_text)
        bp.add_argument("--json", action="store_true", help="print the result as JSON")
        module.add_arguments(bp)
        bp.set_defaults(func=_runner(module))


def _runner(module: Any) -> Any:
    def func(args: argparse.Namespace) -> int:
        result = module.run(args)
        if args.json:
            print(json.dumps(result, indent=2, sort_keys=True))
        else:
            print(module.format(result))
        return 0

    return func
