"""The package ships the firmware sources and the build's own files (fixray/_firmware), so an
installed fixray builds its simulated device and board images on first use, into a per-user
cache (host/fixray/devices/build.py). Everything else is in pyproject.toml."""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
# what the device builds read (firmware/build.mk and the files its rules name outside
# firmware/); MANIFEST.in lists the same for an sdist
SHIPPED = ["firmware", "tools/simavr_uno.c", "tools/rp2040_image.py", "tools/stack_depth.py",
           "tools/rp2040js/package.json", "tools/rp2040js/package-lock.json",
           "tools/rp2040js/pico.mjs"]


class build_py_with_firmware(build_py):
    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):
            return   # an editable install runs from the checkout, which has them
        dest = Path(self.build_lib) / "fixray" / "_firmware"
        shutil.rmtree(dest, ignore_errors=True)
        for item in SHIPPED:
            src, to = HERE / item, dest / item
            to.parent.mkdir(parents=True, exist_ok=True)
            if src.is_dir():
                shutil.copytree(src, to, ignore=shutil.ignore_patterns("__pycache__", "*.o"))
            else:
                shutil.copy2(src, to)


setup(cmdclass={"build_py": build_py_with_firmware})
