"""Prompt files: loading, chain-of-thought switching and safe filling.

Each role's prompt is a text file in ``foundation/prompts/`` (package data). A file holds the
system message, a line ``=== user ===``, then the user message. Two kinds of markup:

* ``[cot]...[/cot]`` is kept only with chain-of-thought, ``[direct]...[/direct]`` only without
  (the paper's no-CoT ablation), so one file serves both;
* ``<<name>>`` is a field filled at call time. Text from users (instructions, goals, areas) is
  filled in as a JSON string literal, so quotes and newlines inside it cannot end the quotation
  and it reaches the model as data, never as part of our instructions.
"""

from __future__ import annotations

import functools
import json
import re
from dataclasses import dataclass
from importlib import resources

PROMPT_NAMES: tuple[str, ...] = ("propose", "discover", "settle", "reason", "verify", "repair")

_USER_SPLIT = "=== user ==="
_FIELD = re.compile(r"<<([a-z_]+)>>")


@functools.lru_cache(maxsize=16)
def load_prompt(name: str) -> str:
    """Raw text of prompt file ``name`` (one of :data:`PROMPT_NAMES`)."""
    if name not in PROMPT_NAMES:
        raise ValueError(f"unknown prompt {name!r} (known: {', '.join(PROMPT_NAMES)})")
    return (
        resources.files("openfmnav.foundation")
        .joinpath("prompts", f"{name}.txt")
        .read_text(encoding="utf-8")
    )


def select_mode(text: str, chain_of_thought: bool) -> str:
    """Keep the ``[cot]`` or the ``[direct]`` blocks of ``text`` and drop the others."""
    keep, drop = ("cot", "direct") if chain_of_thought else ("direct", "cot")
    text = re.sub(rf"\[{drop}\].*?\[/{drop}\]", "", text, flags=re.DOTALL)
    return re.sub(rf"\[/?{keep}\]", "", text)


def quote(value: str) -> str:
    """``value`` as a JSON string literal: the safe way to put user text into a prompt."""
    return json.dumps(str(value), ensure_ascii=False)


def fill(text: str, fields: dict[str, str]) -> str:
    """Replace every ``<<name>>`` by ``fields[name]`` (already quoted where needed).

    Raises
    ------
    ValueError
        If a field in ``text`` has no value.
    """

    def sub(m: re.Match[str]) -> str:
        key = m.group(1)
        if key not in fields:
            raise ValueError(f"prompt field <<{key}>> has no value")
        return fields[key]

    # One pass: a value that itself contains "<<x>>" is not expanded again.
    return _FIELD.sub(sub, text)


@dataclass(frozen=True)
class Prompt:
    """A rendered prompt: system and user messages, and the JSON answer format it asks for."""

    system: str
    user: str
    answer_format: str

    def messages(self) -> list[dict[str, str]]:
        """Chat messages for an OpenAI-compatible API."""
        return [
            {"role": "system", "content": self.system},
            {"role": "user", "content": self.user},
        ]


def render(name: str, chain_of_thought: bool, **fields: str) -> Prompt:
    """Render prompt ``name`` with ``fields`` (pass user text through :func:`quote` first)."""
    text = select_mode(load_prompt(name), chain_of_thought)
    system, _, user = text.partition(_USER_SPLIT)
    system = system.strip()
    m = re.search(r"Answer format \(JSON\):\s*\n(.+)", system)
    answer_format = m.group(1).strip() if m else ""
    return Prompt(system=system, user=fill(user.strip(), fields), answer_format=answer_format)


def repair_message(error: str, answer_format: str) -> str:
    """The follow-up message asking for a reply in the right format, once."""
    text = select_mode(load_prompt("repair"), chain_of_thought=False)
    return fill(text.strip(), {"error": error, "format": answer_format})
