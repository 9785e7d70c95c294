"""`make package`: the zip users install, laid out as ReShade's installer and users expect.

    Shaders/SSILVB.fx, Shaders/SSILVB/*.fxh    the effect and its headers
    Presets/quality/*.ini, Presets/games/...   quality fragments and per-game presets (with how they were made)
    Presets/README.md
    README.txt, LICENSE.txt
"""
from __future__ import annotations

import sys
import zipfile
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from .io import atomic_write
from .run import REPO

INSTALL = """SSILVB {version}: screen-space indirect lighting with a visibility bitmask
(Therrien, Levesque, Gilet 2023), for ReShade, GShade and vkBasalt.

ReShade (Windows)
  1. Install ReShade for your game (reshade.me), with depth access enabled.
  2. Copy the Shaders folder of this package into the game's reshade-shaders folder (it merges with
     Shaders/ there: SSILVB.fx and the SSILVB folder beside it).
  3. In the ReShade overlay, enable SSILVB. Under Camera set the game's field of view and near plane, and
     what the FOV measures ("Field of view is": most games show a horizontal FOV; Hor+ games, most modern
     ones, keep the vertical FOV of a 4:3 or 16:9 reference). Check the depth (Debug view: Depth over
     image) and fix ReShade's global RESHADE_DEPTH_* settings until near is dark, far is bright and the
     depth's edges lie on the image's; then Debug view: Metric grid should draw squares on floors and walls
     (stretched ones mean a wrong field of view).
     Under Range: "Leave nearer pixels untouched" keeps a first-person weapon or a HUD drawn into depth as
     the game draws it; "Fade out from / to" leaves far geometry, fog and the horizon alone.
  4. Optional: Presets/quality holds SSILVB's quality levels, named for what they are (low-half: Low
     quality at half resolution, ... ultra: Ultra at full resolution), and Presets/games holds presets made
     for one game. Selecting one in ReShade's preset list enables only SSILVB and resets what the file does
     not set: merge one into the preset you play with instead (`ssilvb preset merge`, or copy its
     [SSILVB.fx] lines by hand). Depth settings (RESHADE_DEPTH_*) belong in ReShade.ini, not in a preset:
     a preset's override the global ones for every depth effect. Presets/README.md says how each was made.

GShade
  As ReShade: copy Shaders into gshade-shaders. GShade defaults to RESHADE_DEPTH_INPUT_IS_REVERSED=0:
  set it to your game's convention.

vkBasalt (Linux, Vulkan games)
  In vkBasalt.conf:
      effects = ssilvb
      ssilvb = /path/to/Shaders/SSILVB.fx
      reshadeIncludePath = /path/to/Shaders
      depthCapture = on
      SSILVB_FovY = 70
  vkBasalt cannot pass preprocessor definitions: change the #define defaults in SSILVB/Settings.fxh
  (and RESHADE_DEPTH_* in SSILVB/Depth.fxh) instead. Uniforms are set by name as above.

  Enable it per game with the environment variable ENABLE_VKBASALT=1 (for Steam: ENABLE_VKBASALT=1 %command%
  in the launch options). vkBasalt reads vkBasalt.conf from $VKBASALT_CONFIG_FILE if set, else from the
  working directory or ~/.config/vkBasalt/.

Camera settings
  Field of view: the game's own setting, with "Field of view is" set to what it measures. Unity cameras
  take a vertical FOV (near plane 0.3 m by default); Unreal Engine takes a horizontal one (near plane 10 cm
  by default). If a game does not say, try horizontal at the screen's aspect: with the wrong FOV, walls
  and floors meeting at a right angle look bent in the Normals debug view.
  Near plane and far plane: RESHADE_DEPTH_LINEARIZATION_FAR_PLANE is the game's far / near (for an infinite
  far plane, use a very large value such as 10000000), and SSILVB's near plane the game's near plane in
  metres; then radii and distances are in metres.
  Depth: ReShade's DisplayDepth effect shows what ReShade's global depth settings make of the depth buffer.
  With ReShade's Generic Depth add-on (the Add-ons tab), pick the buffer that matches the scene, try "copy
  depth buffer before clear operations" if it is empty, and turn in-game MSAA off.

Troubleshooting
  - The whole screen darkens or nothing changes: the depth is wrong (see Depth above) or upside down
    (RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN), or reversed (RESHADE_DEPTH_INPUT_IS_REVERSED).
  - Halos around the weapon or the HUD: raise "Leave nearer pixels untouched".
  - Far hills or fog darkened: set "Fade out from / to".
  - Too slow: merge Presets/quality/low-half.ini or high-half.ini; half resolution is SSILVB_HALF_RES.

Direct3D 9 games are not supported: the bitmask needs integer operations.

Tested with the SSILVB harness (glslang, Vulkan) and vkBasalt 0.3.2.8; written for ReShade 5 and 6 and
GShade, which are expected to work, and for ReShade 4.4-4.9 (which take vkBasalt's code path). SDR, scRGB,
HDR10 (PQ) and HLG back buffers are supported. Licence: MIT (LICENSE.txt).
"""


def build(out_dir: Path) -> Path:
    try:
        ver = version("ssilvb")
    except PackageNotFoundError:
        ver = "dev"
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"SSILVB-{ver}.zip"
    files = [(REPO / "shaders" / "SSILVB.fx", "Shaders/SSILVB.fx")]
    files += [(p, f"Shaders/SSILVB/{p.name}") for p in sorted((REPO / "shaders" / "SSILVB").glob("*.fxh"))]
    presets = REPO / "presets"
    files += [(p, f"Presets/{p.relative_to(presets).as_posix()}") for p in sorted(presets.rglob("*"))
              if p.is_file() and p.suffix in (".ini", ".md", ".json")]

    def write(tmp: str) -> None:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            for src, name in files:
                z.write(src, name)
            z.writestr("README.txt", INSTALL.format(version=ver))
            z.write(REPO / "LICENSE", "LICENSE.txt")
    atomic_write(target, write)
    return target


if __name__ == "__main__":
    print(build(Path(sys.argv[1] if len(sys.argv) > 1 else REPO / "dist")))
