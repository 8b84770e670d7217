"""The one rule that makes an object label a key: :func:`normalize_label`.

Every part that compares labels (the agent's prompt and proposals, the VSSM's channels, the FBE
baseline's targets, the detector prompt) uses it, so ``"Bed."``, ``" bed"`` and ``"bed"`` are the
same object everywhere. The vocabulary's looser matching key
(:func:`openfmnav.language.vocabulary.normalize`, which also drops punctuation) builds on it.
"""

from __future__ import annotations

#: The twelve basic colour names: the values of the simulator's ``color`` attribute and the
#: colours a detector profile's misread colour is drawn from (one list, so they cannot drift).
BASIC_COLORS: tuple[str, ...] = (
    "red",
    "blue",
    "green",
    "yellow",
    "orange",
    "purple",
    "pink",
    "white",
    "black",
    "gray",
    "brown",
    "beige",
)


def normalize_label(label: object) -> str:
    """The comparison key of an object label.

    Lower case, runs of whitespace made one space, surrounding spaces and full stops removed:
    ``normalize_label("  Potted  Plant.") == "potted plant"``.

    Parameters
    ----------
    label : str
        Label text (other objects are converted with ``str``).

    Returns
    -------
    str
        The key; empty for a label with no text.
    """
    return " ".join(str(label).lower().split()).strip(" .")
