from __future__ import annotations

import pickle

import pytest

from openfmnav.foundation.cache import ResponseCache, cache_key, image_sha256
from openfmnav.foundation.usage import UsageBook, add_error


def test_cache_key_depends_on_every_part_of_the_request():
    msgs = [{"role": "user", "content": "hi"}]
    base = cache_key("openai", "m", msgs, image_hashes=("a",), temperature=0.0, max_tokens=10)
    assert base == cache_key(
        "openai", "m", msgs, image_hashes=("a",), temperature=0.0, max_tokens=10
    )
    others = [
        cache_key("other", "m", msgs, image_hashes=("a",), temperature=0.0, max_tokens=10),
        cache_key("openai", "m2", msgs, image_hashes=("a",), temperature=0.0, max_tokens=10),
        cache_key("openai", "m", [{"role": "user", "content": "ho"}], image_hashes=("a",)),
        cache_key("openai", "m", msgs, image_hashes=("b",), temperature=0.0, max_tokens=10),
        cache_key("openai", "m", msgs, image_hashes=("a",), temperature=0.5, max_tokens=10),
        cache_key("openai", "m", msgs, image_hashes=("a",), temperature=0.0, max_tokens=11),
    ]
    assert base not in others and len(set(others)) == len(others)
    assert image_sha256(b"x") != image_sha256(b"y")


def test_cache_round_trip_persists_and_pickles(tmp_path):
    path = tmp_path / "sub" / "c.sqlite"
    c = ResponseCache(path)
    assert not path.exists()  # nothing opened in the constructor
    assert c.get("k") is None
    c.put("k", "reply", backend="openai", model="m", prompt_tokens=3, completion_tokens=4)
    c.close()
    c2 = pickle.loads(pickle.dumps(ResponseCache(path)))
    hit = c2.get("k")
    assert hit is not None and (hit.reply, hit.prompt_tokens, hit.completion_tokens) == (
        "reply",
        3,
        4,
    )
    assert len(c2) == 1
    with pytest.raises(ValueError, match="empty"):
        ResponseCache("  ")


def test_usage_book_snapshot_total_and_reset_in_place():
    book = UsageBook()
    p = book["propose"]
    p.calls, p.prompt_tokens, p.cost_usd = 2, 100, 0.5
    book["reason"].calls = 3
    add_error(book["reason"], "timeout")
    add_error(book["percept"], "timeout")
    snap = book.snapshot()
    assert snap["total"]["calls"] == 5 and snap["total"]["errors"] == {"timeout": 2}
    assert snap["propose"]["cost_usd"] == 0.5
    snap["propose"]["calls"] = 99  # a copy
    assert p.calls == 2
    book.reset()
    assert p.calls == 0 and book["reason"].errors == {} and book["propose"] is p
    with pytest.raises(KeyError, match="unknown role"):
        book["plan"]
