"""Property tests of the host's Session against whatever a device might send: random byte
streams, and random frames with valid CRCs (so every message parser is reached). Whatever
comes, the session ends with a FixrayError of one line (or, by luck, a result), never
another exception, and within a bounded number of requests: the count of frames it sent
is the deterministic measure of time here."""

from __future__ import annotations

import struct
import time

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fixray import protocol as P
from fixray.errors import FixrayError
from fixray.scene import parse_scene
from fixray.session import Session

SCENE = parse_scene({"width": 8, "height": 4, "viewer": [4, 2, 50], "light": [0, 0, 60],
                     "spheres": [{"center": [4, 2, 5], "radius": 2, "color": [9, 9, 9]}]})
TIMEOUT, RETRIES = 0.01, 1


class ScriptedPort:
    """The device side of a link as a fixed byte string, then silence. Counts the frames
    the host wrote."""

    timeout = 0.001

    def __init__(self, data: bytes):
        self.data = bytearray(data)
        self.written = bytearray()

    @property
    def in_waiting(self) -> int:
        return len(self.data)

    def read(self, n: int = 1) -> bytes:
        if not self.data:
            time.sleep(self.timeout)
            return b""
        out = bytes(self.data[:n])
        del self.data[:n]
        return out

    def write(self, data: bytes) -> int:
        self.written += data
        return len(data)

    def flush(self) -> None:
        pass

    def sent(self, msg_type: int) -> int:
        n = 0
        for raw in bytes(self.written).split(b"\x00"):
            if raw and P.decode_frame(raw).type == msg_type:
                n += 1
        return n


def hello_body(**kw) -> bytes:
    from hostile_device import hello_body as hb   # tests/ is on sys.path under pytest
    return hb(**kw)


def frames(draw_type, body):
    return st.builds(lambda t, s, b: P.encode_frame(t, s, b), draw_type,
                     st.integers(0, 255), body)


ANY_TYPE = st.one_of(st.sampled_from([P.HELLO, P.ACK, P.LINE, P.DONE, P.ERROR]),
                     st.integers(0, 255))
LINE_BODY = st.builds(lambda row, fmt, comp, data: struct.pack("<HBB", row, fmt, comp) + data,
                      st.integers(0, 9), st.sampled_from([1, 2, 3]), st.sampled_from([0, 1, 2]),
                      st.binary(max_size=40))
BODY = st.one_of(st.binary(max_size=80), LINE_BODY,
                 st.builds(lambda b, cut: b[:cut], st.just(hello_body()), st.integers(0, 40)))
RANDOM_FRAMES = st.lists(st.one_of(frames(ANY_TYPE, BODY), st.binary(max_size=30)),
                         max_size=30).map(b"".join)

SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def ends_cleanly(fn):
    try:
        fn()
    except FixrayError as exc:
        assert len(str(exc).splitlines()) == 1 and str(exc)
        return exc
    return None


@SETTINGS
@given(st.one_of(st.binary(max_size=3000), RANDOM_FRAMES))
def test_random_bytes_or_valid_frames_at_hello_end_in_a_clean_error(data):
    port = ScriptedPort(data)
    sess = Session(port, timeout=TIMEOUT, retries=RETRIES)
    ends_cleanly(sess.hello)
    assert port.sent(P.HELLO_REQ) <= RETRIES + 1


@SETTINGS
@given(RANDOM_FRAMES)
def test_random_valid_frames_mid_render_end_in_a_clean_error(data):
    # an honest HELLO and upload, then anything
    good = (P.encode_frame(P.HELLO, 0, hello_body())
            + P.encode_frame(P.ACK, 1, struct.pack("<BH", P.SCENE_HEADER, 0))
            + P.encode_frame(P.ACK, 2, struct.pack("<BH", P.SCENE_SPHERES, 1)))
    port = ScriptedPort(good + data)
    sess = Session(port, timeout=TIMEOUT, retries=RETRIES)

    def go():
        sess.load_scene(SCENE)
        return sess.render(SCENE)

    exc = ends_cleanly(go)
    if exc is not None and port.sent(P.RENDER):
        img, have = exc.partial
        assert img.shape == (SCENE.height, SCENE.width, 3) and have.shape == (SCENE.height,)
    # every pass brings a line or counts towards the retries, and resets (boot HELLOs in
    # the data) are passes too: the passes are bounded by the work
    assert port.sent(P.RENDER) <= (SCENE.height + 1) * (RETRIES + 2) + data.count(b"\x00")


def test_the_receive_buffer_is_searched_once_per_byte():
    """Bytes without a delimiter were searched again on every read (85 MB in 12 s); now
    each byte is searched once: the bytes the delimiter search looks at, counted, equal
    the bytes received, not their square."""
    class CountingBuf(bytearray):
        searched = 0

        def find(self, sub, start=0, *rest):
            CountingBuf.searched += len(self) - start
            return super().find(sub, start, *rest)

    class Trickle(ScriptedPort):
        def read(self, n=1):   # 100 bytes a read, as a slow link delivers them
            return super().read(min(n, 100))

    port = Trickle(b"\x55" * 10_000)
    sess = Session(port, timeout=0.05, retries=0)
    sess.buf = CountingBuf()
    assert sess.read_frame() is None
    assert sess.stats.bytes_in == 10_000
    assert CountingBuf.searched == 10_000


def test_another_protocol_version_is_named_not_called_malformed():
    """A HELLO of another version is not checked against this version's layout: the
    error is the version, at once."""
    body = bytearray(hello_body(coord_frac=255))   # out of range for v2, and v3 anyway
    body[0] = 3
    port = ScriptedPort(P.encode_frame(P.HELLO, 0, bytes(body)))
    sess = Session(port, timeout=TIMEOUT, retries=RETRIES)
    exc = ends_cleanly(sess.hello)
    assert str(exc) == "device speaks protocol v3, this host v2"
    assert port.sent(P.HELLO_REQ) == 1
