"""Runs an effect's technique on a Vulkan device, the way ReShade does.

From the parsed declarations (harness.fx.parse) and the reflected SPIR-V modules it creates the render
targets with their formats, sizes and mip levels, the samplers with their states, one uniform block per pass
packed from reflection, and one graphics pipeline per pass drawing a fullscreen triangle. The game's colour
and depth become the COLOR and DEPTH textures. Passes without a render target write the back buffer; as in
ReShade, later passes then read the updated back buffer through COLOR. Every pass is timed with Vulkan
timestamps (mip generation of its targets included). Knows nothing about SSILVB.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import vulkan as vk

from ..errors import GpuError
from .device import Device
from .formats import FORMATS, Format, decode, encode

BACKBUFFER_FORMAT = "RGBA16F"  # captured frames are float; ReShade's own back buffer is the game's format
_ALL_GRAPHICS = vk.VK_SHADER_STAGE_VERTEX_BIT | vk.VK_SHADER_STAGE_FRAGMENT_BIT
_IMAGE_USAGE = (vk.VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | vk.VK_IMAGE_USAGE_SAMPLED_BIT
                | vk.VK_IMAGE_USAGE_TRANSFER_SRC_BIT | vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT)

_ADDRESS = {"CLAMP": vk.VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, "WRAP": vk.VK_SAMPLER_ADDRESS_MODE_REPEAT,
            "MIRROR": vk.VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT,
            "BORDER": vk.VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER}
_FILTER = {"POINT": vk.VK_FILTER_NEAREST, "LINEAR": vk.VK_FILTER_LINEAR}
_MIPMODE = {"POINT": vk.VK_SAMPLER_MIPMAP_MODE_NEAREST, "LINEAR": vk.VK_SAMPLER_MIPMAP_MODE_LINEAR}
_BLEND = {"ZERO": vk.VK_BLEND_FACTOR_ZERO, "ONE": vk.VK_BLEND_FACTOR_ONE,
          "SRCCOLOR": vk.VK_BLEND_FACTOR_SRC_COLOR, "INVSRCCOLOR": vk.VK_BLEND_FACTOR_ONE_MINUS_SRC_COLOR,
          "SRCALPHA": vk.VK_BLEND_FACTOR_SRC_ALPHA, "INVSRCALPHA": vk.VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA,
          "DESTALPHA": vk.VK_BLEND_FACTOR_DST_ALPHA, "INVDESTALPHA": vk.VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA,
          "DESTCOLOR": vk.VK_BLEND_FACTOR_DST_COLOR, "INVDESTCOLOR": vk.VK_BLEND_FACTOR_ONE_MINUS_DST_COLOR}
_BLEND_OP = {"ADD": vk.VK_BLEND_OP_ADD, "SUBTRACT": vk.VK_BLEND_OP_SUBTRACT,
             "REVSUBTRACT": vk.VK_BLEND_OP_REVERSE_SUBTRACT, "MIN": vk.VK_BLEND_OP_MIN, "MAX": vk.VK_BLEND_OP_MAX}
# Descriptor kinds of a pass's bindings (EffectRunner._reflect_bindings)
_DESCRIPTOR = {"ubo": vk.VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, "sampler": vk.VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
               "image": vk.VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE, "storage": vk.VK_DESCRIPTOR_TYPE_STORAGE_IMAGE}
# spirv-cross reflection type -> (struct code, component count)
_MEMBER = {"float": ("f", 1), "vec2": ("f", 2), "vec3": ("f", 3), "vec4": ("f", 4),
           "int": ("i", 1), "ivec2": ("i", 2), "ivec3": ("i", 3), "ivec4": ("i", 4),
           "uint": ("I", 1), "uvec2": ("I", 2), "uvec3": ("I", 3), "uvec4": ("I", 4),
           "bool": ("I", 1), "bvec2": ("I", 2), "bvec3": ("I", 3), "bvec4": ("I", 4)}


@dataclass
class _Image:
    name: str
    fmt: Format
    fx_format: str
    width: int
    height: int
    mips: int
    image: object = None
    memory: object = None
    view: object = None         # all mip levels: for sampling
    target_view: object = None  # mip 0: for rendering
    mip_filter: int = 0         # blit filter for mip generation: linear where the format supports it
    srgb_view: object = None         # RGBA8 only: the same texels read with sRGB decoding (SRGBTexture)
    srgb_target_view: object = None  # and written with sRGB encoding (SRGBWriteEnable)


@dataclass
class _Pass:
    name: str
    decl: object
    targets: list                 # _Image list; [backbuffer target] for back buffer passes
    to_backbuffer: bool
    render_pass: object = None
    framebuffer: object = None
    pipeline: object = None
    layout: object = None
    set_layout: object = None
    pool: object = None
    descriptor_set: object = None
    ubo: tuple | None = None      # (buffer, memory, size)
    members: list = field(default_factory=list)  # (name, offset, type) of the uniform block
    modules: list = field(default_factory=list)
    compute: bool = False
    storage_views: list = field(default_factory=list)  # one mip level's view per storage object it writes
    written: list = field(default_factory=list)        # the images its storage objects write (mips after)


class EffectRunner:
    """An effect prepared for one frame size on one device. Use as a context manager or call close()."""

    def __init__(self, device: Device, effect, modules: dict, width: int, height: int, technique=None,
                 texture_dirs: list | None = None, shared: dict | None = None):
        """`shared`: the textures of effects loaded before this one (their runners' `images`). As in ReShade,
        a texture of the same name is the same texture: this runner renders into theirs."""
        self.dev, self.effect, self.width, self.height = device, effect, width, height
        self._shared = dict(shared or {})
        self._borrowed: list[_Image] = []
        self.texture_dirs = [Path(d) for d in texture_dirs] if texture_dirs is not None else \
            [Path(effect.path).resolve().parent]
        self.tech = effect.technique(technique)
        self.images: dict[str, _Image] = {}
        self.samplers: dict[str, object] = {}
        self.passes: list[_Pass] = []
        self.uniform_values = {name: list(u.default) for name, u in effect.uniforms.items()}
        self._staging = None
        self.stencil = None  # (image, memory, view, format, aspect): ReShade's one stencil buffer, when a pass uses it
        d = device.device
        try:
            self._create_images()
            self._create_stencil()
            for name, s in effect.samplers.items():
                self.samplers[name] = vk.vkCreateSampler(d, vk.VkSamplerCreateInfo(
                    magFilter=_FILTER[s.mag_filter], minFilter=_FILTER[s.min_filter],
                    mipmapMode=_MIPMODE[s.mip_filter], addressModeU=_ADDRESS[s.address_u],
                    addressModeV=_ADDRESS[s.address_v], addressModeW=_ADDRESS[s.address_w],
                    mipLodBias=s.lod_bias, anisotropyEnable=vk.VK_FALSE, maxAnisotropy=1.0,
                    compareEnable=vk.VK_FALSE, compareOp=vk.VK_COMPARE_OP_ALWAYS, minLod=s.min_lod,
                    maxLod=s.max_lod, borderColor=vk.VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK,
                    unnormalizedCoordinates=vk.VK_FALSE), None)
            for p in self.tech.passes:
                self.passes.append(self._create_pass(p, modules))
            self._create_queries()
            self._init_layouts()
            self._load_sources()
        except Exception:
            self.close()
            raise

    # ---------------------------------------------------------------------------------------------------------
    # Resources

    def _new_image(self, name: str, fx_format: str, width: int, height: int, mips: int,
                   storage: bool = False) -> _Image:
        fmt = FORMATS[fx_format]
        mips = max(1, min(mips, int(np.floor(np.log2(max(width, height)))) + 1))
        img = _Image(name, fmt, fx_format, width, height, mips)
        d = self.dev.device
        srgb = fmt.vk_format == vk.VK_FORMAT_R8G8B8A8_UNORM and not storage
        img.image = vk.vkCreateImage(d, vk.VkImageCreateInfo(
            flags=vk.VK_IMAGE_CREATE_MUTABLE_FORMAT_BIT if srgb else 0,
            imageType=vk.VK_IMAGE_TYPE_2D, format=fmt.vk_format,
            extent=vk.VkExtent3D(width=width, height=height, depth=1), mipLevels=mips, arrayLayers=1,
            samples=vk.VK_SAMPLE_COUNT_1_BIT, tiling=vk.VK_IMAGE_TILING_OPTIMAL,
            usage=_IMAGE_USAGE | (vk.VK_IMAGE_USAGE_STORAGE_BIT if storage else 0),
            sharingMode=vk.VK_SHARING_MODE_EXCLUSIVE, initialLayout=vk.VK_IMAGE_LAYOUT_UNDEFINED), None)
        img.memory = self.dev.allocate(vk.vkGetImageMemoryRequirements(d, img.image),
                                       vk.VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT)
        vk.vkBindImageMemory(d, img.image, img.memory, 0)

        def view(levels, vk_format=fmt.vk_format):
            return vk.vkCreateImageView(d, vk.VkImageViewCreateInfo(
                image=img.image, viewType=vk.VK_IMAGE_VIEW_TYPE_2D, format=vk_format,
                components=vk.VkComponentMapping(r=vk.VK_COMPONENT_SWIZZLE_IDENTITY,
                                                 g=vk.VK_COMPONENT_SWIZZLE_IDENTITY,
                                                 b=vk.VK_COMPONENT_SWIZZLE_IDENTITY,
                                                 a=vk.VK_COMPONENT_SWIZZLE_IDENTITY),
                subresourceRange=_range(0, levels)), None)
        img.view = view(mips)
        img.target_view = view(1)
        if srgb:
            img.srgb_view = view(mips, vk.VK_FORMAT_R8G8B8A8_SRGB)
            img.srgb_target_view = view(1, vk.VK_FORMAT_R8G8B8A8_SRGB)
        props = vk.vkGetPhysicalDeviceFormatProperties(self.dev.physical, fmt.vk_format)
        linear = props.optimalTilingFeatures & vk.VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT
        img.mip_filter = vk.VK_FILTER_LINEAR if linear else vk.VK_FILTER_NEAREST
        return img

    def _create_images(self) -> None:
        w, h = self.width, self.height
        game: dict[str, object] = {}  # every COLOR texture is the one back buffer, every DEPTH one the depth
        for name, t in self.effect.textures.items():
            if t.semantic in game:
                self.images[name] = game[t.semantic]  # owned once (see _owned)
            elif t.semantic == "COLOR":
                self.images[name] = game["COLOR"] = self._new_image(name, BACKBUFFER_FORMAT, w, h, 1)
            elif t.semantic == "DEPTH":
                self.images[name] = game["DEPTH"] = self._new_image(name, "R32F", w, h, 1)
            elif name in self._shared:
                img = self._shared[name]
                if (img.fx_format, img.width, img.height) != (t.format, t.width, t.height):
                    raise GpuError(f"{t.where}: texture {name} is already declared by another effect as "
                                   f"{img.width}x{img.height} {img.fx_format} (ReShade shares textures by name)")
                self.images[name] = img
                self._borrowed.append(img)
            else:
                stored = any(st.texture == name for st in getattr(self.effect, "storages", {}).values())
                self.images[name] = self._new_image(name, t.format, t.width, t.height, t.mip_levels, stored)
        # The back buffer passes render here; COLOR is then refreshed from it (a pass may read COLOR).
        # `source` keeps the uploaded frame, so that every run starts from the game's colour.
        self.backbuffer = self._new_image("<backbuffer>", BACKBUFFER_FORMAT, w, h, 1)
        self.source = self._new_image("<source>", BACKBUFFER_FORMAT, w, h, 1)
        self.color = next((self.images[n] for n, t in self.effect.textures.items() if t.semantic == "COLOR"), None)
        self.depth = next((self.images[n] for n, t in self.effect.textures.items() if t.semantic == "DEPTH"), None)
        if self.color is None:  # an effect that never reads COLOR still has a back buffer to show
            self.color = self._new_image("<color>", BACKBUFFER_FORMAT, w, h, 1)

    def _load_sources(self) -> None:
        """Textures declared with `source = "file"` (ReShade's image textures) hold that image, found in the
        texture folders (by default the effect's own), read with OpenImageIO: R, G, B, A in that order where the
        file names them, else its channels in order; missing channels read 0 (alpha 1). The image must have the
        texture's size."""
        from ..io import read_image
        jobs = []
        for name, t in self.effect.textures.items():
            src = t.annotations.get("source")
            if t.semantic is not None or src is None:
                continue
            if not isinstance(src, str) or not src or Path(src).is_absolute() or ".." in Path(src).parts:
                raise GpuError(f"{t.where}: source must name an image file in the texture folders, got {src!r}")
            path = next((Path(d) / src for d in self.texture_dirs if (Path(d) / src).is_file()), None)
            if path is None:
                raise GpuError(f"{t.where}: source {src!r} not found in {', '.join(map(str, self.texture_dirs))}")
            img = read_image(path, GpuError)
            if img.pixels.shape[:2] != (t.height, t.width):
                raise GpuError(f"{t.where}: {path} is {img.pixels.shape[1]}x{img.pixels.shape[0]}, the texture "
                               f"{t.width}x{t.height}")
            order = [img.channels.index(c) for c in "RGBA" if c in img.channels] or list(range(len(img.channels)))
            data = img.pixels[..., order]
            im = self.images[name]
            full = np.zeros(data.shape[:2] + (im.fmt.channels,), np.float32)
            if im.fmt.channels == 4 and data.shape[2] < 4:
                full[..., 3] = 1.0
            k = min(im.fmt.channels, data.shape[2])
            full[..., :k] = data[..., :k]
            jobs.append((im, encode(im.fmt, full)))
        if jobs:
            self._transfer([j[0] for j in jobs], [j[1] for j in jobs])
            cmd = self.dev.command_buffer()
            vk.vkBeginCommandBuffer(cmd, vk.VkCommandBufferBeginInfo(
                flags=vk.VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT))
            for im, _ in jobs:
                self._generate_mips(cmd, im)
            vk.vkEndCommandBuffer(cmd)
            self.dev.submit_and_wait(cmd)
            vk.vkFreeCommandBuffers(self.dev.device, self.dev.pool, 1, [cmd])

    def _create_stencil(self) -> None:
        """ReShade gives an effect one stencil buffer the size of the back buffer, cleared to 0 at the start of
        each frame before its first use (here: at the start of every frame)."""
        if not any(p.stencil.get("enable") for p in self.tech.passes):
            return
        d, phys = self.dev.device, self.dev.physical
        both = vk.VK_IMAGE_ASPECT_DEPTH_BIT | vk.VK_IMAGE_ASPECT_STENCIL_BIT
        candidates = ((vk.VK_FORMAT_S8_UINT, vk.VK_IMAGE_ASPECT_STENCIL_BIT),
                      (vk.VK_FORMAT_D24_UNORM_S8_UINT, both), (vk.VK_FORMAT_D32_SFLOAT_S8_UINT, both))
        usable = [c for c in candidates if vk.vkGetPhysicalDeviceFormatProperties(phys, c[0]).optimalTilingFeatures
                  & vk.VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT]
        if not usable:
            raise GpuError("the device offers no stencil format for the passes' StencilEnable")
        fmt, aspect = usable[0]
        image = vk.vkCreateImage(d, vk.VkImageCreateInfo(
            imageType=vk.VK_IMAGE_TYPE_2D, format=fmt, extent=vk.VkExtent3D(width=self.width, height=self.height,
                                                                             depth=1),
            mipLevels=1, arrayLayers=1, samples=vk.VK_SAMPLE_COUNT_1_BIT, tiling=vk.VK_IMAGE_TILING_OPTIMAL,
            usage=vk.VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT,
            sharingMode=vk.VK_SHARING_MODE_EXCLUSIVE, initialLayout=vk.VK_IMAGE_LAYOUT_UNDEFINED), None)
        memory = self.dev.allocate(vk.vkGetImageMemoryRequirements(d, image), vk.VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT)
        vk.vkBindImageMemory(d, image, memory, 0)
        view = vk.vkCreateImageView(d, vk.VkImageViewCreateInfo(
            image=image, viewType=vk.VK_IMAGE_VIEW_TYPE_2D, format=fmt,
            subresourceRange=vk.VkImageSubresourceRange(aspectMask=aspect, baseMipLevel=0, levelCount=1,
                                                        baseArrayLayer=0, layerCount=1)), None)
        self.stencil = (image, memory, view, fmt, aspect)
        cmd = self.dev.command_buffer()
        try:
            vk.vkBeginCommandBuffer(cmd, vk.VkCommandBufferBeginInfo(
                flags=vk.VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT))
            barrier = vk.VkImageMemoryBarrier(
                srcAccessMask=0, dstAccessMask=vk.VK_ACCESS_MEMORY_WRITE_BIT | vk.VK_ACCESS_MEMORY_READ_BIT,
                oldLayout=vk.VK_IMAGE_LAYOUT_UNDEFINED, newLayout=vk.VK_IMAGE_LAYOUT_GENERAL,
                srcQueueFamilyIndex=vk.VK_QUEUE_FAMILY_IGNORED, dstQueueFamilyIndex=vk.VK_QUEUE_FAMILY_IGNORED,
                image=image, subresourceRange=vk.VkImageSubresourceRange(aspectMask=aspect, baseMipLevel=0,
                                                                         levelCount=1, baseArrayLayer=0,
                                                                         layerCount=1))
            vk.vkCmdPipelineBarrier(cmd, vk.VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, vk.VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                                    0, 0, None, 0, None, 1, [barrier])
            vk.vkEndCommandBuffer(cmd)
            self.dev.submit_and_wait(cmd)
        finally:
            vk.vkFreeCommandBuffers(d, self.dev.pool, 1, [cmd])

    def _owned(self) -> list:
        """Each image this runner owns once (not those it shares with an effect loaded before it; a texture
        declared twice with one semantic is one image)."""
        out = []
        for img in getattr(self, "images", {}).values():
            if not any(img is b for b in getattr(self, "_borrowed", [])) and not any(img is o for o in out):
                out.append(img)
        return out

    def _all_images(self):
        """The images this runner owns (not those it shares with an effect loaded before it)."""
        yield from self._owned()
        yield self.backbuffer
        yield self.source
        if self.color not in self.images.values():
            yield self.color

    def _init_layouts(self) -> None:
        """Every image lives in GENERAL layout: attachments, sampled images and transfers alike."""
        cmd = self.dev.command_buffer()
        vk.vkBeginCommandBuffer(cmd, vk.VkCommandBufferBeginInfo(
            flags=vk.VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT))
        barriers = [vk.VkImageMemoryBarrier(
            srcAccessMask=0, dstAccessMask=vk.VK_ACCESS_MEMORY_READ_BIT | vk.VK_ACCESS_MEMORY_WRITE_BIT,
            oldLayout=vk.VK_IMAGE_LAYOUT_UNDEFINED, newLayout=vk.VK_IMAGE_LAYOUT_GENERAL,
            srcQueueFamilyIndex=vk.VK_QUEUE_FAMILY_IGNORED, dstQueueFamilyIndex=vk.VK_QUEUE_FAMILY_IGNORED,
            image=img.image, subresourceRange=_range(0, img.mips)) for img in self._all_images()]
        vk.vkCmdPipelineBarrier(cmd, vk.VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, vk.VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                                0, 0, None, 0, None, len(barriers), barriers)
        for img in self._all_images():  # defined contents: ReShade clears its textures on creation
            vk.vkCmdClearColorImage(cmd, img.image, vk.VK_IMAGE_LAYOUT_GENERAL, _clear_value(img.fmt).color, 1,
                                    [_range(0, img.mips)])
        _memory_barrier(cmd)
        vk.vkEndCommandBuffer(cmd)
        self.dev.submit_and_wait(cmd)
        vk.vkFreeCommandBuffers(self.dev.device, self.dev.pool, 1, [cmd])

    # ---------------------------------------------------------------------------------------------------------
    # Passes

    def _create_pass(self, decl, modules: dict) -> _Pass:
        """A pass's uniform block and descriptor set (from reflection), render pass and framebuffer (its
        targets), and graphics pipeline."""
        if decl.compute_shader:
            return self._create_compute_pass(decl, modules[("comp", decl.compute_shader)])
        to_bb = not decl.render_targets
        targets = [self.backbuffer] if to_bb else [self.images[n] for n in decl.render_targets]
        p = _Pass(decl.name, decl, targets, to_bb)
        vert, frag = modules[("vert", decl.vertex_shader)], modules[("frag", decl.pixel_shader)]
        bindings = self._reflect_bindings(p, vert, frag)
        self._create_descriptors(p, bindings)
        self._create_render_pass(p)
        self._create_pipeline(p, vert, frag)
        return p

    def _create_compute_pass(self, decl, comp) -> _Pass:
        """A compute pass (ReShade 5+): its uniform block, descriptor set (samplers, images and the storage
        objects' mip levels) and compute pipeline; it dispatches DispatchSizeX x Y x Z groups."""
        d = self.dev.device
        p = _Pass(decl.name, decl, [], False, compute=True)
        bindings, p.members, size = reflect_bindings(p.name, comp)
        if size:
            buf, mem = self.dev.buffer(size, vk.VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT)
            p.ubo = (buf, mem, size)
        storage_views = {}
        for kind, name in bindings.values():
            if kind == "storage":
                st = self.effect.storages[name]
                img = self.images[st.texture]
                if not 0 <= st.mip < img.mips:
                    raise GpuError(f"{st.where}: storage {name} writes mip {st.mip} of {img.name}, which has "
                                   f"{img.mips}")
                storage_views[name] = vk.vkCreateImageView(d, vk.VkImageViewCreateInfo(
                    image=img.image, viewType=vk.VK_IMAGE_VIEW_TYPE_2D, format=img.fmt.vk_format,
                    components=vk.VkComponentMapping(r=vk.VK_COMPONENT_SWIZZLE_IDENTITY,
                                                     g=vk.VK_COMPONENT_SWIZZLE_IDENTITY,
                                                     b=vk.VK_COMPONENT_SWIZZLE_IDENTITY,
                                                     a=vk.VK_COMPONENT_SWIZZLE_IDENTITY),
                    subresourceRange=_range(st.mip, 1)), None)
                p.storage_views.append(storage_views[name])
                if img not in p.written:
                    p.written.append(img)
        self._create_descriptors(p, bindings, vk.VK_SHADER_STAGE_COMPUTE_BIT, storage_views)
        sm = vk.vkCreateShaderModule(d, vk.VkShaderModuleCreateInfo(codeSize=len(comp.spirv), pCode=comp.spirv),
                                     None)
        p.modules.append(sm)
        stage = vk.VkPipelineShaderStageCreateInfo(stage=vk.VK_SHADER_STAGE_COMPUTE_BIT, module=sm,
                                                   pName=comp.entry)
        p.pipeline = vk.vkCreateComputePipelines(d, None, 1, [vk.VkComputePipelineCreateInfo(
            stage=stage, layout=p.layout)], None)[0]
        return p

    def _reflect_bindings(self, p: _Pass, vert, frag) -> dict[int, tuple[str, str]]:
        """The pass's bindings (reflect_bindings) and its uniform buffer; refuses a pass that samples a
        texture it renders to."""
        bindings, p.members, size = reflect_bindings(p.name, vert, frag)
        if size:
            buf, mem = self.dev.buffer(size, vk.VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT)
            p.ubo = (buf, mem, size)
        written = {t.name for t in p.targets}
        for kind, name in bindings.values():
            if kind in ("sampler", "image"):
                tex = self.images[self.effect.samplers[name].texture]
                if tex.name in written:
                    raise GpuError(f"{p.decl.where}: pass {p.name} samples {tex.name}, which it also renders to")
        return bindings

    def _create_descriptors(self, p: _Pass, bindings: dict[int, tuple[str, str]], stages: int = _ALL_GRAPHICS,
                            storage_views: dict | None = None) -> None:
        """The pass's descriptor set layout, pipeline layout, pool and set, written with its uniform buffer,
        samplers, images and (compute) storage images."""
        d = self.dev.device
        p.set_layout, p.layout = make_layouts(d, bindings, stages)
        counts: dict[int, int] = {}
        for k, _ in bindings.values():
            counts[_DESCRIPTOR[k]] = counts.get(_DESCRIPTOR[k], 0) + 1
        sizes = [vk.VkDescriptorPoolSize(type=t, descriptorCount=n) for t, n in counts.items()]
        p.pool = vk.vkCreateDescriptorPool(d, vk.VkDescriptorPoolCreateInfo(
            maxSets=1, poolSizeCount=len(sizes),
            pPoolSizes=sizes or [vk.VkDescriptorPoolSize(type=vk.VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
                                                         descriptorCount=1)]), None)
        p.descriptor_set = vk.vkAllocateDescriptorSets(d, vk.VkDescriptorSetAllocateInfo(
            descriptorPool=p.pool, descriptorSetCount=1, pSetLayouts=[p.set_layout]))[0]
        writes = []
        for b, (k, name) in sorted(bindings.items()):
            if k == "ubo":
                info = vk.VkDescriptorBufferInfo(buffer=p.ubo[0], offset=0, range=p.ubo[2])
                writes.append(vk.VkWriteDescriptorSet(dstSet=p.descriptor_set, dstBinding=b, descriptorCount=1,
                                                      descriptorType=_DESCRIPTOR[k], pBufferInfo=[info]))
            elif k == "storage":
                info = vk.VkDescriptorImageInfo(imageView=storage_views[name], imageLayout=vk.VK_IMAGE_LAYOUT_GENERAL)
                writes.append(vk.VkWriteDescriptorSet(dstSet=p.descriptor_set, dstBinding=b, descriptorCount=1,
                                                      descriptorType=_DESCRIPTOR[k], pImageInfo=[info]))
            else:
                tex = self.images[self.effect.samplers[name].texture]
                srgb = self.effect.samplers[name].srgb and tex.srgb_view is not None
                info = vk.VkDescriptorImageInfo(sampler=self.samplers[name] if k == "sampler" else None,
                                                imageView=tex.srgb_view if srgb else tex.view,
                                                imageLayout=vk.VK_IMAGE_LAYOUT_GENERAL)
                writes.append(vk.VkWriteDescriptorSet(dstSet=p.descriptor_set, dstBinding=b, descriptorCount=1,
                                                      descriptorType=_DESCRIPTOR[k], pImageInfo=[info]))
        if writes:
            vk.vkUpdateDescriptorSets(d, len(writes), writes, 0, None)

    def _create_render_pass(self, p: _Pass) -> None:
        """The pass's render pass (make_render_pass) and its framebuffer over the targets' mip 0."""
        d = self.dev.device
        # SRGBWriteEnable: 8-bit targets are written through their sRGB view (encoded, blended decoded), as in
        # ReShade; other formats have none and ReShade ignores the flag (the float back buffer: see
        # harness.fx.parse._srgb_write_entries)
        srgb = [p.decl.srgb_write and t.srgb_target_view is not None for t in p.targets]
        w, h = p.targets[0].width, p.targets[0].height
        stencil = self.stencil if p.decl.stencil.get("enable") else None
        if stencil is not None and (w, h) != (self.width, self.height):
            raise GpuError(f"{p.decl.where}: pass {p.name} uses the stencil buffer but renders at {w}x{h}, not the "
                           f"back buffer's {self.width}x{self.height}")
        p.render_pass = make_render_pass(d, [vk.VK_FORMAT_R8G8B8A8_SRGB if s else t.fmt.vk_format
                                             for t, s in zip(p.targets, srgb, strict=True)], p.decl.clear,
                                         stencil[3] if stencil else None)
        views = [t.srgb_target_view if s else t.target_view for t, s in zip(p.targets, srgb, strict=True)]
        views += [stencil[2]] if stencil else []
        p.framebuffer = vk.vkCreateFramebuffer(d, vk.VkFramebufferCreateInfo(
            renderPass=p.render_pass, attachmentCount=len(views), pAttachments=views, width=w, height=h,
            layers=1), None)

    def _create_pipeline(self, p: _Pass, vert, frag) -> None:
        p.pipeline, p.modules = make_pipeline(self.dev.device, p.decl, vert, frag, p.layout, p.render_pass,
                                              len(p.targets))

    def _create_queries(self) -> None:
        self.query_pool = vk.vkCreateQueryPool(self.dev.device, vk.VkQueryPoolCreateInfo(
            queryType=vk.VK_QUERY_TYPE_TIMESTAMP, queryCount=2 * len(self.passes)), None)

    # ---------------------------------------------------------------------------------------------------------
    # Inputs

    def set_uniforms(self, values: dict) -> None:
        """Set uniforms by name (each value a list of the uniform's size)."""
        for name, v in values.items():
            if name not in self.uniform_values:
                raise GpuError(f"the effect has no uniform named {name!r}")
            self.uniform_values[name] = list(v)
        for p in self.passes:
            if p.ubo is None:
                continue
            block = bytearray(p.ubo[2])
            for name, offset, typ in p.members:
                code, n = _MEMBER.get(typ, (None, 0))
                if code is None:
                    raise GpuError(f"uniform {name} has type {typ}, outside the harness's supported subset")
                vals = self.uniform_values.get(name, [0] * n)
                conv = [float(x) for x in vals] if code == "f" else [int(x) for x in vals]
                struct.pack_into(f"<{n}{code}", block, offset, *conv[:n])
            mem = p.ubo[1]
            mapped = vk.vkMapMemory(self.dev.device, mem, 0, p.ubo[2], 0)
            mapped[:] = bytes(block)
            vk.vkUnmapMemory(self.dev.device, mem)

    def upload(self, color: np.ndarray | None, depth: np.ndarray | None) -> None:
        """Colour (H, W, 3 or 4) and raw depth (H, W) of the frame, as float32."""
        jobs = []
        if color is not None:
            c = np.asarray(color, np.float32)
            if c.shape[:2] != (self.height, self.width):
                raise GpuError(f"colour is {c.shape[1]}x{c.shape[0]}, the effect was prepared for "
                               f"{self.width}x{self.height}")
            if c.shape[2] == 3:
                c = np.concatenate([c, np.ones(c.shape[:2] + (1,), np.float32)], axis=2)
            jobs.append((self.source, encode(self.source.fmt, c)))
        if depth is not None and self.depth is not None:
            z = np.asarray(depth, np.float32).reshape(self.height, self.width, 1)
            jobs.append((self.depth, encode(self.depth.fmt, z)))
        if jobs:
            self._transfer([j[0] for j in jobs], [j[1] for j in jobs])

    def _staging_buffer(self, size: int):
        if self._staging is None or self._staging[2] < size:
            if self._staging is not None:
                vk.vkDestroyBuffer(self.dev.device, self._staging[0], None)
                vk.vkFreeMemory(self.dev.device, self._staging[1], None)
            buf, mem = self.dev.buffer(size, vk.VK_BUFFER_USAGE_TRANSFER_SRC_BIT | vk.VK_BUFFER_USAGE_TRANSFER_DST_BIT)
            self._staging = (buf, mem, size)
        return self._staging

    def _transfer(self, images: list, data: list | None = None) -> list[bytes]:
        """Copy mip 0 of several images to (data given) or from the device in one submission, through one
        staging buffer."""
        offsets, total = [], 0
        for img in images:
            offsets.append(total)
            total += -(-img.width * img.height * img.fmt.texel_bytes // 16) * 16
        buf, mem, _ = self._staging_buffer(total)
        d = self.dev.device
        if data is not None:
            mapped = vk.vkMapMemory(d, mem, 0, total, 0)
            for off, raw in zip(offsets, data, strict=True):
                mapped[off:off + len(raw)] = raw
            vk.vkUnmapMemory(d, mem)
        cmd = self.dev.command_buffer()
        vk.vkBeginCommandBuffer(cmd, vk.VkCommandBufferBeginInfo(flags=vk.VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT))
        _memory_barrier(cmd)
        for img, off in zip(images, offsets, strict=True):
            region = vk.VkBufferImageCopy(bufferOffset=off, bufferRowLength=0, bufferImageHeight=0,
                                          imageSubresource=_layers(0), imageOffset=vk.VkOffset3D(x=0, y=0, z=0),
                                          imageExtent=vk.VkExtent3D(width=img.width, height=img.height, depth=1))
            if data is not None:
                vk.vkCmdCopyBufferToImage(cmd, buf, img.image, vk.VK_IMAGE_LAYOUT_GENERAL, 1, [region])
            else:
                vk.vkCmdCopyImageToBuffer(cmd, img.image, vk.VK_IMAGE_LAYOUT_GENERAL, buf, 1, [region])
        _memory_barrier(cmd, dst=vk.VK_PIPELINE_STAGE_ALL_COMMANDS_BIT | vk.VK_PIPELINE_STAGE_HOST_BIT)
        vk.vkEndCommandBuffer(cmd)
        self.dev.submit_and_wait(cmd)
        vk.vkFreeCommandBuffers(d, self.dev.pool, 1, [cmd])
        if data is not None:
            return []
        mapped = vk.vkMapMemory(d, mem, 0, total, 0)
        out = [bytes(mapped[off:off + img.width * img.height * img.fmt.texel_bytes])
               for img, off in zip(images, offsets, strict=True)]
        vk.vkUnmapMemory(d, mem)
        return out

    # ---------------------------------------------------------------------------------------------------------
    # Execution

    def _record(self, cmd) -> None:
        """One frame from the game's colour: every pass in order, each between two timestamps."""
        vk.vkCmdResetQueryPool(cmd, self.query_pool, 0, 2 * len(self.passes))
        _copy(cmd, self.source, self.color)
        if self.stencil is not None:
            image, _, _, _, aspect = self.stencil
            vk.vkCmdClearDepthStencilImage(cmd, image, vk.VK_IMAGE_LAYOUT_GENERAL,
                                           vk.VkClearDepthStencilValue(depth=1.0, stencil=0), 1,
                                           [vk.VkImageSubresourceRange(aspectMask=aspect, baseMipLevel=0, levelCount=1,
                                                                       baseArrayLayer=0, layerCount=1)])
            _memory_barrier(cmd)
        for i, p in enumerate(self.passes):
            vk.vkCmdWriteTimestamp(cmd, vk.VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, self.query_pool, 2 * i)
            if p.compute:
                vk.vkCmdBindPipeline(cmd, vk.VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline)
                vk.vkCmdBindDescriptorSets(cmd, vk.VK_PIPELINE_BIND_POINT_COMPUTE, p.layout, 0, 1,
                                           [p.descriptor_set], 0, None)
                vk.vkCmdDispatch(cmd, *p.decl.dispatch)
                _memory_barrier(cmd)
                if p.decl.generate_mips:
                    for img in p.written:
                        self._generate_mips(cmd, img)
                _memory_barrier(cmd)
                vk.vkCmdWriteTimestamp(cmd, vk.VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, self.query_pool, 2 * i + 1)
                continue
            t = p.targets[0]
            if p.to_backbuffer:
                _copy(cmd, self.color, self.backbuffer)
            clear = [_clear_value(x.fmt) for x in p.targets]
            if p.decl.stencil.get("enable") and self.stencil is not None:
                clear.append(vk.VkClearValue(depthStencil=vk.VkClearDepthStencilValue(depth=1.0, stencil=0)))
            vk.vkCmdBeginRenderPass(cmd, vk.VkRenderPassBeginInfo(
                renderPass=p.render_pass, framebuffer=p.framebuffer,
                renderArea=vk.VkRect2D(offset=vk.VkOffset2D(x=0, y=0),
                                       extent=vk.VkExtent2D(width=t.width, height=t.height)),
                clearValueCount=len(clear), pClearValues=clear), vk.VK_SUBPASS_CONTENTS_INLINE)
            vk.vkCmdBindPipeline(cmd, vk.VK_PIPELINE_BIND_POINT_GRAPHICS, p.pipeline)
            vk.vkCmdBindDescriptorSets(cmd, vk.VK_PIPELINE_BIND_POINT_GRAPHICS, p.layout, 0, 1,
                                       [p.descriptor_set], 0, None)
            # Negative viewport height (Vulkan 1.1) gives D3D's convention: NDC y = +1 is the top row, so the
            # effect's uv (0,0) and SV_Position (0,0) are the top-left corner, as in ReShade.
            vk.vkCmdSetViewport(cmd, 0, 1, [vk.VkViewport(x=0, y=float(t.height), width=float(t.width),
                                                         height=-float(t.height), minDepth=0.0, maxDepth=1.0)])
            vk.vkCmdSetScissor(cmd, 0, 1, [vk.VkRect2D(offset=vk.VkOffset2D(x=0, y=0),
                                                      extent=vk.VkExtent2D(width=t.width, height=t.height))])
            vk.vkCmdDraw(cmd, p.decl.vertex_count, 1, 0, 0)
            vk.vkCmdEndRenderPass(cmd)
            _memory_barrier(cmd)
            if p.to_backbuffer:
                _copy(cmd, self.backbuffer, self.color)
            elif p.decl.generate_mips:
                for img in p.targets:
                    self._generate_mips(cmd, img)
            _memory_barrier(cmd)
            vk.vkCmdWriteTimestamp(cmd, vk.VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, self.query_pool, 2 * i + 1)

    def _generate_mips(self, cmd, img: _Image) -> None:
        w, h = img.width, img.height
        for level in range(1, img.mips):
            nw, nh = max(1, w // 2), max(1, h // 2)
            blit = vk.VkImageBlit(srcSubresource=_layers(level - 1),
                                  srcOffsets=[vk.VkOffset3D(x=0, y=0, z=0), vk.VkOffset3D(x=w, y=h, z=1)],
                                  dstSubresource=_layers(level),
                                  dstOffsets=[vk.VkOffset3D(x=0, y=0, z=0), vk.VkOffset3D(x=nw, y=nh, z=1)])
            vk.vkCmdBlitImage(cmd, img.image, vk.VK_IMAGE_LAYOUT_GENERAL, img.image, vk.VK_IMAGE_LAYOUT_GENERAL,
                              1, [blit], img.mip_filter)
            _memory_barrier(cmd)
            w, h = nw, nh

    def execute(self, repeat: int = 1, warmup: int = 0, before=None) -> list[dict[str, float]]:
        """Run the technique `warmup + repeat` times from the uploaded frame, each a new frame (render targets
        keep what the last one left, as in a game); returns per-pass GPU milliseconds of each timed run.
        `before(n)` is called before frame n (from 0): the runtime-fed uniforms advance there."""
        cmd = self.dev.command_buffer()
        d = self.dev.device
        timings = []
        try:
            for run in range(warmup + repeat):
                if before is not None:
                    before(run)
                vk.vkResetCommandBuffer(cmd, 0)
                vk.vkBeginCommandBuffer(cmd, vk.VkCommandBufferBeginInfo(
                    flags=vk.VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT))
                self._record(cmd)
                vk.vkEndCommandBuffer(cmd)
                self.dev.submit_and_wait(cmd)
                if run >= warmup:
                    n = 2 * len(self.passes)
                    data = vk.ffi.new("uint64_t[]", n)
                    vk.vkGetQueryPoolResults(d, self.query_pool, 0, n, n * 8, vk.ffi.cast("void*", data), 8,
                                             vk.VK_QUERY_RESULT_64_BIT | vk.VK_QUERY_RESULT_WAIT_BIT)
                    ns = self.dev.timestamp_period_ns
                    timings.append({p.name: (data[2 * i + 1] - data[2 * i]) * ns / 1e6
                                    for i, p in enumerate(self.passes)})
        finally:
            vk.vkFreeCommandBuffers(d, self.dev.pool, 1, [cmd])
        return timings

    # ---------------------------------------------------------------------------------------------------------
    # Outputs

    def read_many(self, names: list[str]) -> dict[str, np.ndarray]:
        """Mip 0 of textures (by their .fx names) as (H, W, C) float32, in one transfer; "<final>" is the
        presented frame."""
        imgs = []
        for name in names:
            img = self.color if name == "<final>" else self.images.get(name)
            if img is None:
                raise GpuError(f"the effect has no texture named {name!r}")
            imgs.append(img)
        raws = self._transfer(imgs)
        return {n: decode(i.fmt, r, i.width, i.height) for n, i, r in zip(names, imgs, raws, strict=True)}

    def render_targets(self) -> list[str]:
        """Textures the technique renders to (or writes through storage objects), in pass order."""
        out = []
        for p in self.passes:
            names = p.decl.render_targets or [n for n, img in self.images.items() if any(img is w for w in p.written)]
            for t in names:
                if t not in out:
                    out.append(t)
        return out

    def close(self) -> None:
        d = self.dev.device
        if d is None:
            return
        vk.vkDeviceWaitIdle(d)
        for p in self.passes:
            for sm in p.modules:
                vk.vkDestroyShaderModule(d, sm, None)
            for v in p.storage_views:
                vk.vkDestroyImageView(d, v, None)
            for obj, fn in ((p.pipeline, vk.vkDestroyPipeline), (p.framebuffer, vk.vkDestroyFramebuffer),
                            (p.render_pass, vk.vkDestroyRenderPass), (p.pool, vk.vkDestroyDescriptorPool),
                            (p.layout, vk.vkDestroyPipelineLayout),
                            (p.set_layout, vk.vkDestroyDescriptorSetLayout)):
                if obj is not None:
                    fn(d, obj, None)
            if p.ubo is not None:
                vk.vkDestroyBuffer(d, p.ubo[0], None)
                vk.vkFreeMemory(d, p.ubo[1], None)
        self.passes = []
        if getattr(self, "query_pool", None) is not None:
            vk.vkDestroyQueryPool(d, self.query_pool, None)
            self.query_pool = None
        for s in self.samplers.values():
            vk.vkDestroySampler(d, s, None)
        self.samplers = {}
        imgs = self._owned()
        for extra in (getattr(self, "backbuffer", None), getattr(self, "source", None),
                      getattr(self, "color", None)):
            if extra is not None and extra not in imgs:
                imgs.append(extra)
        for img in imgs:
            for v in (img.view, img.target_view, img.srgb_view, img.srgb_target_view):
                if v is not None:
                    vk.vkDestroyImageView(d, v, None)
            if img.image is not None:
                vk.vkDestroyImage(d, img.image, None)
            if img.memory is not None:
                vk.vkFreeMemory(d, img.memory, None)
        self.images = {}
        if getattr(self, "stencil", None) is not None:
            image, memory, view, _, _ = self.stencil
            vk.vkDestroyImageView(d, view, None)
            vk.vkDestroyImage(d, image, None)
            vk.vkFreeMemory(d, memory, None)
            self.stencil = None
        if self._staging is not None:
            vk.vkDestroyBuffer(d, self._staging[0], None)
            vk.vkFreeMemory(d, self._staging[1], None)
            self._staging = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# -------------------------------------------------------------------------------------------------------------
# Pipeline objects. Module-level so that harness.gpu.isa builds exactly the pipelines the runner runs, on a
# device that cannot run them.

def reflect_bindings(pass_name: str, *stages) -> tuple[dict[int, tuple[str, str]], list, int]:
    """Descriptor bindings from reflection, merged over the pass's stages (vertex and pixel, or compute):
    binding -> (kind, name), kind being "sampler" (name: the sampler), "image" (the sampler whose texture
    tex2Dfetch reads), "storage" (a storage object) or "ubo"; and the uniform block's members (name, offset,
    type) and size in bytes."""
    bindings: dict[int, tuple[str, str]] = {}
    members: list = []
    size = 0
    for m in stages:
        r = m.reflection
        for t in r.get("textures", []):
            bindings[t["binding"]] = ("sampler", t["name"])
        for t in r.get("separate_images", []):
            bindings[t["binding"]] = ("image", t["name"][len("__tex_"):])
        for t in r.get("images", []):
            bindings[t["binding"]] = ("storage", t["name"])
        for u in r.get("ubos", []):
            bindings[u["binding"]] = ("ubo", u["name"])
            these = r["types"][u["type"]]["members"]
            if members and [x["name"] for x in these] != [x[0] for x in members]:
                raise GpuError(f"pass {pass_name}: vertex and pixel shader disagree on the uniform block")
            members = [(x["name"], x["offset"], x["type"]) for x in these]
            size = max(size, u["block_size"])
    return bindings, members, size


def make_layouts(d, bindings: dict[int, tuple[str, str]], stages: int = _ALL_GRAPHICS):
    """A pass's descriptor set layout and pipeline layout."""
    layout_bindings = [vk.VkDescriptorSetLayoutBinding(binding=b, descriptorType=_DESCRIPTOR[k],
                                                        descriptorCount=1, stageFlags=stages)
                       for b, (k, _) in sorted(bindings.items())]
    set_layout = vk.vkCreateDescriptorSetLayout(d, vk.VkDescriptorSetLayoutCreateInfo(
        bindingCount=len(layout_bindings), pBindings=layout_bindings or None), None)
    layout = vk.vkCreatePipelineLayout(d, vk.VkPipelineLayoutCreateInfo(
        setLayoutCount=1, pSetLayouts=[set_layout]), None)
    return set_layout, layout


def make_render_pass(d, vk_formats: list[int], clear: bool, stencil_format: int | None = None):
    """One subpass writing every target (cleared first where the pass says ClearRenderTargets), and the stencil
    buffer where the pass tests it (kept from pass to pass). Every structure stays in a local for the whole
    call: a temporary freed early can make a driver drop a colour export."""
    load = vk.VK_ATTACHMENT_LOAD_OP_CLEAR if clear else vk.VK_ATTACHMENT_LOAD_OP_LOAD
    attachments = [vk.VkAttachmentDescription(
        format=f, samples=vk.VK_SAMPLE_COUNT_1_BIT, loadOp=load,
        storeOp=vk.VK_ATTACHMENT_STORE_OP_STORE, stencilLoadOp=vk.VK_ATTACHMENT_LOAD_OP_DONT_CARE,
        stencilStoreOp=vk.VK_ATTACHMENT_STORE_OP_DONT_CARE, initialLayout=vk.VK_IMAGE_LAYOUT_GENERAL,
        finalLayout=vk.VK_IMAGE_LAYOUT_GENERAL) for f in vk_formats]
    refs = [vk.VkAttachmentReference(attachment=i, layout=vk.VK_IMAGE_LAYOUT_GENERAL)
            for i in range(len(vk_formats))]
    depth_ref = None
    if stencil_format is not None:
        attachments.append(vk.VkAttachmentDescription(
            format=stencil_format, samples=vk.VK_SAMPLE_COUNT_1_BIT, loadOp=vk.VK_ATTACHMENT_LOAD_OP_LOAD,
            storeOp=vk.VK_ATTACHMENT_STORE_OP_STORE, stencilLoadOp=vk.VK_ATTACHMENT_LOAD_OP_LOAD,
            stencilStoreOp=vk.VK_ATTACHMENT_STORE_OP_STORE, initialLayout=vk.VK_IMAGE_LAYOUT_GENERAL,
            finalLayout=vk.VK_IMAGE_LAYOUT_GENERAL))
        depth_ref = vk.VkAttachmentReference(attachment=len(vk_formats), layout=vk.VK_IMAGE_LAYOUT_GENERAL)
    subpass = vk.VkSubpassDescription(pipelineBindPoint=vk.VK_PIPELINE_BIND_POINT_GRAPHICS,
                                      colorAttachmentCount=len(refs), pColorAttachments=refs,
                                      pDepthStencilAttachment=depth_ref)
    return vk.vkCreateRenderPass(d, vk.VkRenderPassCreateInfo(
        attachmentCount=len(attachments), pAttachments=attachments, subpassCount=1, pSubpasses=[subpass]), None)


def make_pipeline(d, decl, vert, frag, layout, render_pass, n_targets: int, flags: int = 0):
    """The fullscreen-triangle pipeline of a pass: its two shader modules and blend state, viewport and
    scissor dynamic. Returns (pipeline, shader modules)."""
    modules, stages = [], []
    for m, bit in ((vert, vk.VK_SHADER_STAGE_VERTEX_BIT), (frag, vk.VK_SHADER_STAGE_FRAGMENT_BIT)):
        sm = vk.vkCreateShaderModule(d, vk.VkShaderModuleCreateInfo(codeSize=len(m.spirv), pCode=m.spirv), None)
        modules.append(sm)
        stages.append(vk.VkPipelineShaderStageCreateInfo(stage=bit, module=sm, pName=m.entry))
    blend = vk.VkPipelineColorBlendAttachmentState(
        blendEnable=vk.VK_TRUE if decl.blend else vk.VK_FALSE,
        srcColorBlendFactor=_BLEND[decl.src_blend], dstColorBlendFactor=_BLEND[decl.dest_blend],
        colorBlendOp=_BLEND_OP[decl.blend_op], srcAlphaBlendFactor=_BLEND[decl.src_blend_alpha],
        dstAlphaBlendFactor=_BLEND[decl.dest_blend_alpha], alphaBlendOp=_BLEND_OP[decl.blend_op_alpha],
        colorWriteMask=decl.write_mask)
    blends = [blend] * n_targets
    vertex_input = vk.VkPipelineVertexInputStateCreateInfo()
    assembly = vk.VkPipelineInputAssemblyStateCreateInfo(topology=vk.VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST,
                                                        primitiveRestartEnable=vk.VK_FALSE)
    viewport = vk.VkPipelineViewportStateCreateInfo(viewportCount=1, scissorCount=1)
    raster = vk.VkPipelineRasterizationStateCreateInfo(
        polygonMode=vk.VK_POLYGON_MODE_FILL, cullMode=vk.VK_CULL_MODE_NONE,
        frontFace=vk.VK_FRONT_FACE_COUNTER_CLOCKWISE, lineWidth=1.0)
    multisample = vk.VkPipelineMultisampleStateCreateInfo(rasterizationSamples=vk.VK_SAMPLE_COUNT_1_BIT)
    st = decl.stencil if getattr(decl, "stencil", {}).get("enable") else None
    depth_stencil = None
    if st is not None:
        op = vk.VkStencilOpState(
            failOp=getattr(vk, "VK_STENCIL_OP_" + st.get("fail", "KEEP")),
            passOp=getattr(vk, "VK_STENCIL_OP_" + st.get("pass", "KEEP")),
            depthFailOp=getattr(vk, "VK_STENCIL_OP_" + st.get("depth_fail", "KEEP")),
            compareOp=getattr(vk, "VK_COMPARE_OP_" + st.get("func", "ALWAYS")),
            compareMask=st.get("read_mask", 0xFF), writeMask=st.get("write_mask", 0xFF), reference=st.get("ref", 0))
        depth_stencil = vk.VkPipelineDepthStencilStateCreateInfo(
            depthTestEnable=vk.VK_FALSE, depthWriteEnable=vk.VK_FALSE, depthCompareOp=vk.VK_COMPARE_OP_ALWAYS,
            depthBoundsTestEnable=vk.VK_FALSE, stencilTestEnable=vk.VK_TRUE, front=op, back=op,
            minDepthBounds=0.0, maxDepthBounds=1.0)
    color_blend = vk.VkPipelineColorBlendStateCreateInfo(logicOpEnable=vk.VK_FALSE, attachmentCount=n_targets,
                                                         pAttachments=blends)
    dynamic_states = [vk.VK_DYNAMIC_STATE_VIEWPORT, vk.VK_DYNAMIC_STATE_SCISSOR]
    dynamic = vk.VkPipelineDynamicStateCreateInfo(dynamicStateCount=2, pDynamicStates=dynamic_states)
    info = vk.VkGraphicsPipelineCreateInfo(
        flags=flags, stageCount=2, pStages=stages, pVertexInputState=vertex_input,
        pInputAssemblyState=assembly, pViewportState=viewport, pRasterizationState=raster,
        pMultisampleState=multisample, pDepthStencilState=depth_stencil, pColorBlendState=color_blend,
        pDynamicState=dynamic,
        layout=layout, renderPass=render_pass, subpass=0)
    return vk.vkCreateGraphicsPipelines(d, None, 1, [info], None)[0], modules


# -------------------------------------------------------------------------------------------------------------

def _range(base: int, count: int):
    return vk.VkImageSubresourceRange(aspectMask=vk.VK_IMAGE_ASPECT_COLOR_BIT, baseMipLevel=base,
                                      levelCount=count, baseArrayLayer=0, layerCount=1)


def _layers(level: int):
    return vk.VkImageSubresourceLayers(aspectMask=vk.VK_IMAGE_ASPECT_COLOR_BIT, mipLevel=level,
                                       baseArrayLayer=0, layerCount=1)


def _clear_value(fmt: Format):
    if fmt.dtype is np.int32:
        return vk.VkClearValue(color=vk.VkClearColorValue(int32=[0, 0, 0, 0]))
    if fmt.dtype is np.uint32 and fmt.vk_format == vk.VK_FORMAT_R32_UINT:
        return vk.VkClearValue(color=vk.VkClearColorValue(uint32=[0, 0, 0, 0]))
    return vk.VkClearValue(color=vk.VkClearColorValue(float32=[0.0, 0.0, 0.0, 0.0]))


def _memory_barrier(cmd, dst=vk.VK_PIPELINE_STAGE_ALL_COMMANDS_BIT) -> None:
    """Everything before completes and is visible to everything after (passes are sequential anyway)."""
    b = vk.VkMemoryBarrier(srcAccessMask=vk.VK_ACCESS_MEMORY_WRITE_BIT,
                           dstAccessMask=vk.VK_ACCESS_MEMORY_READ_BIT | vk.VK_ACCESS_MEMORY_WRITE_BIT
                           | (vk.VK_ACCESS_HOST_READ_BIT if dst & vk.VK_PIPELINE_STAGE_HOST_BIT else 0))
    vk.vkCmdPipelineBarrier(cmd, vk.VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, dst, 0, 1, [b], 0, None, 0, None)


def _copy(cmd, src: _Image, dst: _Image) -> None:
    region = vk.VkImageCopy(srcSubresource=_layers(0), srcOffset=vk.VkOffset3D(x=0, y=0, z=0),
                            dstSubresource=_layers(0), dstOffset=vk.VkOffset3D(x=0, y=0, z=0),
                            extent=vk.VkExtent3D(width=src.width, height=src.height, depth=1))
    _memory_barrier(cmd)
    vk.vkCmdCopyImage(cmd, src.image, vk.VK_IMAGE_LAYOUT_GENERAL, dst.image, vk.VK_IMAGE_LAYOUT_GENERAL, 1, [region])
    _memory_barrier(cmd)

