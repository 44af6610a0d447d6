"""Exceptions that the CLI turns into fixed exit codes (see cli.EXIT_*)."""


class FixrayError(Exception):
    """Base of every error the CLI reports as one line."""

    exit_code = 1


class UsageError(FixrayError):
    """An option or a name the tool does not know (an unknown device kind, output format)."""

    exit_code = 1


class SceneError(FixrayError):
    """A scene that is invalid, or that the device's profile cannot hold. Names the field."""

    exit_code = 2

    def __init__(self, field, message):
        super().__init__(f"{field}: {message}" if field else message)
        self.field, self.reason = field, message

    def within(self, where: str) -> "SceneError":
        """The same error for the field inside `where` (radius -> spheres[2].radius)."""
        return SceneError(f"{where}.{self.field}" if self.field else where, self.reason)


class LinkError(FixrayError):
    """The device could not be reached or stopped answering."""

    exit_code = 3


class DeviceError(FixrayError):
    """The device answered with an ERROR frame."""

    exit_code = 3

    def __init__(self, code, request, index, what):
        self.code, self.request, self.index, self.what = code, request, index, what
        from .protocol import ERROR_NAMES  # local: protocol imports nothing from here

        name = ERROR_NAMES.get(code, f"error {code}")
        head, dot, tail = what.partition(".")
        where = f"{head}[{index}]{dot}{tail}" if index >= 0 else what
        super().__init__(f"device refused {where}: {name}")
