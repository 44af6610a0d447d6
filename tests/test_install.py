"""fixray installed as a user installs it: a wheel of this tree, in a virtualenv of its own,
run from an empty folder with no checkout around and no environment variable. The wheel
carries the firmware sources; the first render builds the simulated device into the
user's cache (XDG_CACHE_HOME here) and says so, the second reuses it.

The virtualenv takes the wheel without its dependencies and reaches this test run's
numpy, Pillow, pyserial... through a .pth file (as --system-site-packages would), so no
network is needed; the test checks that `fixray` itself is the wheel's copy.
FIXRAY_REQUIRE_INSTALL=1 (CI) turns a missing wheel package, make or C compiler into a
failure.
"""

from __future__ import annotations

import ast
import json
import os
import re
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from conftest import require_tools

ROOT = Path(__file__).resolve().parents[1]
SKIP = shutil.ignore_patterns(".git", ".venv", "out", "build", "node_modules", "*.egg-info",
                              ".hypothesis", ".pytest_cache", "__pycache__")


def _shipped() -> list[str]:
    """setup.py's SHIPPED list, read without running setup()."""
    tree = ast.parse((ROOT / "setup.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "SHIPPED":
            return ast.literal_eval(node.value)
    raise AssertionError("setup.py has no SHIPPED list")


def test_the_package_ships_every_file_the_device_rules_read():
    """Every tools/ file a rule of the shipped makefiles reads is shipped, and MANIFEST.in
    (the sdist) names the same: a board rule that gains a helper script must ship it.
    Rules run with $(PY), the checkout's venv (boards-report, uno-report), are development
    targets and are not shipped; $(OUT)/tools/... are outputs."""
    shipped = _shipped()
    named = set()
    for mk in [ROOT / "firmware" / "build.mk", *(ROOT / "firmware").rglob("*.mk")]:
        for line in mk.read_text().splitlines():
            line = line.split("#", 1)[0]
            if "$(PY) " in line:
                continue
            named |= {m for m in re.findall(r"(?<![\w/)])tools/[\w./-]+", line)}
    assert named, "no tools/ file found in the makefiles"
    for path in named:
        assert any(path == s or path.startswith(s + "/") or s.startswith(path + "/")
                   for s in shipped), f"{path} is read by a device rule but not in setup.py SHIPPED"
    manifest = (ROOT / "MANIFEST.in").read_text()
    for s in shipped:
        assert s in manifest, f"MANIFEST.in does not name {s}"


def _missing() -> list[str]:
    missing = [t for t in ("make", os.environ.get("CC", "cc")) if shutil.which(t) is None]
    try:
        import wheel  # noqa: F401  (pip wheel --no-build-isolation needs it)
    except ImportError:
        missing.append("the 'wheel' package (pip install wheel)")
    return missing


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(bin folder of a fresh virtualenv holding this tree's wheel, a clean environment)."""
    require_tools("FIXRAY_REQUIRE_INSTALL", _missing(), "the installed-package test")
    base = tmp_path_factory.mktemp("install")
    src = base / "src"   # a copy: setuptools' build/ in the checkout may hold stale files
    shutil.copytree(ROOT, src, ignore=SKIP)
    res = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps",
                          "--no-build-isolation", "-w", str(base / "dist"), str(src)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr
    whl = next((base / "dist").glob("fixray-*.whl"))

    env_dir = base / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    site = subprocess.run([str(py), "-c", "import sysconfig; "
                           "print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    deps = {str(Path(m.__file__).resolve().parents[1]) for m in (np, Image)}
    Path(site, "fixray-test-deps.pth").write_text("\n".join(sorted(deps)) + "\n")
    res = subprocess.run([str(py), "-m", "pip", "install", "-q", "--no-deps", str(whl)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr

    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("FIXRAY_", "PYTHON", "VIRTUAL_ENV"))}
    env["XDG_CACHE_HOME"] = str(base / "cache")
    where = subprocess.run([str(py), "-c", "import fixray; print(fixray.__file__)"],
                           capture_output=True, text=True, cwd=base, env=env).stdout
    assert where.startswith(site), f"fixray imported from {where.strip()}, not the wheel"
    return env_dir / "bin", env, base


def _run(installed, *args, cwd):
    bindir, env, _ = installed
    return subprocess.run([str(bindir / "fixray"), *args], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=240)


def test_render_demo_from_an_empty_folder_builds_once(installed, tmp_path):
    first = _run(installed, "render", "demo", "-o", "x.png", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    assert "fixray: building the simulated device (fx64) into " in first.stderr
    cache = installed[2] / "cache" / "fixray"
    assert any(cache.glob("*/sim/fixray-sim")), "the simulator was not built into the cache"
    img = np.asarray(Image.open(tmp_path / "x.png"))
    assert img.shape == (240, 320, 3) and img.std() > 10   # the demo, not a blank image

    second = _run(installed, "render", "demo", "-o", "y.png", cwd=tmp_path)
    assert second.returncode == 0, second.stderr
    assert "building" not in second.stderr
    assert np.array_equal(np.asarray(Image.open(tmp_path / "y.png")), img)

    # other build flags are another key: built afresh, beside the first build
    bindir, env, base = installed
    third = subprocess.run([str(bindir / "fixray"), "render", "demo", "-o", "z.png"],
                           capture_output=True, text=True, cwd=tmp_path, timeout=240,
                           env=dict(env, CFLAGS="-O1"))
    assert third.returncode == 0, third.stderr
    assert "fixray: building the simulated device (fx64)" in third.stderr
    assert len(list(cache.glob("*/sim/fixray-sim"))) == 2
    assert np.array_equal(np.asarray(Image.open(tmp_path / "z.png")), img)


def test_a_failed_build_says_what_the_compiler_said(installed, tmp_path):
    """Broken sources in the installed package: a new cache key, a build that fails, and
    the compiler's own message on stderr with the device status."""
    bindir, env, base = installed
    site = Path(subprocess.run([str(bindir / "python"), "-c", "import fixray, os; "
                                "print(os.path.dirname(fixray.__file__))"],
                               capture_output=True, text=True, env=env, check=True).stdout.strip())
    core = site / "_firmware" / "firmware" / "core" / "fr_scene.c"
    kept = core.read_text()
    try:
        core.write_text("#error fixray-test-broken-source\n" + kept)
        res = _run(installed, "render", "demo", "-o", "x.png", cwd=tmp_path)
    finally:
        core.write_text(kept)
    assert res.returncode == 3
    assert "building the simulated device (fx64) failed" in res.stderr
    assert "fixray-test-broken-source" in res.stderr   # cc's message, passed through
    assert not (tmp_path / "x.png").exists()


def test_a_board_image_builds_in_the_cache(installed, tmp_path):
    """qemu-microbit from the installed package: its firmware image is built from the
    shipped sources into the cache, booted under QEMU, and answers HELLO."""
    from fixray.devices import qemu

    require_tools("FIXRAY_REQUIRE_BOARDS", qemu.missing_tools("microbit"), "qemu-microbit")
    res = _run(installed, "info", "--device", "qemu-microbit", "--json", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "fixray: building the microbit firmware (fx64) into " in res.stderr
    hello = json.loads(res.stdout)
    assert (hello["board"], hello["profile"]) == ("microbit", "fx64")
    assert any((installed[2] / "cache" / "fixray").glob("*/fw/microbit/fixray.hex"))
