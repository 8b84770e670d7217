"""What a remembered map counts as searched for a goal (``VSSM.last_seen`` / ``search_from``)."""

import numpy as np

from openfmnav.config import Config
from openfmnav.envs.boxworld import BoxWorld, BoxWorldEnv
from openfmnav.exploration import find_frontiers
from openfmnav.mapping import VSSM
from openfmnav.types import Action, CameraIntrinsics, Pose

K = CameraIntrinsics(160, 120, 79.0)


def _turned_around():
    """A closed 4 x 4 m room seen all round from its middle: nothing left to explore."""
    cfg = Config()
    env = BoxWorldEnv(BoxWorld(0.0, 4.0, 0.0, 4.0), Pose(2.0, 2.0, 0.0), K)
    obs, _ = env.reset()
    vssm = VSSM(cfg.map, center_xy=obs.pose.xy)
    for _ in range(12):
        vssm.update(obs, [])
        obs, *_ = env.step(Action.TURN_LEFT)
    return cfg, env, vssm, obs


def test_cells_are_stamped_with_the_step_they_were_last_seen_at():
    _cfg, _env, vssm, _obs = _turned_around()
    seen = vssm.last_seen[vssm.explored]
    assert seen.min() >= 1 and seen.max() == vssm.steps == 12
    assert (vssm.last_seen[~vssm.explored] == 0).all()


def test_a_new_search_brings_back_frontiers_in_a_fully_explored_room():
    cfg, _env, vssm, obs = _turned_around()
    assert find_frontiers(vssm, obs.pose, cfg.exploration) == []  # the room is done
    vssm.search_from = vssm.steps + 1  # a goal whose labels were never asked for here
    vssm.update(obs, [])  # one more view: only what it sees is searched
    fronts = find_frontiers(vssm, obs.pose, cfg.exploration)
    assert fronts, "the part of the room not seen since the new search began is a frontier"
    vssm.search_from = None
    assert find_frontiers(vssm, obs.pose, cfg.exploration) == []


def test_last_seen_survives_export_and_a_file_without_it_still_loads():
    _cfg, _env, vssm, obs = _turned_around()
    arrays, meta = vssm.export_state()
    other = VSSM(Config().map, center_xy=obs.pose.xy)
    other.import_state(dict(arrays), dict(meta))
    assert np.array_equal(other.last_seen, vssm.last_seen)
    old = {k: v for k, v in arrays.items() if k != "last_seen"}
    older = VSSM(Config().map, center_xy=obs.pose.xy)
    older.import_state(old, dict(meta))
    assert np.array_equal(older.explored, vssm.explored) and not older.last_seen.any()
