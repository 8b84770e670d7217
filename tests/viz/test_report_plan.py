"""The report's episode pictures: the trajectory over the plan of the house it ran in."""

import base64
import io
import json
import os
import re
import shutil

import numpy as np
import pytest
from PIL import Image

from openfmnav.envs.sim import catalog
from openfmnav.envs.sim.house import generate_house
from openfmnav.envs.sim.navigation import build_nav_grid
from openfmnav.viz.map import TARGET
from openfmnav.viz.report import write_report
from openfmnav.viz.report_plan import (
    FURNITURE,
    STOP_ZONE,
    WALL,
    HouseCache,
    house_key,
    plan_picture,
    plan_view,
    stopped_object,
)

SEED = 7


@pytest.fixture(scope="module")
def house():
    return generate_house(SEED)


@pytest.fixture(scope="module")
def nav(house):
    return build_nav_grid(house)


def _big_floor_object(house, exclude=()):
    """The largest free-standing object (its centre pixel is its own, not a neighbour's)."""
    objs = [
        o
        for o in house.objects
        if o.support_id is None
        and catalog.SPECS[o.category].placement not in ("wall_mounted", "floor")
        and o.instance_id not in exclude
    ]
    return max(objs, key=lambda o: o.size_m[0] * o.size_m[1])


def _record(house, nav, targets, *, called_stop=True, **extra):
    pts = nav.reachable_points()
    a, b = pts[0], pts[len(pts) // 2]
    return {
        "episode_id": f"sim-test-{targets[0]:04d}",
        "scene_id": house.scene_id,
        "instruction": "Find it.",
        "kind": "objectnav",
        "targets": list(targets),
        "status": "ok",
        "failure": "stop_too_far" if called_stop else "exploration",
        "metrics": {"success": 0.0, "spl": 0.0, "distance_to_goal_m": 2.0},
        "steps": 2,
        "called_stop": called_stop,
        "trajectory": [[float(a[0]), float(a[1]), 0.0], [float(b[0]), float(b[1]), 0.0]],
        "collision_steps": [],
        "agent": {},
        **extra,
    }


def _pixel(img, view, x, y):
    """The pixel of world point (x, y) m: pixel centres sit at integer coordinates."""
    c, r = (x - view.x0_m) * view.px_per_m, (view.y1_m - y) * view.px_per_m
    return tuple(int(v) for v in img[round(r), round(c)])


def test_house_key_reads_scene_ids_and_run_records():
    assert house_key({"scene_id": "house-00007"}) == (7, "standard")
    assert house_key({"scene_id": "house-large-00400"}) == (400, "large")
    assert house_key({"scene_id": "x", "episode": {"house_seed": 3, "house_size": "large"}}) == (
        3,
        "large",
    )
    assert house_key({"scene_id": "hm3d/abc.glb"}) is None
    assert house_key({"scene_id": None}) is None


def test_thumbnail_has_walls_and_targets_where_the_house_has_them(house, nav):
    target = _big_floor_object(house)
    other = _big_floor_object(house, exclude={target.instance_id})
    rec = _record(house, nav, [target.instance_id])
    img, view, _ = plan_picture(rec, house, nav, longest_px=240)
    assert img.shape == (view.height_px, view.width_px, 3)

    # Along every wall's centre line (doorway gaps are separate walls): wall pixels.
    on_wall = []
    for w in house.walls:
        if w.z0_m > 0.5:
            continue
        cx, cy = (w.x0_m + w.x1_m) / 2, (w.y0_m + w.y1_m) / 2
        long_x = (w.x1_m - w.x0_m) > (w.y1_m - w.y0_m)
        half = ((w.x1_m - w.x0_m) if long_x else (w.y1_m - w.y0_m)) / 2 - 0.1
        for t in np.linspace(-half, half, 9) if half > 0 else [0.0]:
            x, y = (cx + t, cy) if long_x else (cx, cy + t)
            on_wall.append(_pixel(img, view, x, y) == WALL)
    assert len(on_wall) > 50 and np.mean(on_wall) > 0.95

    # Where the agent can stand (at least its radius from any wall) there is no wall pixel.
    pts = nav.reachable_points()[::25]
    assert len(pts) > 50
    assert not any(_pixel(img, view, x, y) == WALL for x, y in pts)

    # The target is filled green, another object is plain furniture, and the floor where a
    # STOP succeeds (the target's view points) is shaded.
    assert _pixel(img, view, target.x_m, target.y_m) == TARGET
    assert _pixel(img, view, other.x_m, other.y_m) == FURNITURE
    rr, cc = np.nonzero(nav.view_point_mask([target.instance_id]))
    xs, ys = nav.grid.cell_to_world(rr, cc)
    zone = [_pixel(img, view, x, y) == STOP_ZONE for x, y in zip(xs[::7], ys[::7], strict=True)]
    assert np.mean(zone) > 0.8
    n_target_px = int(np.all(img == TARGET, axis=-1).sum())
    fp = target.size_m[0] * target.size_m[1] * view.px_per_m**2
    assert 0.5 * fp < n_target_px < 3 * fp + 400  # the footprint plus its ring, nothing else


def test_stopped_object_prefers_the_agents_goal_then_the_nearest(house, nav):
    target = _big_floor_object(house)
    other = _big_floor_object(house, exclude={target.instance_id})
    goal = {"kind": "object", "label": other.category, "xy": [other.x_m, other.y_m]}
    rec = _record(house, nav, [target.instance_id], agent={"goal_changes": [goal]})
    o, how = stopped_object(rec, house)
    assert o.instance_id == other.instance_id and how == "the agent's object goal"
    img, view, text = plan_picture(rec, house, nav)
    color = other.attributes["color"]
    assert text.startswith(f"stopped at {color} {other.category} #{other.instance_id} (not a ")

    near = {"instance_id": target.instance_id, "category": target.category, "distance_m": 0.3}
    rec = _record(house, nav, [target.instance_id], final_nearby=[near])
    o, how = stopped_object(rec, house)
    assert o.instance_id == target.instance_id and how == "nearest object to the stop point"
    no_stop = _record(house, nav, [target.instance_id], called_stop=False)
    assert stopped_object(no_stop, house) is None


def test_house_cache_generates_each_house_once(house, nav, monkeypatch):
    import openfmnav.envs.sim.house as house_mod

    calls = []
    real = house_mod.generate_house
    monkeypatch.setattr(house_mod, "generate_house", lambda *a: calls.append(a) or real(*a))
    cache = HouseCache()
    rec = _record(house, nav, [0])
    first = cache.get(rec)
    assert first is not None and first[0].to_json() == house.to_json()
    assert cache.get(dict(rec, episode_id="other")) is first
    assert calls == [(SEED, "standard")]
    assert cache.get({"scene_id": "house-large-99999999999"}) is None  # bad seed: no plan


def _write_run(path, agent, records):
    path.mkdir()
    (path / "run.json").write_text(json.dumps({"agent": agent, "episodes": "test"}))
    (path / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))


def _decode(uri):
    data = base64.b64decode(uri.split(",", 1)[1])
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))


@pytest.fixture
def two_sim_runs(tmp_path, house, nav):
    target = _big_floor_object(house)
    other = _big_floor_object(house, exclude={target.instance_id})
    a = [_record(house, nav, [target.instance_id]), _record(house, nav, [other.instance_id])]
    toy = dict(a[0], episode_id="toy-0", scene_id=None)  # not the simulator: the grid drawing
    b = [_record(house, nav, [target.instance_id], called_stop=False), toy]
    _write_run(tmp_path / "a", "openfmnav", a)
    _write_run(tmp_path / "b", "fbe", b)
    (tmp_path / "a" / "videos").mkdir()
    (tmp_path / "a" / "videos" / f"{a[1]['episode_id']}.mp4").write_bytes(b"not a video")
    return tmp_path / "a", tmp_path / "b", a, b


def test_report_of_two_runs_has_a_plan_per_episode_and_the_links(two_sim_runs, tmp_path, house):
    dir_a, dir_b, a, b = two_sim_runs
    out = tmp_path / "elsewhere" / "report.html"
    page = write_report([dir_a, dir_b], out).read_text()
    assert page.count('class="thumb plan"') == 3  # the three simulator episodes
    assert page.count('<img class="thumb" ') == 1  # the toy one keeps the grid drawing
    # Each plan thumbnail opens its own larger map, in the page (no script, no network).
    opens = re.findall(r'<a class="plan" href="#([^"]+)"', page)
    boxes = re.findall(r'<div class="lightbox" id="([^"]+)"', page)
    assert len(opens) == 3 and sorted(opens) == sorted(boxes) and len(set(boxes)) == 3
    assert "<script" not in page and not re.search(r'(src|href)="(https?:)?//', page)
    # The video beside run a is linked relative to the report, and the link resolves.
    hrefs = re.findall(r'<a href="([^"#]+)">video</a>', page)
    assert hrefs == [f"../a/videos/{a[1]['episode_id']}.mp4"]
    assert (out.parent / hrefs[0]).resolve() == (dir_a / "videos" / f"{a[1]['episode_id']}.mp4")
    assert page.count("no video") == 3
    assert "legend" in page and "floor where a STOP succeeds" in page
    # The first thumbnail, decoded from the page, has its walls where the house has them.
    uri = re.search(r'class="thumb plan"[^>]*src="([^"]+)"', page).group(1)
    img = _decode(uri)
    traj = np.asarray([p[:2] for p in a[0]["trajectory"]])  # the same path in every record
    view = plan_view(house, 240, traj)
    assert img.shape[:2] == (view.height_px, view.width_px)
    # The north wall (the path starts by the south one, where the start square covers it).
    north = [w for w in house.walls if w.y0_m > house.depth_m - 0.1]
    assert len(north) == 1
    xs = np.linspace(north[0].x0_m + 0.2, north[0].x1_m - 0.2, 20)
    y = house.depth_m
    assert all(np.abs(np.subtract(_pixel(img, view, x, y), WALL)).max() <= 12 for x in xs)
    assert all(np.abs(np.subtract(_pixel(img, view, x, y + 0.3), WALL)).max() > 100 for x in xs)


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.mark.integration
def test_clicking_a_thumbnail_opens_the_larger_map(two_sim_runs, tmp_path):
    exe = _chromium()
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
    if exe is None or sync_playwright is None:
        if os.environ.get("OPENFMNAV_REQUIRE_INTEGRATION") == "1":
            pytest.fail("OPENFMNAV_REQUIRE_INTEGRATION=1 but chromium or playwright is missing")
        pytest.skip("chromium or playwright not installed")
    dir_a, dir_b, _, _ = two_sim_runs
    path = write_report([dir_a, dir_b], tmp_path / "report.html")
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=exe, args=["--headless", "--no-sandbox", "--disable-gpu"]
        )
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.goto(path.as_uri())
        box = page.locator("div.lightbox").first
        assert not box.is_visible()
        page.locator("a.plan").first.click()
        assert box.is_visible()
        big = box.locator("img.map")
        assert big.evaluate("e => e.naturalWidth") == 760
        assert big.bounding_box()["width"] > 500
        box.locator("figure > a", has_text="close").click()
        assert not box.is_visible()
        browser.close()
