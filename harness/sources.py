"""The values ReShade's runtime feeds to `source = "..."` uniforms, frame by frame.

ReShade documents these sources (REFERENCE.md in crosire/reshade-shaders); the harness gives each a value that
is the same on every run, so that a capture's outputs are reproducible:

| source | value on frame n (from 0) |
| --- | --- |
| `frametime` | the frame time in ms (`frame_ms`, 60 Hz unless set) |
| `framecount` | n |
| `timer` | n * frame_ms: milliseconds since the first frame |
| `date` | (2000, 1, 1, seconds since midnight): a fixed day, with the clock at the timer |
| `random` | an integer in [min, max] (annotations, default 0 and 32767) from a generator seeded with 0 |
| `pingpong` | (value, direction): from `min` towards `max` at `step.x` per second and back at `step.y` |
| `bufready_depth` | true: a capture always has its depth |
| `key`, `mousebutton`, `overlay_open`, `overlay_active`, `overlay_hovered`, `screenshot` | false: no input |
| `mousepoint` | the centre of the screen; `mousedelta`, `mousewheel`: 0 |

Any other source is an error naming the uniform's file and line (never a silent zero).
"""
from __future__ import annotations

import numpy as np

from .errors import FxError

FRAME_MS = 1000.0 / 60.0
_FIXED_FALSE = {"key", "mousebutton", "overlay_open", "overlay_active", "overlay_hovered", "screenshot"}
SOURCES = ("frametime", "framecount", "timer", "date", "random", "pingpong", "bufready_depth", "mousepoint",
           "mousedelta", "mousewheel", *sorted(_FIXED_FALSE))


class Clock:
    """Source values for consecutive frames of one run (random and pingpong keep their state)."""

    def __init__(self, effect, width: int, height: int, frame_ms: float = FRAME_MS):
        self.effect, self.width, self.height, self.frame_ms = effect, width, height, float(frame_ms)
        self.rng = np.random.default_rng(0)
        self.pingpong: dict[str, list[float]] = {}
        for name, u in effect.uniforms.items():
            src = u.source
            if src is not None and src not in SOURCES:
                raise FxError(f"uniform {name}: source = {src!r} is not a source the harness feeds "
                              f"({', '.join(SOURCES)})", u.where)

    def values(self, frame: int) -> dict[str, list]:
        out = {}
        for name, u in self.effect.uniforms.items():
            src = u.source
            if src is None:
                continue
            n = u.rows * u.cols
            if src == "frametime":
                v = [self.frame_ms]
            elif src == "framecount":
                v = [frame]
            elif src == "timer":
                v = [frame * self.frame_ms]
            elif src == "date":
                v = [2000, 1, 1, frame * self.frame_ms / 1000.0]
            elif src == "random":
                lo, hi = int(u.annotations.get("min", 0)), int(u.annotations.get("max", 32767))
                v = [int(self.rng.integers(min(lo, hi), max(lo, hi) + 1)) for _ in range(n)]
            elif src == "pingpong":
                v = self._pingpong(name, u, frame)
            elif src == "bufready_depth":
                v = [1]
            elif src == "mousepoint":
                v = [self.width / 2.0, self.height / 2.0]
            else:  # mousedelta, mousewheel and the inputs that are never pressed
                v = [0]
            out[name] = (v + [0] * n)[:n] if len(v) < n else v[:n]
        return out

    def _pingpong(self, name: str, u, frame: int) -> list[float]:
        lo, hi = float(u.annotations.get("min", 0.0)), float(u.annotations.get("max", 1.0))
        step = u.annotations.get("step", [1.0, 1.0])
        up, down = (float(step[0]), float(step[1])) if isinstance(step, list) else (float(step), float(step))
        state = self.pingpong.setdefault(name, [lo, 1.0, -1])
        while state[2] < frame:  # advance one frame at a time, as the runtime does
            state[2] += 1
            if state[2] == 0:
                continue
            dt = self.frame_ms / 1000.0
            state[0] += (up if state[1] > 0 else -down) * dt
            if state[0] >= hi:
                state[0], state[1] = hi, -1.0
            elif state[0] <= lo:
                state[0], state[1] = lo, 1.0
        return [state[0], state[1]]
