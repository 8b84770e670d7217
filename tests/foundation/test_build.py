from __future__ import annotations

import pytest

from openfmnav.config import ConfigError, FoundationConfig, RoleConfig, load_config
from openfmnav.foundation import Roles, build_roles
from openfmnav.foundation.roles import Discoverer, Perceiver, Proposer, Reasoner
from openfmnav.types import ObjectLabel


def test_default_roles_are_offline_and_follow_the_protocols(encoder, make_obs):
    roles = build_roles(FoundationConfig(), encoder=encoder)
    assert isinstance(roles, Roles)
    assert isinstance(roles.proposer, Proposer)
    assert isinstance(roles.discoverer, Discoverer)
    assert isinstance(roles.perceiver, Perceiver)
    assert isinstance(roles.reasoner, Reasoner)

    obs = make_obs(
        {
            1: (ObjectLabel("sink"), (0, 0, 20, 20)),
            2: (ObjectLabel("bed"), (20, 20, 40, 60)),
            3: (ObjectLabel("chair"), (0, 40, 10, 50)),
        }
    )
    prop = roles.proposer.propose("I need to wash my hands")
    disc = roles.discoverer.discover(obs, "I need to wash my hands", ["chair"])
    assert set(disc.new_objects) == {"sink", "bed"}
    assert [o.category for o in disc.new_proposals] == ["sink"]
    dets = roles.perceiver.detect(obs, [o.category for o in prop.objects])
    assert [d.label for d in dets] == ["sink"]
    roles.reasoner.score(
        "sink", prop.thought, ["This area contains bathtub.", "This area contains bed."]
    )

    snap = roles.snapshot()
    assert {k: v["calls"] for k, v in snap.items()} == {
        "propose": 1,
        "discover": 1,
        "percept": 1,
        "reason": 1,
        "verify": 0,  # the optional VerifyVLM role (backend none by default)
        "total": 4,
    }
    roles.reset(seed=7)
    assert roles.snapshot()["total"]["calls"] == 0


def test_backend_that_cannot_serve_a_role_is_a_config_error():
    with pytest.raises(ConfigError, match=r"foundation\.percept\.backend: 'embedding'"):
        build_roles(FoundationConfig(percept=RoleConfig(backend="embedding")))
    with pytest.raises(ConfigError, match=r"foundation\.propose\.backend: 'oracle'"):
        build_roles(FoundationConfig(propose=RoleConfig(backend="oracle")))


def test_none_backends_for_ablations(make_obs):
    cfg = load_config(
        {
            "foundation": {
                b: {"backend": "none"} for b in ("propose", "discover", "percept", "reason")
            }
        }
    ).foundation
    roles = build_roles(cfg)
    p = roles.proposer.propose("red chair")
    assert [(o.category, dict(o.attributes)) for o in p.objects] == [("chair", {"color": "red"})]
    obs = make_obs({1: (ObjectLabel("chair"), (0, 0, 20, 20))})
    assert roles.discoverer.discover(obs, "red chair", []).new_objects == ()
    assert roles.perceiver.detect(obs, ["chair"]) == []
    assert roles.reasoner.score("chair", "", ["a", "b"]).values == (0.5, 0.5)


def test_encoder_model_names_the_sentence_encoder_folder(tmp_path):
    from openfmnav.foundation.backends.encoder import default_model_path

    folder = tmp_path / "my-encoder"
    folder.symlink_to(default_model_path(), target_is_directory=True)
    cfg = load_config({"foundation": {"encoder_model": str(folder), "embedding_cache_dir": ""}})
    roles = build_roles(cfg.foundation)
    encoder = roles.proposer._encoder  # the encoder the embedding proposer was built with
    assert encoder is not None and encoder.identity.startswith("sentence-transformers:my-encoder:")
    assert roles.proposer.propose("I need to wash my hands").objects[0].category == "sink"


def test_an_encoder_model_that_is_no_folder_is_a_config_error(tmp_path):
    cfg = load_config({"foundation": {"encoder_model": str(tmp_path / "nope")}})
    with pytest.raises(ConfigError, match=r"foundation\.encoder_model: .*nope.* is not a folder"):
        build_roles(cfg.foundation)
