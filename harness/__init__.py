"""SSILVB harness: compiles a ReShade FX effect through glslang and runs it on Vulkan over captured frames.

The API (errors are harness.errors.HarnessError subclasses with messages naming file and problem):
    load_capture(folder) -> Capture
    compile_effect(effect_path, width, height, definitions) -> Compiled
    run_effect(capture, effect_path, preset, defines, uniforms, device, ...) -> RunResult
    run_effects(capture, [(effect_path, defines, uniforms), ...], device) -> [outputs, ...]
    write_outputs(result, folder, effect_path)
"""
from .capture import Capture, load_capture
from .errors import HarnessError
from .run import DEFAULT_EFFECT, RunResult, compile_effect, run_effect, run_effects, write_outputs

__all__ = ["Capture", "DEFAULT_EFFECT", "HarnessError", "RunResult", "compile_effect", "load_capture",
           "run_effect", "run_effects", "write_outputs"]
