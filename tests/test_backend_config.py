"""One config shape per role and backend (openfmnav.config_roles), removed keys, one home per
number (detection threshold, room_off_fit, the proposer's deferred scores)."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import pytest

from openfmnav.config import (
    DETECTION_THRESHOLD,
    ROLES,
    AgentConfig,
    Config,
    ConfigError,
    EmbeddingProposeConfig,
    FoundationConfig,
    GroundedSAMConfig,
    NoneConfig,
    OpenAIConfig,
    OpenAIProposeConfig,
    OraclePerceptConfig,
    OracleVerifyConfig,
    RoleConfig,
    config_from_dict,
    config_to_dict,
    dump_config,
    load_config,
    replace_role,
    role_backends,
    with_overrides,
)


def test_a_key_of_another_role_is_refused_with_the_backend_and_its_keys():
    with pytest.raises(ConfigError) as e:
        with_overrides(Config(), {"foundation.percept.top_k": 3})
    msg = str(e.value)
    assert msg.startswith("foundation.percept.top_k: not a key of the percept role's 'oracle'")
    assert "a key of propose: embedding, propose: openai" in msg
    assert "allowed: backend, false_positive_rate, min_pixels, miss_rate, profile" in msg
    assert "\n" not in msg
    # The verifier has no detector profile; the embedding reasoner no api key.
    with pytest.raises(ConfigError, match=r"foundation\.verify\.profile: not a key .*'oracle'"):
        load_config({"foundation": {"verify": {"backend": "oracle", "profile": "hard"}}})
    with pytest.raises(ConfigError, match=r"foundation\.reason\.api_key_env: .*'embedding'"):
        load_config({"foundation": {"reason": {"api_key_env": "X"}}})
    with pytest.raises(ConfigError, match=r"foundation\.propose\.top_kk: .*did you mean 'top_k'"):
        load_config({"foundation": {"propose": {"top_kk": 3}}})


def test_the_cli_refuses_another_roles_key_with_exit_status_2():
    run = subprocess.run(
        [sys.executable, "-m", "openfmnav.cli", "run", "find a bed"]
        + ["--set", "foundation.percept.top_k=3"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1
    assert "foundation.percept.top_k: not a key of the percept role's 'oracle' backend" in lines[0]


def test_configs_that_set_only_valid_keys_load_and_round_trip(tmp_path):
    data = {
        "foundation": {
            "propose": {"backend": "openai", "model": "gpt-4o", "api_key_env": "OPENAI_API_KEY"},
            "reason": {"backend": "openai", "model": "local", "base_url": "http://127.0.0.1:8/v1"},
            "discover": {"backend": "openai", "model": "gpt-4o"},
            "percept": {"backend": "grounded_sam", "box_threshold": 0.4},
            "verify": {"backend": "oracle", "seed": 4, "false_positive_rate": 0.5},
        }
    }
    cfg = load_config(data)
    f = cfg.foundation
    assert type(f.propose) is OpenAIProposeConfig and f.propose.top_k == 5
    assert type(f.reason) is OpenAIConfig and not hasattr(f.reason, "top_k")
    assert type(f.percept) is GroundedSAMConfig and f.percept.box_threshold == 0.4
    assert type(f.verify) is OracleVerifyConfig and f.verify.seed == 4
    written = config_to_dict(cfg)["foundation"]
    assert written["percept"] == {
        "backend": "grounded_sam",
        "grounding_dino_path": "IDEA-Research/grounding-dino-tiny",
        "sam_path": "facebook/sam-vit-base",
        "box_threshold": 0.4,
        "text_threshold": 0.25,
        "device": "cpu",
    }
    assert written["verify"] == {
        "backend": "oracle",
        "miss_rate": None,
        "false_positive_rate": 0.5,
        "seed": 4,
    }
    p = tmp_path / "c.yaml"
    p.write_text(dump_config(cfg))
    assert load_config(p) == cfg
    assert config_from_dict(config_to_dict(Config())) == Config()


def test_every_role_has_its_backends_and_a_builder_for_each():
    from openfmnav.foundation.build import _BUILDERS, ROLE_CHOICES

    assert ROLE_CHOICES == {
        "propose": ("embedding", "openai", "none"),
        "discover": ("oracle", "openai", "none"),
        "percept": ("oracle", "grounded_sam", "none"),
        "reason": ("embedding", "openai", "none"),
        "verify": ("oracle", "openai", "none"),
    }
    registered = {(r, b) for r in ROLES for b in role_backends(r)}
    assert registered == set(_BUILDERS)
    with pytest.raises(ConfigError, match=r"foundation\.percept\.backend: 'embedding' is not"):
        load_config({"foundation": {"percept": {"backend": "embedding"}}})


def test_defaults_are_unchanged():
    f = FoundationConfig()
    assert (f.propose.top_k, f.propose.proposal_margin, f.propose.min_confidence) == (5, 0.04, 0.3)
    assert (f.reason.unknown_area_score, f.reason.area_score_floor) == (0.4, 0.2)
    assert (f.percept.profile, f.percept.seed, f.percept.min_pixels) == ("perfect", 0, 50)
    assert (f.discover.seed, f.discover.min_pixels, f.discover.chain_of_thought) == (0, 50, True)
    assert type(f.verify) is NoneConfig
    assert Config().agent.detection_threshold == DETECTION_THRESHOLD == 0.55
    assert Config().agent.room_off_fit == 0.3


def test_a_section_made_by_hand_takes_its_roles_class():
    # RoleConfig(...) builds the backend's class with every key given.
    assert type(RoleConfig(backend="oracle", profile="hard")) is OraclePerceptConfig
    assert type(RoleConfig(top_k=3)) is EmbeddingProposeConfig
    assert isinstance(RoleConfig(backend="openai", model="m"), OpenAIConfig)
    with pytest.raises(ConfigError, match="top_k: not a key of the oracle backend"):
        RoleConfig(backend="oracle", top_k=3)
    with pytest.raises(ConfigError, match="backend: 'gpt4' is not one of"):
        RoleConfig(backend="gpt4")
    # ... and FoundationConfig converts it to the class of the role it is given for.
    fc = FoundationConfig(verify=RoleConfig(backend="oracle", seed=2))
    assert fc.verify == OracleVerifyConfig(seed=2)
    with pytest.raises(ConfigError, match=r"foundation\.verify\.profile: not a key"):
        FoundationConfig(verify=RoleConfig(backend="oracle", profile="hard"))
    with pytest.raises(ConfigError, match="given to OraclePerceptConfig"):
        OraclePerceptConfig(backend="openai")


def test_changing_a_backend_keeps_the_shared_keys_and_drops_the_others():
    cfg = load_config({"foundation": {"propose": {"top_k": 3, "proposal_margin": 0.1}}})
    # Either order of the overrides: the backend change applies first.
    new = with_overrides(
        cfg, {"foundation.propose.model": "gpt-4o", "foundation.propose.backend": "openai"}
    ).foundation.propose
    assert new == OpenAIProposeConfig(model="gpt-4o", top_k=3)
    assert replace_role(cfg.foundation.propose, "propose", backend="openai", model="m").top_k == 3
    with pytest.raises(ConfigError, match=r"foundation\.propose\.chain_of_thought: .*'none'"):
        replace_role(cfg.foundation.propose, "propose", backend="none", chain_of_thought=False)
    with pytest.raises(ConfigError, match=r"foundation\.propose\.backend: 'oracle' is not one"):
        with_overrides(cfg, {"foundation.propose.backend": "oracle"})


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"planner": {"waypoint_radius_m": 0.5}}, r"planner\.waypoint_radius_m: removed \(never"),
        (
            {"exploration": {"score_threshold": 0.55}},
            r"exploration\.score_threshold: removed .*agent\.detection_threshold",
        ),
        (
            {"foundation": {"propose": {"embedding_model": ""}}},
            r"foundation\.propose\.embedding_model: removed .*foundation\.encoder_model",
        ),
        (
            {"foundation": {"percept": {"embedding_model": "x"}}},
            r"foundation\.percept\.embedding_model: removed",
        ),
    ],
)
def test_removed_keys_are_refused_with_the_reason(data, match):
    with pytest.raises(ConfigError, match=match):
        load_config(data)


def test_commit_fraction_must_stay_above_the_proposers_deferred_scores():
    deferred = EmbeddingProposeConfig.DEFERRED_SCORES
    assert max(deferred.values()) < AgentConfig().proposal_commit_fraction
    with pytest.raises(ConfigError, match=r"agent\.proposal_commit_fraction: 0\.55 must be above"):
        load_config({"agent": {"proposal_commit_fraction": 0.55}})
    # The relation belongs to the embedding proposer; another proposer has no such scores.
    cfg = load_config(
        {
            "agent": {"proposal_commit_fraction": 0.5},
            "foundation": {"propose": {"backend": "openai", "model": "m"}},
        }
    )
    assert cfg.agent.proposal_commit_fraction == 0.5


def test_the_proposer_reads_its_deferred_scores_from_the_config_class():
    # The proposer modules hold no copy of their own: the values they use are these.
    from openfmnav.foundation.backends import embedding_proposer, proposal_places

    deferred = EmbeddingProposeConfig.DEFERRED_SCORES
    assert deferred["patient_score"] == embedding_proposer._PATIENT_SCORE
    assert deferred["patient_place_lead"] == proposal_places.PATIENT_PLACE_LEAD
    assert deferred["third_place_step"] == proposal_places.PLACE_STEPS[-1]


def test_the_reasoner_reads_the_agents_room_off_fit():
    from openfmnav.factory import make_roles

    roles = make_roles(with_overrides(Config(), {"agent.room_off_fit": 0.45}))
    assert roles.reasoner._room_off_fit == 0.45
    assert make_roles(Config()).reasoner._room_off_fit == AgentConfig().room_off_fit


def test_cot_ablation_skips_backends_without_the_key():
    from openfmnav.factory import foundation_config

    cfg = load_config({"foundation": {"propose": {"backend": "none"}}})
    fc = foundation_config(cfg, ["cot"])
    assert fc.propose == NoneConfig()
    assert not fc.reason.chain_of_thought and not fc.discover.chain_of_thought
    assert dataclasses.replace(fc.reason, chain_of_thought=True) == cfg.foundation.reason
