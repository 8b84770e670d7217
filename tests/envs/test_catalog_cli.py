"""``openfmnav catalog``: the categories and colours the generator produces."""

import json

from openfmnav.cli import main
from openfmnav.envs.sim import catalog


def test_catalog_json_lists_every_category_with_its_colours(capsys):
    assert main(["catalog", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    by_name = {c["name"]: c for c in rec["categories"]}
    assert list(by_name) == list(catalog.CATEGORIES)
    assert by_name["toilet"]["colors"] == ["white", "beige", "gray"]
    assert by_name["plant"]["multi_colored"] is False
    assert "plant" in rec["single_colored"] and "bed" in rec["multi_colored"]
    assert set(rec["multi_colored"]) | set(rec["single_colored"]) == set(catalog.CATEGORIES)
    assert by_name["chair"]["hm3d"] and not by_name["piano"]["hm3d"]
    assert rec["colors"] == list(catalog.COLORS)
    assert rec["sampled_houses"] == 0 and "instances" not in by_name["bed"]


def test_catalog_sample_counts_what_houses_hold(capsys):
    from openfmnav.envs.sim.house import generate_house

    assert main(["catalog", "--sample", "1", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    house = generate_house(0, "large")
    beds = [o for o in house.objects if o.category == "bed"]
    bed = next(c for c in rec["categories"] if c["name"] == "bed")
    assert bed["instances"] == len(beds) and sum(bed["rooms"].values()) == len(beds)
    assert set(bed["colors_seen"]) <= set(bed["colors"])
    assert sum(c["instances"] for c in rec["categories"]) == len(house.objects)


def test_catalog_table_and_bad_sample(capsys):
    assert main(["catalog"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{len(catalog.CATEGORIES)} categories")
    assert "one colour (2): plant, globe" in out
    assert main(["catalog", "--sample", "-1"]) == 2
    assert "--sample must be >= 0" in capsys.readouterr().err
