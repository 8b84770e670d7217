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

    from openfmnav.commands.common import check_stdout_not_read, print_out
    from openfmnav.eval.records import RECORD_FILES, check_run_dir_readable, iter_run_dirs
    from openfmnav.eval.runner import compare_table, load_summary
    from openfmnav.redact import redact

    dirs = list(iter_run_dirs(args.dirs))
    # Before reading anything: `compare DIR --json >> DIR/episodes.jsonl` must not get going.
    check_stdout_not_read([d / name for d in dirs for name in RECORD_FILES], "compare")
    for d in dirs:
        check_run_dir_readable(d)  # a damaged run.json or summary.json is named
    if args.json:
        summaries = {str(d): load_summary(d) for d in dirs}
        print_out(json.dumps(redact(summaries), indent=2, sort_keys=True))
    else:
        print_out(compare_table(dirs))
    return 0
