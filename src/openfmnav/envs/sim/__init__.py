"""The embedded household simulator: procedural houses rendered with MuJoCo.

* :mod:`~openfmnav.envs.sim.catalog`: object categories, colours and shapes.
* :mod:`~openfmnav.envs.sim.house`: ``generate_house(seed) -> House`` (with
  :mod:`~openfmnav.envs.sim.layout` for rooms, doors, walls and
  :mod:`~openfmnav.envs.sim.furnish` for furniture).
* :mod:`~openfmnav.envs.sim.navigation`: navigability, collisions, geodesics, view points.
* :mod:`~openfmnav.envs.sim.builder` / :mod:`~openfmnav.envs.sim.render`: MuJoCo model and
  offscreen RGB-D + instance rendering.
* :mod:`~openfmnav.envs.sim.episodes`: ``Episode``, ``load_episodes("sim-val")``.
* :class:`SimEnv`: the Gymnasium-style environment;
  :mod:`~openfmnav.envs.sim.shortest_path`: a privileged shortest-path follower;
  :mod:`~openfmnav.envs.sim.make_split`: regenerates the shipped ``sim-val`` split.

Importing this package does not import MuJoCo; that happens when a house is first built.
"""

from __future__ import annotations

from openfmnav.envs.sim.catalog import CATEGORIES, HM3D_CATEGORIES
from openfmnav.envs.sim.env import SimEnv
from openfmnav.envs.sim.episodes import Episode, load_episodes, save_episodes
from openfmnav.envs.sim.house import House, SceneObject, generate_house

__all__ = [
    "CATEGORIES",
    "HM3D_CATEGORIES",
    "Episode",
    "House",
    "SceneObject",
    "SimEnv",
    "generate_house",
    "load_episodes",
    "save_episodes",
]
