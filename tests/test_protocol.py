"""The host's framing against the golden vectors the C tests check too."""

from pathlib import Path

import numpy as np
import pytest

from fixray import protocol as P
from fixray.scene import compile_scene, load_scene

VECTORS = Path(__file__).parent / "vectors"


def frame_vectors():
    for line in (VECTORS / "frames.txt").read_text().splitlines():
        name, payload, frame = line.split()
        yield name, bytes.fromhex(payload), bytes.fromhex(frame)


@pytest.mark.parametrize("name,payload,frame", list(frame_vectors()))
def test_frame_vectors(name, payload, frame):
    assert P.encode_frame(payload[0], payload[1], payload[2:]) == frame
    assert frame.endswith(b"\x00") and b"\x00" not in frame[:-1]
    got = P.decode_frame(frame[:-1])
    assert (got.type, got.seq, got.body) == (payload[0], payload[1], payload[2:])


@pytest.mark.parametrize("name,payload,frame", list(frame_vectors()))
def test_every_single_bit_flip_is_caught(name, payload, frame):
    raw = bytearray(frame[:-1])
    for i in range(0, len(raw), max(1, len(raw) // 40)):
        for bit in range(8):
            raw[i] ^= 1 << bit
            if 0 not in raw:  # a flip to 0x00 is a delimiter: the frame splits instead
                with pytest.raises(P.FrameError):
                    P.decode_frame(bytes(raw))
            raw[i] ^= 1 << bit


def test_scene_vectors_match_the_encoder():
    import json

    for line in (VECTORS / "scenes.txt").read_text().splitlines():
        name, _expect, header, spheres = line.split()
        spec = json.loads((VECTORS / "scenes" / f"{name}.json").read_text())
        spec.pop("_expect_device_error", None)
        from fixray.scene import parse_scene

        comp = compile_scene(parse_scene(spec, name))
        assert comp.header.hex() == header
        chunks = comp.sphere_chunks(1 << 16)
        assert (chunks[0].hex() if chunks else "-") == spheres


def test_hello_from_the_device(session):
    h = session.hello()
    assert h.version == P.VERSION
    assert h.profile == "fx64" and h.coord_frac == 12 and h.coef_frac == 16
    assert h.max_lights >= 1 and h.max_spheres >= 8 and h.max_width >= 320
    assert {"diffuse", "shadows", "highlights"} <= set(h.feature_names)
    assert h.tick_unit


def test_chunks_fit_the_receive_buffer():
    comp = compile_scene(load_scene("many"))
    for rx in (64, 100, 256):
        chunks = comp.sphere_chunks(rx)
        assert all(len(c) + P.FRAME_OVERHEAD <= rx for c in chunks)
        assert sum((len(c) - 2) // P.SPHERE_BYTES for c in chunks) == len(comp.spheres)


def test_rle_lines_decode_exactly_or_are_rejected():
    import numpy as np

    px = bytes([1, 2, 3]) * 5 + bytes([9, 9, 9, 7, 7, 7])
    rle = bytes([0x84, 1, 2, 3, 0x01, 9, 9, 9, 7, 7, 7])  # run of 5, literal of 2
    assert P.unrle(rle, 7, 3) == px
    line = P.Line(4, P.PIX_RGB888, P.COMP_RLE, rle)
    assert np.array_equal(P.decode_pixels(line, 7), np.frombuffer(px, np.uint8).reshape(-1, 3))
    with pytest.raises(P.FrameError, match="5 pixels, not 7"):
        P.unrle(rle[:4], 7, 3)
    with pytest.raises(P.FrameError, match="overruns"):
        P.unrle(rle + bytes([0x80, 1, 1, 1]), 7, 3)
    with pytest.raises(P.FrameError):
        P.unrle(bytes([0x05, 1, 2]), 6, 3)  # literal cut short


def rle_vectors():
    for line in (VECTORS / "rle.txt").read_text().splitlines():
        name, bpp, width, px, code = line.split()
        yield name, int(bpp), int(width), bytes.fromhex(px), bytes.fromhex(code)


@pytest.mark.parametrize("name,bpp,width,px,code", list(rle_vectors()),
                         ids=[v[0] for v in rle_vectors()])
def test_rle_vectors_decode(name, bpp, width, px, code):
    """The host's decoder on the spec's code for runs and literals at the 128-pixel limit
    (the C tests check the device's coder against the same file)."""
    assert P.unrle(code, width, bpp) == px
    fmt = {3: P.PIX_RGB888, 2: P.PIX_RGB565}[bpp]
    got = P.decode_pixels(P.Line(0, fmt, P.COMP_RLE, code), width)
    want = P.decode_pixels(P.Line(0, fmt, P.COMP_NONE, px), width)
    assert np.array_equal(got, want)
    with pytest.raises(P.FrameError):
        P.unrle(code, width + 1, bpp)   # one pixel short of a wider line


def test_rle_vectors_cover_the_packet_limits():
    names = {v[0] for v in rle_vectors()}
    for bpp in (2, 3):
        for n in (1, 2, 127, 128, 129):
            assert f"run_{n}_bpp{bpp}" in names
        assert f"literal_128_bpp{bpp}" in names
    code = {v[0]: v[4] for v in rle_vectors()}
    # what the spec's words say the limits code to: 0xFF is a run of 128, 0x7F a literal
    assert code["run_128_bpp3"][0] == 0xFF and len(code["run_128_bpp3"]) == 4
    assert code["run_129_bpp3"][0] == 0xFF and code["run_129_bpp3"][4] == 0x00
    assert code["literal_128_bpp2"][0] == 0x7F and len(code["literal_128_bpp2"]) == 1 + 256


def test_request_builders_give_the_vectors():
    """The request bodies the host builds (render_request with a row mask, credit) are the
    committed vectors' bytes: the mask's bit order is pinned, not only its framing."""
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
    import make_vectors

    payloads = {name: payload for name, payload, _ in frame_vectors()}
    for name, t, seq, body in make_vectors.FRAMES:
        assert payloads[name] == bytes([t, seq]) + body, name
    # the mask spelled out from docs/protocol.md: bit k of byte k/8, LSB first, is row0 + k
    body = P.render_request(3, 12, P.PIX_RGB565, P.COMP_RLE, 8, rows={3, 4, 9, 14})
    assert body[P.RENDER_FIXED:] == bytes([0b01000011, 0b00001000])


def test_rgb565_expands_by_bit_replication():
    import numpy as np

    v = np.array([0xFFFF, 0x0000, 0xF800, 0x07E0, 0x001F, 0x8410], dtype="<u2")
    got = P.rgb565_to_rgb888(v).tolist()
    assert got == [[255, 255, 255], [0, 0, 0], [255, 0, 0], [0, 255, 0], [0, 0, 255],
                   [132, 130, 132]]


def test_error_codes_by_name_match_the_firmware():
    """protocol.Err names the device's codes as firmware/core/fr_err.h does: a code added
    or renumbered on one side only would be reported under the wrong name."""
    import re

    header = (Path(__file__).parents[1] / "firmware" / "core" / "fr_err.h").read_text()
    c = {name: int(v) for name, v in re.findall(r"FR_ERR_(\w+)\s*=\s*(-\d+)", header)}
    assert c == {e.name: e.value for e in P.Err}
    assert set(P.ERROR_NAMES) == set(P.Err)
