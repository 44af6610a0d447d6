"""Scene files: load, validate (every error names its field), and compile for a device.

The JSON format is specified in README.md ("Scene format"). Validation is strict: unknown
keys, wrong types and out-of-range values are errors, never silently fixed. Compilation
converts the scene into the device's number format (announced in HELLO) and refuses what
the device cannot represent before a byte is sent.
"""

from __future__ import annotations

import json
import math
import numbers
import re
import struct
from dataclasses import dataclass, field, fields
from importlib import resources
from pathlib import Path

from . import protocol as P
from .errors import SceneError

EFFECTS = ("diffuse", "shadows", "highlights")
EFFECT_BITS = {"diffuse": 1, "shadows": 2, "highlights": 4}
COORD_LIMIT = 30000.0  # the declared range of the default profile
# Limits checked while a file is read, before it costs time or memory: the format needs a
# depth of 4 and at most 65535 spheres (u16 on the wire), each under 200 bytes of JSON.
MAX_SCENE_BYTES = 16 << 20
MAX_DEPTH = 16
MAX_SPHERES = 65535
MAX_DIGITS = 20        # an integer longer than this is out of every range here
QUOTE_CHARS = 40       # how much of a bad value a message repeats


# --- validation -------------------------------------------------------------------------

class _Huge(str):
    """An integer literal too long to be any valid value (kept as its text: converting a
    5000-digit literal is itself an error, and using a 400-digit one overflows)."""


def _quote(v) -> str:
    """A bad value as a message shows it: JSON, at most QUOTE_CHARS of it."""
    if isinstance(v, _Huge):
        return f"a {len(v.lstrip('-'))}-digit integer ({v[:12]}...)"
    if isinstance(v, str) and len(v) > QUOTE_CHARS:
        v = v[:QUOTE_CHARS]   # never encode all of a 200 MB string to show 40 characters
        return json.dumps(v)[:-1] + '..."'
    text = json.dumps(v)
    return text if len(text) <= QUOTE_CHARS else text[:QUOTE_CHARS] + "..."


def _fmt(v) -> str:
    """A number as a message shows it: exact enough that 30000.001 is not '30000'."""
    return f"{v:.15g}"


def _is_num(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _number(v, where, lo=None, hi=None, lo_open=False):
    if isinstance(v, _Huge):
        raise SceneError(where, f"{_quote(v)} is out of range")
    if not _is_num(v):
        raise SceneError(where, f"must be a number, not {_quote(v)}")
    if not math.isfinite(v):
        raise SceneError(where, "must be finite")
    if lo is not None and (v <= lo if lo_open else v < lo):
        raise SceneError(where, f"must be {'>' if lo_open else '>='} {lo:g}, not {_fmt(v)}")
    if hi is not None and v > hi:
        raise SceneError(where, f"must be <= {hi:g}, not {_fmt(v)}")
    return float(v)


def _integer(v, where, lo, hi):
    if isinstance(v, _Huge):
        raise SceneError(where, f"{_quote(v)} is out of range")
    if isinstance(v, bool) or not (isinstance(v, numbers.Integral)
                                   or (isinstance(v, float) and v.is_integer())):
        raise SceneError(where, f"must be an integer, not {_quote(v)}")
    v = int(v)
    if not lo <= v <= hi:
        raise SceneError(where, f"must be in {lo}..{hi}, not {v}")
    return v


def _seq(v):
    """A list, tuple or numpy array as a list (Python callers); anything else as it is."""
    return v.tolist() if hasattr(v, "tolist") and hasattr(v, "shape") else v


def _vec3(v, where):
    v = _seq(v)
    if not isinstance(v, (list, tuple)) or len(v) != 3:
        raise SceneError(where, f"must be a list [x, y, z], not {_quote(v)}")
    return tuple(_number(c, f"{where}[{i}]") for i, c in enumerate(v))


def _color(v, where):
    v = _seq(v)
    if not isinstance(v, (list, tuple)) or len(v) != 3:
        raise SceneError(where, f"must be a list [r, g, b], not {_quote(v)}")
    return tuple(_integer(c, f"{where}[{i}]", 0, 255) for i, c in enumerate(v))


def _keys(obj, where, allowed, required=()):
    if not isinstance(obj, dict):
        raise SceneError(where, f"must be an object, not {_quote(obj)}")
    for k in obj:
        if k not in allowed:
            k = _quote(k)[1:-1]
            raise SceneError(f"{where}.{k}" if where else k,
                             f"unknown key (allowed: {', '.join(sorted(allowed))})")
    for k in required:
        if k not in obj:
            raise SceneError(f"{where}.{k}" if where else k, "is required")


# --- the scene types: validated on construction, with the JSON path's messages -------------

@dataclass
class Sphere:
    """One sphere. Building one checks every field as a scene file's sphere is checked
    (an invalid field raises SceneError naming it) and normalises the values (tuples,
    floats)."""

    center: tuple[float, float, float]
    radius: float
    color: tuple[int, int, int]
    ks: float = 0.0
    n: int = 1
    ka: float = 0.2
    kd: float = 0.8

    def __post_init__(self):
        self.center = _vec3(self.center, "center")
        self.radius = _number(self.radius, "radius", 0, lo_open=True)
        self.color = _color(self.color, "color")
        self.ks = _number(self.ks, "ks", 0, 2)
        self.n = _integer(self.n, "n", 1, 4096)
        self.ka = _number(self.ka, "ka", 0, 2)
        self.kd = _number(self.kd, "kd", 0, 2)


@dataclass
class Scene:
    """A scene. Building one checks every field as parse_scene checks a file (an invalid
    one raises SceneError naming it: `lights[0][2]`, `spheres[1].radius`); spheres may be
    given as Sphere objects or as dicts of Sphere's fields."""

    width: int
    height: int
    viewer: tuple[float, float, float]
    lights: list[tuple[float, float, float]]
    background: tuple[int, int, int] = (0, 0, 0)
    ambient: float = 0.2
    diffuse: float = 0.8
    effects: tuple[str, ...] = EFFECTS
    shadow_background: float = 0.5
    shadow_sphere_diffuse: float = 0.0
    spheres: list[Sphere] = field(default_factory=list)
    name: str = "scene"

    def __post_init__(self):
        self.width = _integer(self.width, "width", 1, 4096)
        self.height = _integer(self.height, "height", 1, 4096)
        self.viewer = _vec3(self.viewer, "viewer")
        _in_front(self.viewer, "viewer", "the viewer is in front of the plane")
        self.background = _color(self.background, "background")
        self.ambient = _number(self.ambient, "ambient", 0, 2)
        self.diffuse = _number(self.diffuse, "diffuse", 0, 2)
        if not isinstance(self.lights, (list, tuple)) or not 1 <= len(self.lights) <= 4:
            raise SceneError("lights", "must be a list of 1 to 4 lights")
        self.lights = [_vec3(v, f"lights[{i}]") for i, v in enumerate(self.lights)]
        for i, pos in enumerate(self.lights):
            _in_front(pos, f"lights[{i}]", "lights are in front of the plane")
        self.effects = _effects(self.effects)
        self.shadow_background = _number(self.shadow_background, "shadow_background", 0, 1)
        self.shadow_sphere_diffuse = _number(self.shadow_sphere_diffuse,
                                             "shadow_sphere_diffuse", 0, 1)
        self.spheres = _spheres(self.spheres, _sphere_from_dict)
        if not isinstance(self.name, str):
            raise SceneError("name", f"must be a string, not {_quote(self.name)}")

    @property
    def effect_bits(self) -> int:
        return sum(EFFECT_BITS[e] for e in self.effects)


def _in_front(pos, where, why):
    if pos[2] <= 0:
        raise SceneError(f"{where}[2]", f"must be > 0 ({why}), not {pos[2]:g}")


def _effects(effects) -> tuple[str, ...]:
    """The effects in their canonical order, or SceneError."""
    if not isinstance(effects, (list, tuple)):
        raise SceneError("effects", "must be a list drawn from diffuse, shadows, highlights")
    for i, e in enumerate(effects):
        if e not in EFFECTS:
            raise SceneError(f"effects[{i}]", f"unknown effect {_quote(e)} (allowed: {', '.join(EFFECTS)})")
    if len(set(effects)) != len(effects):
        raise SceneError("effects", "lists an effect twice")
    for e in ("shadows", "highlights"):
        if e in effects and "diffuse" not in effects:
            raise SceneError("effects", f"'{e}' requires 'diffuse'")
    return tuple(e for e in EFFECTS if e in effects)


def _spheres(spheres, make) -> list[Sphere]:
    """Sphere objects (kept) or what `make` turns into one, each error prefixed spheres[i]."""
    if not isinstance(spheres, (list, tuple)):
        raise SceneError("spheres", "must be a list of spheres")
    if len(spheres) > MAX_SPHERES:
        raise SceneError("spheres", f"{len(spheres)} spheres exceed the format's limit "
                                    f"of {MAX_SPHERES}")
    out = []
    for i, so in enumerate(spheres):
        if isinstance(so, Sphere):
            out.append(so)
            continue
        try:
            out.append(make(so))
        except SceneError as exc:
            raise exc.within(f"spheres[{i}]") from None
    return out


def _sphere_from_dict(so) -> Sphere:
    """A Python caller's sphere given as a dict of Sphere's fields."""
    if not isinstance(so, dict):
        raise SceneError("", f"must be a Sphere or a dict of its fields, not "
                             f"{type(so).__name__}")
    _keys(so, "", {f.name for f in fields(Sphere)}, ("center", "radius", "color"))
    return Sphere(**so)


def parse_scene(data, name="scene") -> Scene:
    """Validates a decoded JSON object and returns a Scene, or raises SceneError."""
    top = {"width", "height", "viewer", "background", "ambient", "diffuse", "lights",
           "light", "effects", "shadow", "spheres"}
    _keys(data, "", top, ("width", "height", "viewer"))
    width = _integer(data["width"], "width", 1, 4096)
    height = _integer(data["height"], "height", 1, 4096)
    viewer = _vec3(data["viewer"], "viewer")
    if viewer[2] <= 0:
        raise SceneError("viewer[2]", f"must be > 0 (the viewer is in front of the plane), not {viewer[2]:g}")
    background = _color(data.get("background", [0, 0, 0]), "background")
    ka = _number(data.get("ambient", 0.2), "ambient", 0, 2)
    kd = _number(data.get("diffuse", 0.8), "diffuse", 0, 2)

    if "light" in data and "lights" in data:
        raise SceneError("light", "give either 'light' or 'lights', not both")
    if "light" in data:
        lights = [_vec3(data["light"], "light")]
        lwhere = ["light"]
    elif "lights" in data:
        ls = data["lights"]
        if not isinstance(ls, list) or not 1 <= len(ls) <= 4:
            raise SceneError("lights", "must be a list of 1 to 4 lights")
        lights, lwhere = [], []
        for i, lo in enumerate(ls):
            _keys(lo, f"lights[{i}]", {"position"}, ("position",))
            lights.append(_vec3(lo["position"], f"lights[{i}].position"))
            lwhere.append(f"lights[{i}].position")
    else:
        raise SceneError("lights", "is required (or the shorthand 'light': [x, y, z])")
    for pos, w in zip(lights, lwhere):
        if pos[2] <= 0:
            raise SceneError(f"{w}[2]", f"must be > 0 (lights are in front of the plane), not {pos[2]:g}")

    effects = _effects(data.get("effects", list(EFFECTS)))

    shadow = data.get("shadow", {})
    _keys(shadow, "shadow", {"background", "sphere_diffuse"})
    f = _number(shadow.get("background", 0.5), "shadow.background", 0, 1)
    sd = _number(shadow.get("sphere_diffuse", 0.0), "shadow.sphere_diffuse", 0, 1)

    def sphere(so):
        _keys(so, "", {"center", "radius", "color", "ks", "n", "ka", "kd"},
              ("center", "radius", "color"))
        return Sphere(so["center"], so["radius"], so["color"], so.get("ks", 0.0),
                      so.get("n", 1), so.get("ka", ka), so.get("kd", kd))

    spheres = _spheres(data.get("spheres", []), sphere)
    return Scene(width, height, viewer, lights, background, ka, kd, effects, f, sd,
                 spheres, name)


def bundled_scenes() -> list[str]:
    d = resources.files("fixray") / "scenes"
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".json"))


def _read_limited(path: Path, spec: str) -> bytes:
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_SCENE_BYTES + 1)
    except OSError as exc:
        raise SceneError("", f"cannot read {spec}: {exc.strerror}") from None
    if len(data) > MAX_SCENE_BYTES:
        raise SceneError("", f"{spec}: larger than the {MAX_SCENE_BYTES >> 20} MiB a scene "
                             f"file may be")
    return data


# the tokens that nest (strings skipped whole: a bracket inside one does not count)
_NESTING = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')
_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')


_SYNTAX = b'"\\[]{}'
_NOT_SYNTAX = bytes(sorted(set(range(256)) - set(_SYNTAX)))


def _check_depth(data: bytes, text: str, spec: str) -> None:
    """Refuses nesting deeper than MAX_DEPTH before the parser recurses into it. Counted
    fast on the file's quotes, backslashes and brackets alone (all a string's extent
    depends on); only a file that fails is scanned again for the byte offset."""
    import numpy as np

    syntax = _STRING.sub("", data.translate(None, _NOT_SYNTAX).decode("ascii"))
    bare = np.frombuffer(syntax.encode(), dtype=np.uint8)
    step = np.isin(bare, (0x5B, 0x7B)).astype(np.int32) - np.isin(bare, (0x5D, 0x7D))
    if not bare.size or np.cumsum(step).max() <= MAX_DEPTH:
        return
    depth = 0
    for m in _NESTING.finditer(text):
        c = text[m.start()]
        if c in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                at = len(text[:m.start()].encode())
                raise SceneError("", f"{spec}: nested deeper than {MAX_DEPTH} levels at byte {at}")
        elif c in "]}":
            depth -= 1


def _object(pairs):
    d = {}
    for k, v in pairs:
        if k in d:
            raise SceneError(_quote(k)[1:-1], "duplicate key")
        d[k] = v
    return d


def decode_scene_json(data: bytes, spec: str):
    """Bytes of a scene file to JSON values; every failure is a SceneError naming the
    byte offset or the key, never a traceback."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError("", f"{spec}: not UTF-8 text (byte {exc.start} is "
                             f"0x{data[exc.start]:02x})") from None
    _check_depth(data, text, spec)
    try:
        return json.loads(text, parse_constant=float, object_pairs_hook=_object,
                          parse_int=lambda t: int(t) if len(t) <= MAX_DIGITS else _Huge(t))
    except json.JSONDecodeError as exc:
        raise SceneError("", f"{spec}: not valid JSON (line {exc.lineno}, column "
                             f"{exc.colno}: {exc.msg})") from None
    except RecursionError:   # _check_depth makes this unreachable; kept as a backstop
        raise SceneError("", f"{spec}: nested too deeply") from None


def load_scene(spec: str) -> Scene:
    """Loads a scene from a path, or a bundled scene by name (`demo`)."""
    path = Path(spec)
    shown = json.dumps(spec)[1:-1]   # control characters escaped, and not all of a huge one
    if len(shown) > 160:
        shown = shown[:40] + "..." + shown[-80:]
    try:
        exists = path.exists()
    except (OSError, ValueError):   # a name too long, an embedded NUL
        exists = False
    if not exists and "/" not in spec and not spec.endswith(".json"):
        if spec not in bundled_scenes():
            raise SceneError("", f"no scene file '{shown}' and no bundled scene of that name "
                                 f"(bundled: {', '.join(bundled_scenes())})")
        data, name = (resources.files("fixray") / "scenes" / f"{spec}.json").read_bytes(), spec
    else:
        data, name = _read_limited(path, shown), path.stem
    return parse_scene(decode_scene_json(data, shown), name)


# --- compilation for a device -----------------------------------------------------------

def _fix(v: float, frac: int) -> int:
    return int(math.floor(v * (1 << frac) + 0.5))


@dataclass
class Compiled:
    header: bytes
    spheres: list[bytes]  # one record per sphere

    def sphere_chunks(self, rx_max: int) -> list[bytes]:
        """SCENE_SPHERES bodies, each fitting the device's receive buffer."""
        per = max(1, (rx_max - P.FRAME_OVERHEAD - 2) // P.SPHERE_BYTES)
        return [struct.pack("<H", i) + b"".join(self.spheres[i:i + per])
                for i in range(0, len(self.spheres), per)]


def check_for_device(scene: Scene, hello: P.Hello) -> None:
    """Refuses, naming the culprit, what this device cannot render."""
    check_limits(scene, hello)
    from .profiles import check_profile

    check_profile(scene, hello.profile)


def check_limits(scene: Scene, hello: P.Hello) -> None:
    """Refuses, naming the culprit, what exceeds the limits and features the device
    announced in HELLO (not yet its number profile: check_for_device)."""
    if scene.width > hello.max_width:
        raise SceneError("width", f"{scene.width} exceeds this device's limit of {hello.max_width}")
    if len(scene.spheres) > hello.max_spheres:
        raise SceneError("spheres", f"{len(scene.spheres)} spheres exceed this device's limit of {hello.max_spheres}")
    if len(scene.lights) > 1 and not hello.features & P.FEAT_MULTILIGHT:
        raise SceneError("lights", "more than one light needs the 'multilight' feature, "
                                   "which this device lacks")
    if len(scene.lights) > hello.max_lights:
        raise SceneError("lights", f"{len(scene.lights)} lights exceed this device's limit of {hello.max_lights}")
    need = {"diffuse": P.FEAT_DIFFUSE, "shadows": P.FEAT_SHADOWS, "highlights": P.FEAT_HIGHLIGHTS}
    for e in scene.effects:
        if not hello.features & need[e]:
            raise SceneError(f"effects", f"'{e}' is not compiled into this device "
                                         f"(it has: {', '.join(hello.feature_names) or 'flat only'})")


def compile_scene(scene: Scene, coord_frac: int = 12, coef_frac: int = 16) -> Compiled:
    """Converts to the device's fixed-point formats; raises SceneError for what it cannot hold."""
    lim = COORD_LIMIT
    one = 1 << coord_frac

    def coord(v, where):
        if abs(v) > lim:
            raise SceneError(where, f"{_fmt(v)} is outside the profile's range of ±{lim:g}")
        return _fix(v, coord_frac)

    def vec(v, where):
        return [coord(c, f"{where}[{i}]") for i, c in enumerate(v)]

    def positive(v, where, what):
        q = coord(v, where)
        if q <= 0:
            raise SceneError(where, f"{v:g} is below the profile's resolution of 1/{one} ({what})")
        return q

    def coef(v):
        return _fix(v, coef_frac)

    vx, vy, _ = vec(scene.viewer, "viewer")
    vz = positive(scene.viewer[2], "viewer[2]", "the viewer must stay in front of the plane")
    lights = []
    for i, l in enumerate(scene.lights):
        w = f"lights[{i}].position"
        q = vec(l, w)
        q[2] = positive(l[2], f"{w}[2]", "lights must stay in front of the plane")
        lights.append(q)
    header = struct.pack("<HHiii3BBiiHBH", scene.width, scene.height, vx, vy, vz,
                         *scene.background, scene.effect_bits, coef(scene.shadow_background),
                         coef(scene.shadow_sphere_diffuse), 0, len(lights), len(scene.spheres))
    header += b"".join(struct.pack("<iii", *l) for l in lights)
    recs = []
    for i, s in enumerate(scene.spheres):
        w = f"spheres[{i}]"
        c = vec(s.center, f"{w}.center")
        r = positive(s.radius, f"{w}.radius", "too small for this profile")
        recs.append(struct.pack("<iiii3BiiiH", *c, r, *s.color, coef(s.ks), coef(s.ka),
                                coef(s.kd), s.n))
    return Compiled(header, recs)
