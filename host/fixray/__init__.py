"""fixray: a fixed-point ray caster for small boards, and the host tool that drives it.

The public API (fixray.api) is imported on first use, so `import fixray` stays cheap:

    import fixray
    result = fixray.render("demo", check=True)          # on the simulated device
    result.image, result.stats.device_ticks, result.accuracy["psnr_db"]
    with fixray.open_device("qemu-microbit") as dev:    # one device, several scenes
        dev.render(fixray.load_scene("flat")).save("flat.png")
"""

__version__ = "0.1.0"

# name -> the module that defines it (imported when the name is first used)
_LAZY = {
    "render": "api", "open_device": "api", "Device": "api", "Result": "api",
    "SharedResult": "api",
    "RenderStats": "api", "Reference": "api", "metrics": "api", "as_scene": "api",
    "Scene": "scene", "Sphere": "scene", "load_scene": "scene", "parse_scene": "scene",
    "bundled_scenes": "scene",
    "FixrayError": "errors", "UsageError": "errors", "SceneError": "errors",
    "LinkError": "errors", "DeviceError": "errors", "OutputError": "outputs",
}

__all__ = ["__version__", "reference", *_LAZY]


def __getattr__(name):
    import importlib

    if name == "reference":
        # fixray.reference is the reference module; calling it (fixray.reference(scene))
        # is api.reference: see reference.py's end
        return importlib.import_module(".reference", __name__)
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'fixray' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
