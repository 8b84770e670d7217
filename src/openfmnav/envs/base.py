"""The environment contract every simulator adapter (and a real robot wrapper) follows.

Gymnasium's API: ``reset(*, seed=None, options=None) -> (obs, info)`` and
``step(action) -> (obs, reward, terminated, truncated, info)``, with observations of type
:class:`~openfmnav.types.Observation`.

``info`` keys shared by all environments (others may be added):

* ``"collision"`` (bool): the last MOVE_FORWARD was blocked and the agent did not move.
* ``"distance_to_goal_m"`` (float): geodesic distance to the nearest view point of any target.
* ``"episode"`` (dict): the episode being run (its JSON record, see ``envs.sim.episodes``).
* at the end of an episode, ``"metrics"`` (dict): success, success_1m, spl, soft_spl,
  distance_to_goal_m, path_length_m, steps.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

from openfmnav.types import Action, Observation


@runtime_checkable
class NavEnv(Protocol):
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]: ...

    def step(
        self, action: Action | int
    ) -> tuple[Observation, float, bool, bool, dict[str, Any]]: ...

    def close(self) -> None: ...
