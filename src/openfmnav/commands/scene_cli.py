"""``openfmnav scene --seed 7 [--size large] --out DIR``: look at a generated house.

Writes ``DIR/scene.json`` (the house record, byte-identical for the same seed),
``DIR/topdown.png`` (plan with rooms, labelled furniture and view points), and a few egocentric
frames ``DIR/view_K_rgb.png``, ``view_K_depth.png``, ``view_K_instances.png`` with their poses
in ``DIR/views.json``.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any


def register(sub: Any) -> None:
    p = sub.add_parser("scene", help="generate a house and write its plan, frames and JSON")
    p.add_argument("--seed", type=int, default=7, help="house seed (0 .. 2^31-1)")
    p.add_argument(
        "--size",
        default="standard",
        help="house size: standard (4-9 rooms, sim-val v1) or large (10-14 rooms, sim-val v2)",
    )
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--views", type=int, default=4, help="number of egocentric views")
    p.add_argument("--width", type=int, default=640, help="frame width in pixels")
    p.add_argument("--height", type=int, default=480, help="frame height in pixels")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import imageio.v3 as iio
    import numpy as np

    from openfmnav.config import SimConfig
    from openfmnav.envs.sim.env import SimEnv
    from openfmnav.envs.sim.house import check_seed, check_size
    from openfmnav.viz.topdown import draw_topdown

    seed = check_seed(args.seed)
    size = check_size(args.size)
    if args.views < 0:
        raise ValueError(f"--views must be >= 0, got {args.views}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = SimConfig(width_px=args.width, height_px=args.height)
    with SimEnv(cfg) as env:
        house = env.load_house(seed, size)
        nav = env.nav
        assert nav is not None
        (out / "scene.json").write_text(house.to_json(), encoding="utf-8")
        poses = view_poses(house, nav, args.views)
        draw_topdown(house, nav, out=out / "topdown.png")
        records = []
        for k, (x, y, yaw, room) in enumerate(poses):
            obs = env.render_view(x, y, yaw, 0.0)
            iio.imwrite(out / f"view_{k}_rgb.png", obs.rgb)
            iio.imwrite(out / f"view_{k}_depth.png", depth_picture(obs.depth_m, cfg.max_depth_m))
            assert obs.semantic is not None
            ids = obs.semantic.instance_ids
            iio.imwrite(out / f"view_{k}_instances.png", instance_picture(ids))
            seen = sorted({int(i) for i in np.unique(ids) if i >= 0})
            records.append(
                {
                    "view": k,
                    "room": room,
                    "pose": {"x_m": round(x, 3), "y_m": round(y, 3), "yaw_rad": round(yaw, 4)},
                    "visible": [f"{i}: {house.object(i).label.text}" for i in seen],
                }
            )
        (out / "views.json").write_text(json.dumps(records, indent=1) + "\n", encoding="utf-8")
    print(f"{house.scene_id}: {len(house.rooms)} rooms, {len(house.objects)} objects -> {out}")
    return 0


def view_poses(house: Any, nav: Any, n: int) -> list[tuple[float, float, float, str]]:
    """Up to ``n`` poses, one per room (largest rooms first), looking from a reachable point
    near the room's centre towards its biggest object."""
    import numpy as np

    poses = []
    pts = nav.reachable_points()
    for room in sorted(house.rooms, key=lambda r: -r.area_m2)[:n]:
        objs = [o for o in house.objects if o.room_id == room.room_id and o.support_id is None]
        if not objs:
            continue
        big = max(objs, key=lambda o: o.size_m[0] * o.size_m[1] * o.size_m[2])
        x0, y0, x1, y1 = room.interior(0.3)
        inside = (pts[:, 0] > x0) & (pts[:, 0] < x1) & (pts[:, 1] > y0) & (pts[:, 1] < y1)
        cand = pts[inside]
        if len(cand) == 0:
            continue
        d_obj = np.hypot(cand[:, 0] - big.x_m, cand[:, 1] - big.y_m)
        # A point 2-3 m from the object, as central in the room as possible.
        cx, cy = room.center_xy
        score = np.abs(d_obj - 2.5) + 0.3 * np.hypot(cand[:, 0] - cx, cand[:, 1] - cy)
        x, y = (float(v) for v in cand[int(np.argmin(score))])
        yaw = math.atan2(big.y_m - y, big.x_m - x)
        poses.append((x, y, yaw, room.name))
    return poses


def depth_picture(depth_m: Any, max_depth_m: float) -> Any:
    """Depth as a colour picture (near = bright yellow, far = dark purple, no reading black)."""
    import numpy as np

    from openfmnav.extras import require

    colormaps = require("matplotlib", "viz").colormaps

    d = np.clip(depth_m / max_depth_m, 0.0, 1.0)
    rgb = (colormaps["magma"](1.0 - d)[..., :3] * 255).astype(np.uint8)
    rgb[depth_m <= 0] = 0
    return rgb


def instance_picture(ids: Any) -> Any:
    """Instance ids as distinct colours (background dark gray)."""
    import numpy as np

    ids = np.asarray(ids)
    rng = np.random.default_rng(12345)
    lut = rng.integers(40, 256, size=(int(max(ids.max(), 0)) + 2, 3)).astype(np.uint8)
    out = lut[np.clip(ids, 0, None)]
    out[ids < 0] = (30, 30, 30)
    return out
