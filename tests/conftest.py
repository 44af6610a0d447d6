"""Shared fixtures. Every device test runs against FIXRAY_TEST_DEVICE (default: sim), so the
same suite covers the simulated device, an emulated board or a real one on a serial port."""

from __future__ import annotations

import os

import numpy as np
import pytest
import pytest_timeout  # noqa: F401  (pyproject's per-test `timeout` needs it: fail if absent)

from fixray.link import open_link
from fixray.session import Session


def device_name() -> str:
    return os.environ.get("FIXRAY_TEST_DEVICE", "sim")


def session_on(device: str, **kw):
    """A Session on a fresh link to `device`, HELLO done, for a fixture to `yield from`: the
    link closes when the fixture ends. Keyword arguments go to Session (timeout 10 s)."""
    link = open_link(device)
    try:
        sess = Session(link.port, **{"timeout": 10.0, **kw})
        sess.hello()
        yield sess
    finally:
        link.close()


@pytest.fixture(scope="session")
def session():
    yield from session_on(device_name())


def render_on(session: Session, scene) -> np.ndarray:
    session.load_scene(scene)
    return session.render(scene).image


def huge_close_sphere():
    """A scene fx32 refuses by name: a huge sphere (R = 20010) raises its frame format's
    scale while a close viewer keeps the rays short (docs/numerics.md, fx32)."""
    from fixray.scene import parse_scene
    return parse_scene({"width": 64, "height": 48, "viewer": [32, 24, 50],
                        "light": [0, 0, 300],
                        "spheres": [{"center": [10, 10, 5], "radius": 4, "color": [9, 9, 9]},
                                    {"center": [32, 24, -20000], "radius": 20010,
                                     "color": [9, 9, 9]}]},
                       "far")
