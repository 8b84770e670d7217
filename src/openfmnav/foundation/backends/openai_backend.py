"""Roles served by any OpenAI-compatible chat server (OpenAI, vLLM, llama.cpp, Ollama, LM Studio).

Requests go through the official ``openai`` client. Each role renders its prompt file, sends it,
parses the reply, asks once for a repair when the reply is not the JSON asked for, and otherwise
takes a recorded fallback (``Proposal/Scores/Discovery.fallback`` set and ``Usage.fallbacks``
counted). Timeouts, connection errors, HTTP 429 and 5xx are retried ``max_retries`` times with
exponential backoff, then raise :class:`FoundationError`; other HTTP errors (401, 404, ...)
raise at once.

The API key is read from the environment variable named by ``OpenAIConfig.api_key_env`` at each
call; it is never logged, cached or kept on the object. A server at a custom ``base_url`` may
need no key; then a placeholder is sent.
"""

from __future__ import annotations

import base64
import io
import logging
import os
import time
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

import numpy as np

from openfmnav.config import OpenAIConfig, OpenAIProposeConfig
from openfmnav.foundation.cache import ResponseCache, cache_key, image_sha256
from openfmnav.foundation.errors import FoundationError
from openfmnav.foundation.parsing import (
    ReplyError,
    parse_discovery,
    parse_proposal_probabilities,
    parse_scores,
    parse_settle,
    parse_verdict,
)
from openfmnav.foundation.prompting import Prompt, quote, render, repair_message
from openfmnav.foundation.roles import Discovery, Proposal, Scores, Usage, Verdict
from openfmnav.foundation.usage import add_error
from openfmnav.language.instruction import parse_instruction
from openfmnav.language.text import clean_instruction
from openfmnav.language.vocabulary import load_vocabulary
from openfmnav.tuning import tuned
from openfmnav.types import AreaDescription, Observation

log = logging.getLogger(__name__)

T = TypeVar("T")

#: Sent as the key to servers at a custom base_url when the key variable is unset.
NO_KEY = "sk-no-key-required"
#: Score given to every area when the Reasoner's reply could not be used.
FALLBACK_SCORE = tuned("openai_backend.fallback_score")


def encode_png(rgb: np.ndarray) -> bytes:
    """PNG bytes of an (H, W, 3) uint8 image."""
    from PIL import Image

    arr = np.ascontiguousarray(rgb, dtype=np.uint8)
    if arr.ndim != 3 or arr.shape[2] != 3:
        raise ValueError(f"rgb must be (H, W, 3), got shape {arr.shape}")
    buf = io.BytesIO()
    Image.fromarray(arr).save(buf, format="PNG")
    return buf.getvalue()


def import_openai() -> Any:
    """The ``openai`` module, or an ImportError that names the extra to install."""
    try:
        import openai
    except ImportError as exc:
        raise ImportError(
            'the openai backend needs the openai package: pip install "openfmnav[openai]"'
        ) from exc
    return openai


class ChatClient:
    """One role's connection settings, retries, cache and usage accounting.

    Parameters
    ----------
    config : OpenAIConfig
        ``model``, ``base_url``, ``api_key_env``, ``temperature``, ``timeout_s``,
        ``max_retries``, ``backoff_s``, ``max_tokens`` and the per-1k token prices.
    usage : Usage
        The role's usage record.
    cache : ResponseCache, optional
        Replies at temperature 0 are stored and served from here.
    sleep : callable
        ``time.sleep``; tests pass a fake to skip the backoff waits.
    """

    backend = "openai"

    def __init__(
        self,
        config: OpenAIConfig,
        usage: Usage,
        cache: ResponseCache | None = None,
        *,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.config = config
        self.usage = usage
        self.cache = cache
        self._sleep = sleep

    def _api_key(self) -> str:
        key = os.environ.get(self.config.api_key_env, "") if self.config.api_key_env else ""
        if key:
            return key
        if self.config.base_url:
            return NO_KEY
        raise FoundationError(
            f"the openai backend needs an API key in the environment variable "
            f"{self.config.api_key_env!r} (or set base_url for a local server)"
        )

    def _new_client(self) -> Any:
        openai = import_openai()
        return openai.OpenAI(
            api_key=self._api_key(),
            base_url=self.config.base_url or None,
            timeout=self.config.timeout_s,
            max_retries=0,  # retries are ours: bounded, counted and logged
        )

    def complete(self, messages: list[dict[str, Any]], image_png: bytes | None = None) -> str:
        """Send ``messages`` (plus an image in the last user message) and return the reply text.

        Raises
        ------
        FoundationError
            When the server cannot be reached or keeps failing after the retries, or refuses
            the request (4xx other than 429).
        """
        if not self.config.model:
            raise FoundationError("the openai backend needs a model name (RoleConfig.model)")
        hashes = (image_sha256(image_png),) if image_png is not None else ()
        key = cache_key(
            self.backend,
            self.config.model,
            messages,
            image_hashes=hashes,
            temperature=self.config.temperature,
            max_tokens=self.config.max_tokens,
        )
        use_cache = self.cache is not None and self.config.temperature == 0.0
        if use_cache:
            assert self.cache is not None
            hit = self.cache.get(key)
            if hit is not None:
                self.usage.cache_hits += 1
                return hit.reply
        api_messages = [dict(m) for m in messages]
        if image_png is not None:
            url = "data:image/png;base64," + base64.b64encode(image_png).decode("ascii")
            last = api_messages[-1]
            last["content"] = [
                {"type": "text", "text": str(last["content"])},
                {"type": "image_url", "image_url": {"url": url}},
            ]
        response = self._send(api_messages)
        text = ""
        if response.choices:
            text = response.choices[0].message.content or ""
        pt = int(getattr(response.usage, "prompt_tokens", 0) or 0) if response.usage else 0
        ct = int(getattr(response.usage, "completion_tokens", 0) or 0) if response.usage else 0
        self.usage.calls += 1
        self.usage.prompt_tokens += pt
        self.usage.completion_tokens += ct
        self.usage.cost_usd += (
            pt * self.config.prompt_cost_per_1k_usd + ct * self.config.completion_cost_per_1k_usd
        ) / 1000.0
        if use_cache:
            assert self.cache is not None
            self.cache.put(
                key,
                text,
                backend=self.backend,
                model=self.config.model,
                prompt_tokens=pt,
                completion_tokens=ct,
            )
        return text

    def _send(self, api_messages: list[dict[str, Any]]) -> Any:
        openai = import_openai()

        attempts = 1 + self.config.max_retries
        last: str = ""
        for attempt in range(attempts):
            client = self._new_client()
            try:
                return client.chat.completions.create(
                    model=self.config.model,
                    messages=api_messages,
                    temperature=self.config.temperature,
                    max_tokens=self.config.max_tokens,
                    timeout=self.config.timeout_s,
                )
            except openai.APITimeoutError:
                kind, last = "timeout", f"timed out after {self.config.timeout_s:g} s"
            except openai.APIConnectionError as exc:
                kind, last = "connection", f"connection failed ({type(exc).__name__})"
            except openai.APIStatusError as exc:
                code = int(exc.status_code)
                kind, last = f"http_{code}", f"HTTP {code}"
                if code != 429 and code < 500:
                    add_error(self.usage, kind)
                    raise FoundationError(
                        f"openai backend: {self._where()} refused the request: HTTP {code}"
                    ) from exc
            finally:
                client.close()
            add_error(self.usage, kind)
            if attempt + 1 < attempts:
                wait = self.config.backoff_s * (2**attempt)
                log.warning(
                    "openai backend: %s on attempt %d/%d to %s; retrying in %.2f s",
                    last,
                    attempt + 1,
                    attempts,
                    self._where(),
                    wait,
                )
                self._sleep(wait)
        raise FoundationError(
            f"openai backend: request to {self._where()} failed after {attempts} attempts "
            f"(last: {last})"
        )

    def _where(self) -> str:
        from openfmnav.redact import redact_url

        # Every error text names the server: its credentials and query values are masked here,
        # at the source, so that no log, record or message can carry them.
        url = redact_url(self.config.base_url) if self.config.base_url else "api.openai.com"
        return f"{url} (model {self.config.model!r})"


def _ask(
    client: ChatClient,
    prompt: Prompt,
    parse: Callable[[str], T],
    image_png: bytes | None = None,
) -> tuple[T | None, str]:
    """Send ``prompt``; on an unusable reply, ask once for a repair. Returns (parsed, error)."""
    messages: list[dict[str, Any]] = list(prompt.messages())
    reply = client.complete(messages, image_png)
    try:
        return parse(reply), ""
    except ReplyError as exc:
        add_error(client.usage, "parse")
        first = str(exc)
        log.info("reply not usable (%s); asking once for a repair", first)
    messages = [
        *messages,
        {"role": "assistant", "content": reply},
        {"role": "user", "content": repair_message(first, prompt.answer_format)},
    ]
    reply = client.complete(messages, image_png)
    try:
        return parse(reply), ""
    except ReplyError as exc:
        add_error(client.usage, "parse")
        return None, f"{first}; after one repair: {exc}"


class _OpenAIRole:
    """What the OpenAI-compatible roles share: their config, usage counter and chat client."""

    def __init__(
        self,
        config: OpenAIConfig,
        usage: Usage | None = None,
        *,
        cache: ResponseCache | None = None,
        max_instruction_chars: int = 2000,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.config = config
        self.usage = usage if usage is not None else Usage()
        self.client = ChatClient(config, self.usage, cache, sleep=sleep)
        self.max_instruction_chars = max_instruction_chars


class OpenAIProposer(_OpenAIRole):
    """ProposeLLM on an OpenAI-compatible server.

    The prompt asks for a ``probability`` per object (that the person accepts it); it becomes
    the object's ``score``, which ranks the proposals and which the agent compares with
    ``agent.proposal_commit_fraction`` of the best (the offline proposer's scores are the
    fitted acceptance model's, so both backends give the agent the same quantity). An object
    without a valid probability is scored by
    :func:`~openfmnav.foundation.parsing.parse_proposal_probabilities` and counted as a
    ``"probability"`` error in the role's usage.

    Fallback, when the reply cannot be used after one repair: the objects the instruction names
    itself, read from the household vocabulary (possibly none), with ``fallback`` set.
    """

    config: OpenAIProposeConfig  # the chat keys and top_k

    def propose(self, instruction: str) -> Proposal:
        text = clean_instruction(instruction, self.max_instruction_chars)
        prompt = render("propose", self.config.chain_of_thought, instruction=quote(text))
        parsed, error = _ask(self.client, prompt, parse_proposal_probabilities)
        reading = parse_instruction(text, load_vocabulary())
        if parsed is not None:
            objects, thought, missing = parsed
            if missing:
                # Usable, but not rated: counted as a "probability" error in the role's usage
                # (run results), the objects scored as parse_proposal_probabilities says.
                add_error(self.usage, "probability")
                log.warning(
                    "ProposeLLM gave no valid probability for %d of %d objects (%s); "
                    "they keep the reply's score or the lowest probability given",
                    len(missing),
                    len(objects),
                    ", ".join(missing),
                )
            # Ranked best first by P(accept): equal ones keep the reply's order.
            objects = tuple(sorted(objects[: self.config.top_k], key=lambda o: -o.score))
            return Proposal(
                objects,
                thought if self.config.chain_of_thought else "",
                confidence=reading.confidence,
                context=reading.context,
            )
        from openfmnav.foundation.backends.embedding import named_objects

        self.usage.fallbacks += 1
        named = tuple(named_objects(text, load_vocabulary()))
        log.warning("ProposeLLM reply unusable (%s); fallback: objects named in the text", error)
        return Proposal(
            objects=named,
            confidence=reading.confidence,
            context=reading.context,
            thought="",
            fallback=f"propose: reply unusable ({error}); used the objects the instruction "
            f"names ({len(named)})",
        )


class OpenAIReasoner(_OpenAIRole):
    """ReasonLLM on an OpenAI-compatible server.

    Fallback: every area scores :data:`FALLBACK_SCORE` (the agent then takes the nearest
    frontier), with ``fallback`` set.
    """

    def score(
        self, goal: str, thought: str, descriptions: Sequence[AreaDescription | str]
    ) -> Scores:
        if not descriptions:
            return Scores(values=())
        n = len(descriptions)
        # The model reads the text: an AreaDescription renders as "This area contains ...".
        areas = "\n".join(f"{i + 1}. {quote(str(d))}" for i, d in enumerate(descriptions))
        prompt = render(
            "reason",
            self.config.chain_of_thought,
            goal=quote(goal),
            thought=quote(thought or "(none)"),
            count=str(n),
            areas=areas,
        )
        parsed, error = _ask(self.client, prompt, lambda r: (parse_scores(r, n), r))
        if parsed is not None:
            values, reply = parsed
            from openfmnav.foundation.parsing import extract_thought

            return Scores(values, extract_thought(reply) if self.config.chain_of_thought else "")
        self.usage.fallbacks += 1
        log.warning("ReasonLLM reply unusable (%s); fallback: equal scores", error)
        return Scores(
            values=tuple(FALLBACK_SCORE for _ in descriptions),
            fallback=f"reason: reply unusable ({error}); all {n} areas scored {FALLBACK_SCORE}",
        )


class OpenAIDiscoverer(_OpenAIRole):
    """DiscoverVLM on an OpenAI-compatible server with image input (base64 PNG).

    Fallback: an empty discovery with ``fallback`` set.
    """

    def discover(
        self, observation: Observation, instruction: str, known: Sequence[str]
    ) -> Discovery:
        text = clean_instruction(instruction, self.max_instruction_chars)
        prompt = render(
            "discover",
            self.config.chain_of_thought,
            instruction=quote(text),
            known="[" + ", ".join(quote(k) for k in known) + "]",
        )
        png = encode_png(observation.rgb)
        parsed, error = _ask(self.client, prompt, parse_discovery, image_png=png)
        if parsed is not None:
            vocab = load_vocabulary()
            known_set = {vocab.canonical(k) for k in known}
            new, proposals, thought = parsed
            new = tuple(n for n in new if n not in known_set)
            return Discovery(new, proposals, thought if self.config.chain_of_thought else "")
        self.usage.fallbacks += 1
        log.warning("DiscoverVLM reply unusable (%s); fallback: nothing discovered", error)
        return Discovery(fallback=f"discover: reply unusable ({error}); nothing discovered")

    def settle(self, instruction: str, seen: Sequence[str]) -> Discovery:
        """Which object on the map serves best (text only; see
        :class:`~openfmnav.foundation.Settler`). Fallback: none, with ``fallback`` set."""
        text = clean_instruction(instruction, self.max_instruction_chars)
        prompt = render(
            "settle",
            self.config.chain_of_thought,
            instruction=quote(text),
            seen="[" + ", ".join(quote(k) for k in seen) + "]",
        )
        parsed, error = _ask(self.client, prompt, lambda r: parse_settle(r, seen))
        if parsed is not None:
            objects, thought = parsed
            objects = tuple(sorted(objects, key=lambda o: -o.score))[:1]
            return Discovery((), objects, thought if self.config.chain_of_thought else "")
        self.usage.fallbacks += 1
        log.warning("DiscoverVLM settle reply unusable (%s); fallback: nothing", error)
        return Discovery(fallback=f"settle: reply unusable ({error}); nothing chosen")


def crop_box(
    rgb: np.ndarray, box_xyxy: tuple[float, float, float, float], margin: float = 0.15
) -> np.ndarray:
    """The part of ``rgb`` (H, W, 3) inside ``box_xyxy`` (pixels) widened by ``margin`` of its
    size on each side, clipped to the image (at least 1 × 1 pixel)."""
    h, w = rgb.shape[:2]
    x0, y0, x1, y1 = (float(v) for v in box_xyxy)
    mx, my = margin * max(1.0, x1 - x0), margin * max(1.0, y1 - y0)
    c0, c1 = int(max(0, np.floor(x0 - mx))), int(min(w, np.ceil(x1 + mx)))
    r0, r1 = int(max(0, np.floor(y0 - my))), int(min(h, np.ceil(y1 + my)))
    c1, r1 = max(c1, min(w, c0 + 1)), max(r1, min(h, r0 + 1))
    return rgb[r0:r1, c0:c1]


class OpenAIVerifier(_OpenAIRole):
    """VerifyVLM on an OpenAI-compatible server: the candidate's crop (base64 PNG) and its name.

    Fallback, when the reply cannot be used after one repair: a "no" with confidence 0 (no
    evidence either way) with ``fallback`` set.
    """

    def verify(
        self, observation: Observation, label: str, box_xyxy: tuple[float, float, float, float]
    ) -> Verdict:
        prompt = render("verify", self.config.chain_of_thought, label=quote(label))
        png = encode_png(crop_box(observation.rgb, box_xyxy))
        parsed, error = _ask(self.client, prompt, lambda r: (parse_verdict(r), r), image_png=png)
        if parsed is not None:
            (yes, conf), reply = parsed
            from openfmnav.foundation.parsing import extract_thought

            thought = extract_thought(reply) if self.config.chain_of_thought else ""
            return Verdict(yes, conf, thought)
        self.usage.fallbacks += 1
        log.warning("VerifyVLM reply unusable (%s); fallback: no evidence", error)
        return Verdict(False, 0.0, fallback=f"verify: reply unusable ({error}); no evidence")
