"""Optional dependencies name the extra that installs them."""

import pytest

from openfmnav.extras import require


def test_require_names_the_extra_for_a_missing_module():
    with pytest.raises(ImportError, match=r"pip install 'openfmnav\[sim\]'"):
        require("no_such_module_for_openfmnav", "sim")
    assert require("json", "viz").dumps([1]) == "[1]"
