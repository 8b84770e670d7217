"""Goal sequences as a Gymnasium environment: the next goal is handed out after a STOP.

``import openfmnav.envs`` registers ``"openfmnav/ObjectNavSequence-v0"`` (entry point
:class:`SequenceNavEnv`)::

    env = gymnasium.make("openfmnav/ObjectNavSequence-v0", sequences="sim-seq:0")
    obs, info = env.reset(seed=0)          # obs["instruction"]: goal 0
    obs, reward, terminated, truncated, info = env.step(0)   # STOP: goal 0 is scored ...
    info["goal_done"], info["metrics"], obs["instruction"]   # ... and goal 1 begins here

One Gymnasium episode is one :class:`~openfmnav.envs.sim.sequences.SequenceEpisode`. The goal
ends at STOP or at its step budget (``sim.max_steps`` per goal); the simulator scores it
(Habitat Success, SPL, ... as for one episode) and, unless it was the last goal, starts the
next goal in the same house from the very pose the agent ended at (the house stays loaded; the
camera tilt returns to level and the goal's step counter to 0, as at the start of a goal of
``openfmnav session``; sensor errors, when configured, are drawn afresh per goal). The step
that ends the last goal ends the episode: ``terminated`` if
it was a STOP, ``truncated`` if the budget ran out.

Info keys (besides the simulator's ``collision``, ``distance_to_goal_m``, ``step`` and
``episode``, which describe the goal of the returned observation):

``sequence_id`` (str), ``goals`` (int, goals in the sequence), ``goal_index`` (int, 0-based: the
goal the returned observation and its ``instruction`` belong to), ``goal_done`` (bool: this
step ended a goal). When ``goal_done``: ``ended_goal_index`` (int), ``metrics`` and
``nearby_objects`` of the ended goal (as the single-goal env's final info), ``ended_episode``
(the ended goal's episode dict) and ``results`` (list of the metrics of every goal ended so
far, in order). After a goal that was not the last, ``new_goal`` is True and ``episode`` and
``distance_to_goal_m`` are the next goal's.

With the library's agent, keep one agent for the whole sequence: ``agent.reset(first)``, then
``agent.new_task(obs["instruction"])`` after every ``goal_done`` step that did not end the
episode (the agent keeps its map of the house).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from openfmnav.envs.gym import SEQUENCE_ENV_ID, ObjectNavEnv
from openfmnav.types import Action


def load_sequence_source(source: str | Sequence[Any]) -> list[Any]:
    """The sequences ``source`` names: a shipped split (``"sim-seq"``), a sequence file,
    ``"SPLIT:N"`` (sequence N, 0-based, of that split or file) or a list of
    :class:`~openfmnav.envs.sim.sequences.SequenceEpisode` (or their dicts).

    Raises
    ------
    ValueError
        An empty list, an index out of range, or what
        :func:`~openfmnav.envs.sim.sequences.load_sequences` refuses.
    """
    from pathlib import Path

    from openfmnav.envs.sim.sequences import SEQUENCE_SPLITS, SequenceEpisode, load_sequences

    if isinstance(source, str):
        name, sep, index = source.rpartition(":")
        if source in SEQUENCE_SPLITS or Path(source).exists() or not (sep and index.isdigit()):
            return load_sequences(source)
        seqs = load_sequences(name)
        if int(index) >= len(seqs):
            raise ValueError(f"sequences {source!r}: {name} has sequences 0-{len(seqs) - 1}")
        return [seqs[int(index)]]
    items: list[Any] = list(source)
    out = [s if isinstance(s, SequenceEpisode) else SequenceEpisode.from_dict(s) for s in items]
    if not out:
        raise ValueError("no sequences to draw from")
    return out


class SequenceNavEnv(ObjectNavEnv):
    """Gymnasium face of goal sequences in the embedded simulator (see the module docstring).

    Parameters
    ----------
    config : SimConfig, mapping or None
        As for :class:`~openfmnav.envs.gym.ObjectNavEnv`; ``max_steps`` is each goal's budget.
    sequences : str or sequence of SequenceEpisode
        What ``reset`` draws from (:func:`load_sequence_source`); default ``"sim-seq"``.
    render_mode : None
        No render modes.

    Observation and action spaces are :class:`ObjectNavEnv`'s; ``instruction`` is the current
    goal's. ``reset(options=...)`` takes ``{"sequence": SequenceEpisode or its dict}`` or
    ``{"sequence_id": str}``; without either it draws a sequence with ``self.np_random``.
    """

    def __init__(
        self,
        config: Any = None,
        sequences: str | Sequence[Any] = "sim-seq",
        render_mode: str | None = None,
    ) -> None:
        super().__init__(config=config, episodes=[], render_mode=render_mode)
        self._source = sequences
        self._sequences: list[Any] | None = None
        self.sequence: Any = None  # the current SequenceEpisode
        self.goal_index = 0
        self._results: list[dict[str, Any]] = []
        self._over = True

    def sequences(self) -> list[Any]:
        """The sequences ``reset`` draws from (loaded on first use)."""
        if self._sequences is None:
            self._sequences = load_sequence_source(self._source)
        return self._sequences

    def _info(self, info: dict[str, Any]) -> dict[str, Any]:
        out = {k: v for k, v in info.items() if k != "observation"}
        out.update(
            sequence_id=self.sequence.sequence_id,
            goals=len(self.sequence.goals),
            goal_index=self.goal_index,
        )
        return out

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        from openfmnav.envs.sim.sequences import SequenceEpisode

        super(ObjectNavEnv, self).reset(seed=seed)  # seeds self.np_random (gymnasium.Env)
        options = dict(options or {})
        unknown = set(options) - {"sequence", "sequence_id"}
        if unknown:
            raise ValueError(
                f"unknown reset option(s) {sorted(unknown)} (allowed: 'sequence', 'sequence_id')"
            )
        seq = options.get("sequence")
        if seq is None and "sequence_id" in options:
            wanted = str(options["sequence_id"])
            found = [s for s in self.sequences() if s.sequence_id == wanted]
            if not found:
                raise ValueError(f"no sequence with id {wanted!r}")
            seq = found[0]
        if seq is None:
            seqs = self.sequences()
            seq = seqs[int(self.np_random.integers(len(seqs)))]
        if isinstance(seq, Mapping):
            seq = SequenceEpisode.from_dict(seq)
        if not isinstance(seq, SequenceEpisode):
            raise ValueError(
                f"options['sequence'] must be a SequenceEpisode, got {type(seq).__name__}"
            )
        self.sequence, self.goal_index, self._results = seq, 0, []
        obs, info = self.sim.reset(seed=seed, options={"episode": seq.goal_episode(0)})
        self.observation = obs
        self._over = False
        out = self._info(info)
        out.update(goal_done=False, new_goal=True)
        return self._obs(obs), out

    def step(self, action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        if self._over:
            raise RuntimeError("the sequence is over (or not started): call reset() first")
        obs, reward, terminated, truncated, info = self.sim.step(Action(int(action)))
        if not (terminated or truncated):
            self.observation = obs
            out = self._info(info)
            out.update(goal_done=False, new_goal=False)
            return self._obs(obs), float(reward), False, False, out
        ended = self.goal_index
        self._results.append(dict(info["metrics"]))
        out = self._info(info)
        out.update(
            goal_done=True,
            ended_goal_index=ended,
            ended_episode=info["episode"],
            results=[dict(m) for m in self._results],
            new_goal=False,
        )
        if ended + 1 >= len(self.sequence.goals):
            self._over = True
            self.observation = obs
            return self._obs(obs), float(reward), bool(terminated), bool(truncated), out
        # The next goal, in the same house, from exactly where the agent is (its true pose).
        pose = self.sim.pose
        self.goal_index = ended + 1
        episode = self.sequence.goal_episode(self.goal_index, (pose.x_m, pose.y_m, pose.yaw_rad))
        obs, start = self.sim.reset(options={"episode": episode, "continue_sensors": True})
        self.observation = obs
        out.update(
            goal_index=self.goal_index,
            new_goal=True,
            episode=start["episode"],
            distance_to_goal_m=start["distance_to_goal_m"],
            step=0,
            collision=bool(info.get("collision", False)),
        )
        return self._obs(obs), float(reward), False, False, out


__all__ = ["SEQUENCE_ENV_ID", "SequenceNavEnv", "load_sequence_source"]
