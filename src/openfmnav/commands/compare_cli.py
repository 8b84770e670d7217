"""``openfmnav compare DIR1 DIR2 ...``: one table of several ``eval`` runs (Table 1/2 shape)."""

from __future__ import annotations

import argparse
from typing import Any


def register(sub: Any) -> None:
    p = sub.add_parser("compare", help="print one table of several eval output directories")
    p.add_argument("dirs", nargs="+", metavar="DIR", help="eval output directories")
    p.add_argument("--json", action="store_true", help="print the summaries as JSON")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    import json

    from openfmnav.eval.records import iter_run_dirs
    from openfmnav.eval.runner import compare_table, load_summary

    dirs = list(iter_run_dirs(args.dirs))
    if args.json:
        print(json.dumps({str(d): load_summary(d) for d in dirs}, indent=2, sort_keys=True))
    else:
        print(compare_table(dirs))
    return 0
