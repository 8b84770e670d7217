"""``openfmnav report DIR [DIR2 ...] [--out FILE]``: one self-contained HTML report of eval runs.

Summary, per-kind and failure tables with 95% intervals, a plot of success and SPL per episode
kind, and every episode (failed first) with a trajectory thumbnail, instruction, proposals,
decisions and a video link. No network is needed to view it.
"""

from __future__ import annotations

import argparse
from pathlib import Path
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


# The head of every report write_report makes: an existing --out is replaced only if it is one.
_REPORT_TITLE = "<title>openfmnav report</title>"


def check_report_out(out: Path, dirs: list[Path]) -> None:
    """Refuse a report path that would replace a run's records or any file that is not an
    earlier openfmnav report (never judged by the file name alone).

    Raises
    ------
    RunDirError
        ``out`` is a record of a run (``episodes.jsonl``, ``run.json``, ...) or an existing
        file other than an openfmnav report, naming it.
    OutputWriteError
        ``out`` is an existing directory.
    """
    import errno
    import os

    from openfmnav.eval.records import OutputWriteError, RunDirError, check_output_path

    check_output_path(out, run_dirs=dirs)
    if out.is_dir():
        exc = IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), str(out))
        raise OutputWriteError(out, exc, "give a file name, e.g. DIR/report.html")
    if out.exists():
        try:
            with open(out, "rb") as fh:
                head = fh.read(4096).decode("utf-8", errors="replace")
        except OSError:
            head = ""
        if _REPORT_TITLE not in head:
            raise RunDirError(
                f"--out {str(out)!r} exists and is not an openfmnav report; choose another file"
            )


def main(args: argparse.Namespace) -> int:
    import contextlib
    import os

    from openfmnav.eval.records import check_run_dir_readable, iter_run_dirs, writing
    from openfmnav.viz.report import write_report

    dirs = list(iter_run_dirs(args.dirs))
    out = Path(args.out) if args.out else dirs[0] / "report.html"
    check_report_out(out, dirs)
    for d in dirs:
        check_run_dir_readable(d)  # a damaged run.json or summary.json is named
    # Written beside the target and renamed: a full disk leaves an earlier report as it was.
    # Links in the report are relative to each run directory, not to the report file.
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    with writing(out):
        out.parent.mkdir(parents=True, exist_ok=True)
        try:
            write_report(dirs, tmp)
            os.replace(tmp, out)
        finally:
            with contextlib.suppress(OSError):
                tmp.unlink()
    print(f"wrote {out}")
    return 0
