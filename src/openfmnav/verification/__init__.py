"""openfmnav.verification: do not stop at an object until the views agree it is the target.

:mod:`.verifier` holds the verifier, :mod:`.state` the evidence kept per candidate object and
:mod:`.geometry` where a detection lies in the world and where a world point falls in a frame.
"""
