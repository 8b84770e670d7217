"""openfmnav.language: reading instructions with no model.

The rule-based English understanding that the offline proposer, reasoner and verifier share:
the household vocabulary (:mod:`.vocabulary`, package data ``data/vocabulary.json``), the
words the offline models can read and typo repair (:mod:`.lexicon`), situation frames
(:mod:`.frames`), attribute phrases (:mod:`.attribute_phrases`), rooms (:mod:`.rooms`), the
instruction parser (:mod:`.instruction`) and instruction checks (:mod:`.text`). Nothing here
imports a model or a simulator.
"""
