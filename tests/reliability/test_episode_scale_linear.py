"""Episode files load and validate in time linear in their size (issue: 100,000 episodes hung).

The tests check that 100,000 episodes are prepared whole and that a repeated id among 50,000 is
named. Speed is the benchmark's, not a test's: it times 10,000 against 100,000 episodes in one
run (CPU time) and prints the ratio, about 10 for a linear load (the old quadratic duplicate-id
check gave about 100)::

    python tests/reliability/test_episode_scale_linear.py
"""

from __future__ import annotations

import copy
import json
import time
from pathlib import Path
from typing import Any

import pytest

pytestmark = pytest.mark.reliability


def write_episode_file(path: Path, n: int, *, duplicate: str | None = None) -> Path:
    """``n`` valid episodes (five shipped ones repeated under new ids), optionally one id twice."""
    from openfmnav.envs.sim.episodes import split_path

    doc = json.loads(split_path("sim-val-v1").read_text(encoding="utf-8"))
    base = doc["episodes"][:5]
    episodes = []
    for i in range(n):
        ep = copy.copy(base[i % len(base)])
        ep["episode_id"] = f"gen-{i:06d}"
        episodes.append(ep)
    if duplicate is not None:
        episodes[-1]["episode_id"] = duplicate
    doc["episodes"] = episodes
    path.write_text(json.dumps(doc), encoding="utf-8")
    return path


def load_and_prepare(path: Path) -> tuple[int, float]:
    """What ``eval`` does before the first episode: load, check against the houses, check the
    ids and hash every episode for ``run.json``. Returns (episodes, CPU seconds)."""
    from openfmnav.commands.eval_cli import load_episode_list
    from openfmnav.eval.runner import check_unique_ids, episode_hashes, episode_id

    t0 = time.process_time()
    episodes = load_episode_list(str(path), None)
    check_unique_ids([episode_id(e) for e in episodes])
    episode_hashes(episodes)
    return len(episodes), time.process_time() - t0


@pytest.mark.slow
def test_100k_episodes_load_check_and_hash(tmp_path):
    """The whole preparation of a 100,000-episode file finishes and keeps every episode. The old
    quadratic duplicate-id check took hours here; how long a linear one takes is the benchmark's
    to print (``python tests/reliability/test_episode_scale_linear.py``), not a test's."""
    path = write_episode_file(tmp_path / "100k.json", 100_000)
    n, _ = load_and_prepare(path)
    assert n == 100_000


@pytest.mark.slow
def test_a_duplicate_id_in_a_large_file_is_named(tmp_path):
    from openfmnav.commands.eval_cli import load_episode_list

    path = write_episode_file(tmp_path / "dup50k.json", 50_000, duplicate="gen-000007")
    with pytest.raises(ValueError, match=r"duplicate episode ids \['gen-000007'\]"):
        load_episode_list(str(path), None)


def test_check_unique_ids_names_the_repeated_ids_sorted():
    from openfmnav.eval.runner import check_unique_ids

    check_unique_ids(["a", "b", "c"])
    with pytest.raises(ValueError, match=r"duplicate episode ids: \['a', 'c'\]"):
        check_unique_ids(["c", "a", "b", "a", "c", "c"])


def test_a_slow_load_prints_a_progress_line(tmp_path, capsys, monkeypatch):
    import openfmnav.commands.eval_cli as eval_cli

    path = write_episode_file(tmp_path / "few.json", 20)
    monkeypatch.setattr(eval_cli, "SLOW_LOAD_S", 0.0)  # every load counts as slow
    episodes = eval_cli.load_episode_list(str(path), None)
    err = capsys.readouterr().err
    assert f"openfmnav eval: {len(episodes)} episodes loaded and checked in" in err
    monkeypatch.setattr(eval_cli, "SLOW_LOAD_S", 60.0)
    eval_cli.load_episode_list(str(path), None)
    assert capsys.readouterr().err == ""  # a quick load says nothing


def _main(argv: Any = None) -> None:  # pragma: no cover - benchmark entry point
    """Prints the CPU time for 10,000 and 100,000 episodes and their ratio, side by side in one
    run: about 10 for a linear load, about 100 for a quadratic one."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        small = write_episode_file(Path(tmp) / "10k.json", 10_000)
        large = write_episode_file(Path(tmp) / "100k.json", 100_000)
        load_and_prepare(small)  # imports and the house, once
        _, t_small = min((load_and_prepare(small) for _ in range(2)), key=lambda r: r[1])
        wall0 = time.perf_counter()
        n, t_large = load_and_prepare(large)
        wall_s = time.perf_counter() - wall0
    print(f"{n} episodes loaded, checked and hashed: {wall_s:.2f} s wall, {t_large:.2f} s CPU")
    ratio = t_large / max(t_small, 1e-3)
    print(f"10,000 episodes: {t_small:.2f} s CPU; ratio 100k/10k: {ratio:.1f}")


if __name__ == "__main__":  # pragma: no cover
    _main()
