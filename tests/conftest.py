"""Shared fixtures. Every device test runs against FIXRAY_TEST_DEVICE (default: sim), so the
same suite covers the simulated device, an emulated board or a real one on a serial port."""

from __future__ import annotations

import os

import numpy as np
import pytest
import pytest_timeout  # noqa: F401  (pyproject's per-test `timeout` needs it: fail if absent)

from fixray.api import open_device
from fixray.session import Session


def device_name() -> str:
    return os.environ.get("FIXRAY_TEST_DEVICE", "sim")


def session_on(device: str, timeout: float = 10.0, retries: int = 3,
               window_limit: int | None = None):
    """The Session of a freshly opened `device` (fixray.open_device, HELLO done), for a
    fixture to `yield from`: the device closes when the fixture ends."""
    with open_device(device, timeout=timeout, retries=retries, window=window_limit) as dev:
        yield dev.session


@pytest.fixture(scope="session")
def session():
    yield from session_on(device_name())


def render_result(session: Session, scene):
    """Uploads and renders `scene`: the Session's RenderResult (image, ticks, stats)."""
    session.load_scene(scene)
    return session.render(scene)


def render_on(session: Session, scene) -> np.ndarray:
    return render_result(session, scene).image


def assert_burst_answered(session: Session, n: int = 200, timeout: float = 10.0) -> None:
    """Sends n HELLO requests at once, far more bytes than a board's UART and receive ring
    hold, and asserts every one is answered intact: the link must hold the sender off
    rather than drop a byte."""
    from fixray import protocol as P

    session.port.write(b"".join(P.encode_frame(P.HELLO_REQ, i, b"") for i in range(n)))
    hellos = 0
    while hellos < n:
        f = session.read_frame(timeout=timeout)
        assert f is not None, f"only {hellos} of {n} answers"
        hellos += f.type == P.HELLO
    assert session.stats.crc_errors == 0


def require_tools(switch: str, missing: list[str], what: str) -> None:
    """Skips a tier's tests, saying what is missing, or fails them when the tier's switch
    (FIXRAY_REQUIRE_*, set in CI) is 1, so a missing tool never passes for a skip there.
    Works at module level and inside a test."""
    if not missing:
        return
    why = f"{what} needs {', '.join(missing)}"
    if os.environ.get(switch) == "1":
        pytest.fail(f"{switch}=1 but {why}", pytrace=False)
    pytest.skip(why, allow_module_level=True)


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
