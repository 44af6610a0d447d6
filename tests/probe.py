"""The core's decisions at each pixel, read through the probe build (tests/c/probe.c).

This is the firmware's own C (firmware/core + scene decoding) built as a shared library
with its hooks (tests/c/fr_probe.h, force-included); the scene goes in through the same
wire encoding the device receives."""

from __future__ import annotations

import ctypes
import os
import subprocess
from pathlib import Path

import numpy as np

from fixray.scene import Scene, compile_scene

ROOT = Path(__file__).resolve().parents[1]


class ProbeRec(ctypes.Structure):
    _fields_ = [("k", ctypes.c_int32), ("inner", ctypes.c_int32), ("t30", ctypes.c_int32),
                ("n", ctypes.c_int32 * 3), ("fctr", ctypes.c_int32 * 4),
                ("lit", ctypes.c_int32 * 4), ("hf", ctypes.c_int32 * 4), ("bg_lit", ctypes.c_int32)]


_lib = None


def lib():
    global _lib
    if _lib is None:
        name = "libfrprobe-asan.so" if os.environ.get("FIXRAY_SIM_VARIANT") == "asan" else "libfrprobe.so"
        target = f"out/test/{name}"
        subprocess.run(["make", "-s", "-C", str(ROOT), target], check=True)
        _lib = ctypes.CDLL(str(ROOT / target))
    return _lib


def probe(scene: Scene) -> dict:
    """Per-pixel arrays (H, W[, ...]): image, k, inner, t, normal (3), fctr/lit/hf (L)."""
    comp = compile_scene(scene)
    spheres = comp.sphere_chunks(1 << 30)
    body = spheres[0] if spheres else b""
    err = lib().fr_probe_load(comp.header, len(comp.header), body, len(body))
    if err != 0:
        raise ValueError(f"probe refused the scene: {err}")
    w, h, nl = scene.width, scene.height, len(scene.lights)
    recs = (ProbeRec * w)()
    rgb = (ctypes.c_uint8 * (3 * w))()
    img = np.zeros((h, w, 3), np.uint8)
    out = {key: np.zeros((h, w) + shape, dtype) for key, shape, dtype in [
        ("k", (), np.int32), ("inner", (), bool), ("t", (), float), ("normal", (3,), float),
        ("fctr", (nl,), float), ("lit", (nl,), bool), ("hf", (nl,), float), ("bg_lit", (), np.int32)]}
    for j in range(h):
        if lib().fr_probe_row_render(j, rgb, recs) != 0:
            raise ValueError(f"row {j} failed")
        img[j] = np.frombuffer(bytes(rgb), np.uint8).reshape(w, 3)
        arr = np.ctypeslib.as_array(recs)
        out["k"][j] = arr["k"]
        out["inner"][j] = arr["inner"] != 0
        out["t"][j] = arr["t30"] / 2.0 ** 30
        out["normal"][j] = arr["n"] / 2.0 ** 30
        out["fctr"][j] = arr["fctr"][:, :nl] / 2.0 ** 30
        out["lit"][j] = arr["lit"][:, :nl] != 0
        out["hf"][j] = arr["hf"][:, :nl] / 2.0 ** 30
        out["bg_lit"][j] = arr["bg_lit"]
    out["image"] = img
    return out
