"""The map file: one house's VSSM and what the agent knows of it, as arrays and a JSON header.

Format ``openfmnav.map``, version 1: one NumPy ``.npz`` archive (a zip file, compressed, read
with ``allow_pickle=False``) holding

* ``header``: a uint8 array, the UTF-8 bytes of a JSON object::

    {"format": "openfmnav.map", "version": 1, "house_id": "house-00007",
     "grid": {"cell_m": 0.05, "rows": 960, "cols": 960, "x0_m": -21.0, "y0_m": -23.5},
     "labels": ["bed", "chair", ...],          # channel_000, channel_001, ... in this order
     "map": {...},                             # VSSM.export_state meta: boxes, steps, views
     "instances": [{"label", "center_xy", "score", "cells"}, ...],   # for people; not read
     "verification": {...} or null,            # openfmnav.verification.persist
     "session": {"goal_counter": 1},           # written by openfmnav.agent.memory
     "arrays": {"occupied": {"dtype": "bool", "shape": [960, 960]}, ...}}

* the (rows, cols) arrays named in ``header["arrays"]``: ``occupied``, ``blocked``,
  ``explored``, ``tall`` (bool), ``det_zmin``, ``det_zmax`` (float32 metres, NaN: no
  detection), ``clear_votes`` (uint8) and one float32 score channel per label.

Rows grow with +y and columns with +x from the world point ``(x0_m, y0_m)``
(:class:`~openfmnav.mapping.grid.Grid`). A reader refuses a newer ``version``; a change that
an old reader would misread raises the version.

Writes are atomic (a temporary file in the same folder, then a rename), so a crash never
leaves half a map under the name. :func:`read_map_file` reads and checks the whole file before
returning: a caller that changes its state only after it returns is never left half-loaded.
"""

from __future__ import annotations

import json
import math
import os
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from openfmnav.mapping.grid import Grid

MAP_FORMAT = "openfmnav.map"
MAP_VERSION = 1
HEADER_KEY = "header"
#: Grid origins this close (m) are the same (a centre recomputed from a corner rounds).
ORIGIN_TOLERANCE_M = 1e-6


class MapFileError(ValueError):
    """A map file that cannot be used here; the message is one line naming the file."""


@dataclass(frozen=True)
class MapFile:
    """A map file read and checked by :func:`read_map_file`."""

    header: dict[str, Any]
    grid: Grid
    arrays: dict[str, np.ndarray]


def grid_json(grid: Grid) -> dict[str, Any]:
    return {
        "cell_m": float(grid.cell_m),
        "rows": int(grid.rows),
        "cols": int(grid.cols),
        "x0_m": float(grid.x0_m),
        "y0_m": float(grid.y0_m),
    }


def same_grid(a: Grid, b: Grid) -> bool:
    """Same cell size and shape, origins within :data:`ORIGIN_TOLERANCE_M`."""
    return (
        a.shape == b.shape
        and math.isclose(a.cell_m, b.cell_m, rel_tol=1e-9)
        and abs(a.x0_m - b.x0_m) <= ORIGIN_TOLERANCE_M
        and abs(a.y0_m - b.y0_m) <= ORIGIN_TOLERANCE_M
    )


def describe_grid(g: Grid) -> str:
    return f"{g.rows}x{g.cols} cells of {g.cell_m:g} m from ({g.x0_m:g}, {g.y0_m:g})"


def write_map_file(
    path: str | os.PathLike[str],
    *,
    house_id: str,
    grid: Grid,
    arrays: dict[str, np.ndarray],
    header: dict[str, Any],
) -> Path:
    """Write a map file atomically and return its path.

    Parameters
    ----------
    path : path-like
        The file (any name; ``.npz`` is not appended).
    house_id : str
        The house the map is of (a scene id); a reader for another house refuses the file.
    grid : Grid
        Geometry of every array.
    arrays : dict of str to np.ndarray
        (rows, cols) arrays; names must not be ``header``.
    header : dict
        The rest of the header (``labels``, ``map``, ``verification``, ...): JSON-able.

    Raises
    ------
    ValueError
        An empty house id, or an array of another shape than the grid.
    OSError
        The folder cannot be written (the old file, if any, is unchanged).
    """
    if not isinstance(house_id, str) or not house_id.strip():
        raise ValueError(f"house_id must be a non-empty string, got {house_id!r}")
    for name, a in arrays.items():
        if name == HEADER_KEY or a.shape != grid.shape:
            raise ValueError(f"map array {name!r} of shape {a.shape} does not fit {grid.shape}")
    head = {
        **header,
        "format": MAP_FORMAT,
        "version": MAP_VERSION,
        "house_id": house_id,
        "grid": grid_json(grid),
        "arrays": {k: {"dtype": str(a.dtype), "shape": list(a.shape)} for k, a in arrays.items()},
    }
    text = json.dumps(head, sort_keys=True, allow_nan=True).encode("utf-8")
    members: dict[str, Any] = {HEADER_KEY: np.frombuffer(text, np.uint8), **arrays}
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **members)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def _fail(path: Path, why: str) -> MapFileError:
    return MapFileError(f"map file {str(path)!r} {why}")


def read_map_file(path: str | os.PathLike[str], *, house_id: str) -> MapFile:
    """Read and check a whole map file (nothing else is changed).

    Raises
    ------
    MapFileError
        One line naming the file and why: it does not exist, is not a map file, is
        truncated or corrupt, is of a newer version or of another house.
    """
    path = Path(path)
    if not path.is_file():
        raise _fail(path, "does not exist")
    try:
        with np.load(path, allow_pickle=False) as npz:
            if HEADER_KEY not in npz.files:
                raise _fail(path, "is not an openfmnav map file (no header)")
            raw = npz[HEADER_KEY]
            try:
                header = json.loads(raw.tobytes().decode("utf-8"))
            except (UnicodeDecodeError, json.JSONDecodeError) as exc:
                raise _fail(path, f"has a corrupt header ({exc})") from exc
            grid = _check_header(path, header, house_id)
            specs = header.get("arrays")
            if not isinstance(specs, dict):
                raise _fail(path, "has a corrupt header (no array list)")
            arrays: dict[str, np.ndarray] = {}
            for name, spec in specs.items():
                if name not in npz.files:
                    raise _fail(path, f"is truncated or corrupt (array {name!r} missing)")
                a = npz[name]  # zipfile checks the CRC-32 of every member it reads
                if not isinstance(spec, dict) or list(a.shape) != spec.get("shape"):
                    raise _fail(path, f"is corrupt (array {name!r} has shape {a.shape})")
                if str(a.dtype) != spec.get("dtype") or a.shape != grid.shape:
                    raise _fail(path, f"is corrupt (array {name!r} is {a.dtype} {a.shape})")
                arrays[name] = a
    except MapFileError:
        raise
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, KeyError) as exc:
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise _fail(path, f"is truncated or corrupt ({detail})") from exc
    return MapFile(header=header, grid=grid, arrays=arrays)


def _check_header(path: Path, header: Any, house_id: str) -> Grid:
    if not isinstance(header, dict) or header.get("format") != MAP_FORMAT:
        got = header.get("format") if isinstance(header, dict) else type(header).__name__
        raise _fail(path, f"is not an openfmnav map file (format {got!r}, not {MAP_FORMAT!r})")
    version = header.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise _fail(path, f"has a corrupt header (version {version!r})")
    if version > MAP_VERSION:
        raise _fail(
            path,
            f"is of format version {version}, newer than this openfmnav reads "
            f"({MAP_VERSION}): update openfmnav",
        )
    if header.get("house_id") != house_id:
        raise _fail(path, f"is of house {header.get('house_id')!r}, not of {house_id!r}")
    g = header.get("grid")
    if not isinstance(g, dict):
        raise _fail(path, f"has a corrupt header (grid {g!r})")
    try:
        return Grid(
            cell_m=float(g["cell_m"]),
            rows=int(g["rows"]),
            cols=int(g["cols"]),
            x0_m=float(g["x0_m"]),
            y0_m=float(g["y0_m"]),
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise _fail(path, f"has a corrupt header (grid {g!r})") from exc


__all__ = [
    "HEADER_KEY",
    "MAP_FORMAT",
    "MAP_VERSION",
    "MapFile",
    "MapFileError",
    "describe_grid",
    "grid_json",
    "read_map_file",
    "same_grid",
    "write_map_file",
]
