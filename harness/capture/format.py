"""The capture format: one captured frame in a folder (see captures/README.md for the specification).

    capture.json   metadata (format, version, size, camera, ReShade depth settings, colour encoding)
    colour.exr     what the game presented to the post-process: channels R, G, B (A optional), half or float
    depth.exr      the raw depth buffer as the effect's DEPTH texture sees it: one 32-bit float channel Z

Row 0 of both images is the top of the screen. Nothing outside this module parses capture files.
Everything read is untrusted: sizes and channels are checked from the EXR header before pixels are read.
"""
from __future__ import annotations

import json
import math
import os
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import CaptureError
from ..io import read_image, write_exr, write_text

FORMAT_NAME = "ssilvb-capture"
FORMAT_VERSION = 1
MAX_PIXELS = 8192 * 8192
COLOUR_ENCODINGS = ("srgb", "linear")
# The global depth settings of ReShade.fxh a capture may declare, with their allowed ranges.
_FLAGS = ("UPSIDE_DOWN", "MIRRORED", "REVERSED", "LOGARITHMIC")
_INTEGER_DEPTH_KEYS = {"RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN", "RESHADE_DEPTH_INPUT_IS_MIRRORED",
                       "RESHADE_DEPTH_INPUT_IS_REVERSED", "RESHADE_DEPTH_INPUT_IS_LOGARITHMIC",
                       "RESHADE_DEPTH_INPUT_X_PIXEL_OFFSET", "RESHADE_DEPTH_INPUT_Y_PIXEL_OFFSET"}
RESHADE_DEPTH_KEYS = {
    "RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN": (0, 1), "RESHADE_DEPTH_INPUT_IS_MIRRORED": (0, 1),
    "RESHADE_DEPTH_INPUT_IS_REVERSED": (0, 1), "RESHADE_DEPTH_INPUT_IS_LOGARITHMIC": (0, 1),
    "RESHADE_DEPTH_MULTIPLIER": (1e-6, 1e6), "RESHADE_DEPTH_LINEARIZATION_FAR_PLANE": (1.0, 1e9),
    "RESHADE_DEPTH_INPUT_X_SCALE": (1e-3, 1e3), "RESHADE_DEPTH_INPUT_Y_SCALE": (1e-3, 1e3),
    "RESHADE_DEPTH_INPUT_X_OFFSET": (-1.0, 1.0), "RESHADE_DEPTH_INPUT_Y_OFFSET": (-1.0, 1.0),
    "RESHADE_DEPTH_INPUT_X_PIXEL_OFFSET": (-1e4, 1e4), "RESHADE_DEPTH_INPUT_Y_PIXEL_OFFSET": (-1e4, 1e4),
}
# Camera metadata: what a game does not tell ReShade. Effects bind uniforms to these keys with the
# annotation `capture = "<key>"`.
CAMERA_KEYS = {"fov_y_degrees": (1.0, 179.0), "near": (1e-6, 1e6), "far": (1e-6, 1e12)}
# What a reference's entry in capture.json may say about it
REFERENCE_ENTRY_KEYS = {"file", "radius", "rays", "quantity", "encoding", "mantissa_bits", "sources"}
# indirect.sources (`ssilvb capture bounce`): the bounce's shares by where its first hit lies, and how measured
BOUNCE_SOURCES = ("visible", "hidden", "offscreen")
# The values a reference may hold besides -1 (none): AO in [0, 1], light and errors not negative
REFERENCE_RANGES = {"ao": (0.0, 1.0), "ao_sigma": (0.0, 1.0), "indirect": (0.0, None), "indirect_sigma": (0.0, None),
                    "indirect_near": (0.0, None), "ambient": (0.0, None), "presented_ambient": (0.0, None),
                    "final": (0.0, None), "albedo": (0.0, 1.0)}
# References a capture may carry, with their channels; -1 where there is none (sky, unsampled pixels).
REFERENCE_KINDS = {"ao": ("AO",), "ao_sigma": ("AO",), "indirect": ("R", "G", "B"),
                   "indirect_sigma": ("R", "G", "B"), "indirect_near": ("R", "G", "B"),
                   "ambient": ("R", "G", "B"), "presented_ambient": ("R", "G", "B"), "final": ("R", "G", "B"),
                   "normals": ("X", "Y", "Z"), "albedo": ("R", "G", "B")}
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


@dataclass
class Capture:
    name: str
    path: Path
    width: int
    height: int
    camera: dict
    reshade_depth: dict
    colour_encoding: str
    colour: np.ndarray = field(repr=False)  # (H, W, 3) float32
    depth: np.ndarray = field(repr=False)   # (H, W) float32, raw
    description: str = ""
    references: dict = field(default_factory=dict, repr=False)  # name -> (H, W) float32; -1 = no reference
    reference_info: dict = field(default_factory=dict)          # name -> metadata (radius, rays, ...)

    def definitions(self) -> dict[str, str]:
        """The capture's ReShade depth settings as preprocessor definitions."""
        return {k: macro_text(v) for k, v in self.reshade_depth.items()}

    def values(self) -> dict:
        """Metadata an effect may bind uniforms to with `capture = "<key>"`: the camera keys, `fov_input` 0
        (what a capture's FOV measures: the vertical angle), and `ao_radius` (the radius the AO reference was
        rendered with) when there is one."""
        out = {**self.camera, "fov_input": 0}
        if "ao" in self.reference_info:
            out["ao_radius"] = self.reference_info["ao"]["radius"]
        return out


def macro_text(v) -> str:
    """A capture setting as the preprocessor definition ReShade would get: 1, 2, 1000.0."""
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, int):
        return str(v)
    return repr(float(v))


# -------------------------------------------------------------------------------------------------------------
# Reading

def read_json(path: Path, what: str, missing: str = "missing"):
    """A small JSON file (at most 1 MiB), parsed without evaluating anything; CaptureError names the file."""
    path = Path(path)
    if not path.is_file():
        raise CaptureError(f"{path}: {missing}")
    if path.stat().st_size > 1 << 20:
        raise CaptureError(f"{path}: larger than 1 MiB, not {what}")
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError) as e:
        raise CaptureError(f"{path}: not valid JSON ({e})") from None
    except RecursionError:
        raise CaptureError(f"{path}: nested too deeply to be {what}") from None


def read_metadata(folder: Path, require_camera: bool = True) -> dict:
    """capture.json, checked; raises CaptureError naming the file and the problem. `require_camera=False`
    accepts a frame whose camera is not known yet (what `ssilvb calibrate` infers)."""
    meta_path = Path(folder) / "capture.json"
    meta = read_json(meta_path, "capture metadata", "missing (a capture folder needs capture.json)")
    problems = _check_metadata(meta, require_camera)
    if problems:
        raise CaptureError(f"{meta_path}: " + "; ".join(problems))
    return meta


def _check_metadata(meta, require_camera: bool = True) -> list[str]:
    p: list[str] = []
    if not isinstance(meta, dict):
        return ["top level must be an object"]
    if meta.get("format") != FORMAT_NAME:
        p.append(f"'format' must be {FORMAT_NAME!r}")
    if meta.get("version") != FORMAT_VERSION:
        p.append(f"'version' must be {FORMAT_VERSION} (got {meta.get('version')!r})")
    for k in ("width", "height"):
        v = meta.get(k)
        if not isinstance(v, int) or isinstance(v, bool) or v < 1:
            p.append(f"'{k}' must be a positive integer")
    if not p and meta["width"] * meta["height"] > MAX_PIXELS:
        p.append(f"{meta['width']}x{meta['height']} exceeds the limit of {MAX_PIXELS} pixels")
    cam = meta.get("camera", None if require_camera else {})
    if not isinstance(cam, dict):
        p.append("'camera' must be an object with fov_y_degrees (and near, far); `ssilvb calibrate CAPTURE "
                 "--write-capture` infers them from the frame")
    else:
        if "fov_y_degrees" not in cam and require_camera:
            p.append("camera.fov_y_degrees is required (`ssilvb calibrate CAPTURE --write-capture` infers it)")
        for k, v in cam.items():
            if k not in CAMERA_KEYS:
                p.append(f"camera.{k} is not a known key ({', '.join(CAMERA_KEYS)})")
            elif not _number_in(v, *CAMERA_KEYS[k]):
                p.append(f"camera.{k} must be a number in [{CAMERA_KEYS[k][0]:g}, {CAMERA_KEYS[k][1]:g}]")
        if _number_in(cam.get("near"), 0, 1e12) and _number_in(cam.get("far"), 0, 1e12) and cam["far"] <= cam["near"]:
            p.append("camera.far must be greater than camera.near")
    rd = meta.get("reshade_depth", {})
    if not isinstance(rd, dict):
        p.append("'reshade_depth' must be an object")
    else:
        for k, v in rd.items():
            if k not in RESHADE_DEPTH_KEYS:
                p.append(f"reshade_depth.{k} is not a ReShade depth setting")
            elif not _number_in(v, *RESHADE_DEPTH_KEYS[k]):
                lo, hi = RESHADE_DEPTH_KEYS[k]
                p.append(f"reshade_depth.{k} must be a number in [{lo:g}, {hi:g}]")
            elif k in _INTEGER_DEPTH_KEYS and (isinstance(v, bool) or not isinstance(v, int)):
                # the shaders test these with #if: 1.0 is not a preprocessor integer
                p.append(f"reshade_depth.{k} must be an integer{' (0 or 1)' if k.endswith(_FLAGS) else ''}, "
                         f"got {v!r}")
    for key, default in (("colour", "colour.exr"), ("depth", "depth.exr")):
        sec = meta.get(key)
        if not isinstance(sec, dict):
            p.append(f"'{key}' must be an object with 'file'")
            continue
        f = sec.get("file", default)
        if not isinstance(f, str) or not _NAME.match(f) or "/" in f or "\\" in f:
            p.append(f"{key}.file must be a plain file name inside the capture folder (got {f!r})")
    refs = meta.get("references", {})
    if not isinstance(refs, dict):
        p.append("'references' must be an object")
    else:
        for name, ref in refs.items():
            if name not in REFERENCE_KINDS:
                p.append(f"references.{name} is not a known reference ({', '.join(REFERENCE_KINDS)})")
            elif not isinstance(ref, dict) or not isinstance(ref.get("file"), str) or not _NAME.match(ref["file"]):
                p.append(f"references.{name}.file must be a plain file name inside the capture folder")
            elif name == "ao" and not _number_in(ref.get("radius"), 1e-6, 1e6):
                p.append("references.ao.radius must be a positive number")
            elif "sources" in ref and (name != "indirect" or _bad_sources(ref["sources"])):
                p.append(f"references.{name}.sources must be an object of the shares "
                         f"{', '.join(BOUNCE_SOURCES)} (numbers in [0, 1]), rays and stride, under indirect only")
            elif set(ref) - REFERENCE_ENTRY_KEYS:
                bad = sorted(set(ref) - REFERENCE_ENTRY_KEYS)[0]
                p.append(f"references.{name}.{bad} is not a known key ({', '.join(sorted(REFERENCE_ENTRY_KEYS))})")
    enc = meta.get("colour", {}).get("encoding") if isinstance(meta.get("colour"), dict) else None
    if enc not in COLOUR_ENCODINGS:
        p.append(f"colour.encoding must be one of {', '.join(COLOUR_ENCODINGS)}")
    return p


def _bad_sources(v) -> bool:
    if not isinstance(v, dict) or set(v) != {*BOUNCE_SOURCES, "rays", "stride"}:
        return True
    return not all(_number_in(v[k], 0.0, 1.0) for k in BOUNCE_SOURCES) or \
        not all(_number_in(v[k], 1, 1e9) for k in ("rays", "stride"))


def write_metadata(folder: str | Path, meta: dict) -> Path:
    """capture.json replaced atomically by `meta`, checked first: nothing is written if it is not valid."""
    problems = _check_metadata(meta)
    path = Path(folder) / "capture.json"
    if problems:
        raise CaptureError(f"{path}: " + "; ".join(problems))
    return write_text(path, json.dumps(meta, indent=2) + "\n")


def _number_in(v, lo, hi) -> bool:
    if not isinstance(v, (int, float)) or isinstance(v, bool):
        return False
    try:
        return math.isfinite(v) and lo <= v <= hi
    except OverflowError:  # an integer of hundreds of digits has no float
        return False


def _read_exr(path: Path, want: list[list[str]], width: int, height: int, full_float: bool = False) -> np.ndarray:
    """Read an EXR whose channels are one of the name lists in `want`, after checking its header. A capture's
    files are its own: a symbolic link (which may lead out of the folder) is refused. `full_float`: 32-bit
    float channels required (depth: half floats hold 11 bits, far too few for hardware depth)."""
    import OpenEXR
    if path.is_symlink():
        raise CaptureError(f"{path}: a symbolic link; a capture's files must be in its folder")
    if not path.is_file():
        raise CaptureError(f"{path}: missing")
    try:
        header = OpenEXR.File(str(path), header_only=True).header()
    except Exception as e:  # the library raises plain RuntimeErrors
        raise CaptureError(f"{path}: not a readable EXR file ({e})") from None
    lo, hi = header["dataWindow"]
    w, h = int(hi[0] - lo[0] + 1), int(hi[1] - lo[1] + 1)
    if w < 1 or h < 1 or w * h > MAX_PIXELS:
        raise CaptureError(f"{path}: image size {w}x{h} is out of range")
    if (w, h) != (width, height):
        raise CaptureError(f"{path}: image is {w}x{h}, capture.json says {width}x{height}")
    names = sorted(c.name for c in header["channels"])
    match = next((cs for cs in want if sorted(cs) == names), None)
    if match is None:
        raise CaptureError(f"{path}: channels {', '.join(names)}; expected "
                           + " or ".join("(" + ", ".join(cs) + ")" for cs in want))
    if full_float:
        import OpenImageIO as oiio
        inp = oiio.ImageInput.open(str(path))
        fmt = str(inp.spec().format) if inp else ""
        if inp:
            inp.close()
        if fmt and fmt != "float":
            raise CaptureError(f"{path}: {fmt} channels; depth must be 32-bit float")
    image = read_image(path, CaptureError, MAX_PIXELS)
    return image.pixels[..., [image.channels.index(c) for c in match]]


def load_capture(folder: str | Path, require_camera: bool = True) -> Capture:
    folder = Path(folder)
    if not folder.is_dir():
        raise CaptureError(f"{folder}: not a capture folder")
    meta = read_metadata(folder, require_camera)
    w, h = meta["width"], meta["height"]
    colour = _read_exr(folder / meta["colour"].get("file", "colour.exr"),
                       [["R", "G", "B"], ["R", "G", "B", "A"]], w, h)[..., :3]
    depth = _read_exr(folder / meta["depth"].get("file", "depth.exr"), [["Z"]], w, h, full_float=True)[..., 0]
    if not np.isfinite(colour).all():
        raise CaptureError(f"{folder / meta['colour'].get('file', 'colour.exr')}: holds NaN or infinite values")
    depth_path = folder / meta["depth"].get("file", "depth.exr")
    if not np.isfinite(depth).all():
        raise CaptureError(f"{depth_path}: holds NaN or infinite values")
    mult = float(meta.get("reshade_depth", {}).get("RESHADE_DEPTH_MULTIPLIER", 1))
    lo, hi = float(depth.min()) * mult, float(depth.max()) * mult
    if lo < 0 or hi > 1:
        raise CaptureError(f"{depth_path}: depth times RESHADE_DEPTH_MULTIPLIER spans [{lo:g}, {hi:g}]; hardware "
                           "depth in any convention lies in [0, 1]")
    refs, info = {}, {}
    for name, ref in meta.get("references", {}).items():
        path = folder / ref["file"]
        data = _read_exr(path, [list(REFERENCE_KINDS[name])], w, h)
        data = data[..., 0] if data.shape[-1] == 1 else data
        if not np.isfinite(data).all():
            raise CaptureError(f"{path}: holds NaN or infinite values (use -1 for 'no reference')")
        if name in REFERENCE_RANGES:
            lo, hi = REFERENCE_RANGES[name]
            v = data[data != -1]
            if v.size and (v.min() < lo or (hi is not None and v.max() > hi)):
                span = f"[{lo:g}, {hi:g}]" if hi is not None else f"{lo:g} or more"
                raise CaptureError(f"{path}: values from {v.min():g} to {v.max():g}; a {name} reference holds {span} "
                                   "(or -1 where there is none)")
        refs[name], info[name] = data, {k: v for k, v in ref.items() if k != "file"}
    return Capture(folder.name, folder, w, h, dict(meta.get("camera", {})), dict(meta.get("reshade_depth", {})),
                   meta["colour"]["encoding"], colour, depth, str(meta.get("description", "")), refs, info)


def find_captures(root: str | Path) -> list[Path]:
    """Capture folders directly below `root` (those holding a capture.json)."""
    root = Path(root)
    return sorted(p for p in root.iterdir() if (p / "capture.json").is_file()) if root.is_dir() else []


# -------------------------------------------------------------------------------------------------------------
# Writing

def round_mantissa(a: np.ndarray, bits: int) -> np.ndarray:
    """`a` rounded to `bits` bits of mantissa (half floats hold 10). Noisy references are stored this way: a
    relative step of 2^-bits far below their own noise costs nothing in accuracy, and the zeroed low bits
    make them compress (8 bits: steps of 0.4 %, against references with noise of 1 % and more; with 8 bits
    for the values and 6 for the standard errors, demo-room's 320x180 capture of commit 2f504e5 shrinks from
    701 to 540 kB, 23 %)."""
    a = np.asarray(a, np.float32)
    u = a.view(np.uint32).astype(np.uint64)
    drop = 23 - bits
    u = ((u + (1 << (drop - 1))) >> drop) << drop  # round half up on the magnitude (sign bit untouched)
    return u.astype(np.uint32).view(np.float32).reshape(a.shape)


def write_capture(folder: str | Path, colour: np.ndarray, depth: np.ndarray, camera: dict,
                  reshade_depth: dict, colour_encoding: str = "srgb", description: str = "",
                  overwrite: bool = False, references: dict | None = None, require_camera: bool = True) -> Path:
    """Write a capture atomically: into a temporary sibling folder, then renamed into place. `references`:
    name -> (array, metadata dict), e.g. {"ao": (ao, {"radius": 1.5, "rays": 256})}."""
    folder = Path(folder)
    if folder.exists() and not overwrite:
        raise CaptureError(f"{folder}: already exists (--overwrite, or overwrite=True, replaces it)")
    colour = np.asarray(colour, np.float32)
    depth = np.asarray(depth, np.float32)
    h, w = depth.shape
    meta = {"format": FORMAT_NAME, "version": FORMAT_VERSION, "width": w, "height": h,
            "description": description, "camera": camera, "reshade_depth": reshade_depth,
            "colour": {"file": "colour.exr", "encoding": colour_encoding}, "depth": {"file": "depth.exr"}}
    references = references or {}
    if references:
        meta["references"] = {name: {"file": f"reference_{name}.exr", **info}
                              for name, (_, info) in references.items()}
    if not camera and not require_camera:
        del meta["camera"]
    problems = _check_metadata(meta, require_camera)
    if colour.shape[:2] != (h, w):
        problems.append(f"colour is {colour.shape[1]}x{colour.shape[0]}, depth is {w}x{h}")
    if problems:
        raise CaptureError(f"{folder}: " + "; ".join(problems))
    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=folder.parent))
    try:
        c16 = colour.astype(np.float16)
        write_exr(tmp / "colour.exr", {"R": c16[..., 0], "G": c16[..., 1], "B": c16[..., 2]})
        write_exr(tmp / "depth.exr", {"Z": depth})
        for name, (data, _) in references.items():
            # Half floats: references are noisy estimates (sigma 1e-2), half's 1e-3 steps lose nothing.
            data = np.asarray(data, np.float32).reshape(h, w, -1).astype(np.float16)
            write_exr(tmp / f"reference_{name}.exr", {c: data[..., i] for i, c in enumerate(REFERENCE_KINDS[name])})
        write_text(tmp / "capture.json", json.dumps(meta, indent=2) + "\n")
        os.chmod(tmp, 0o755)
        if folder.exists():
            old = folder.with_name(f".{folder.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            os.replace(folder, old)
            os.replace(tmp, folder)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, folder)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return folder
