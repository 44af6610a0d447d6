"""Shared fixtures. Every device test runs against FIXRAY_TEST_DEVICE (default: sim), so the
same suite covers the simulated device, an emulated board or a real one on a serial port."""

from __future__ import annotations

import os

import numpy as np
import pytest

from fixray.link import open_link
from fixray.session import Session


def device_name() -> str:
    return os.environ.get("FIXRAY_TEST_DEVICE", "sim")


@pytest.fixture(scope="session")
def session():
    link = open_link(device_name())
    sess = Session(link.port, timeout=10.0)
    sess.hello()
    yield sess
    link.close()


def render_on(session: Session, scene) -> np.ndarray:
    session.load_scene(scene)
    return session.render(scene).image
