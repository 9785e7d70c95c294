"""Exceptions of the harness. Every message names the file (and line, where there is one) and the problem;
only harness.cli turns these into exit codes."""


class HarnessError(Exception):
    """Base class: something the user can fix (bad input, missing tool, unsupported construct)."""


class FxError(HarnessError):
    """An .fx file could not be preprocessed, parsed or compiled. `where` is 'file:line' when known."""

    def __init__(self, message: str, where: str | None = None):
        self.where = where
        super().__init__(f"{where}: {message}" if where else message)


class CaptureError(HarnessError):
    """A capture folder or one of its files is missing, malformed or inconsistent."""


class PresetError(HarnessError):
    """A ReShadePreset.ini file could not be read or names something the effect does not declare."""


class GpuError(HarnessError):
    """No usable Vulkan device, or the device failed while running an effect."""
