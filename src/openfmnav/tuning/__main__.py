"""``python -m openfmnav.tuning``: the decision constants still set by hand, as markdown."""

from __future__ import annotations

import sys

from openfmnav.tuning import hand_table

if __name__ == "__main__":
    sys.stdout.write(hand_table())
