"""openfmnav.foundation."""
