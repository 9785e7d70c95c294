"""Scene descriptions: planes, boxes and spheres with albedo and emission, a sun, point lights, an ambient term
(optionally darkened by the game's own AO), a sky, a camera and a depth convention. They live in
captures/scenes/*.json (untrusted data, checked field by field); the analytic ray caster (synth.py) and the
Mitsuba renderer (render.py) both read them."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CaptureError
from .format import read_json

SCENE_DIR = Path(__file__).resolve().parents[2] / "captures" / "scenes"
MAX_OBJECTS = 256
CONVENTIONS = ("standard", "reversed", "reversed-infinite", "logarithmic", "upside-down")


@dataclass
class Plane:
    normal: tuple  # unit, pointing towards the camera side
    offset: float  # points P with dot(normal, P) = offset
    albedo: tuple = (0.7, 0.7, 0.7)
    emission: tuple = (0.0, 0.0, 0.0)


@dataclass
class Sphere:
    centre: tuple
    radius: float
    albedo: tuple = (0.7, 0.7, 0.7)
    emission: tuple = (0.0, 0.0, 0.0)


@dataclass
class Box:
    lo: tuple  # axis-aligned box corners
    hi: tuple
    albedo: tuple = (0.7, 0.7, 0.7)
    emission: tuple = (0.0, 0.0, 0.0)


def unit(v) -> tuple:
    v = np.asarray(v, float)
    n = np.linalg.norm(v)
    if not n > 0:
        raise CaptureError(f"zero-length direction {tuple(v)}")
    return tuple(v / n)


def _vec(v, n, where, lo=-1e6, hi=1e6):
    if not (isinstance(v, list) and len(v) == n and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                        and math.isfinite(x) and lo <= x <= hi for x in v)):
        raise CaptureError(f"{where}: expected {n} numbers in [{lo:g}, {hi:g}], got {v!r}")
    return tuple(float(x) for x in v)


def _num(v, where, lo, hi):
    if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and lo <= v <= hi):
        raise CaptureError(f"{where}: expected a number in [{lo:g}, {hi:g}], got {v!r}")
    return float(v)


def load_scene(path: str | Path) -> dict:
    path = Path(path)
    s = read_json(path, "a scene description", "scene description not found")
    if not isinstance(s, dict):
        raise CaptureError(f"{path}: top level must be an object")
    cam = s.get("camera", {})
    if not isinstance(cam, dict):
        raise CaptureError(f"{path}: camera must be an object")
    sun = s.get("sun", {})
    if not isinstance(sun, dict):
        raise CaptureError(f"{path}: sun must be an object")
    if s.get("depth", "reversed") not in CONVENTIONS:
        raise CaptureError(f"{path}: depth must be one of {', '.join(CONVENTIONS)}")
    if s.get("colour_encoding", "srgb") not in ("srgb", "linear"):
        raise CaptureError(f"{path}: colour_encoding must be srgb or linear")
    objs = s.get("objects")
    if not isinstance(objs, list) or not 0 < len(objs) <= MAX_OBJECTS:
        raise CaptureError(f"{path}: objects must be a list of 1 to {MAX_OBJECTS} shapes")
    near = _num(cam.get("near", 0.1), f"{path}: camera.near", 1e-6, 1e6)
    scene = {
        "name": path.stem, "description": str(s.get("description", "")),
        "camera": {"fov_y_degrees": _num(cam.get("fov_y_degrees"), f"{path}: camera.fov_y_degrees", 1, 179),
                   "near": near, "far": _num(cam.get("far", 100.0), f"{path}: camera.far", near * 1.001, 1e12)},
        "depth": s.get("depth", "reversed"), "colour_encoding": s.get("colour_encoding", "srgb"),
        "sun_direction": unit(_vec(sun.get("direction", [-0.4, 0.8, -0.45]), 3, f"{path}: sun.direction")),
        "sun_irradiance": _vec(sun.get("irradiance", [3.0, 2.85, 2.55]), 3, f"{path}: sun.irradiance", 0, 1e6),
        "ambient": _vec(s.get("ambient", [0.18, 0.2, 0.24]), 3, f"{path}: ambient", 0, 1e6),
        "lights": _lights(s.get("lights", []), path),
        "game_ao_radius": _game_ao(s.get("game_ao"), path),
        "ao_radius": _num(s.get("ao_radius", 1.5), f"{path}: ao_radius", 1e-4, 1e6),
        "objects": [],
    }
    # What the background shows: the ambient radiance unless the scene says otherwise (a game's sky box need
    # not be the light its ambient term stands for).
    scene["sky"] = _vec(s.get("sky", list(scene["ambient"])), 3, f"{path}: sky", 0, 1e6)
    for i, o in enumerate(objs):
        where = f"{path}: objects[{i}]"
        if not isinstance(o, dict):
            raise CaptureError(f"{where}: must be an object")
        albedo = _vec(o.get("albedo", [0.7, 0.7, 0.7]), 3, f"{where}.albedo", 0, 1)
        emission = _vec(o.get("emission", [0, 0, 0]), 3, f"{where}.emission", 0, 1e6)
        kind = o.get("type")
        if kind == "plane":
            obj = Plane(unit(_vec(o.get("normal"), 3, f"{where}.normal")), _num(o.get("offset", 0), f"{where}.offset",
                                                                                  -1e6, 1e6), albedo, emission)
        elif kind == "box":
            lo, hi = _vec(o.get("lo"), 3, f"{where}.lo"), _vec(o.get("hi"), 3, f"{where}.hi")
            if any(a >= b for a, b in zip(lo, hi, strict=True)):
                raise CaptureError(f"{where}: box lo must be below hi on every axis")
            obj = Box(lo, hi, albedo, emission)
        elif kind == "sphere":
            obj = Sphere(_vec(o.get("centre"), 3, f"{where}.centre"),
                         _num(o.get("radius"), f"{where}.radius", 1e-6, 1e6), albedo, emission)
        else:
            raise CaptureError(f"{where}: type must be plane, box or sphere")
        scene["objects"].append(obj)
    return scene


MAX_LIGHTS = 16


def _lights(v, path) -> list[dict]:
    """Point lights (a game's lamps): {"position": [x, y, z], "intensity": [r, g, b]} in W/sr-like units, so
    that a surface at distance r facing the light receives irradiance intensity / r^2."""
    if not isinstance(v, list) or len(v) > MAX_LIGHTS:
        raise CaptureError(f"{path}: lights must be a list of at most {MAX_LIGHTS} point lights")
    out = []
    for i, lt in enumerate(v):
        where = f"{path}: lights[{i}]"
        if not isinstance(lt, dict) or set(lt) - {"position", "intensity"}:
            raise CaptureError(f"{where}: must be an object with position and intensity")
        out.append({"position": _vec(lt.get("position"), 3, f"{where}.position"),
                    "intensity": _vec(lt.get("intensity"), 3, f"{where}.intensity", 0, 1e6)})
    return out


def _game_ao(v, path) -> float | None:
    """The game's own ambient occlusion, applied to the ambient term of the presented colour: {"radius": r}
    (cosine-weighted visibility within r, as a game's SSAO or baked AO would darken its ambient light)."""
    if v is None:
        return None
    if not isinstance(v, dict) or set(v) != {"radius"}:
        raise CaptureError(f"{path}: game_ao must be an object with a radius")
    return _num(v["radius"], f"{path}: game_ao.radius", 1e-4, 1e6)


class _Scenes(dict):
    """name -> a function returning the scene's objects, for every captures/scenes/*.json."""

    def __init__(self):
        super().__init__()
        for p in sorted(SCENE_DIR.glob("*.json")):
            self[p.stem] = (lambda path=p: load_scene(path)["objects"])


SCENES = _Scenes()
