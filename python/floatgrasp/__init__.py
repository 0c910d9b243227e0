"""floatgrasp: grasp planning for multi-fingered hands on objects never seen before.

Python bindings of the floatgrasp Rust workspace (the methods of F. Ruggiero's thesis,
"Grasp and Manipulation of Objects with a Multi-Fingered Hand in Unstructured
Environments", 2010): grasp-quality indices (Q1, Q2, Q3, force closure, GWS volume,
Mirtich–Canny), hands from URDF with their kinematics, and the visual grasp of a mesh —
views, preshaped ellipsoid, elastic reconstruction and the local planner in parallel.

Conventions: SI units (m, rad); positions and normals in the object (world) frame with
normals pointing out of the object; hand poses in the palm link's frame. Every Rust error
is raised as :class:`FloatgraspError` with the Rust message, which names the field and the
fix. Long calls release the GIL.

>>> import floatgrasp, numpy as np
>>> p = np.array([[1, 0, 0], [-0.5, 0.8660254, 0], [-0.5, -0.8660254, 0]])
>>> r = floatgrasp.quality(p, p, center=[0, 0, 0])  # normals outward
>>> r["force_closure"]
True
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from typing import Any, Dict, Iterable, Optional, Sequence, Union

import numpy as np

from . import _native
from ._native import FloatgraspError, Hand

__all__ = [
    "FloatgraspError",
    "Hand",
    "quality",
    "quality_batch",
    "plan",
    "reconstruct",
    "dataset",
    "__version__",
]

__version__: str = _native.__version__

PathLike = Union[str, "os.PathLike[str]"]

_CONTACT_MODELS = ("frictionless", "hard_finger", "soft_finger")


def _check_model(contact_model: str) -> None:
    if contact_model not in _CONTACT_MODELS:
        raise ValueError(
            f"contact_model {contact_model!r}: expected one of {', '.join(_CONTACT_MODELS)}"
        )


def _vec3(v: Any, name: str) -> list:
    a = np.asarray(v, dtype=np.float64)
    if a.shape != (3,):
        raise ValueError(f"{name}: expected 3 numbers, got shape {a.shape}")
    return a.tolist()


def _measure_list(measures: Union[str, Iterable[str]]) -> str:
    return measures if isinstance(measures, str) else ",".join(measures)


def quality(
    positions: Any,
    normals: Any,
    *,
    center: Any,
    contact_model: str = "hard_finger",
    friction: float = 0.5,
    cone_edges: int = 8,
    planar: bool = False,
    plane_normal: Optional[Any] = None,
    torsional_friction: float = 0.0,
    object_radius: Optional[float] = None,
    torque_scale: Optional[float] = None,
    linf: bool = False,
    measures: Optional[Union[str, Iterable[str]]] = None,
) -> Dict[str, Any]:
    """The quality indices of one grasp, as ``grasp quality`` computes them.

    ``positions`` and ``normals`` are ``(k, 3)`` (object frame, m; normals outward, any
    non-zero length); ``center`` is the torque reference (the centre of mass). The other
    arguments are the request fields of ``grasp quality`` (docs/conventions.md): the contact
    model, Coulomb ``friction`` μ, the edges of the linearised cones, a planar grasp in the
    plane of normal ``plane_normal``. ``measures`` picks a subset of ``q1``, ``q2``, ``q3``,
    ``q3_linf``, ``gws_volume``, ``force_closure``, ``mirtich_canny`` (default: all but
    ``q3_linf``).

    Returns a dict with the keys of ``grasp quality``'s JSON answer
    (``q1_min_singular_value``, ``q2_ellipsoid_volume``, ``q3_epsilon``, ``gws_volume``,
    ``force_closure``, and ``cei_deg``/``eegi_deg`` for three contacts).
    """
    _check_model(contact_model)
    p = np.asarray(positions, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3 or n.shape != p.shape:
        raise ValueError(
            f"positions and normals: expected two (k, 3) arrays, got {p.shape} and {n.shape}"
        )
    request: Dict[str, Any] = {
        "contacts": [
            {"position": pi.tolist(), "normal": ni.tolist()} for pi, ni in zip(p, n)
        ],
        "contact_model": contact_model,
        "friction": float(friction),
        "torsional_friction": float(torsional_friction),
        "cone_edges": int(cone_edges),
        "center": _vec3(center, "center"),
        "planar": bool(planar),
        "linf": bool(linf),
    }
    if plane_normal is not None:
        request["plane_normal"] = _vec3(plane_normal, "plane_normal")
    if object_radius is not None:
        request["object_radius"] = float(object_radius)
    if torque_scale is not None:
        request["torque_scale"] = float(torque_scale)
    listed = None if measures is None else _measure_list(measures)
    return json.loads(_native.quality_json(json.dumps(request), listed))


def quality_batch(
    positions: Any,
    normals: Any,
    *,
    center: Any,
    contact_model: str = "hard_finger",
    friction: float = 0.5,
    cone_edges: int = 8,
    planar: bool = False,
    plane_normal: Optional[Any] = None,
    torsional_friction: float = 0.0,
    measures: Union[str, Iterable[str]] = ("q1", "q2", "q3", "force_closure"),
) -> Dict[str, np.ndarray]:
    """The quality indices of ``B`` grasps of ``k`` contacts each, in parallel on every core.

    ``positions`` and ``normals`` are ``(B, k, 3)``; ``center`` is ``(3,)`` (shared) or
    ``(B, 3)``. Options as :func:`quality`, shared by every grasp. ``measures`` defaults to
    Q1–Q3 and force closure (the GWS volume builds the whole hull: ask for it only when
    needed).

    Returns a dict of numpy arrays of length ``B``: one per measured key of
    :func:`quality` (``float64``; ``bool`` for ``force_closure``), ``valid`` (``bool``) and
    ``errors`` (a list of ``B`` strings, empty where the grasp is valid; an invalid grasp
    has NaN values and ``force_closure`` False).
    """
    _check_model(contact_model)
    p = np.ascontiguousarray(positions, dtype=np.float64)
    n = np.ascontiguousarray(normals, dtype=np.float64)
    if p.ndim != 3 or p.shape[2] != 3 or n.shape != p.shape:
        raise ValueError(
            f"positions and normals: expected two (B, k, 3) arrays, got {p.shape} and {n.shape}"
        )
    c = np.asarray(center, dtype=np.float64)
    if c.shape == (3,):
        c = np.broadcast_to(c, (p.shape[0], 3))
    c = np.ascontiguousarray(c)
    if c.shape != (p.shape[0], 3):
        raise ValueError(f"center: expected (3,) or ({p.shape[0]}, 3), got {c.shape}")
    plane = [0.0, 0.0, 1.0] if plane_normal is None else _vec3(plane_normal, "plane_normal")
    return _native.quality_batch(
        p,
        n,
        c,
        contact_model=contact_model,
        friction=float(friction),
        torsional_friction=float(torsional_friction),
        cone_edges=int(cone_edges),
        planar=bool(planar),
        plane_normal=plane,
        measures=_measure_list(measures),
    )


def _finite(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise FloatgraspError(f"{name} {value}: expected a finite number")
    return v


def _with_out(out: Optional[PathLike], run):
    if out is not None:
        return run(os.fspath(out))
    with tempfile.TemporaryDirectory(prefix="floatgrasp-") as d:
        return run(d)


def plan(
    mesh_path: PathLike,
    *,
    hand: Optional[PathLike] = None,
    fingers: int = 3,
    kcm: float = 1.0,
    approach: str = "parallel",
    feed: str = "free-running",
    fit_size: Optional[float] = None,
    points: int = 1500,
    out: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """The visual grasp of a mesh, as ``grasp plan --object MESH`` plans it.

    The mesh (OBJ or STL, z up, the table at its lowest z; scaled so its largest side is
    ``fit_size`` m when given) is seen by the simulated eye-in-hand camera, reconstructed,
    and grasped by ``fingers`` fingers of ``hand`` (a URDF; default the bundled
    DEXMART-like hand); ``approach`` is ``"parallel"`` (the thesis') or ``"serial"``,
    ``feed`` ``"free-running"`` or ``"lock-step"`` (deterministic). The grasp's files
    (``grasp.json``, trajectories, ``surface.ply``, ``grasp.png``, ``scene.glb``) go to
    ``out`` (default: a temporary folder, removed).

    Returns the content of ``grasp.json``: ``status`` is ``"ok"`` or ``"failed"`` with its
    ``reasons``; a failed grasp is returned, not raised. Bad input raises
    :class:`FloatgraspError`.
    """
    for name, value, choices in (
        ("approach", approach, ("parallel", "serial")),
        ("feed", feed, ("free-running", "lock-step")),
    ):
        if value not in choices:
            raise FloatgraspError(f"{name} {value!r}: expected {' or '.join(choices)}")
    request: Dict[str, Any] = {
        "mesh": os.fspath(mesh_path),
        "fingers": int(fingers),
        "kcm": _finite("kcm", kcm),
        "approach": approach,
        "feed": feed,
        "points": int(points),
    }
    if hand is not None:
        request["hand"] = os.fspath(hand)
    if fit_size is not None:
        request["fit_size"] = _finite("fit_size", fit_size)
    text = json.dumps(request)
    return _with_out(out, lambda d: json.loads(_native.plan_json(text, d)))


def reconstruct(
    mesh_path: PathLike,
    *,
    fit_size: Optional[float] = None,
    points: int = 1500,
    view_count: int = 13,
    hull_voxel: float = 0.001,
    out: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """The elastic reconstruction of a mesh's visual hull, as ``grasp reconstruct`` does it.

    Writes ``surface.ply``, ``surface.obj``, the reticulum pictures and ``report.json`` to
    ``out`` (default: a temporary folder, removed) and returns ``report.json``'s content:
    points, iterations, convergence, timing and the area-sampled accuracy against the
    object and its visual hull (mm).
    """
    request: Dict[str, Any] = {
        "mesh": os.fspath(mesh_path),
        "points": int(points),
        "view_count": int(view_count),
        "hull_voxel": _finite("hull_voxel", hull_voxel),
    }
    if fit_size is not None:
        request["fit_size"] = _finite("fit_size", fit_size)
    text = json.dumps(request)
    return _with_out(out, lambda d: json.loads(_native.reconstruct_json(text, d)))


from . import dataset  # noqa: E402  (the dataset helpers use the names above)
