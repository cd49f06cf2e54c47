"""A scene: the obstacles around the arm, read from and written to JSON.

File format (SI units)::

    {"obstacles": [
        {"type": "sphere",  "center": [0.25, 0.10, 0.55], "radius": 0.06},
        {"type": "capsule", "p0": [0.4, -0.2, 0.0], "p1": [0.4, -0.2, 0.5], "radius": 0.03},
        {"type": "box", "center": [0.0, 0.5, 0.2], "half_extents": [0.1, 0.1, 0.2],
         "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
        {"type": "plane", "normal": [0, 0, 1], "offset": 0.0},
        {"type": "sphere", "center": [0.3, 0, 0.4], "radius": 0.05,
         "motion": {"type": "linear", "velocity": [0, 0.05, 0]}},
        {"type": "sphere", "center": [0.3, 0, 0.4], "radius": 0.05,
         "motion": {"type": "waypoints", "times": [0, 1, 3], "offsets": [[0, 0, 0], [0, 0.1, 0], [0, 0.1, 0.1]]}}
    ],
     "floor": {"normal": [0, 0, 1], "offset": 0.0}}

``floor`` (optional) is the floor half-space of the arm's self-collision check
(:mod:`redkin.obstacles.selfcollision`): a plane object without ``type``, or
``null`` for no floor; missing = :data:`FLOOR` (z = 0).

A bad file raises ``ValueError`` naming the file and the field, e.g.
``scene.json: obstacles[1].radius must be a finite length >= 0 (m), got -0.03``; so do an
unknown key at any level, a file over :data:`MAX_FILE_BYTES`, a scene of more than
:data:`MAX_OBSTACLES` obstacles, JSON nested deeper than Python's parser goes, a number
too large for a float and a file that is not UTF-8 (a UTF-8 byte-order mark is accepted).

The work of a scene grows with its obstacles: every clearance evaluation computes every
link against every obstacle. :meth:`Scene.work` is the memory (bytes) one tracked sample
needs per the scene, for a work budget to add to its own per-sample cost.

Examples
--------
>>> s = Scene([Sphere((0.25, 0.1, 0.55), 0.06), Plane((0, 0, 1), 0.0)])
>>> Scene.from_json(text=s.to_json()) == s, len(s)
(True, 2)
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from typing import IO, Iterable, Mapping

from .shapes import Box, Capsule, Linear, Plane, Shape, Sphere, Waypoints

__all__ = ["Scene", "SHAPES", "FLOOR", "MAX_FILE_BYTES", "MAX_OBSTACLES", "BYTES_PER_OBSTACLE_SAMPLE"]

#: The largest scene file read (bytes): 16 MiB. A scene of :data:`MAX_OBSTACLES` spheres is about 0.8 MiB.
MAX_FILE_BYTES = 16 * 1024 ** 2
#: The most obstacles a scene holds (each clearance evaluation is linear in their number).
MAX_OBSTACLES = 10_000
#: Peak memory (bytes) per obstacle and tracked sample of the clearance policy (:meth:`Scene.work`): measured
#: 5.2 KB (``redkin track eq43 --dt 0.01 --policy clearance --obstacles F``, 301 samples, F 100 or 1000 small
#: far spheres: peak RSS 0.54 and 1.94 GB), rounded up to 6 KiB.
BYTES_PER_OBSTACLE_SAMPLE = 6 * 1024

#: The default floor of the self-collision check: the half-space z <= 0 (the arm stands on it at O).
FLOOR = Plane((0.0, 0.0, 1.0), 0.0)

#: The shape classes by their ``type`` in a scene file.
SHAPES = {cls.kind: cls for cls in (Sphere, Capsule, Box, Plane)}
_FIELDS = {"sphere": ("center", "radius"), "capsule": ("p0", "p1", "radius"),
           "box": ("center", "half_extents"), "plane": ("normal",)}
_OPTIONAL = {"sphere": ("motion",), "capsule": ("motion",), "box": ("rotation", "motion"), "plane": ("offset",)}
_MOTIONS = {"linear": (Linear, ("velocity",)), "waypoints": (Waypoints, ("times", "offsets"))}


def _no_nan(v, where, depth=0):
    """Refuse NaN/inf and non-numbers inside a JSON value (json reads NaN and Infinity); at most 3 levels of lists."""
    if isinstance(v, bool) or v is None or depth > 3:
        raise ValueError(f"{where} must be numbers, got {_short_json(v)}")
    if isinstance(v, (int, float)):
        try:
            finite = math.isfinite(v)
        except OverflowError:                          # an integer beyond the float range
            finite = False
        if not finite:
            raise ValueError(f"{where} must be finite, got {_short(v)}")
        return
    if isinstance(v, list):
        for i, x in enumerate(v):
            _no_nan(x, f"{where}[{i}]", depth + 1)
        return
    raise ValueError(f"{where} must be numbers, got {_short_json(v)}")


def _short(v):
    """``repr(v)``, cut to 40 characters (a 400-digit number is named, not printed)."""
    r = repr(v) if not isinstance(v, int) or abs(v) < 10 ** 30 else f"an integer of {len(str(abs(v)))} digits"
    return r if len(r) <= 40 else r[:37] + "..."


def _kind(d, names):
    """The ``type`` of an obstacle or motion object if it is one of ``names`` (a string), else None."""
    kind = d.get("type") if isinstance(d, dict) else None
    return kind if isinstance(kind, str) and kind in names else None


def _unknown_keys(d, allowed, where, what):
    extra = sorted(set(d) - set(allowed))
    if extra:
        raise ValueError(f"{where}.{extra[0]}: unknown field ({what} has {', '.join(allowed)})")


def _build(cls, fields, d, where, optional=()):
    if not isinstance(d, dict):
        raise ValueError(f"{where} must be an object with a \"type\", got {json.dumps(d)}")
    for f in fields:
        if f not in d:
            raise ValueError(f"{where}.{f} is missing")
    _unknown_keys(d, ("type",) + tuple(fields) + tuple(optional), where, f"a {d.get('type')}")
    kw = {}
    for f in fields + tuple(optional):
        if f not in d:
            continue
        if f == "motion":
            kw[f] = _motion(d[f], f"{where}.motion")
            continue
        _no_nan(d[f], f"{where}.{f}")
        kw[f] = d[f]
    for f, v in kw.items():                       # each field alone first, so the error names it
        try:
            if f != "motion":
                cls(**{**_probe(cls), f: v})
        except (TypeError, ValueError) as e:
            raise ValueError(f"{where}.{f}: {e}") from None
    try:
        return cls(**kw)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{where}: {e}") from None


def _probe(cls):
    """Valid values of every required field (to test one field of a file alone)."""
    return {Sphere: {"center": (0, 0, 0), "radius": 1.0}, Capsule: {"p0": (0, 0, 0), "p1": (0, 0, 1), "radius": 1.0},
            Box: {"center": (0, 0, 0), "half_extents": (1, 1, 1)}, Plane: {"normal": (0, 0, 1)},
            Linear: {"velocity": (0, 0, 0)}, Waypoints: {"times": (0.0,), "offsets": ((0, 0, 0),)}}[cls]


def _motion(d, where):
    kind = _kind(d, _MOTIONS)
    if kind is None:
        got = d.get("type") if isinstance(d, dict) else d
        raise ValueError(f"{where}.type must be one of {', '.join(_MOTIONS)}, got {_short_json(got)}")
    cls, fields = _MOTIONS[kind]
    if cls is Waypoints:
        for f in fields:
            if f not in d:
                raise ValueError(f"{where}.{f} is missing")
        _unknown_keys(d, ("type",) + fields, where, "a waypoints motion")
        _no_nan(d["times"], f"{where}.times")
        _no_nan(d["offsets"], f"{where}.offsets")
        try:
            return Waypoints(d["times"], d["offsets"])
        except (TypeError, ValueError) as e:
            raise ValueError(f"{where}: {e}") from None
    return _build(cls, fields, d, where)


def _short_json(v):
    t = json.dumps(v)
    return t if len(t) <= 40 else t[:37] + "..."


def _read(source, where):
    """The text of a scene file (a path or a binary/text file object): at most MAX_FILE_BYTES, UTF-8 (BOM ok)."""
    try:
        if hasattr(source, "read"):
            data = source.read(MAX_FILE_BYTES + 1)
        else:
            with open(source, "rb") as f:
                data = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise ValueError(f"{where}: cannot read the scene file ({e.strerror or e})") from None
    if len(data) > MAX_FILE_BYTES:
        raise ValueError(f"{where}: a scene file is at most {MAX_FILE_BYTES // 1024 ** 2} MiB; this one is larger")
    if isinstance(data, str):
        return data[1:] if data[:1] == "\ufeff" else data
    for bom, name in ((b"\xff\xfe\x00\x00", "UTF-32"), (b"\x00\x00\xfe\xff", "UTF-32"), (b"\xff\xfe", "UTF-16"),
                      (b"\xfe\xff", "UTF-16")):
        if data.startswith(bom):
            raise ValueError(f"{where}: the scene file is {name} text, not UTF-8: save it as UTF-8")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise ValueError(f"{where}: the scene file is not UTF-8 text (byte {e.start}: {e.reason})") from None


def _parse_int(s):
    """JSON integers: beyond 18 digits as floats; one beyond the float range is refused (ValueError)."""
    if len(s.lstrip("-")) <= 18:
        return int(s)
    v = float(s)
    if not math.isfinite(v):
        raise ValueError(f"an integer of {len(s.lstrip('-'))} digits is too large for a float")
    return v


@dataclass(frozen=True)
class Scene:
    """The obstacles of a scene: an immutable tuple of shapes, equal by value.

    Parameters
    ----------
    obstacles : sequence of Sphere, Capsule, Box, Plane
    floor : Plane or None
        The floor of the self-collision check (every link but the column against
        it, :mod:`redkin.obstacles.selfcollision`): default :data:`FLOOR`
        (z <= 0); None: no floor. Not one of the obstacles (``len``, iteration).

    Examples
    --------
    >>> Scene([Sphere((0, 0, 1), 0.1)]).moving
    False
    >>> Scene(floor=None).floor is None, Scene().floor
    (True, Plane(normal=(0.0, 0.0, 1.0), offset=0.0))
    """

    obstacles: tuple = ()
    floor: Plane | None = FLOOR

    def __init__(self, obstacles: Iterable[Shape] = (), floor: Plane | None = FLOOR):
        obs = tuple(obstacles)
        if len(obs) > MAX_OBSTACLES:
            raise ValueError(f"a scene holds at most {MAX_OBSTACLES:,} obstacles, got {len(obs):,}")
        for i, o in enumerate(obs):
            if not isinstance(o, Shape):
                raise TypeError(f"obstacles[{i}] must be a Sphere, Capsule, Box or Plane, got {o!r}")
        if floor is not None and not isinstance(floor, Plane):
            raise TypeError(f"floor must be a Plane or None, got {floor!r}")
        object.__setattr__(self, "obstacles", obs)
        object.__setattr__(self, "floor", floor)

    def __len__(self):
        return len(self.obstacles)

    def __iter__(self):
        return iter(self.obstacles)

    def __getitem__(self, i):
        return self.obstacles[i]

    @property
    def moving(self) -> bool:
        """True if any obstacle moves."""
        return any(o.moving for o in self.obstacles)

    def work(self) -> int:
        """Peak memory (bytes) per tracked sample that this scene adds: :data:`BYTES_PER_OBSTACLE_SAMPLE` per obstacle.

        A work budget (:mod:`redkin.planning.budget`) adds ``samples * scene.work()`` to its estimate.

        Examples
        --------
        >>> Scene([Sphere((0, 0, 1), 0.1)] * 3).work() == 3 * BYTES_PER_OBSTACLE_SAMPLE
        True
        """
        return BYTES_PER_OBSTACLE_SAMPLE * len(self.obstacles)

    def to_dict(self) -> dict:
        """The JSON structure of the module docstring (``floor`` only when it is not :data:`FLOOR`)."""
        doc: dict = {"obstacles": [o.to_dict() for o in self.obstacles]}
        if self.floor != FLOOR:
            doc["floor"] = None if self.floor is None else {"normal": list(self.floor.normal),
                                                            "offset": self.floor.offset}
        return doc

    def to_json(self, file: str | os.PathLike | None = None, indent: int | None = None) -> str | None:
        """The scene as JSON text; with ``file`` (a path), written there atomically."""
        text = json.dumps(self.to_dict(), indent=indent)
        if file is None:
            return text
        from .._io import atomic_file
        with atomic_file(file) as f:
            f.write(text + "\n")
        return None

    @classmethod
    def from_dict(cls, doc: Mapping, where: str = "scene") -> "Scene":
        """A scene from the JSON structure of the module docstring; ValueError naming the bad field."""
        if isinstance(doc, list):
            doc = {"obstacles": doc}
        if not isinstance(doc, dict) or "obstacles" not in doc:
            raise ValueError(f"{where}: obstacles is missing (a scene is {{\"obstacles\": [...]}})")
        extra = sorted(set(doc) - {"obstacles", "floor"})
        if extra:
            raise ValueError(f"{where}: {_short(extra[0])}: unknown key (a scene has \"obstacles\" and \"floor\")")
        if not isinstance(doc["obstacles"], list):
            raise ValueError(f"{where}: obstacles must be a list")
        if len(doc["obstacles"]) > MAX_OBSTACLES:
            raise ValueError(f"{where}: a scene holds at most {MAX_OBSTACLES:,} obstacles, got "
                             f"{len(doc['obstacles']):,}")
        floor: Plane | None = FLOOR
        if "floor" in doc:
            f = doc["floor"]
            floor = None if f is None else _build(Plane, _FIELDS["plane"], {**f, "type": "plane"} if isinstance(
                f, dict) else f, f"{where}: floor", _OPTIONAL["plane"])
        out = []
        for i, d in enumerate(doc["obstacles"]):
            w = f"{where}: obstacles[{i}]"
            if isinstance(d, dict) and "type" not in d:
                raise ValueError(f"{w}.type is missing (one of {', '.join(SHAPES)})")
            kind = _kind(d, SHAPES)
            if kind is None:
                got = d.get("type") if isinstance(d, dict) else d
                raise ValueError(f"{w}.type: unknown shape {_short_json(got)} (one of {', '.join(SHAPES)})")
            out.append(_build(SHAPES[kind], _FIELDS[kind], d, w, _OPTIONAL[kind]))
        return cls(out, floor)

    @classmethod
    def from_json(cls, source: str | os.PathLike | IO[str] | None = None, *, text: str | None = None) -> "Scene":
        """A scene from a JSON file (``source``: a path or a file object) or from JSON ``text`` (a keyword).

        A path is always a path, whatever its first character (a file named ``[x].json``).
        ValueError naming the file (``"scene"`` for text) on anything bad (module docstring).

        Examples
        --------
        >>> Scene.from_json(text='{"obstacles": [{"type": "plane", "normal": [0, 0, 1]}]}')
        Scene([Plane(normal=(0.0, 0.0, 1.0), offset=0.0)])
        """
        if (source is None) == (text is None):
            raise TypeError("Scene.from_json takes a file (a path or a file object) or text=..., one of them")
        if text is not None:
            if not isinstance(text, str):
                raise TypeError(f"text must be a str of JSON, got {type(text).__name__}")
            if len(text) > MAX_FILE_BYTES:
                raise ValueError(f"scene: a scene is at most {MAX_FILE_BYTES // 1024 ** 2} MiB of JSON")
            where = "scene"
        elif isinstance(source, (str, bytes, os.PathLike)):
            where = os.fsdecode(source)
            text = _read(source, where)
        elif hasattr(source, "read"):
            where = str(getattr(source, "name", "scene"))
            text = _read(source, where)
        else:
            raise TypeError(f"Scene.from_json takes a path or a file object, got {type(source).__name__}")
        try:
            doc = json.loads(text, parse_int=_parse_int)
        except json.JSONDecodeError as e:
            raise ValueError(f"{where}: not JSON ({e.msg}, line {e.lineno})") from None
        except RecursionError:
            raise ValueError(f"{where}: not a scene (JSON nested too deeply)") from None
        except ValueError as e:                        # e.g. Python's limit on the digits of a number
            raise ValueError(f"{where}: not JSON ({e})") from None
        return cls.from_dict(doc, where)

    def __repr__(self):
        return f"Scene({list(self.obstacles)!r}" + ("" if self.floor == FLOOR else f", floor={self.floor!r}") + ")"
