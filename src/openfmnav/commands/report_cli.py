"""``openfmnav report DIR [DIR2 ...] [--out FILE]``: one self-contained HTML report of eval runs.

Summary, per-kind and failure tables with 95% intervals, a plot of success and SPL per episode
kind, and every episode (failed first) with a trajectory thumbnail, instruction, proposals,
decisions and a video link. No network is needed to view it.
"""

from __future__ import annotations

import argparse
from typing import Any


def register(sub: Any) -> None:
    p = sub.add_parser(
        "report",
        help="write an HTML report (tables, plot, episodes) of eval output directories",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    p.add_argument("dirs", nargs="+", metavar="DIR", help="eval output directories")
    p.add_argument("--out", help="HTML file to write (default DIR/report.html of the first)")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from openfmnav.eval.records import iter_run_dirs
    from openfmnav.viz.report import write_report

    dirs = list(iter_run_dirs(args.dirs))
    path = write_report(dirs, args.out)
    print(f"wrote {path}")
    return 0
