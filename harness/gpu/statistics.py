"""What a device's shader compiler makes of each pass of a technique: the compiler's own statistics
(registers, spills, code size, instruction count, occupancy) and the pixel shader's assembly, through
VK_KHR_pipeline_executable_properties. Builds the very pipelines EffectRunner runs (same SPIR-V, vertex
shader, render-target formats, blend state and descriptor layout), but allocates no memory and runs
nothing, so it also works on a device that cannot execute, such as RADV's null device (harness.isa).
Knows nothing about SSILVB."""
from __future__ import annotations

import vulkan as vk

from ..errors import GpuError
from .device import Device
from .formats import FORMATS
from .runtime import BACKBUFFER_FORMAT, make_layouts, make_pipeline, make_render_pass, reflect_bindings

_CAPTURE = (vk.VK_PIPELINE_CREATE_CAPTURE_STATISTICS_BIT_KHR
            | vk.VK_PIPELINE_CREATE_CAPTURE_INTERNAL_REPRESENTATIONS_BIT_KHR)


def _text(x) -> str:
    return x if isinstance(x, str) else vk.ffi.string(x).decode(errors="replace")


def _statistic_value(s):
    f = s.format
    if f == vk.VK_PIPELINE_EXECUTABLE_STATISTIC_FORMAT_BOOL32_KHR:
        return bool(s.value.b32)
    if f == vk.VK_PIPELINE_EXECUTABLE_STATISTIC_FORMAT_INT64_KHR:
        return int(s.value.i64)
    if f == vk.VK_PIPELINE_EXECUTABLE_STATISTIC_FORMAT_UINT64_KHR:
        return int(s.value.u64)
    return float(s.value.f64)


def _enumerate(d, name: str, struct: str, stype: int, info) -> list:
    """Call a two-call enumeration entry point of the extension through its raw function pointer, with every
    returned structure's sType set as the spec requires (the binding's wrappers leave it zero, which the
    validation layer reports)."""
    raw = vk.lib.vkGetDeviceProcAddr(d, name.encode())
    if raw == vk.ffi.NULL:
        raise GpuError(f"the device has no {name}")
    fn = vk.ffi.cast("PFN_" + name, raw)
    count = vk.ffi.new("uint32_t*")
    if fn(d, info, count, vk.ffi.NULL) != vk.VK_SUCCESS:
        raise GpuError(f"{name} failed")
    items = vk.ffi.new(f"{struct}[]", count[0])
    for item in items:
        item.sType = stype
    if fn(d, info, count, items) != vk.VK_SUCCESS:
        raise GpuError(f"{name} failed")
    return items


def _internal_representations(d, info) -> dict[str, str]:
    """The executable's textual representations (name -> text): sizes first, then the texts into buffers
    allocated here."""
    name = "vkGetPipelineExecutableInternalRepresentationsKHR"
    reps = _enumerate(d, name, "VkPipelineExecutableInternalRepresentationKHR",
                      vk.VK_STRUCTURE_TYPE_PIPELINE_EXECUTABLE_INTERNAL_REPRESENTATION_KHR, info)
    buffers = []
    for r in reps:
        buffers.append(vk.ffi.new("char[]", r.dataSize))
        r.pData = buffers[-1]
    fn = vk.ffi.cast("PFN_" + name, vk.lib.vkGetDeviceProcAddr(d, name.encode()))
    count = vk.ffi.new("uint32_t*", len(reps))
    if fn(d, info, count, reps) != vk.VK_SUCCESS:
        raise GpuError(f"{name} failed")
    return {vk.ffi.string(r.name).decode(): vk.ffi.buffer(b, r.dataSize)[:].rstrip(b"\0").decode(errors="replace")
            for r, b in zip(reps, buffers, strict=True) if r.isText}


def pass_statistics(device: Device, effect, modules: dict, width: int, height: int,
                    technique: str | None = None) -> list[dict]:
    """Per pass of the technique, in order: {"pass", "pixel_shader", "targets" (render-target count), "width",
    "height" (of its targets; the back buffer is width x height),
    "statistics" (the compiler's, by its names), "representations" (its texts, by name, e.g. "Assembly")},
    for the pixel shader's executable. The device must have been created with pipeline_statistics=True."""
    if not getattr(device, "statistics", False):
        raise GpuError("pass_statistics needs a Device(pipeline_statistics=True)")
    d = device.device
    out = []
    for decl in effect.technique(technique).passes:
        if decl.compute_shader:
            raise GpuError(f"{decl.where}: pass {decl.name} is a compute pass: ssilvb isa measures pixel passes")
        vert, frag = modules[("vert", decl.vertex_shader)], modules[("frag", decl.pixel_shader)]
        formats = ([FORMATS[BACKBUFFER_FORMAT].vk_format] if not decl.render_targets else
                   [FORMATS[effect.textures[n].format].vk_format for n in decl.render_targets])
        first = effect.textures[decl.render_targets[0]] if decl.render_targets else None
        size = (first.width, first.height) if first else (width, height)
        bindings, _, _ = reflect_bindings(decl.name, vert, frag)
        objects = []
        try:
            set_layout, layout = make_layouts(d, bindings)
            objects += [(set_layout, vk.vkDestroyDescriptorSetLayout), (layout, vk.vkDestroyPipelineLayout)]
            render_pass = make_render_pass(d, formats, decl.clear)
            objects.append((render_pass, vk.vkDestroyRenderPass))
            pipeline, shader_modules = make_pipeline(d, decl, vert, frag, layout, render_pass, len(formats),
                                                     flags=_CAPTURE)
            objects += [(m, vk.vkDestroyShaderModule) for m in shader_modules]
            objects.append((pipeline, vk.vkDestroyPipeline))
            pipeline_info = vk.ffi.new("VkPipelineInfoKHR*", {"sType": vk.VK_STRUCTURE_TYPE_PIPELINE_INFO_KHR,
                                                              "pipeline": pipeline})
            executables = _enumerate(d, "vkGetPipelineExecutablePropertiesKHR", "VkPipelineExecutablePropertiesKHR",
                                     vk.VK_STRUCTURE_TYPE_PIPELINE_EXECUTABLE_PROPERTIES_KHR, pipeline_info)
            index = next((i for i, e in enumerate(executables) if e.stages & vk.VK_SHADER_STAGE_FRAGMENT_BIT), None)
            if index is None:
                raise GpuError(f"{decl.where}: the compiler reports no pixel shader executable for pass {decl.name}")
            info = vk.ffi.new("VkPipelineExecutableInfoKHR*", {
                "sType": vk.VK_STRUCTURE_TYPE_PIPELINE_EXECUTABLE_INFO_KHR, "pipeline": pipeline,
                "executableIndex": index})
            stats = {_text(s.name): _statistic_value(s) for s in _enumerate(
                d, "vkGetPipelineExecutableStatisticsKHR", "VkPipelineExecutableStatisticKHR",
                vk.VK_STRUCTURE_TYPE_PIPELINE_EXECUTABLE_STATISTIC_KHR, info)}
            out.append({"pass": decl.name, "pixel_shader": decl.pixel_shader, "targets": len(formats),
                        "width": size[0], "height": size[1],
                        "subgroup_size": int(executables[index].subgroupSize),
                        "statistics": stats, "representations": _internal_representations(d, info)})
        finally:
            for obj, destroy in reversed(objects):
                destroy(d, obj, None)
    return out
