"""Goal sequences as units of work of an evaluation run (issue #28, GOAT-Bench-style).

A *unit* is what one worker runs and the runner records in one go: an episode (one record), or
a sequence (:class:`openfmnav.envs.sim.sequences.SequenceEpisode`, or any object with
``sequence_id``, ``goals`` and ``goal_episode(i, start)``), whose goals run in order in one
house, each starting at the true pose where the goal before stopped, one record per goal.

Record shape of a sequence (one ordinary episode record per goal, so every per-episode tool
reads them), with these fields added:

``sequence_id`` (str), ``goal_index`` (int, 0-based; ``episode_id`` is
``<sequence_id>-gNN``), ``n_goals`` (int), ``memory`` (bool: the agent began this goal with
the map of the goals before, through ``new_task``; False for the first goal, under
``--ablate memory`` and for agents without ``new_task``), ``seen_before`` (bool: a target
instance of this goal was in view and near enough to be detectable during an earlier goal of
the sequence; simulator truth, see :func:`near_instances`; None for a goal that never ran),
``instances_seen_near`` (the sequence's target instances in view near during this goal),
``shortest_path_m`` (m, the shortest path from this goal's start, where the goal before
ended, to a view point of a target: the SPL's denominator), ``repeat_of`` and
``seen_before_likely`` (the split's annotations of the goal).

All goals of a sequence are appended together once it ends. A goal that raises is recorded as
an error and the goals after it as errors too ("not run"): the sequence has a record for every
goal. On ``--resume`` (:func:`take_out_partial`) a sequence with records for only some goals
(the run was killed while writing them) or, with ``retry_errors``, one with an errored goal is
taken out whole (its records move to ``errors.jsonl``) and run again from its first goal, so no
half sequence is ever counted.

``--ablate memory`` (:data:`MEMORY_ABLATION`): the agent is reset (empty map) at every goal,
still starting where the goal before stopped. It is refused for runs that are not of sequences
(:func:`check_units`).
"""

from __future__ import annotations

import logging
import traceback
from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from openfmnav.eval.episode_run import (
    DETECTABLE_RANGE_M,
    VISIBLE_SHARE,
    StepCallback,
    episode_id,
    episode_seed,
    error_record,
    run_episode,
)

if TYPE_CHECKING:
    from openfmnav.eval.records import RunDir

log = logging.getLogger(__name__)

#: The ablation that resets the agent at every goal of a sequence (no memory across goals).
MEMORY_ABLATION = "memory"
#: Error text of the goals after a goal that raised.
NOT_RUN = "not run: an earlier goal of the sequence failed"
#: ``taken_out`` of the records a resume moves to ``errors.jsonl`` with their sequence.
PARTIAL = "its sequence was cut off or errored part way and is run again whole"


def is_sequence(unit: Any) -> bool:
    """Whether a unit of work is a goal sequence (duck-typed, so tests can use toy ones)."""
    return all(hasattr(unit, a) for a in ("sequence_id", "goals", "goal_episode"))


def goal_id(seq: Any, index: int) -> str:
    """``episode_id`` of goal ``index`` of ``seq``, as :meth:`SequenceEpisode.goal_episode`
    names it."""
    return f"{seq.sequence_id}-g{int(index):02d}"


def unit_ids(unit: Any) -> list[str]:
    """The record ids a unit writes: its goals' for a sequence, else its episode id."""
    if is_sequence(unit):
        return [goal_id(unit, i) for i in range(len(unit.goals))]
    return [episode_id(unit)]


def check_units(units: Sequence[Any], ablations: Iterable[str]) -> bool:
    """Check that a run is all episodes or all sequences; return whether it is of sequences.

    Raises
    ------
    ValueError
        Sequences mixed with single episodes, or ``memory`` ablated in a run of episodes.
    """
    kinds = {is_sequence(u) for u in units}
    if len(kinds) > 1:
        raise ValueError("a run is of single episodes or of goal sequences, not of both")
    sequences = kinds == {True}
    if MEMORY_ABLATION in set(ablations) and not sequences:
        raise ValueError(
            "--ablate memory (reset the map at every goal) needs a run of goal sequences "
            "(--episodes sim-seq or a sequence file), not of single episodes"
        )
    return sequences


def as_records(result: Mapping[str, Any] | Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """A unit's result (one record, or a sequence's list of records) as a list."""
    if isinstance(result, Mapping):
        return [dict(result)]
    return [dict(r) for r in result]


def unit_error(
    run_seed: int, unit: Any, exc: BaseException | str, tb: str = ""
) -> dict[str, Any] | list[dict[str, Any]]:
    """The error record(s) of a unit that raised or whose worker died: one per goal of a
    sequence (each with its sequence fields), else :func:`error_record`."""
    if not is_sequence(unit):
        return error_record(unit, episode_seed(run_seed, episode_id(unit)), exc, tb)
    out = []
    for i in range(len(unit.goals)):
        ep = unit.goal_episode(i, _first_start(unit))
        rec = error_record(ep, episode_seed(run_seed, episode_id(ep)), exc, tb)
        out.append(_goal_fields(rec, unit, i, seen_before=None, memory=False, seen_now=set()))
    return out


def _first_start(seq: Any) -> tuple[float, float, float]:
    """The sequence's start pose (x_m, y_m, yaw_rad): a valid start for any goal's episode."""
    pos = seq.start_position
    return (float(pos[0]), float(pos[1]), float(seq.start_yaw_rad))


# ----------------------------------------------------------------------------------------------
# Running one sequence


def near_instances(
    obs: Any, candidates: Iterable[int], range_m: float = DETECTABLE_RANGE_M
) -> set[int]:
    """Instances of ``candidates`` in view and near enough to be detectable in ``obs``.

    The test of :func:`openfmnav.eval.episode_run._target_near`, per instance: its pixels cover at
    least :data:`~openfmnav.eval.worker.VISIBLE_SHARE` of the frame and their median depth is
    at most ``range_m`` (m). Ground truth (the semantic frame), never shown to the agent.
    """
    sem = getattr(obs, "semantic", None)
    cand = np.fromiter((int(c) for c in candidates), np.int64)
    if sem is None or cand.size == 0:
        return set()
    ids = np.asarray(sem.instance_ids)
    depth = np.asarray(getattr(obs, "depth_m", np.zeros(0)))
    if ids.size == 0 or depth.shape != ids.shape:
        return set()
    hit = np.isin(ids, cand)  # most frames show no candidate: one pass, then only the few
    if not hit.any():
        return set()
    vals, counts = np.unique(ids[hit], return_counts=True)
    out: set[int] = set()
    for v, n in zip(vals.tolist(), counts.tolist(), strict=True):
        if n < VISIBLE_SHARE * ids.size:
            continue
        d = depth[ids == v]
        d = d[np.isfinite(d) & (d > 0)]
        if d.size and float(np.median(d)) <= range_m:
            out.add(int(v))
    return out


def _goal_fields(
    rec: dict[str, Any],
    seq: Any,
    index: int,
    *,
    seen_before: bool | None,
    memory: bool,
    seen_now: set[int],
) -> dict[str, Any]:
    """``rec`` with the sequence fields of the module docstring."""
    goal = seq.goals[index]
    metrics = rec.get("metrics") or {}
    shortest = metrics.get("shortest_m")
    if shortest is None and index == 0:  # the split's geodesic distance, for the first goal
        shortest = (getattr(seq, "info", None) or {}).get("geodesic_distance")
    rec.update(
        {
            "sequence_id": str(seq.sequence_id),
            "goal_index": int(index),
            "n_goals": len(seq.goals),
            "memory": bool(memory),
            "seen_before": seen_before,
            "instances_seen_near": sorted(seen_now),
            "shortest_path_m": None if shortest is None else round(float(shortest), 3),
            "repeat_of": getattr(goal, "repeat_of", None),
            "seen_before_likely": bool(getattr(goal, "seen_before_likely", False)),
        }
    )
    return rec


def _end_pose(env: Any, rec: Mapping[str, Any]) -> tuple[float, float, float]:
    """Where the goal ended: the environment's true pose (exact), else the record's last
    trajectory point (the true pose rounded to mm)."""
    pose = getattr(env, "pose", None)
    if pose is not None and hasattr(pose, "x_m"):
        return (float(pose.x_m), float(pose.y_m), float(pose.yaw_rad))
    x, y, yaw = rec["trajectory"][-1][:3]
    return (float(x), float(y), float(yaw))


class _SeenNear:
    """``on_step`` of a goal: collects the watched instances in view near (then chains)."""

    def __init__(self, watch: set[int], then: StepCallback | None) -> None:
        self.watch, self.then = watch, then
        self.seen: set[int] = set()

    def __call__(
        self, t: int, obs: Any, action: Any, info: Any, env_info: Mapping[str, Any], agent: Any
    ) -> None:
        self.seen.update(near_instances(obs, self.watch))
        if self.then is not None:
            self.then(t, obs, action, info, env_info, agent)


def run_sequence(
    env: Any,
    agent: Any,
    seq: Any,
    *,
    run_seed: int = 0,
    memory: bool = True,
    on_step: StepCallback | None = None,
    max_steps: int = 100_000,
) -> list[dict[str, Any]]:
    """Run the goals of ``seq`` in order and return one record per goal (module docstring).

    Parameters
    ----------
    env, agent
        As for :func:`openfmnav.eval.worker.run_episode`; the environment is reset at every
        goal with the goal's episode, which starts where the goal before ended.
    seq : SequenceEpisode
    run_seed : int
        Goal ``i``'s seed is :func:`episode_seed` of the run seed and its episode id.
    memory : bool
        Keep the agent's map between goals (``new_task``, through
        :class:`openfmnav.agent.memory.ContinuingAgent`); False resets it at every goal. An
        agent without ``new_task`` (the baselines) is reset at every goal either way.
    on_step : callable, optional
        Passed on to :func:`run_episode` (the parent-death check of pool workers).
    max_steps : int
        Safety bound per goal.

    Returns
    -------
    list of dict
        One record per goal, in order. A goal that raised is an error record and every later
        goal an error record saying it did not run; nothing propagates.
    """
    from openfmnav.agent.memory import ContinuingAgent

    keeps = bool(memory) and callable(getattr(agent, "new_task", None))
    watch = {int(t) for g in seq.goals for t in g.targets}
    seen: set[int] = set()  # target instances seen near during the goals so far
    start: tuple[float, float, float] | None = None
    out: list[dict[str, Any]] = []
    for i, goal in enumerate(seq.goals):
        episode = seq.goal_episode(i, start)
        seed = episode_seed(run_seed, episode_id(episode))
        seen_before = bool({int(t) for t in goal.targets} & seen)
        step = _SeenNear(watch, on_step)
        now = step.seen
        continues = keeps and i > 0
        run_agent = ContinuingAgent(agent) if continues else agent
        try:
            # Goals after the first go on with the robot's odometry (a simulator that has the
            # option: SimEnv), memory or not; only the agent's map is what memory keeps.
            more = {"continue_sensors": True} if i > 0 and _continues_sensors(env) else None
            rec = run_episode(
                env,
                run_agent,
                episode,
                seed=seed,
                on_step=step,
                max_steps=max_steps,
                reset_options=more,
            )
        except Exception as exc:  # noqa: BLE001 - recorded as the goal's error, see docstring
            log.warning("sequence %s goal %d failed: %s", seq.sequence_id, i, exc)
            rec = error_record(episode, seed, exc, traceback.format_exc())
            out.append(
                _goal_fields(rec, seq, i, seen_before=seen_before, memory=continues, seen_now=now)
            )
            out.extend(
                _goal_fields(
                    error_record(
                        seq.goal_episode(j, _first_start(seq)),
                        episode_seed(run_seed, goal_id(seq, j)),
                        NOT_RUN,
                    ),
                    seq,
                    j,
                    seen_before=None,
                    memory=False,
                    seen_now=set(),
                )
                for j in range(i + 1, len(seq.goals))
            )
            return out
        out.append(
            _goal_fields(rec, seq, i, seen_before=seen_before, memory=continues, seen_now=now)
        )
        seen |= now
        start = _end_pose(env, rec)
    return out


# ----------------------------------------------------------------------------------------------
# Resume


def take_out_partial(
    run_dir: RunDir, done: list[dict[str, Any]], units: Sequence[Any]
) -> list[dict[str, Any]]:
    """Move the records of sequences recorded only in part to ``errors.jsonl``; return the rest.

    ``done`` is what :meth:`RunDir.open` returned (the whole of ``episodes.jsonl``, errored
    records already taken out when retrying). A sequence some but not all of whose goals have
    a record is run again whole: its records are appended to ``errors.jsonl`` (marked
    ``taken_out``; nothing is lost) before ``episodes.jsonl`` is rewritten without them.
    """
    have = {str(r.get("episode_id")) for r in done}
    partial: set[str] = set()
    for u in units:
        if not is_sequence(u):
            continue
        ids = unit_ids(u)
        got = [i for i in ids if i in have]
        if got and len(got) < len(ids):
            partial.update(got)
    if not partial:
        return done
    moved = [dict(r, taken_out=PARTIAL) for r in done if str(r.get("episode_id")) in partial]
    kept = [r for r in done if str(r.get("episode_id")) not in partial]
    # errors.jsonl first: if the rewrite fails, the records are in both files, never in neither.
    run_dir._rewrite_lines(run_dir.errors_file, moved, append=True)
    run_dir._rewrite_lines(run_dir.records_file, kept, append=False)
    n_seq = len({str(r.get("sequence_id")) for r in moved})
    log.info("resume: %d sequence(s) recorded in part will run again whole", n_seq)
    return kept


def _continues_sensors(env: Any) -> bool:
    """Whether ``env`` takes the ``continue_sensors`` reset option (the embedded simulator)."""
    from openfmnav.envs.sim.env import SimEnv

    return isinstance(getattr(env, "unwrapped", env), SimEnv)
