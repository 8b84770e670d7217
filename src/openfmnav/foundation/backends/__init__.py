"""openfmnav.foundation.backends."""
