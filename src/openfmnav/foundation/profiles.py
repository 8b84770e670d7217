"""Detector error profiles of the simulator oracle: ``perfect``, ``realistic``, ``hard``.

``foundation.percept.profile`` names one of :data:`PROFILES`. A profile is a table of chosen
numbers (:class:`DetectorProfile`), not a model fitted to a real detector; where each number
comes from is in ``docs/perception.md``. It resolves where it is used, never stored resolved in
the config (so that ``--set foundation.percept.profile=hard`` on any config takes effect):

* :func:`resolve_detector` turns the percept section
  (:class:`~openfmnav.config.OraclePerceptConfig`) into the concrete error model of
  :class:`~openfmnav.foundation.backends.oracle.OraclePerceiver`; the
  knobs ``miss_rate``, ``false_positive_rate`` and ``score_noise``, when set (not ``None``),
  override the profile's values (see :func:`resolve_detector`);
* :func:`resolve_sim` fills the simulator's ``sim.depth_noise_m`` and ``sim.pose_drift_m_per_m``
  from the profile where they are ``None`` (:func:`openfmnav.factory.make_env` calls it).

:data:`LOOKALIKE_GROUPS` is the table of categories a detector confuses persistently (a couch
taken for a bed from every view); the failure analysis uses it too (:func:`lookalikes`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from openfmnav.config import PERCEPTION_PROFILES, Config, OraclePerceptConfig, SimConfig
from openfmnav.labels import BASIC_COLORS

PROFILES: tuple[str, ...] = PERCEPTION_PROFILES

#: Groups of categories that look alike (canonical vocabulary / catalog names). Every member of
#: a group is a look-alike of every other member; a category may sit in several groups.
LOOKALIKE_GROUPS: tuple[tuple[str, ...], ...] = (
    ("couch", "armchair", "bed", "bench"),
    ("chair", "stool", "armchair"),
    ("couch", "ottoman", "bench"),
    ("bed", "crib"),
    ("tv", "computer", "painting", "mirror"),
    ("tv", "aquarium"),
    ("painting", "clock"),
    ("sink", "bathtub"),
    ("bathtub", "shower"),
    ("desk", "counter", "dining table"),
    ("dining table", "coffee table", "desk", "kitchen island"),
    ("counter", "kitchen island"),
    ("cabinet", "dresser", "nightstand", "wardrobe", "filing cabinet"),
    ("tv stand", "dresser", "cabinet"),
    ("bookshelf", "cabinet", "shoe rack"),
    ("refrigerator", "wardrobe"),
    ("washing machine", "dryer", "dishwasher"),
    ("oven", "stove", "microwave"),
    ("microwave", "toaster", "printer"),
    ("fireplace", "tv stand"),
    ("treadmill", "exercise bike"),
    ("coat rack", "lamp", "fan"),
    ("trashcan", "laundry basket"),
    ("plant", "vase"),
    ("rug", "towel"),
    ("piano", "desk"),
)

#: Colour names a misread colour is drawn from (the simulator's ``color`` attribute values).
COLOR_NAMES: tuple[str, ...] = BASIC_COLORS


def lookalikes(category: str) -> frozenset[str]:
    """Categories that look like ``category`` (itself excluded; empty if it has none)."""
    out: set[str] = set()
    for group in LOOKALIKE_GROUPS:
        if category in group:
            out.update(group)
    out.discard(category)
    return frozenset(out)


@dataclass(frozen=True)
class DetectorProfile:
    """Concrete error model of the oracle perceiver (one requested label, one frame).

    Attributes
    ----------
    name : str
        Profile name (``perfect`` keeps the legacy oracle code path bit for bit).
    miss_at_1m, miss_at_5m : float
        Miss probability of a visible matching instance at 1 m and at 5 m (median depth of its
        mask); linear in between and beyond, clipped to [0, 0.95]. An instance without a valid
        depth reading (beyond range) counts as at ``far_m``.
    far_m : float
        Distance (m) assumed for an instance with no valid depth on its mask.
    small_mask_px : int
        Masks with fewer pixels than this are missed more, in proportion to how small they are.
    small_mask_miss : float
        Extra miss probability of a mask of ``min_pixels`` pixels (0 at ``small_mask_px``);
        combined with the distance term as ``1 - (1 - p_dist)(1 - p_small)``.
    lookalike_rate : float
        Probability that an instance of a look-alike category is "confusing" for a requested
        category; drawn once per (episode seed, instance, category), so stable for the episode.
    confusion_frame_rate : float
        Probability that a confusing instance in view is detected under the requested label
        in a frame (scores from the true-positive distribution).
    false_positive_rate : float
        Probability per requested label per frame of one random false detection (another
        visible object's mask, or a patch of wall or floor when there is none).
    tp_score_mean, tp_score_sd : float
        Normal distribution of true-positive (and confusion) scores, clipped to [0, 1].
    fp_score_mean, fp_score_sd : float
        Normal distribution of random false-positive scores, clipped to [0, 1].
    color_misread_rate : float
        Probability per instance and frame that its colour is read as another colour, when the
        requested label names a colour (``"red chair"``).
    bleed_rate : float
        Probability that a mask bleeds onto the background (walls, floor) around it.
    bleed_px : int
        Width in pixels of that bleed.
    score_noise : float
        Extra Gaussian noise (sd) on every score (the ``score_noise`` knob; 0 in the profiles).
    depth_noise_m : float
        Depth noise sd at 1 m, growing with the square of the depth (simulator knob).
    pose_drift_m_per_m : float
        Odometry drift per metre travelled (simulator knob).
    """

    name: str
    miss_at_1m: float = 0.0
    miss_at_5m: float = 0.0
    far_m: float = 6.0
    small_mask_px: int = 0
    small_mask_miss: float = 0.0
    lookalike_rate: float = 0.0
    confusion_frame_rate: float = 0.0
    false_positive_rate: float = 0.0
    tp_score_mean: float = 0.9
    tp_score_sd: float = 0.0
    fp_score_mean: float = 0.675
    fp_score_sd: float = 0.0
    color_misread_rate: float = 0.0
    bleed_rate: float = 0.0
    bleed_px: int = 0
    score_noise: float = 0.0
    depth_noise_m: float = 0.0
    pose_drift_m_per_m: float = 0.0

    def miss_probability(self, distance_m: float, pixels: int, min_pixels: int) -> float:
        """Miss probability of a visible matching instance at ``distance_m`` with ``pixels``."""
        slope = (self.miss_at_5m - self.miss_at_1m) / 4.0
        p_dist = min(0.95, max(0.0, self.miss_at_1m + slope * (distance_m - 1.0)))
        p_small = 0.0
        if self.small_mask_px > min_pixels and pixels < self.small_mask_px:
            share = (self.small_mask_px - pixels) / (self.small_mask_px - min_pixels)
            p_small = self.small_mask_miss * min(1.0, max(0.0, share))
        return 1.0 - (1.0 - p_dist) * (1.0 - p_small)


#: The profiles' numbers (see ``docs/perception.md`` for where each comes from).
PROFILE_TABLE: dict[str, DetectorProfile] = {
    "perfect": DetectorProfile(name="perfect"),
    "realistic": DetectorProfile(
        name="realistic",
        miss_at_1m=0.15,
        miss_at_5m=0.5,
        small_mask_px=1500,
        small_mask_miss=0.4,
        lookalike_rate=0.35,
        confusion_frame_rate=0.6,
        false_positive_rate=0.03,
        tp_score_mean=0.72,
        tp_score_sd=0.12,
        fp_score_mean=0.6,
        fp_score_sd=0.1,
        color_misread_rate=0.12,
        bleed_rate=0.15,
        bleed_px=4,
        depth_noise_m=0.005,
        pose_drift_m_per_m=0.02,
    ),
    "hard": DetectorProfile(
        name="hard",
        miss_at_1m=0.25,
        miss_at_5m=0.7,
        small_mask_px=2500,
        small_mask_miss=0.6,
        lookalike_rate=0.5,
        confusion_frame_rate=0.75,
        false_positive_rate=0.06,
        tp_score_mean=0.68,
        tp_score_sd=0.14,
        fp_score_mean=0.62,
        fp_score_sd=0.12,
        color_misread_rate=0.25,
        bleed_rate=0.3,
        bleed_px=8,
        depth_noise_m=0.012,
        pose_drift_m_per_m=0.05,
    ),
}


def profile(name: str) -> DetectorProfile:
    """The profile called ``name``; ``ValueError`` naming the allowed ones otherwise."""
    try:
        return PROFILE_TABLE[name]
    except KeyError:
        raise ValueError(
            f"unknown detector profile {name!r} (allowed: {', '.join(PROFILES)})"
        ) from None


def resolve_detector(role: OraclePerceptConfig) -> DetectorProfile:
    """The error model of a percept role: its profile with the knobs that are set on top.

    ``miss_rate`` replaces the distance term by a flat rate (``miss_at_1m = miss_at_5m``; the
    small-mask term stays); ``false_positive_rate`` replaces the random false-positive rate;
    ``score_noise`` adds Gaussian noise of that sd to every score. Under ``perfect`` the knobs
    act exactly as they always did (the legacy code path).
    """
    p = profile(role.profile)
    changes: dict[str, Any] = {}
    if role.miss_rate is not None:
        changes["miss_at_1m"] = changes["miss_at_5m"] = role.miss_rate
    if role.false_positive_rate is not None:
        changes["false_positive_rate"] = role.false_positive_rate
    if role.score_noise is not None:
        changes["score_noise"] = role.score_noise
    return dataclasses.replace(p, **changes) if changes else p


def resolve_sim(config: Config) -> SimConfig:
    """``config.sim`` with ``depth_noise_m`` / ``pose_drift_m_per_m`` that are ``None`` taken
    from ``foundation.percept.profile`` (an explicit value, 0 included, wins).

    Only the oracle perceiver has a profile; under any other percept backend the simulator
    adds no sensor errors unless ``sim.*`` sets them (as before, when its profile was unread
    and "perfect")."""
    percept = config.foundation.percept
    p = profile(percept.profile if isinstance(percept, OraclePerceptConfig) else "perfect")
    sim = config.sim
    changes: dict[str, Any] = {}
    if sim.depth_noise_m is None:
        changes["depth_noise_m"] = p.depth_noise_m
    if sim.pose_drift_m_per_m is None:
        changes["pose_drift_m_per_m"] = p.pose_drift_m_per_m
    return dataclasses.replace(sim, **changes) if changes else sim


__all__ = [
    "COLOR_NAMES",
    "LOOKALIKE_GROUPS",
    "PROFILES",
    "PROFILE_TABLE",
    "DetectorProfile",
    "lookalikes",
    "profile",
    "resolve_detector",
    "resolve_sim",
]
