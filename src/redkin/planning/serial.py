"""JSON-ready encoding of the planning layer's small values, for :meth:`Trajectory.to_json` (exact round trips).

:func:`encode` maps a value onto JSON types and :func:`decode` maps it back
exactly: floats keep every bit (JSON numbers are written with ``repr``), NaN
and infinities are tagged, tuples stay tuples, arrays keep their dtype and
shape. Frozen dataclasses registered with :func:`register` (the built-in path
functions, the time scalings, the policies and objectives) are written as
``{"$type": name, "fields": {...}}`` and rebuilt by calling the class with their
fields. Anything else (a user's lambda) raises :class:`NotSerializable`.

Examples
--------
>>> v = {"a": (1.0, float("inf")), "b": np.array([0.5, np.nan])}
>>> w = decode(encode(v))
>>> w["a"], w["b"].tolist()
((1.0, inf), [0.5, nan])
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any, Mapping, Sequence, TypeVar

import numpy as np

from ..models.arm import ArmModel, ArmT

T = TypeVar("T")

__all__ = ["register", "encode", "decode", "NotSerializable", "encode_arm", "decode_arm"]

_TYPES: dict = {}


class NotSerializable(TypeError):
    """A value :func:`encode` cannot write (e.g. a user's function)."""


def register(cls: type[T]) -> type[T]:
    """Class decorator: instances of the frozen dataclass ``cls`` can be encoded and decoded."""
    _TYPES[cls.__name__] = cls
    return cls


def _float(x):
    x = float(x)
    if math.isfinite(x):
        return x
    return {"$float": "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")}


def _flat(a):
    if a.dtype.kind == "f":
        return [x if math.isfinite(x) else (None if math.isnan(x) else ("inf" if x > 0 else "-inf"))
                for x in a.ravel().tolist()]
    if a.dtype.kind in "biu":
        return a.ravel().tolist()
    raise NotSerializable(f"arrays of dtype {a.dtype} are not written")


def encode_arm(arm: ArmModel) -> dict:
    """An arm's numbers (``ArmModel`` fields) as a JSON-ready dict."""
    return {"base_height": float(arm.base_height), "links": [float(v) for v in arm.links],
            "limits": encode(np.array(arm.limits)), "speed_limits": encode(np.array(arm.speed_limits)),
            "name": arm.name, "inertia": _encode_inertia(arm.inertia),
            "torque_limits": encode(np.array(arm.torque_limits)),
            "link_radii": [float(v) for v in arm.link_radii], **_encode_extras(arm)}


def _encode_extras(arm):
    """The newer ArmModel fields, written only when not their defaults (older files stay as they were)."""
    out = {}
    if np.any(np.isfinite(arm.accel_limits)):
        out["accel_limits"] = encode(np.array(arm.accel_limits))
    if arm.lateral_offset != 0.0:
        out["lateral_offset"] = float(arm.lateral_offset)
    if arm.radial_offset != 0.0:
        out["radial_offset"] = float(arm.radial_offset)
    if arm.base_transform is not None:
        out["base_transform"] = encode(np.array(arm.base_transform))
    if arm.model_error != 0.0:
        out["model_error"] = float(arm.model_error)
    c = arm.convention
    if c is not None:
        out["convention"] = {"names": list(c.names), "signs": list(c.signs), "offsets": list(c.offsets),
                             "locked": [[k, v] for k, v in c.locked]}
    return out


def _encode_inertia(inertia):
    body = lambda b: None if b is None else [b.mass, list(b.com), list(b.inertia)]  # noqa: E731
    return {"bodies": [body(b) for b in inertia.bodies], "payload": body(inertia.payload)}


def _decode_inertia(d):
    if d is None:
        return None
    from ..models.inertia import Inertia, LinkInertia
    body = lambda v: None if v is None else LinkInertia(v[0], tuple(v[1]), tuple(v[2]))  # noqa: E731
    return Inertia(tuple(body(v) for v in d["bodies"]), body(d["payload"]))


def decode_arm(d: Mapping, cls: type[ArmT] = ArmModel) -> ArmT:  # type: ignore[assignment]
    """The arm of :func:`encode_arm` as a ``cls`` (default :class:`redkin.models.ArmModel`)."""
    tl = d.get("torque_limits")
    return cls(d["base_height"], tuple(d["links"]), decode(d["limits"]), decode(d["speed_limits"]), d["name"],
               inertia=_decode_inertia(d.get("inertia")), torque_limits=None if tl is None else decode(tl),
               link_radii=d.get("link_radii"),
               accel_limits=None if d.get("accel_limits") is None else decode(d["accel_limits"]),
               lateral_offset=d.get("lateral_offset", 0.0),
               base_transform=None if d.get("base_transform") is None else decode(d["base_transform"]),
               model_error=d.get("model_error", 0.0), convention=_decode_convention(d.get("convention")),
               radial_offset=d.get("radial_offset", 0.0))


def _decode_convention(c):
    if c is None:
        return None
    from ..models.convention import JointConvention
    return JointConvention(tuple(c["names"]), tuple(c["signs"]), tuple(c["offsets"]),
                           tuple((k, v) for k, v in c["locked"]))


def encode(v: object) -> object:
    """A JSON-ready form of ``v``; see the module docstring."""
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return _float(v)
    if isinstance(v, np.ndarray):
        return {"$array": _flat(v), "dtype": v.dtype.str, "shape": list(v.shape)}
    if isinstance(v, tuple):
        return {"$tuple": [encode(x) for x in v]}
    if isinstance(v, list):
        return [encode(x) for x in v]
    if isinstance(v, dict):
        if not all(isinstance(k, str) for k in v):
            raise NotSerializable("only dicts with str keys are written")
        return {"$dict": {k: encode(x) for k, x in v.items()}}
    if isinstance(v, ArmModel):
        return {"$arm": encode_arm(v)}
    cls = type(v)
    if dataclasses.is_dataclass(v) and _TYPES.get(cls.__name__) is cls:
        return {"$type": cls.__name__,
                "fields": {f.name: encode(getattr(v, f.name)) for f in dataclasses.fields(v) if f.init}}
    raise NotSerializable(f"cannot write {cls.__name__} {v!r} (only redkin's registered values)")


def decode(v: object, arms: Sequence[ArmModel] = ()) -> Any:
    """The value :func:`encode` wrote; an arm equal in its numbers to one of ``arms`` is that arm."""
    if isinstance(v, list):
        return [decode(x, arms) for x in v]
    if not isinstance(v, dict):
        return v
    if "$float" in v:
        return float(v["$float"])
    if "$array" in v:
        dt = np.dtype(v["dtype"])
        vals = v["$array"]
        if dt.kind == "f":
            vals = [math.nan if x is None else float(x) for x in vals]
        return np.array(vals, dtype=dt).reshape(v["shape"])
    if "$tuple" in v:
        return tuple(decode(x, arms) for x in v["$tuple"])
    if "$dict" in v:
        return {k: decode(x, arms) for k, x in v["$dict"].items()}
    if "$arm" in v:
        for a in arms:
            if decode_arm(v["$arm"], type(a)) == a:
                return a
        return decode_arm(v["$arm"])
    if "$type" in v:
        cls = _TYPES.get(v["$type"])
        if cls is None:
            raise ValueError(f"unknown type {v['$type']!r} in the file")
        return cls(**{k: decode(x, arms) for k, x in v["fields"].items()})
    raise ValueError(f"not a value written by redkin: {v!r}")
