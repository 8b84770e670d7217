import pytest

from openfmnav.config import PRIOR_OBJECTS
from openfmnav.envs.sim import catalog
from openfmnav.envs.sim.builder import object_meshes
from tests.envs.conftest import make_object


def test_catalog_covers_priors_and_rare_objects() -> None:
    assert len(catalog.CATEGORIES) >= 40
    assert len(set(catalog.CATEGORIES)) == len(catalog.CATEGORIES)
    for name in PRIOR_OBJECTS:
        assert name in catalog.CATEGORIES, name
    for rare in ("piano", "fireplace", "washing machine", "treadmill", "aquarium"):
        assert rare in catalog.CATEGORIES
    assert set(catalog.HM3D_CATEGORIES) <= set(catalog.CATEGORIES)


@pytest.mark.parametrize("name", catalog.CATEGORIES)
def test_every_shape_is_several_primitives_within_its_box(name: str) -> None:
    spec = catalog.SPECS[name]
    parts = spec.shape(*spec.size)
    assert len(parts) >= 2
    for c in spec.colors:
        catalog.color_rgb(c)
    w, d, h = spec.size
    for p in parts:
        assert p.kind in ("box", "cylinder", "sphere")
        # Parts stay close to the nominal footprint (a few cm of handles/knobs allowed).
        assert abs(p.center[0]) - p.half[0] <= w / 2 + 0.1
        assert abs(p.center[1]) - p.half[1] <= d / 2 + 0.1
        assert p.center[2] - p.half[2] >= -1e-6
    # At least two colours per object, so shapes read at a glance.
    meshes = object_meshes(make_object(0, name, 0.0, 0.0, size=spec.size, color=spec.colors[0]))
    assert len(meshes) >= 2 or name in ("globe",)


def test_unknown_category_names_the_value() -> None:
    with pytest.raises(ValueError, match="'couchh'.*did you mean 'couch'"):
        catalog.check_category("couchh")
    with pytest.raises(ValueError, match="42"):
        catalog.check_category(42)
