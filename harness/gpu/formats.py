"""FX texture formats as Vulkan formats, and conversion of their texels to and from float32 numpy arrays."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import vulkan as vk


@dataclass(frozen=True)
class Format:
    vk_format: int
    channels: int
    dtype: type        # numpy type of one channel as stored (uint32 for the packed RGB10A2)
    scale: float       # UNORM: stored / scale = value; 0 for float and integer formats
    texel_bytes: int


FORMATS = {
    "R8": Format(vk.VK_FORMAT_R8_UNORM, 1, np.uint8, 255.0, 1),
    "R16": Format(vk.VK_FORMAT_R16_UNORM, 1, np.uint16, 65535.0, 2),
    "R16F": Format(vk.VK_FORMAT_R16_SFLOAT, 1, np.float16, 0, 2),
    "R32F": Format(vk.VK_FORMAT_R32_SFLOAT, 1, np.float32, 0, 4),
    "R32I": Format(vk.VK_FORMAT_R32_SINT, 1, np.int32, 0, 4),
    "R32U": Format(vk.VK_FORMAT_R32_UINT, 1, np.uint32, 0, 4),
    "RG8": Format(vk.VK_FORMAT_R8G8_UNORM, 2, np.uint8, 255.0, 2),
    "RG16": Format(vk.VK_FORMAT_R16G16_UNORM, 2, np.uint16, 65535.0, 4),
    "RG16F": Format(vk.VK_FORMAT_R16G16_SFLOAT, 2, np.float16, 0, 4),
    "RG32F": Format(vk.VK_FORMAT_R32G32_SFLOAT, 2, np.float32, 0, 8),
    "RGBA8": Format(vk.VK_FORMAT_R8G8B8A8_UNORM, 4, np.uint8, 255.0, 4),
    "RGBA16": Format(vk.VK_FORMAT_R16G16B16A16_UNORM, 4, np.uint16, 65535.0, 8),
    "RGBA16F": Format(vk.VK_FORMAT_R16G16B16A16_SFLOAT, 4, np.float16, 0, 8),
    "RGBA32F": Format(vk.VK_FORMAT_R32G32B32A32_SFLOAT, 4, np.float32, 0, 16),
    "RGB10A2": Format(vk.VK_FORMAT_A2B10G10R10_UNORM_PACK32, 4, np.uint32, 0, 4),
}


def encode(fmt: Format, data: np.ndarray) -> bytes:
    """(H, W, C) float values -> texel bytes in `fmt`."""
    h, w = data.shape[:2]
    data = data.reshape(h, w, -1)
    if data.shape[2] != fmt.channels:
        raise ValueError(f"{data.shape[2]} channels given for a {fmt.channels}-channel format")
    if fmt.dtype is np.uint32 and fmt.scale == 0 and fmt.vk_format == vk.VK_FORMAT_A2B10G10R10_UNORM_PACK32:
        q = np.clip(np.rint(np.clip(data, 0, 1) * [1023, 1023, 1023, 3]), 0, 1023).astype(np.uint32)
        return (q[..., 0] | (q[..., 1] << 10) | (q[..., 2] << 20) | (q[..., 3] << 30)).astype("<u4").tobytes()
    if fmt.scale:
        return np.rint(np.clip(data, 0, 1) * fmt.scale).astype(fmt.dtype).tobytes()
    return np.ascontiguousarray(data.astype(fmt.dtype)).tobytes()


def decode(fmt: Format, raw: bytes, width: int, height: int) -> np.ndarray:
    """Texel bytes in `fmt` -> (H, W, C) float32 (integer formats keep their integer values)."""
    if fmt.vk_format == vk.VK_FORMAT_A2B10G10R10_UNORM_PACK32:
        p = np.frombuffer(raw, "<u4", width * height).reshape(height, width)
        out = np.stack([(p & 1023) / 1023.0, ((p >> 10) & 1023) / 1023.0, ((p >> 20) & 1023) / 1023.0,
                        (p >> 30) / 3.0], axis=-1)
        return out.astype(np.float32)
    a = np.frombuffer(raw, fmt.dtype, width * height * fmt.channels).reshape(height, width, fmt.channels)
    if fmt.scale:
        return (a.astype(np.float32) / fmt.scale).astype(np.float32)
    if np.issubdtype(fmt.dtype, np.integer):
        return a.copy()
    return a.astype(np.float32)
