"""The on-disk store of phrase embeddings, the vectorised need ranking and the fast typo index."""

from __future__ import annotations

import difflib
import hashlib
import logging
from collections.abc import Sequence

import numpy as np
import pytest

from openfmnav.config import FoundationConfig
from openfmnav.foundation.backends.embedding import (
    EmbeddingProposer,
    NeedRanker,
    _torch_threads,
    _use_phrases,
)
from openfmnav.foundation.backends.embedding_store import (
    default_cache_dir,
    encode_stored,
    resolve_cache_dir,
    store_key,
)
from openfmnav.foundation.backends.need_ranker import (
    ALSO_NEEDS_DISCOUNT,
    LEXICAL_WEIGHT,
    LexicalIndex,
)
from openfmnav.language.lexicon import _close_key, _vocab_words
from openfmnav.language.vocabulary import load_vocabulary


class HashEncoder:
    """Deterministic unit vectors from a hash of each text; counts the texts it embeds."""

    def __init__(self, identity: str | None = "hash-encoder-v1", dim: int = 16) -> None:
        if identity is not None:
            self.identity = identity
        self.dim = dim
        self.encoded = 0

    def encode(self, texts: Sequence[str]) -> np.ndarray:
        self.encoded += len(texts)
        out = np.empty((len(texts), self.dim), dtype=np.float32)
        for i, t in enumerate(texts):
            seed = int.from_bytes(hashlib.sha256(t.encode()).digest()[:8], "little")
            v = np.random.default_rng(seed).normal(size=self.dim)
            out[i] = v / np.linalg.norm(v)
        return out


TEXTS = ["wash your hands", "sit down", "use the sink"]


def test_second_call_reads_the_file_instead_of_encoding(tmp_path):
    enc = HashEncoder()
    first = encode_stored(enc, TEXTS, tmp_path, "t")
    assert enc.encoded == 3
    files = list(tmp_path.glob("t-*.npz"))
    assert len(files) == 1
    again = encode_stored(enc, TEXTS, tmp_path, "t")
    assert enc.encoded == 3  # nothing re-embedded
    np.testing.assert_array_equal(first, again)
    np.testing.assert_array_equal(first, HashEncoder().encode(TEXTS))


def test_other_texts_or_model_get_another_key(tmp_path):
    enc = HashEncoder()
    encode_stored(enc, TEXTS, tmp_path, "t")
    encode_stored(enc, [*TEXTS, "a new use"], tmp_path, "t")
    assert enc.encoded == 3 + 4
    other = HashEncoder(identity="another-model")
    encode_stored(other, TEXTS, tmp_path, "t")
    assert other.encoded == 3
    assert len(list(tmp_path.glob("t-*.npz"))) == 3
    assert store_key("m", ["ab", "c"]) != store_key("m", ["a", "bc"])


def test_corrupted_or_malformed_file_is_rebuilt(tmp_path, caplog):
    enc = HashEncoder()
    want = encode_stored(enc, TEXTS, tmp_path, "t")
    (path,) = tmp_path.glob("t-*.npz")
    path.write_bytes(b"not a zip file at all")
    with caplog.at_level(logging.WARNING):
        got = encode_stored(enc, TEXTS, tmp_path, "t")
    assert enc.encoded == 6
    assert "unreadable" in caplog.text
    np.testing.assert_array_equal(got, want)
    # Rewritten whole: the next call reads it again.
    encode_stored(enc, TEXTS, tmp_path, "t")
    assert enc.encoded == 6
    # Right key, wrong number of rows: rebuilt too.
    np.savez(path, key=np.asarray(store_key(enc.identity, TEXTS)), vectors=np.zeros((2, 16)))
    got = encode_stored(enc, TEXTS, tmp_path, "t")
    assert enc.encoded == 9
    np.testing.assert_array_equal(got, want)


def test_unwritable_folder_means_no_caching(tmp_path):
    blocker = tmp_path / "a file"
    blocker.write_text("x")
    enc = HashEncoder()
    out = encode_stored(enc, TEXTS, blocker / "cache", "t")  # its parent is a file
    assert out.shape == (3, 16)
    encode_stored(enc, TEXTS, blocker / "cache", "t")
    assert enc.encoded == 6
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a file"]


def test_no_folder_or_no_identity_never_writes(tmp_path):
    enc = HashEncoder(identity=None)
    encode_stored(enc, TEXTS, tmp_path, "t")
    encode_stored(HashEncoder(), TEXTS, None, "t")
    assert list(tmp_path.iterdir()) == []


def test_cache_dir_setting(monkeypatch, tmp_path):
    assert resolve_cache_dir("") is None
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert resolve_cache_dir("auto") == tmp_path / "openfmnav" == default_cache_dir()
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert default_cache_dir().parts[-2:] == (".cache", "openfmnav")
    assert resolve_cache_dir(str(tmp_path / "x")) == tmp_path / "x"


def test_build_roles_passes_the_folder(tmp_path):
    from openfmnav.foundation import build_roles

    roles = build_roles(FoundationConfig(embedding_cache_dir=str(tmp_path)), encoder=HashEncoder())
    assert isinstance(roles.proposer, EmbeddingProposer)
    assert roles.proposer.cache_dir == tmp_path
    roles.proposer.propose("I need to wash my hands")
    assert len(list(tmp_path.glob("vocabulary-uses-*.npz"))) == 1
    off = build_roles(FoundationConfig(embedding_cache_dir=""), encoder=HashEncoder())
    assert off.proposer.cache_dir is None  # type: ignore[attr-defined]


def test_ranker_scores_match_the_per_phrase_definition(tmp_path):
    vocab = load_vocabulary()
    enc = HashEncoder()
    ranker = NeedRanker(enc, vocab, cache_dir=tmp_path)
    texts = ["wash my hands", "watch the game", "I am cold"]
    got = ranker.vocabulary_scores_many(texts)
    phrases, owner, offset = _use_phrases(vocab)
    # An also_needs phrase counts ALSO_NEEDS_DISCOUNT less; uses and needs count in full.
    for phrase, o, off in zip(phrases, owner, offset, strict=True):
        e = vocab.entries[o]
        full = {x.strip().lower() for x in f"{e.uses},{e.needs}".split(",")}
        assert off == pytest.approx(0.0 if phrase.lower() in full else -ALSO_NEEDS_DISCOUNT)
    assert (offset < 0).sum() >= 4000  # ten also_needs for each of ~500 entries
    q = enc.encode(texts)
    p = q @ enc.encode(phrases).T + offset
    s = q @ enc.encode([e.sentence for e in vocab.entries]).T
    for row in range(len(texts)):
        best = np.full(len(vocab.entries), -1.0)
        np.maximum.at(best, owner, p[row])
        lexical = LEXICAL_WEIGHT * ranker.lexical.coverage(texts[row])
        np.testing.assert_allclose(got[row], 0.7 * best + 0.3 * s[row] + lexical, rtol=0, atol=1e-6)
    # A fresh ranker in a new "process" reads the matrices from disk and agrees.
    enc2 = HashEncoder()
    again = NeedRanker(enc2, vocab, cache_dir=tmp_path).vocabulary_scores_many(texts)
    assert enc2.encoded == len(texts)
    np.testing.assert_array_equal(got, again)


def test_torch_threads_are_put_back():
    torch = pytest.importorskip("torch")
    before = torch.get_num_threads()
    with _torch_threads(1):
        assert torch.get_num_threads() == 1
    assert torch.get_num_threads() == before
    with pytest.raises(RuntimeError), _torch_threads(1):
        raise RuntimeError("boom")
    assert torch.get_num_threads() == before


@pytest.mark.parametrize(
    "word",
    ["towle", "chiar", "sofaa", "refridgerator", "televison", "matress", "xqzvw", "lamb", "bedd"],
)
def test_length_index_gives_difflib_answer(word):
    _words, by_len = _vocab_words(load_vocabulary())
    keys = [k for group in by_len.values() for k in group]
    want = difflib.get_close_matches(word, keys, 1, 0.8)
    assert _close_key(word, by_len, 0.8) == (want[0] if want else None)


def test_an_also_needs_phrase_counts_less_than_a_need():
    # The same phrase as a need of one thing and an also_need of another: the thing whose own
    # needs name it ranks first, by 0.7 * ALSO_NEEDS_DISCOUNT (the phrase term's weight).
    from openfmnav.language.vocabulary import VocabEntry, Vocabulary

    need = "the strap on my bag snapped"
    vocab = Vocabulary(
        (
            VocabEntry("sewing kit", uses="sew on a button", needs=need, kind="small"),
            VocabEntry("safety pin", uses="pin a hem", also_needs=need, kind="small"),
        )
    )
    enc = HashEncoder()
    ranker = NeedRanker(enc, vocab)
    kit, pin = ranker.vocabulary_scores(need)
    q, s_kit, s_pin = enc.encode([need, *(e.sentence for e in vocab.entries)])
    sentences = 0.3 * float(q @ s_kit - q @ s_pin)  # both share every word of the need
    assert kit - pin == pytest.approx(0.7 * ALSO_NEEDS_DISCOUNT + sentences, abs=1e-5)
    assert ranker.closest_phrase([need], "safety pin") == need


def test_lexical_coverage_weighs_shared_rare_words():
    index = LexicalIndex(
        [
            ("draw a picture", "colour in a drawing"),  # crayon
            ("draw the curtains", "block the light"),  # curtain
            ("put up a picture", "hang a photo"),  # picture frame
            ("sit down", "rest my legs"),  # chair
        ]
    )
    # "draw" is in two objects' phrases, "picture" in two: the crayon has both.
    got = index.coverage("my daughter wants to draw a picture")
    assert got[0] == pytest.approx(1.0) and got[3] == 0.0
    assert 0.0 < got[1] < 1.0 and 0.0 < got[2] < 1.0
    # Stems: "drawing" and "pictures" are "draw" and "picture".
    np.testing.assert_allclose(index.coverage("drawing pictures"), got)
    # Function words and words no phrase has say nothing.
    assert not index.coverage("I need something please").any()
    assert not index.coverage("a unicorn").any()
