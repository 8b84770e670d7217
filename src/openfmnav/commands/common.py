"""Options and config loading shared by the commands that run an agent (``run``, ``eval``)."""

from __future__ import annotations

import argparse
from typing import Any


def add_agent_arguments(p: argparse.ArgumentParser) -> None:
    """``--agent``, ``--ablate``, ``--config`` and ``--set KEY=VALUE``."""
    p.add_argument("--agent", default="openfmnav", help="openfmnav (default), fbe or random")
    p.add_argument(
        "--ablate",
        action="append",
        default=[],
        metavar="NAME",
        help="ablation of openfmnav: discovery, scoring, cot or verification (repeatable)",
    )
    p.add_argument("--config", help="YAML config file (default: offline defaults)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a config value, e.g. sim.width_px=320 (repeatable)",
    )


def load_cli_config(path: str | None, sets: list[str]) -> Any:
    """Config from ``--config`` and ``--set key=value`` (values parsed as YAML scalars)."""
    import yaml

    from openfmnav.config import load_config, with_overrides

    cfg = load_config(path)
    overrides: dict[str, Any] = {}
    for item in sets:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set expects KEY=VALUE, got {item!r}")
        overrides[key.strip()] = yaml.safe_load(value)
    return with_overrides(cfg, overrides) if overrides else cfg
