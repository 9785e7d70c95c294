"""A Vulkan device for running effects: instance (optionally with the Khronos validation layer), physical
device choice (a GPU when there is one, else the CPU driver lavapipe), one queue, and small helpers for
buffers, memory and one-shot command buffers. Knows nothing about effects."""
from __future__ import annotations

import os

import vulkan as vk

from ..errors import GpuError

VALIDATION_LAYER = "VK_LAYER_KHRONOS_validation"
API_VERSION = vk.VK_MAKE_VERSION(1, 1, 0)  # HLSL cbuffer layouts need Vulkan 1.1's relaxed block layout

_TYPE_NAMES = {
    vk.VK_PHYSICAL_DEVICE_TYPE_OTHER: "other", vk.VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: "integrated GPU",
    vk.VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: "discrete GPU", vk.VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: "virtual GPU",
    vk.VK_PHYSICAL_DEVICE_TYPE_CPU: "CPU",
}


def _version(v: int) -> str:
    return f"{vk.VK_VERSION_MAJOR(v)}.{vk.VK_VERSION_MINOR(v)}.{vk.VK_VERSION_PATCH(v)}"


def _name(props) -> str:
    n = props.deviceName
    return n if isinstance(n, str) else vk.ffi.string(n).decode()


def _instance_layers() -> set[str]:
    try:
        return {(lp.layerName if isinstance(lp.layerName, str) else vk.ffi.string(lp.layerName).decode())
                for lp in vk.vkEnumerateInstanceLayerProperties()}
    except Exception:  # a loader without layers
        return set()


class Device:
    """One Vulkan device. `kind` is "auto" (GPU if any, else CPU), "cpu" or "gpu".

    With SSILVB_VALIDATION=1 in the environment every device runs under the Khronos validation layer; with
    SSILVB_VALIDATION=strict, closing a device on which the layer reported anything raises (the tests set
    it, so that no command they run, bench, stress or regress included, escapes validation)."""

    def __init__(self, kind: str = "auto", validation: bool = False, pipeline_statistics: bool = False):
        """`pipeline_statistics`: enable VK_KHR_pipeline_executable_properties (what the compiler made of each
        pipeline: registers, instruction counts, assembly), for harness.gpu.statistics."""
        if kind not in ("auto", "cpu", "gpu"):
            raise GpuError(f"unknown device kind {kind!r} (auto, cpu, gpu)")
        env = os.environ.get("SSILVB_VALIDATION", "")
        self.strict = env == "strict"
        validation = validation or env in ("1", "strict")
        self.messages: list[str] = []  # validation layer reports (warnings and errors)
        self._pending_fences: list = []  # of submissions that timed out
        self._callback = None
        self.instance = None
        self.device = None
        self._messenger = None
        try:
            self._create_instance(validation)
        except vk.VkError as e:
            raise GpuError(f"cannot create a Vulkan instance ({type(e).__name__}): is a Vulkan driver installed? "
                           "(Debian: mesa-vulkan-drivers)") from None
        except OSError as e:
            raise GpuError(f"cannot load the Vulkan loader: {e} (Debian: libvulkan1)") from None
        self._choose(kind)
        self._create_device(pipeline_statistics)

    # ---------------------------------------------------------------------------------------------------------
    def _create_instance(self, validation: bool) -> None:
        layers, exts = [], []
        if validation:
            if VALIDATION_LAYER not in _instance_layers():
                raise GpuError("the Khronos validation layer is not installed (Debian: vulkan-validationlayers)")
            layers, exts = [VALIDATION_LAYER], [vk.VK_EXT_DEBUG_UTILS_EXTENSION_NAME]
        app = vk.VkApplicationInfo(pApplicationName="ssilvb", applicationVersion=1, pEngineName="ssilvb",
                                   engineVersion=1, apiVersion=API_VERSION)
        info = vk.VkInstanceCreateInfo(pApplicationInfo=app, enabledLayerCount=len(layers),
                                       ppEnabledLayerNames=layers or None, enabledExtensionCount=len(exts),
                                       ppEnabledExtensionNames=exts or None)
        self.instance = vk.vkCreateInstance(info, None)
        if validation:
            def callback(severity, types, data, user):
                msg = vk.ffi.string(data.pMessage).decode(errors="replace")
                self.messages.append(msg)
                return vk.VK_FALSE
            self._callback = callback
            create = vk.vkGetInstanceProcAddr(self.instance, "vkCreateDebugUtilsMessengerEXT")
            self._messenger = create(self.instance, vk.VkDebugUtilsMessengerCreateInfoEXT(
                messageSeverity=vk.VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT
                | vk.VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT,
                # Performance advice is not gated: the runtime keeps every image in GENERAL layout on purpose
                # (attachments, sampled images and copies alike), which the layer's performance category flags.
                messageType=vk.VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT
                | vk.VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT,
                pfnUserCallback=callback), None)

    def _choose(self, kind: str) -> None:
        candidates = []
        for pd in vk.vkEnumeratePhysicalDevices(self.instance):
            props = vk.vkGetPhysicalDeviceProperties(pd)
            if props.apiVersion < API_VERSION:
                continue
            family = None
            for i, q in enumerate(vk.vkGetPhysicalDeviceQueueFamilyProperties(pd)):
                if q.queueFlags & vk.VK_QUEUE_GRAPHICS_BIT and q.timestampValidBits > 0:
                    family = i
                    break
            if family is None:
                continue
            is_cpu = props.deviceType == vk.VK_PHYSICAL_DEVICE_TYPE_CPU
            if (kind == "cpu" and not is_cpu) or (kind == "gpu" and is_cpu):
                continue
            rank = {vk.VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: 0, vk.VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: 1,
                    vk.VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: 2}.get(props.deviceType, 3)
            candidates.append((rank, pd, props, family))
        if not candidates:
            want = {"auto": "Vulkan 1.1", "cpu": "CPU (lavapipe)", "gpu": "GPU"}[kind]
            raise GpuError(f"no {want} device with graphics and timestamps found"
                           + (" (Debian: mesa-vulkan-drivers provides lavapipe)" if kind != "gpu" else ""))
        candidates.sort(key=lambda c: c[0])
        _, self.physical, props, self.family = candidates[0]
        self.name = _name(props)
        # RADV's null device (RADV_FORCE_FAMILY with no AMD hardware) compiles pipelines but cannot run work
        self.can_execute = not self.name.startswith("Null hardware")
        self.type = _TYPE_NAMES.get(props.deviceType, "other")
        self.api_version = _version(props.apiVersion)
        self.driver_version = props.driverVersion
        self.timestamp_period_ns = props.limits.timestampPeriod
        self.memory = vk.vkGetPhysicalDeviceMemoryProperties(self.physical)

    def _create_device(self, pipeline_statistics: bool) -> None:
        queue = vk.VkDeviceQueueCreateInfo(queueFamilyIndex=self.family, queueCount=1, pQueuePriorities=[1.0])
        exts, features = [], None
        if pipeline_statistics:
            name = vk.VK_KHR_PIPELINE_EXECUTABLE_PROPERTIES_EXTENSION_NAME
            have = {e.extensionName for e in vk.vkEnumerateDeviceExtensionProperties(self.physical, None)}
            if name not in have:
                raise GpuError(f"{self.name} does not report pipeline statistics ({name})")
            exts = [name]
            features = vk.VkPhysicalDevicePipelineExecutablePropertiesFeaturesKHR(pipelineExecutableInfo=vk.VK_TRUE)
        info = vk.VkDeviceCreateInfo(pNext=features, queueCreateInfoCount=1, pQueueCreateInfos=[queue],
                                     enabledExtensionCount=len(exts), ppEnabledExtensionNames=exts or None)
        self.device = vk.vkCreateDevice(self.physical, info, None)
        self.statistics = pipeline_statistics
        self.queue = vk.vkGetDeviceQueue(self.device, self.family, 0)
        self.pool = vk.vkCreateCommandPool(self.device, vk.VkCommandPoolCreateInfo(
            flags=vk.VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT, queueFamilyIndex=self.family), None)

    # ---------------------------------------------------------------------------------------------------------
    def describe(self) -> dict:
        return {"name": self.name, "type": self.type, "api_version": self.api_version,
                "driver_version": self.driver_version}

    def memory_type(self, bits: int, flags: int) -> int:
        for i in range(self.memory.memoryTypeCount):
            if bits & (1 << i) and (self.memory.memoryTypes[i].propertyFlags & flags) == flags:
                return i
        raise GpuError("no suitable Vulkan memory type")

    def allocate(self, requirements, flags: int):
        return vk.vkAllocateMemory(self.device, vk.VkMemoryAllocateInfo(
            allocationSize=requirements.size,
            memoryTypeIndex=self.memory_type(requirements.memoryTypeBits, flags)), None)

    def buffer(self, size: int, usage: int):
        """A host-visible, coherent buffer: (buffer, memory)."""
        buf = vk.vkCreateBuffer(self.device, vk.VkBufferCreateInfo(
            size=max(size, 4), usage=usage, sharingMode=vk.VK_SHARING_MODE_EXCLUSIVE), None)
        mem = self.allocate(vk.vkGetBufferMemoryRequirements(self.device, buf),
                            vk.VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | vk.VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)
        vk.vkBindBufferMemory(self.device, buf, mem, 0)
        return buf, mem

    def command_buffer(self):
        return vk.vkAllocateCommandBuffers(self.device, vk.VkCommandBufferAllocateInfo(
            commandPool=self.pool, level=vk.VK_COMMAND_BUFFER_LEVEL_PRIMARY, commandBufferCount=1))[0]

    def submit_and_wait(self, cmd) -> None:
        fence = vk.vkCreateFence(self.device, vk.VkFenceCreateInfo(), None)
        try:
            vk.vkQueueSubmit(self.queue, 1, [vk.VkSubmitInfo(commandBufferCount=1, pCommandBuffers=[cmd])], fence)
            vk.vkWaitForFences(self.device, 1, [fence], vk.VK_TRUE, 120 * 10**9)
        except vk.VkTimeout:
            # The work may still run: the fence is destroyed when the device closes, after waiting for it
            # (destroying a fence in use is invalid)
            self._pending_fences.append(fence)
            raise GpuError("the Vulkan device did not finish the frame within 120 s (a hung or far too slow "
                           "shader)") from None
        except vk.VkError as e:
            vk.vkDestroyFence(self.device, fence, None)
            raise GpuError(f"the Vulkan device failed while running commands ({type(e).__name__})") from None
        vk.vkDestroyFence(self.device, fence, None)

    def close(self) -> None:
        if self.device is not None:
            if self.can_execute:
                vk.vkDeviceWaitIdle(self.device)
            for fence in self._pending_fences:
                vk.vkDestroyFence(self.device, fence, None)
            self._pending_fences = []
            vk.vkDestroyCommandPool(self.device, self.pool, None)
            vk.vkDestroyDevice(self.device, None)
            self.device = None
        if self._messenger is not None:
            destroy = vk.vkGetInstanceProcAddr(self.instance, "vkDestroyDebugUtilsMessengerEXT")
            destroy(self.instance, self._messenger, None)
            self._messenger = None
        if self.instance is not None:
            vk.vkDestroyInstance(self.instance, None)
            self.instance = None
        if self.strict and self.messages:
            messages, self.messages = self.messages, []
            raise GpuError("the Khronos validation layer reported:\n" + "\n".join(messages[:5]))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def list_devices() -> list[dict]:
    """Every Vulkan physical device: name, type, API and driver versions."""
    app = vk.VkApplicationInfo(pApplicationName="ssilvb", apiVersion=API_VERSION)
    try:
        inst = vk.vkCreateInstance(vk.VkInstanceCreateInfo(pApplicationInfo=app), None)
    except (vk.VkError, OSError) as e:
        raise GpuError(f"cannot create a Vulkan instance: {e}") from None
    try:
        out = []
        for pd in vk.vkEnumeratePhysicalDevices(inst):
            p = vk.vkGetPhysicalDeviceProperties(pd)
            out.append({"name": _name(p), "type": _TYPE_NAMES.get(p.deviceType, "other"),
                        "api_version": _version(p.apiVersion), "driver_version": p.driverVersion})
        return out
    finally:
        vk.vkDestroyInstance(inst, None)


def validation_available() -> bool:
    return VALIDATION_LAYER in _instance_layers()

