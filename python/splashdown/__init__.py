"""splashdown: SPH fluids with volume-corrected single-layer boundary particles.

Build a :class:`Scene` (from a scene file, a dict with the scene file's keys, or the builder
methods), make a :class:`Simulation` of it, step it, and read its particle fields as numpy
arrays. Runs can be recorded to MCAP logs, read back with :func:`read_log` and continued
with :meth:`Simulation.resume`. Scene keys are documented in ``scenes/README.md``.

>>> import splashdown as sd
>>> scene = (sd.Scene(dimension=2, spacing=0.02, solver="pcisph")
...          .add_fluid([0.0, 0.0], [0.2, 0.4])
...          .add_container([0.0, 0.0], [0.6, 0.6]))
>>> sim = sd.Simulation(scene)
>>> stats = sim.step(10)
>>> sim.positions.shape
(200, 2)
"""

from __future__ import annotations

import copy
import json
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import Simulation

__all__ = ["Scene", "Simulation", "Frame", "Log", "read_log", "export_vtk", "reconstruct_surface", "sweep", "study", "__version__"]
__version__: str = _native.version()

PathLike = Union[str, "os.PathLike[str]"]


def _plain(value: Any) -> Any:
    """numpy arrays and scalars as lists and numbers, for JSON."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not a scene value (numbers, strings, lists and dicts are)")


def _to_json(keys: Dict[str, Any], origin: str) -> str:
    """Scene keys as JSON text; JSON has no NaN or infinity, so those are refused here,
    naming the key."""

    def finite(value: Any, key: str) -> None:
        if isinstance(value, dict):
            for k, v in value.items():
                finite(v, f"{key}.{k}" if key else str(k))
        elif isinstance(value, (list, tuple, np.ndarray)):
            for i, v in enumerate(value):
                finite(v, f"{key}[{i}]")
        elif isinstance(value, (float, np.floating)) and not np.isfinite(value):
            raise ValueError(f"{origin}: key `{key}`: {value} is not finite")

    finite(keys, "")
    return json.dumps(keys, default=_plain)


class Scene:
    """A scene: the keys of a scene file (see ``scenes/README.md``), held as a dict.

    ``Scene(dimension=2, spacing=0.02, **keys)`` starts one with any top-level keys;
    :meth:`add_fluid`, :meth:`add_container` and :meth:`add_body` append the tables of
    ``[[fluid]]``, ``[[container]]`` and ``[[body]]``. :meth:`load`, :meth:`from_dict` and
    :meth:`check` check every key and fill in the defaults; errors are ``ValueError`` (or
    ``OSError`` for a file that cannot be read) naming the key and the value.
    """

    def __init__(self, dimension: int = 2, spacing: float = 0.02, **keys: Any) -> None:
        self._keys: Dict[str, Any] = {"dimension": dimension, "spacing": spacing}
        self._keys.update(copy.deepcopy(keys))

    @classmethod
    def load(cls, path: PathLike) -> "Scene":
        """Reads and checks a scene file (``.toml``, or ``.json``)."""
        return cls.from_json(_native.load_scene(os.fspath(path)))

    @classmethod
    def from_dict(cls, keys: Dict[str, Any]) -> "Scene":
        """Checks a dict with the keys of a scene file."""
        if not isinstance(keys, dict):
            raise TypeError(f"a scene is a dict of scene keys, got {type(keys).__name__}")
        return cls._checked(_to_json(keys, "<scene dict>"), "<scene dict>")

    @classmethod
    def from_json(cls, text: str) -> "Scene":
        """Checks a scene given as JSON text."""
        return cls._checked(text, "<scene json>")

    @classmethod
    def _checked(cls, text: str, origin: str) -> "Scene":
        scene = cls.__new__(cls)
        scene._keys = json.loads(_native.check_scene(text, origin))
        return scene

    def check(self) -> "Scene":
        """This scene checked, with every default filled in (raises on a bad key)."""
        return Scene.from_dict(self._keys)

    def to_dict(self) -> Dict[str, Any]:
        """A copy of the keys."""
        return copy.deepcopy(self._keys)

    def to_json(self) -> str:
        """The keys as JSON text (what :class:`Simulation` reads)."""
        return _to_json(self._keys, "<scene>")

    def set(self, **keys: Any) -> "Scene":
        """Sets top-level keys (``solver="pcisph"``, ``pcisph={"eta": 0.001}``, ...)."""
        self._keys.update(copy.deepcopy(keys))
        return self

    def add_fluid(self, min: Sequence[float], max: Sequence[float], velocity: Optional[Sequence[float]] = None) -> "Scene":
        """Adds a fluid block filling ``[min, max]`` on the lattice of spacing ``spacing``."""
        block: Dict[str, Any] = {"min": list(min), "max": list(max)}
        if velocity is not None:
            block["velocity"] = list(velocity)
        self._keys.setdefault("fluid", []).append(block)
        return self

    def add_container(self, min: Sequence[float], max: Sequence[float], open_top: bool = False) -> "Scene":
        """Adds a static box whose inside ``[min, max]`` the fluid may fill."""
        self._keys.setdefault("container", []).append({"min": list(min), "max": list(max), "open_top": open_top})
        return self

    def add_body(self, shape: str, position: Sequence[float], **keys: Any) -> "Scene":
        """Adds a rigid body: ``shape`` and ``position`` plus any ``[[body]]`` keys
        (``radius``, ``half_extents``, ``density``, ``kind``, ``carve``, ...)."""
        body: Dict[str, Any] = {"shape": shape, "position": list(position)}
        body.update(copy.deepcopy(keys))
        self._keys.setdefault("body", []).append(body)
        return self

    def __getitem__(self, key: str) -> Any:
        return self._keys[key]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scene):
            return NotImplemented
        try:
            return self.check()._keys == other.check()._keys
        except ValueError:
            return self._keys == other._keys

    def __repr__(self) -> str:
        return f"Scene({self._keys!r})"


@dataclass
class Frame:
    """One logged frame of the fluid, rows in particle-id order (as the live arrays)."""

    time: float
    ids: np.ndarray
    positions: np.ndarray
    velocities: Optional[np.ndarray] = None
    densities: Optional[np.ndarray] = None
    pressures: Optional[np.ndarray] = None


@dataclass
class Log:
    """A recorded run: its scene, the program version that wrote it, frames and per-step statistics."""

    path: str
    scene: Scene
    version: str
    frames: List[Frame] = field(default_factory=list)
    stats: List[Dict[str, Any]] = field(default_factory=list)


def read_log(path: PathLike) -> Log:
    """Reads an MCAP log written by splashdown (a truncated log is read up to its last full chunk)."""
    path = os.fspath(path)
    scene_json, version, raw_frames, stats = _native.read_log_raw(path)
    scene = Scene.from_json(scene_json)
    axes = ["x", "y", "z"][: scene["dimension"]]
    frames = []
    for time, f in raw_frames:
        order = np.argsort(f["id"], kind="stable") if "id" in f else slice(None)
        columns = {name: values[order] for name, values in f.items()}

        def stack(names: List[str]) -> Optional[np.ndarray]:
            return np.column_stack([columns[n] for n in names]) if all(n in columns for n in names) else None

        positions = stack(axes)
        ids = columns["id"].astype(np.uint32) if "id" in columns else np.arange(len(positions) if positions is not None else 0, dtype=np.uint32)
        frames.append(
            Frame(
                time=time,
                ids=ids,
                positions=positions if positions is not None else np.empty((0, len(axes))),
                velocities=stack(["v" + a for a in axes]),
                densities=columns.get("density"),
                pressures=columns.get("pressure"),
            )
        )
    return Log(path=path, scene=scene, version=version, frames=frames, stats=stats)


def export_vtk(log: PathLike, directory: PathLike) -> Dict[str, Any]:
    """Writes a log's frames into `directory` as VTK series for ParaView (or ``meshio``,
    pyvista): ``fluid_*.vtu`` (one vertex cell per particle, every logged field as point
    data) and ``bodies_*.vtu`` per frame, the time series ``fluid.pvd`` and ``bodies.pvd``,
    and ``walls.vtu``, as ``splashdown export LOG --vtk DIR`` does. Returns ``{"fluid":
    path of fluid.pvd, "bodies": path or None, "walls": path or None, "frames": count}``."""
    fluid, bodies, walls, frames = _native.export_vtk_raw(os.fspath(log), os.fspath(directory))
    return {"fluid": fluid, "bodies": bodies, "walls": walls, "frames": frames}


def reconstruct_surface(
    positions: Any,
    spacing: float,
    smoothing_length: float = 1.0,
    cube_size: float = 0.25,
    iso_level: float = 0.6,
    path: Optional[PathLike] = None,
    format: str = "ply",
) -> Tuple[np.ndarray, np.ndarray]:
    """The free surface of the 3D particles at ``positions`` (``(N, 3)``, spacing
    ``spacing``) as a closed triangle mesh: ``(vertices (V, 3) float64, triangles (T, 3)
    int64)``, counter-clockwise seen from outside. Reconstructed with ``splashsurf_lib``
    (the level set ``iso_level * rho0`` of an SPH density with smoothing length
    ``smoothing_length`` spacings, marching cubes of ``cube_size`` spacings), as
    ``splashdown export LOG --surface DIR`` does per frame. With ``path`` the mesh is also
    written there as ``format`` (``"ply"``, ``"obj"`` or ``"vtk"``). Runs without the GIL.
    Works on a live simulation: ``reconstruct_surface(sim.positions, d)``."""
    array = np.ascontiguousarray(positions, dtype=np.float64)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"positions: expected an (N, 3) array of 3D positions, got shape {array.shape}")
    return _native.reconstruct_surface_raw(
        array,
        float(spacing),
        float(smoothing_length),
        float(cube_size),
        float(iso_level),
        None if path is None else os.fspath(path),
        format,
    )


from .sweep import sweep  # noqa: E402 - needs Scene and Simulation above
from . import study  # noqa: E402
