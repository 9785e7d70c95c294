"""SSILVB.fx inside vkBasalt 0.3.2.8 (Debian `vkbasalt`), whose FX compiler is a mid-2020 copy of ReShade's:
the oldest dialect the effect claims. vkcube is the game, lavapipe the GPU, Xvfb the display.

vkBasalt keeps running after a compile error, so the test reads its log for compiler errors and for every pass
of the technique, and reads the screen: debug view 8 without SSILVB_DEBUG paints the frame magenta, which
proves that the effect ran and that a uniform set in vkBasalt.conf reached it. The negative case forces the
modern host path (native countbits), which vkBasalt's compiler must reject."""
from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from harness import fx
from harness.run import DEFAULT_EFFECT, INCLUDE_DIRS

SHADERS = DEFAULT_EFFECT.parent
LVP = "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json"


def _free_display() -> int:
    for n in range(90, 140):
        if not Path(f"/tmp/.X{n}-lock").exists() and not Path(f"/tmp/.X11-unix/X{n}").exists():
            return n
    raise RuntimeError("no free X display number")


@pytest.fixture(scope="module")
def xvfb(tmp_path_factory):
    for tool in ("Xvfb", "vkcube"):
        assert shutil.which(tool), f"{tool} is missing: `make test` installs xvfb and vulkan-tools"
    assert Path("/usr/share/vulkan/implicit_layer.d/vkBasalt.json").exists(), "vkbasalt is not installed"
    fb = tmp_path_factory.mktemp("fb")
    n = _free_display()
    proc = subprocess.Popen(["Xvfb", f":{n}", "-screen", "0", "320x240x24", "-fbdir", str(fb), "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(100):
        if (fb / "Xvfb_screen0").exists():
            break
        time.sleep(0.05)
    yield f":{n}", fb / "Xvfb_screen0"
    proc.terminate()
    proc.wait(10)


def screen(path: Path) -> np.ndarray:
    """Xvfb's framebuffer file (XWD: big-endian header, colour map, then 32-bit BGRX pixels) as (H, W, 3)."""
    d = path.read_bytes()
    f = struct.unpack(">25I", d[:100])
    header, width, height, bpl, ncolors = f[0], f[4], f[5], f[12], f[19]
    px = np.frombuffer(d, np.uint8, bpl * height, header + 12 * ncolors).reshape(height, bpl)
    return px[:, : width * 4].reshape(height, width, 4)[..., 2::-1]


def run_vkbasalt(display, fbfile, tmp: Path, effect: Path, settings: str = "", wait_for=None, seconds=30):
    conf, log = tmp / "vkBasalt.conf", tmp / "vkBasalt.log"
    conf.write_text(f"effects = ssilvb\nssilvb = {effect}\nreshadeIncludePath = {SHADERS}\n"
                    f"reshadeTexturePath = {tmp}\ndepthCapture = on\n{settings}")
    env = {**os.environ, "DISPLAY": display, "ENABLE_VKBASALT": "1", "VKBASALT_CONFIG_FILE": str(conf),
           "VKBASALT_LOG_FILE": str(log), "VKBASALT_LOG_LEVEL": "debug", "VK_ICD_FILENAMES": LVP}
    env.pop("VK_INSTANCE_LAYERS", None)  # the validation layer reports vkBasalt's own bugs
    game = subprocess.Popen(["vkcube"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    seen = None
    try:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline and game.poll() is None:
            time.sleep(0.5)
            if wait_for is not None:
                seen = screen(fbfile)
                if wait_for(seen):
                    break
            elif log.exists() and "fragment entry" in log.read_text(errors="replace"):
                time.sleep(2)
                break
    finally:
        game.terminate()
        try:
            game.wait(10)
        except subprocess.TimeoutExpired:
            game.kill()
    return log.read_text(errors="replace") if log.exists() else "", seen


def compile_errors(log: str) -> list[str]:
    # vkBasalt logs warnings at its "err" level too: only the compiler's "error X" lines are errors.
    return [line for line in log.splitlines() if re.search(r": error X\d+", line)]


def test_ssilvb_compiles_and_runs_in_vkbasalt(xvfb, tmp_path):
    display, fbfile = xvfb

    def magenta(img):
        return (np.abs(img[120, 160].astype(int) - [255, 0, 255]) <= 2).all()
    log, img = run_vkbasalt(display, fbfile, tmp_path, DEFAULT_EFFECT, "SSILVB_DebugView = 8\n", magenta)
    assert not compile_errors(log), "\n".join(compile_errors(log))
    # Every pass of the technique (as the harness reads it from the .fx with vkBasalt's macros) was built.
    eff = fx.load_effect(DEFAULT_EFFECT, fx.reshade_macros(500, 500, None), INCLUDE_DIRS)
    for p in eff.technique().passes:
        assert f"fragment entry: F__{p.pixel_shader}" in log, f"pass {p.name} missing from vkBasalt's log"
    assert img is not None and magenta(img), "the debug view did not reach the screen"


def test_modern_host_path_is_rejected_by_vkbasalt(xvfb, tmp_path):
    """The negative case: forcing the ReShade 5+ path (native countbits) must fail in vkBasalt's compiler,
    and the log check must see it."""
    display, fbfile = xvfb
    wrapper = tmp_path / "forced_modern.fx"
    wrapper.write_text('#define _SSILVB_HOST_MODERN 1\n#include "SSILVB.fx"\n')
    log, _ = run_vkbasalt(display, fbfile, tmp_path, wrapper, seconds=20)
    errors = compile_errors(log)
    assert errors and any("countbits" in e for e in errors), log[-2000:]
