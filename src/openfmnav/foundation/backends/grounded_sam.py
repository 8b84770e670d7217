"""PerceptVLM with Grounded-SAM through ``transformers``: Grounding DINO boxes, then SAM masks.

Grounding DINO (``GroundingDinoForObjectDetection``) gets the image and the dot-joined object
prompt (``"chair.bed.plant."``) and returns boxes with a score and the prompt phrase each box
answers; SAM (``SamModel``) turns each box into a mask. Weights come from a local folder or the
Hugging Face cache only (``local_files_only=True``); nothing is downloaded. To use real weights,
fetch them once yourself (for example ``IDEA-Research/grounding-dino-tiny`` and
``facebook/sam-vit-base``) and point ``grounding_dino_path``/``sam_path`` at them.

The models load on the first :meth:`GroundedSAMPerceiver.detect` call.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from openfmnav.config import GroundedSAMConfig
from openfmnav.foundation.roles import Usage, object_prompt
from openfmnav.language.vocabulary import normalize
from openfmnav.types import Detection, Observation

log = logging.getLogger(__name__)


@dataclass
class GroundedSAMModels:
    """The four loaded pieces (processors and models) of Grounded-SAM."""

    dino_processor: Any
    dino_model: Any
    sam_processor: Any
    sam_model: Any


def load_grounded_sam(dino_path: str, sam_path: str, device: str = "cpu") -> GroundedSAMModels:
    """Load Grounding DINO and SAM from local folders or the local Hugging Face cache.

    Raises
    ------
    FileNotFoundError
        If the weights are not available locally (they are never downloaded).
    ImportError
        If transformers or torch is missing.
    """
    try:
        from transformers import (
            AutoProcessor,
            GroundingDinoForObjectDetection,
            SamModel,
            SamProcessor,
        )
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError(
            "the grounded_sam backend needs transformers and torch: "
            'pip install "openfmnav[grounded-sam]"'
        ) from exc
    try:
        dino_processor = AutoProcessor.from_pretrained(dino_path, local_files_only=True)
        dino_model = GroundingDinoForObjectDetection.from_pretrained(
            dino_path, local_files_only=True
        )
        sam_processor = SamProcessor.from_pretrained(sam_path, local_files_only=True)
        sam_model = SamModel.from_pretrained(sam_path, local_files_only=True)
    except OSError as exc:
        raise FileNotFoundError(
            f"Grounded-SAM weights not found locally (grounding_dino_path={dino_path!r}, "
            f"sam_path={sam_path!r}); openfmnav never downloads weights: fetch them into a "
            f"folder or the Hugging Face cache first"
        ) from exc
    dino_model.to(device).eval()
    sam_model.to(device).eval()
    return GroundedSAMModels(dino_processor, dino_model, sam_processor, sam_model)


def match_phrase(phrase: str, labels: Sequence[str]) -> str | None:
    """The requested label a Grounding DINO phrase answers, or None.

    Exact match first; otherwise the label sharing the most words with the phrase (Grounding DINO
    can return part of a label, "chair" for "red chair", or run two together), ties to the
    earlier label.
    """
    p = normalize(phrase)
    if not p:
        return None
    norm = [normalize(label) for label in labels]
    if p in norm:
        return labels[norm.index(p)]
    words = set(p.split())
    best, best_n = None, 0
    for label, n in zip(labels, norm, strict=True):
        k = len(words & set(n.split()))
        if k > best_n:
            best, best_n = label, k
    return best


class GroundedSAMPerceiver:
    """PerceptVLM with Grounding DINO + SAM (see the module docstring).

    Parameters
    ----------
    config : GroundedSAMConfig
        ``grounding_dino_path``, ``sam_path``, ``box_threshold``, ``text_threshold``, ``device``.
    usage : Usage
        The role's usage record (``calls`` per :meth:`detect`).
    models : GroundedSAMModels, optional
        Already loaded models (tests pass tiny random ones); default: loaded on first use.
    """

    def __init__(
        self,
        config: GroundedSAMConfig | None = None,
        usage: Usage | None = None,
        *,
        models: GroundedSAMModels | None = None,
    ) -> None:
        self.config = config or GroundedSAMConfig()
        self.usage = usage if usage is not None else Usage()
        self._models = models

    @property
    def models(self) -> GroundedSAMModels:
        if self._models is None:
            self._models = load_grounded_sam(
                self.config.grounding_dino_path, self.config.sam_path, self.config.device
            )
        return self._models

    def detect(self, observation: Observation, labels: Sequence[str]) -> list[Detection]:
        """Detect and segment ``labels`` in ``observation.rgb``.

        Returns
        -------
        list of Detection
            One per kept box: the requested label it answers, Grounding DINO's box score,
            the SAM mask (H, W) bool at the image's size and the box in pixels.
        """
        import torch
        from PIL import Image

        prompt = object_prompt(labels)
        if not prompt:
            return []
        self.usage.calls += 1
        m = self.models
        image = Image.fromarray(np.ascontiguousarray(observation.rgb, dtype=np.uint8))
        h, w = observation.rgb.shape[:2]
        device = self.config.device
        inputs = m.dino_processor(images=image, text=prompt.lower() + ".", return_tensors="pt")
        inputs = inputs.to(device)
        with torch.no_grad():
            outputs = m.dino_model(**inputs)
        result = m.dino_processor.post_process_grounded_object_detection(
            outputs,
            inputs["input_ids"],
            threshold=self.config.box_threshold,
            text_threshold=self.config.text_threshold,
            target_sizes=[(h, w)],
        )[0]
        phrases = result["text_labels"] if "text_labels" in result else result["labels"]
        boxes = result["boxes"].detach().cpu().numpy().reshape(-1, 4)
        scores = result["scores"].detach().cpu().numpy().reshape(-1)
        log.debug("grounding dino: %d boxes, phrases %s", len(boxes), list(phrases)[:10])
        keep = []
        for i, phrase in enumerate(phrases):
            label = match_phrase(str(phrase), list(labels))
            if label is not None:
                keep.append((i, label))
        if not keep:
            return []
        box_list = [[float(v) for v in boxes[i]] for i, _ in keep]
        sam_inputs = m.sam_processor(images=image, input_boxes=[box_list], return_tensors="pt")
        sam_inputs = sam_inputs.to(device)
        with torch.no_grad():
            sam_out = m.sam_model(**sam_inputs, multimask_output=False)
        masks = m.sam_processor.image_processor.post_process_masks(
            sam_out.pred_masks.cpu(),
            sam_inputs["original_sizes"].cpu(),
            sam_inputs["reshaped_input_sizes"].cpu(),
        )[0]  # (boxes, 1, H, W) bool
        out = []
        for k, (i, label) in enumerate(keep):
            mask = np.asarray(masks[k, 0].numpy(), dtype=bool)
            x0, x1 = (float(np.clip(v, 0, w)) for v in boxes[i][[0, 2]])
            y0, y1 = (float(np.clip(v, 0, h)) for v in boxes[i][[1, 3]])
            out.append(Detection(label, float(scores[i]), mask, (x0, y0, x1, y1)))
        return out
