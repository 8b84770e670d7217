"""The decision constants' data file (openfmnav.tuning): complete, read once each, and the only
home of the decision packages' module-level numbers."""

from __future__ import annotations

import ast
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

from openfmnav import tuning
from openfmnav.tuning import ORIGINS, entries, hand_table, tuned, tuned_int

SRC = Path(tuning.__file__).resolve().parents[1]  # src/openfmnav
DATA = Path(tuning.__file__).with_name(tuning.DATA_FILE)
DECISION_PACKAGES = (
    "agent",
    "verification",
    "foundation/backends",
    "language",
    "exploration",
    "planning",
    "mapping",
)
_READ = re.compile(r"\btuned(?:_int)?\(\s*\"([^\"]+)\"\s*\)")

# Module-level numbers in the decision packages that are not decisions, with the reason.
ALLOWED: dict[tuple[str, str], str] = {
    ("agent/state.py", "MAX_FALLBACK_DETAILS"): "size of a record (details kept), no decision",
    ("verification/geometry.py", "MAX_POINTS"): "compute budget: mask points subsampled",
    ("mapping/relocalize.py", "MAX_POINTS"): "compute budget: frame points subsampled",
    ("foundation/backends/encoder.py", "_SMALL_BATCH"): "compute: encoder batch size",
    ("planning/collision.py", "STEP_CHECK_FRACTIONS"): "sampling: no gap between body checks",
    ("planning/collision.py", "MARK_SAMPLE_CELLS"): "sampling: every cell under a mark is hit",
    ("planning/field.py", "START_NEIGHBOURHOOD_CELLS"): "geometry: the 8-neighbourhood",
    ("planning/field.py", "DESCENT_MAX_STEPS_PER_CELL"): "guard against a malformed field",
    ("planning/goals.py", "POINT_KEY_DECIMALS"): "cache key rounding (centimetres)",
    ("planning/planner.py", "IN_REGION_M"): "numeric tolerance for a zero distance",
    ("planning/recovery.py", "BREADCRUMB_REACH_M"): "absorbs rounding of repeated poses",
    ("planning/sight.py", "SIGHT_CROP_PAD_CELLS"): "compute: crop margin of a sight line",
    ("planning/sight.py", "STOP_LEVEL_DECIMALS"): "rounding so equal stop levels collapse",
    ("planning/sight.py", "LEVEL_TOLERANCE_TILT_STEPS"): "quantisation: half a whole tilt step",
    # The oracle backends simulate models (like foundation/profiles.py the detector): their
    # numbers are data about the simulator, not decisions of the agent.
    ("foundation/backends/oracle.py", "MATCH_SCORE"): "simulated detector score",
    ("foundation/backends/oracle.py", "ATTRIBUTE_MISMATCH_SCORE"): "simulated detector score",
    ("foundation/backends/oracle.py", "FALSE_POSITIVE_SCORES"): "simulated detector scores",
    ("foundation/backends/oracle.py", "VERIFY_NONTARGET_ERROR"): "simulated VerifyVLM error",
    ("foundation/backends/oracle.py", "VERIFY_TARGET_ERROR"): "simulated VerifyVLM error",
    ("mapping/grid.py", "SIGHT_SAMPLES_PER_CELL"): "sampling: no cell a sight line crosses missed",
    ("mapping/grid.py", "SIGHT_SKIP_END_CELLS"): "geometry: one cell of projection noise",
    ("mapping/label_queries.py", "LABELS_IN_SIGHT_SAMPLES"): "compute: cells of a label tried",
    ("mapping/persist.py", "MAP_VERSION"): "the saved map's file format version",
    ("mapping/persist.py", "ORIGIN_TOLERANCE_M"): "numeric tolerance: recomputed origins round",
    ("mapping/projection.py", "_NO_EXTENT"): "a sentinel value, not a number",
    ("mapping/score_fusion.py", "MAX_MASK_PIXELS"): "compute: mask pixels subsampled",
    ("mapping/score_fusion.py", "VIEW_MEMORY"): "size of a record (views kept per label)",
}
# Decision numbers still to move into decisions.yaml (none now; the test fails while a listed
# one remains bare or once it has moved, so this list cannot go stale).
PENDING: set[tuple[str, str]] = set()


def _is_bare_number(value: ast.expr) -> bool:
    """A numeric literal expression (``0.5``, ``-1``, ``(1, 2)``, ``math.log(0.9 / 0.3)``): a
    number and no name but a called function's; not drawn from ``tuned()`` or another
    constant."""
    called = set()
    for n in ast.walk(value):
        if isinstance(n, ast.Call):
            f = n.func
            while isinstance(f, ast.Attribute):
                called.add(id(f))
                f = f.value
            called.add(id(f))
    number = False
    for n in ast.walk(value):
        if isinstance(n, (ast.Name, ast.Attribute)) and id(n) not in called:
            return False
        if isinstance(n, ast.Name) and n.id in ("tuned", "tuned_int"):
            return False
        if isinstance(n, ast.Constant) and type(n.value) in (int, float):
            number = True
    return number


def _bare_constants(source: str) -> list[str]:
    """Names of the module-level assignments of ``source`` whose value is a bare number."""
    names = []
    for stmt in ast.parse(source).body:
        if isinstance(stmt, ast.Assign):
            targets, value = stmt.targets, stmt.value
        elif isinstance(stmt, ast.AnnAssign) and stmt.value is not None:
            targets, value = [stmt.target], stmt.value
        else:
            continue
        if _is_bare_number(value):
            names += [t.id for t in targets if isinstance(t, ast.Name)]
    return names


def _package_sources() -> dict[str, str]:
    return {
        str(p.relative_to(SRC)): p.read_text(encoding="utf-8")
        for p in sorted(SRC.rglob("*.py"))
        if "tuning" not in p.relative_to(SRC).parts
    }


def test_every_entry_is_complete() -> None:
    es = entries()
    assert len(es) >= 40
    for key, e in es.items():
        assert e.key == key and re.fullmatch(r"[a-z_]+\.[a-z0-9_]+", key), key
        assert type(e.value) in (int, float), key
        assert e.origin in ORIGINS, key
        assert len(e.source) > 10 and "\n" not in e.source, key
        assert len(e.decides) > 10 and "\n" not in e.decides, key
    # A sweep or a fit says what it was measured on; swept values name the values tried.
    for e in es.values():
        if e.origin == "swept":
            assert re.search(r"\d.*,.*\d", e.source), e.key


def test_no_key_written_twice() -> None:
    # safe_load keeps the last of two equal keys silently; count them in the text itself.
    written = re.findall(r"^([a-z_]+\.[a-z0-9_]+):\s*$", DATA.read_text("utf-8"), flags=re.M)
    assert len(written) == len(set(written)) == len(entries())


def test_every_key_is_read_exactly_once() -> None:
    reads: dict[str, list[str]] = {}
    for rel, text in _package_sources().items():
        for key in _READ.findall(text):
            reads.setdefault(key, []).append(rel)
    assert set(reads) == set(entries()), (
        f"read but not in the file: {sorted(set(reads) - set(entries()))}; "
        f"in the file but read nowhere (dead): {sorted(set(entries()) - set(reads))}"
    )
    twice = {k: v for k, v in reads.items() if len(v) > 1}
    assert not twice, f"one number read in two places: {twice}"
    # The key's module is the module that reads it.
    for key, (rel,) in reads.items():
        assert Path(rel).stem == key.split(".")[0], (key, rel)


def test_decision_packages_have_no_bare_numbers() -> None:
    found = {
        (rel, name)
        for rel, text in _package_sources().items()
        if rel.startswith(tuple(p + "/" for p in DECISION_PACKAGES))
        for name in _bare_constants(text)
    }
    unlisted = found - set(ALLOWED) - PENDING
    assert not unlisted, f"module-level numbers not drawn from tuned(): {sorted(unlisted)}"
    stale = (set(ALLOWED) | PENDING) - found
    assert not stale, f"listed but no longer a bare number (drop from the list): {sorted(stale)}"
    assert not set(ALLOWED) & PENDING


def test_scan_sees_the_forms_it_must() -> None:
    src = (
        "A = 0.5\nB: int = -3\nC = (1, 2)\nD = math.log(0.9 / 0.3)\nE = tuned('x.y')\n"
        "F = A * 2\nG = 'text'\nH = tuned_int('x.z') + 1\n"
    )
    assert _bare_constants(src) == ["A", "B", "C", "D"]


def test_values_match_the_constants_that_read_them() -> None:
    from openfmnav.foundation.backends import need_ranker
    from openfmnav.planning import controller, goals
    from openfmnav.verification import verifier

    assert need_ranker.ALSO_NEEDS_DISCOUNT == 0.06
    assert goals.OBJECT_KEY_CENTRE_CELLS == 5 and isinstance(goals.OBJECT_KEY_CENTRE_CELLS, int)
    assert controller.LOOK_AHEAD_STEPS == (1, 2)
    # Derived numbers: the same floats as the literals they replaced.
    assert math.log(0.9 / 0.3) == verifier.VLM_YES and math.log(0.1 / 0.7) == verifier.VLM_NO
    assert (1.0 - verifier.FRAME_MARGIN_X, 1.0 - verifier.FRAME_MARGIN_Y) == (0.9, 0.95)
    assert tuned("need_ranker.phrase_weight") + tuned("need_ranker.sentence_weight") == 1.0


def test_the_proposers_numbers_have_one_home_each() -> None:
    from openfmnav.config import AgentConfig, EmbeddingProposeConfig
    from openfmnav.foundation.backends import embedding_proposer, proposal_places, proposal_ranking

    deferred = EmbeddingProposeConfig.DEFERRED_SCORES
    # The place steps: the unit, this file's second step, the config class's deferred third.
    steps = proposal_places.PLACE_STEPS
    assert steps == (1.0, 0.75, deferred["third_place_step"])
    assert proposal_places.GUESS_POOL == 12 and isinstance(proposal_places.GUESS_POOL, int)
    # A handheld's places wait behind a device that stays put at the agent's commit fraction.
    assert proposal_places.HANDHELD_BEHIND == AgentConfig().proposal_commit_fraction == 0.6
    assert embedding_proposer._MIN_PROPOSAL_SCORE == proposal_ranking.MIN_PROPOSAL_SCORE == 0.35
    # What the config class holds is not written again here.
    for key in deferred:
        assert not any(k.endswith("." + key) for k in entries()), key


def test_verifier_rates_are_the_oracle_verifiers() -> None:
    # "derived": the verifier weighs a VerifyVLM answer by the oracle VerifyVLM's error rates.
    from openfmnav.foundation.backends import oracle

    assert tuned("verifier.vlm_target_no_rate") == oracle.VERIFY_TARGET_ERROR
    assert tuned("verifier.vlm_lookalike_yes_rate") == oracle.VERIFY_NONTARGET_ERROR


def test_lookup_errors_name_the_key_and_the_file() -> None:
    with pytest.raises(KeyError, match=r"no tuned number 'planner\.nope' in .*decisions\.yaml"):
        tuned("planner.nope")
    with pytest.raises(TypeError, match="object_retry_steps = 60 .* is an int"):
        tuned("contracts.object_retry_steps")
    with pytest.raises(TypeError, match="lexical_weight = 0.15 .* is a float"):
        tuned_int("need_ranker.lexical_weight")
    assert tuned_int("contracts.object_retry_steps") == 60


@pytest.mark.parametrize(
    ("raw", "message"),
    [
        ({"value": 1.0, "origin": "hand", "source": "s"}, "must have exactly"),
        ({"value": "1e-9", "origin": "hand", "source": "s", "decides": "d"}, "not a number"),
        ({"value": True, "origin": "hand", "source": "s", "decides": "d"}, "not a number"),
        ({"value": 1.0, "origin": "guessed", "source": "s", "decides": "d"}, "origin 'guessed'"),
        ({"value": 1.0, "origin": "hand", "source": " ", "decides": "d"}, "source must be"),
    ],
)
def test_bad_entries_are_refused(raw: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        tuning._entry("m.k", raw, "decisions.yaml")


def test_hand_table_lists_the_hand_entries() -> None:
    table = hand_table()
    hand = [e for e in entries().values() if e.origin == "hand"]
    first = table.splitlines()[0]
    assert first.startswith(f"{len(hand)} of {len(entries())} decision constants")
    rows = [line for line in table.splitlines() if line.startswith("| `")]
    assert [r.split("`")[1] for r in rows] == [e.key for e in hand]
    assert "need_ranker.also_needs_discount" not in table  # swept, not by hand
    out = subprocess.run(
        [sys.executable, "-m", "openfmnav.tuning"], capture_output=True, text=True, check=True
    )
    assert out.stdout == table
