"""One label rule: the VSSM, the detector prompt and the vocabulary key agree with it."""

import pytest

from openfmnav.config import MapConfig
from openfmnav.foundation.roles import object_prompt
from openfmnav.labels import normalize_label
from openfmnav.language.vocabulary import normalize
from openfmnav.mapping import VSSM


@pytest.mark.parametrize(
    ("raw", "key"),
    [
        ("bed", "bed"),
        ("  Potted\tPlant. ", "potted plant"),
        ("TV monitor", "tv monitor"),
        (".", ""),
    ],
)
def test_normalize_label_rule(raw, key):
    assert normalize_label(raw) == key


def test_vssm_channels_and_detector_prompt_use_the_rule():
    vssm = VSSM(MapConfig(), center_xy=(0.0, 0.0))
    vssm.add_channel("Potted  Plant.")
    vssm.add_channel("potted plant")
    assert vssm.labels == ["potted plant"]
    with pytest.raises(ValueError, match="empty"):
        vssm.add_channel(" . ")
    assert object_prompt(["Chair", "chair.", "Potted  plant"]) == "chair.potted plant"


def test_vocabulary_key_builds_on_the_rule():
    # The vocabulary key also drops punctuation and separators; on plain text it is the rule.
    assert normalize("Potted-Plant!") == "potted plant"
    assert normalize("  Coffee  Table ") == normalize_label("  Coffee  Table ")
