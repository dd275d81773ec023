"""The exception types benzin raises.

Every failure a user can cause (bad files, bad settings, bad shaders) surfaces as one of these,
never as a raw KeyError/IndexError/struct.error from deep inside a library.
"""


class BenzinError(Exception):
    """Base class of all benzin errors."""


class AssetError(BenzinError, ValueError):
    """A file (glTF, mesh, image, HDR) could not be loaded.

    The message names the file, the place inside it (a JSON pointer such as ``/accessors/3`` or a
    byte offset) and the cause.
    """

    def __init__(self, file, where, cause):
        self.file = str(file)
        self.where = str(where) if where is not None else ""
        self.cause = str(cause)
        place = f" at {self.where}" if self.where else ""
        super().__init__(f"{self.file}{place}: {self.cause}")


class ConfigError(BenzinError, ValueError):
    """Impossible settings: a zero or too-large size, an unknown tonemapper, a bad setup file."""


class OutputError(ConfigError):
    """Output cannot be written: a full disk, a read-only or vanished folder (the path is named)."""


class GpuError(BenzinError):
    """A GPU-side failure: no adapter, a validation error, an out-of-memory, a lost device."""


class ShaderError(GpuError):
    """A WGSL file failed to preprocess or compile; the message names the original file and line."""

    def __init__(self, file, line, message):
        self.file = str(file)
        self.line = line
        self.detail = message
        loc = f"{self.file}:{line}" if line else self.file
        super().__init__(f"{loc}: {message}")


class DeviceLostError(GpuError):
    """The GPU device was lost (driver reset, out of memory, destroyed)."""
