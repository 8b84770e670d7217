"""Simulator oracle for the vision roles: ground-truth instance masks as detections.

:class:`OraclePerceiver` (PerceptVLM) answers each requested label with the masks of the visible
instances whose category matches it, through the vocabulary's synonyms (``"sofa"`` finds couches,
``"television"`` finds TVs). An attribute phrase such as ``"red chair"`` finds red chairs at a
high score; chairs of another colour come back at a low score below the detection threshold,
as a real open-set detector would give them. The error model is ``config.profile``
(:mod:`openfmnav.foundation.profiles`, ``docs/perception.md``): ``perfect`` is the exact oracle,
where the seeded knobs add flat misses, false positives (another visible object's mask under the
requested label) and score noise; ``realistic`` and ``hard`` miss more with distance and with
small masks, confuse look-alike instances persistently (the same couch is taken for a bed in
most frames of the episode), give true and false positives overlapping scores, misread colours
and let masks bleed onto the wall or floor. :class:`OracleSeer` is the seeing half of
DiscoverVLM: the categories in view.

Both read ``observation.semantic``; an observation without it raises ``ValueError``.
"""

from __future__ import annotations

import zlib
from collections.abc import Sequence

import numpy as np
from scipy import ndimage

from openfmnav.config import OracleDiscoverConfig, OraclePerceptConfig, OracleVerifyConfig
from openfmnav.foundation.profiles import (
    COLOR_NAMES,
    DetectorProfile,
    lookalikes,
    resolve_detector,
)
from openfmnav.foundation.roles import Usage, Verdict
from openfmnav.language.vocabulary import Vocabulary, load_vocabulary, normalize, parse_label
from openfmnav.types import Detection, ObjectLabel, Observation, SemanticFrame

#: Score of a visible instance that matches a label (before noise).
MATCH_SCORE = 0.9
#: Score of an instance of the right category whose attributes differ from the label's.
ATTRIBUTE_MISMATCH_SCORE = 0.3
#: Range of scores given to false positives.
FALSE_POSITIVE_SCORES = (0.55, 0.8)


def _semantic(observation: Observation) -> SemanticFrame:
    if observation.semantic is None:
        raise ValueError(
            "the oracle backend needs observation.semantic (ground-truth instances from a "
            "simulator); use the grounded_sam or openai backend on real images"
        )
    return observation.semantic


def visible_instances(frame: SemanticFrame, min_pixels: int) -> list[tuple[int, int]]:
    """(instance id, pixel count) of instances with at least ``min_pixels`` pixels, id order."""
    ids = np.asarray(frame.instance_ids)
    flat = ids[ids >= 0].ravel()
    if flat.size == 0:
        return []
    uniq, counts = np.unique(flat, return_counts=True)
    return [
        (int(i), int(n))
        for i, n in zip(uniq, counts, strict=True)
        if n >= min_pixels and int(i) in frame.objects
    ]


def _box(mask: np.ndarray) -> tuple[float, float, float, float]:
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    return (float(cols[0]), float(rows[0]), float(cols[-1] + 1), float(rows[-1] + 1))


def attributes_match(wanted: ObjectLabel, have: ObjectLabel) -> bool:
    """True when every attribute of ``wanted`` has the same value in ``have`` (gray == grey)."""
    for key, value in wanted.attributes.items():
        got = have.attributes.get(key)
        if got is None or normalize(got).replace("grey", "gray") != normalize(value).replace(
            "grey", "gray"
        ):
            return False
    return True


class OraclePerceiver:
    """PerceptVLM from simulator ground truth, with seeded detector errors.

    Parameters
    ----------
    config : OraclePerceptConfig
        Uses ``profile``, ``miss_rate``, ``false_positive_rate``, ``score_noise``, ``seed``,
        ``min_pixels``.
    usage : Usage
        The role's usage record (``calls`` per :meth:`detect`).
    """

    def __init__(
        self,
        config: OraclePerceptConfig | None = None,
        usage: Usage | None = None,
        *,
        vocabulary: Vocabulary | None = None,
    ) -> None:
        self.config = config or OraclePerceptConfig()
        self.usage = usage if usage is not None else Usage()
        self.vocab = vocabulary or load_vocabulary()
        self.errors: DetectorProfile = resolve_detector(self.config)
        self.rng = np.random.default_rng(self.config.seed)
        self._episode_seed = int(self.config.seed)
        self._canon: dict[str, str] = {}

    def reset(self, seed: int | None = None) -> None:
        """Restart the error generator (from ``seed``, else from ``config.seed``).

        The seed also fixes which look-alike instances are confusing for the episode.
        """
        self._episode_seed = int(self.config.seed if seed is None else seed)
        self.rng = np.random.default_rng(self._episode_seed)

    def _category(self, name: str) -> str:
        c = self._canon.get(name)
        if c is None:
            c = self._canon[name] = self.vocab.canonical(name)
        return c

    def _noisy(self, score: float) -> float:
        noise = self.errors.score_noise
        if noise > 0:
            score += float(self.rng.normal(0.0, noise))
        return float(np.clip(score, 0.0, 1.0))

    def detect(self, observation: Observation, labels: Sequence[str]) -> list[Detection]:
        """Detections of ``labels`` in ``observation`` (one per matching visible instance).

        Returns
        -------
        list of Detection
            ``label`` is the requested label text as given; ``mask`` (H, W) bool.
        """
        frame = _semantic(observation)
        self.usage.calls += 1
        ids = np.asarray(frame.instance_ids)
        visible = visible_instances(frame, self.config.min_pixels)
        wanted: list[tuple[str, ObjectLabel]] = []
        for label in dict.fromkeys(labels):
            try:
                wanted.append((label, parse_label(label, self.vocab)))
            except ValueError:
                continue
        if self.errors.name != "perfect":
            return self._detect_modelled(observation, frame, ids, visible, wanted)
        # The legacy oracle, draw for draw (profile "perfect" with the flat knobs).
        miss_rate = self.errors.miss_at_1m
        fp_rate = self.errors.false_positive_rate
        out: list[Detection] = []
        for text, want in wanted:
            matched: set[int] = set()
            for inst, _n in visible:
                have = frame.objects[inst]
                if self._category(have.category) != want.category:
                    continue
                matched.add(inst)
                score = MATCH_SCORE if attributes_match(want, have) else ATTRIBUTE_MISMATCH_SCORE
                if miss_rate > 0 and self.rng.random() < miss_rate:
                    continue
                mask = ids == inst
                out.append(Detection(text, self._noisy(score), mask, _box(mask)))
            if fp_rate > 0 and self.rng.random() < fp_rate:
                others = [i for i, _n in visible if i not in matched]
                if others:
                    inst = int(others[int(self.rng.integers(len(others)))])
                    mask = ids == inst
                    lo, hi = FALSE_POSITIVE_SCORES
                    score = float(self.rng.uniform(lo, hi))
                    out.append(Detection(text, self._noisy(score), mask, _box(mask)))
        return out

    # -- realistic / hard ------------------------------------------------------------------

    def is_confusing(self, instance_id: int, category: str) -> bool:
        """Whether look-alike instance ``instance_id`` is taken for ``category`` this episode.

        A hash of (episode seed, instance id, category): the same answer in every frame.
        """
        key = f"{self._episode_seed}:{int(instance_id)}:{category}".encode()
        return zlib.crc32(key) / 2**32 < self.errors.lookalike_rate

    def _score(self, mean: float, sd: float) -> float:
        score = mean + (float(self.rng.normal(0.0, sd)) if sd > 0 else 0.0)
        return self._noisy(score)

    def _bleed(self, mask: np.ndarray, ids: np.ndarray) -> np.ndarray:
        """``mask`` grown by ``bleed_px`` onto background pixels (walls, floor) only."""
        k = self.errors.bleed_px
        rows = np.flatnonzero(mask.any(axis=1))
        cols = np.flatnonzero(mask.any(axis=0))
        r0, r1 = max(0, rows[0] - k), min(mask.shape[0], rows[-1] + k + 1)
        c0, c1 = max(0, cols[0] - k), min(mask.shape[1], cols[-1] + k + 1)
        crop = mask[r0:r1, c0:c1]
        grown = ndimage.binary_dilation(crop, iterations=k)
        out = mask.copy()
        out[r0:r1, c0:c1] = crop | (grown & (ids[r0:r1, c0:c1] < 0))
        return out

    def _emit(
        self, out: list[Detection], text: str, score: float, mask: np.ndarray, ids: np.ndarray
    ) -> None:
        e = self.errors
        if e.bleed_rate > 0 and e.bleed_px > 0 and self.rng.random() < e.bleed_rate:
            mask = self._bleed(mask, ids)
        out.append(Detection(text, score, mask, _box(mask)))

    def _seen_label(self, have: ObjectLabel, want: ObjectLabel) -> ObjectLabel:
        """``have`` as the detector reads it: its colour misread with ``color_misread_rate``."""
        rate = self.errors.color_misread_rate
        color = have.attributes.get("color")
        if "color" not in want.attributes or color is None or rate <= 0:
            return have
        if self.rng.random() >= rate:
            return have
        others = [c for c in COLOR_NAMES if c != normalize(color).replace("grey", "gray")]
        wrong = others[int(self.rng.integers(len(others)))]
        return ObjectLabel(have.category, {**have.attributes, "color": wrong})

    def _detect_modelled(
        self,
        observation: Observation,
        frame: SemanticFrame,
        ids: np.ndarray,
        visible: list[tuple[int, int]],
        wanted: list[tuple[str, ObjectLabel]],
    ) -> list[Detection]:
        e = self.errors
        depth = np.asarray(observation.depth_m)
        distance: dict[int, float] = {}
        masks: dict[int, np.ndarray] = {}

        def mask_of(inst: int) -> np.ndarray:
            m = masks.get(inst)
            if m is None:
                m = masks[inst] = ids == inst
            return m

        def distance_of(inst: int) -> float:
            d = distance.get(inst)
            if d is None:
                vals = depth[mask_of(inst)]
                vals = vals[np.isfinite(vals) & (vals > 0)]
                d = distance[inst] = float(np.median(vals)) if vals.size else e.far_m
            return d

        out: list[Detection] = []
        for text, want in wanted:
            alike = lookalikes(want.category)
            used: set[int] = set()
            for inst, n in visible:
                have = frame.objects[inst]
                cat = self._category(have.category)
                if cat == want.category:
                    used.add(inst)
                    p_miss = e.miss_probability(distance_of(inst), n, self.config.min_pixels)
                    if self.rng.random() < p_miss:
                        continue
                    if attributes_match(want, self._seen_label(have, want)):
                        score = self._score(e.tp_score_mean, e.tp_score_sd)
                    else:
                        score = self._noisy(ATTRIBUTE_MISMATCH_SCORE)
                    self._emit(out, text, score, mask_of(inst), ids)
                elif cat in alike and self.is_confusing(inst, want.category):
                    used.add(inst)
                    if self.rng.random() >= e.confusion_frame_rate:
                        continue
                    # Confused for the category; its colour is still read (a blue armchair is
                    # no "red couch" unless the colour is misread too).
                    seen = ObjectLabel(want.category, dict(self._seen_label(have, want).attributes))
                    if attributes_match(want, seen):
                        score = self._score(e.tp_score_mean, e.tp_score_sd)
                    else:
                        score = self._noisy(ATTRIBUTE_MISMATCH_SCORE)
                    self._emit(out, text, score, mask_of(inst), ids)
            if e.false_positive_rate > 0 and self.rng.random() < e.false_positive_rate:
                others = [i for i, _n in visible if i not in used]
                if others:
                    mask = mask_of(int(others[int(self.rng.integers(len(others)))]))
                else:
                    mask = self._background_patch(ids)
                score = self._score(e.fp_score_mean, e.fp_score_sd)
                if mask.any():
                    self._emit(out, text, score, mask, ids)
        return out

    def _background_patch(self, ids: np.ndarray) -> np.ndarray:
        """A random rectangle of background (wall or floor) pixels: a hallucinated object."""
        h, w = ids.shape
        ph = int(self.rng.integers(max(2, h // 12), max(3, h // 4)))
        pw = int(self.rng.integers(max(2, w // 12), max(3, w // 4)))
        r0 = int(self.rng.integers(0, max(1, h - ph)))
        c0 = int(self.rng.integers(0, max(1, w - pw)))
        mask = np.zeros((h, w), bool)
        mask[r0 : r0 + ph, c0 : c0 + pw] = True
        return mask & (ids < 0)


class OracleSeer:
    """Seeing half of DiscoverVLM: the object categories in view (misses apply)."""

    def __init__(
        self,
        config: OracleDiscoverConfig | None = None,
        *,
        vocabulary: Vocabulary | None = None,
    ) -> None:
        self.config = config or OracleDiscoverConfig()
        self.vocab = vocabulary or load_vocabulary()
        self.rng = np.random.default_rng(self.config.seed + 1)

    def reset(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng((self.config.seed if seed is None else seed) + 1)

    def see(self, observation: Observation) -> list[str]:
        """Canonical category names of the visible instances, largest first, no repeats."""
        frame = _semantic(observation)
        visible = visible_instances(frame, self.config.min_pixels)
        visible.sort(key=lambda item: -item[1])
        miss_rate = self.config.miss_rate or 0.0
        out: dict[str, None] = {}
        for inst, _n in visible:
            if miss_rate > 0 and self.rng.random() < miss_rate:
                continue
            out.setdefault(self.vocab.canonical(frame.objects[inst].category), None)
        return list(out)


#: Least error rates of :class:`OracleVerifier`: a "yes" for a non-target, a "no" for a target.
VERIFY_NONTARGET_ERROR = 0.3
VERIFY_TARGET_ERROR = 0.1


class OracleVerifier:
    """VerifyVLM from simulator ground truth, fooled as often as a real model may be.

    The object in the box is the instance with most pixels inside it. For a non-target (what
    the detector mistook for the target) it answers "yes" with probability
    ``max(0.3, config.false_positive_rate)``; for a target it answers "no" with
    ``max(0.1, config.miss_rate)``. Confidence is drawn from [0.6, 0.95] either way, so it
    cannot stand in for ground truth.
    """

    def __init__(
        self,
        config: OracleVerifyConfig | None = None,
        usage: Usage | None = None,
        *,
        vocabulary: Vocabulary | None = None,
    ) -> None:
        self.config = config or OracleVerifyConfig()
        self.usage = usage if usage is not None else Usage()
        self.vocab = vocabulary or load_vocabulary()
        self.rng = np.random.default_rng(self.config.seed + 2)

    def reset(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng((self.config.seed if seed is None else seed) + 2)

    def verify(
        self, observation: Observation, label: str, box_xyxy: tuple[float, float, float, float]
    ) -> Verdict:
        frame = _semantic(observation)
        self.usage.calls += 1
        ids = np.asarray(frame.instance_ids)
        h, w = ids.shape
        x0, y0, x1, y1 = (int(round(float(v))) for v in box_xyxy)
        sub = ids[max(0, y0) : min(h, max(y1, y0 + 1)), max(0, x0) : min(w, max(x1, x0 + 1))]
        sub = sub[sub >= 0]
        truth = False
        if sub.size:
            uniq, counts = np.unique(sub, return_counts=True)
            inst = int(uniq[int(np.argmax(counts))])
            have = frame.objects.get(inst)
            try:
                want = parse_label(label, self.vocab)
            except ValueError:
                want = None
            truth = (
                have is not None
                and want is not None
                and self.vocab.canonical(have.category) == want.category
                and attributes_match(want, have)
            )
        if truth:
            wrong = max(VERIFY_TARGET_ERROR, self.config.miss_rate or 0.0)
        else:
            wrong = max(VERIFY_NONTARGET_ERROR, self.config.false_positive_rate or 0.0)
        answer = truth != bool(self.rng.random() < wrong)
        return Verdict(answer, float(self.rng.uniform(0.6, 0.95)))
