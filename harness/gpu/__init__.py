"""The Vulkan runtime: runs any effect in the supported FX subset. Never imports bench, stress or regress."""
from .device import Device, list_devices, validation_available
from .runtime import EffectRunner

__all__ = ["Device", "EffectRunner", "list_devices", "validation_available"]
