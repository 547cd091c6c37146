"""The compiled part of splashdown (pyo3). Use it through ``import splashdown``."""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]
_ArrayLike = Union[npt.ArrayLike, Sequence[float]]

def version() -> str: ...
def load_scene(path: _Path) -> str:
    """Reads and checks a scene file; the scene as JSON with every default filled in."""

def check_scene(text: str, origin: str) -> str:
    """Checks a scene given as JSON; the scene as JSON with every default filled in."""

def read_log_raw(path: _Path) -> Tuple[str, str, List[Tuple[float, Dict[str, np.ndarray]]], List[Dict[str, Any]]]:
    """``(scene_json, version, [(time, {field: values})], [stats])`` of an MCAP log; fields x, y, (z), vx, ..., density, pressure, id, in storage order."""

class Simulation:
    """A scene's simulation, in the scene's dimension, precision, solver and boundary
    model, two-way coupled with the scene's rigid bodies.

    ``Simulation(scene)`` takes a :class:`splashdown.Scene`, a dict of scene keys or the
    path of a scene file. Errors: ``ValueError`` for a bad scene or value (naming the key),
    ``OSError`` for files, ``RuntimeError`` when a step blows up (non-finite state; the
    message names the step, the particle and the quantity; a log being recorded is closed
    as a valid file holding every frame before it).

    Arrays: every field is returned as a new float64 array (a copy, never a view: it stays
    valid and unchanged whatever the simulation does next), rows in particle-id order
    (``ids``), which is stable while the solver reorders its storage internally. Vectors
    have shape ``(N, dimension)``, scalars ``(N,)``. The setters copy in and refuse
    non-finite values and wrong shapes with ``ValueError``.
    """

    def __init__(self, scene: Union["splashdown.Scene", Dict[str, Any], _Path]) -> None: ...
    @staticmethod
    def resume(log: _Path) -> "Simulation":
        """The scene of an MCAP log, restored to the log's last checkpoint: stepping it
        continues the logged run bit for bit."""

    def step(self, n: int = 1) -> Dict[str, Any]:
        """Takes ``n`` steps with the GIL released (Ctrl-C is honoured within 50 ms, or one step if longer);
        returns the last step's statistics (``stats``)."""

    def run(self, time: Optional[float] = None, steps: Optional[int] = None) -> Dict[str, Any]:
        """Steps for ``time`` simulated seconds or ``steps`` steps (default: the scene's
        ``run`` table); returns :meth:`summary`."""

    def record(
        self,
        path: _Path,
        every: Optional[float] = None,
        checkpoint_every: Optional[float] = None,
        compression: Optional[str] = None,
        fields: Optional[List[str]] = None,
    ) -> None:
        """Starts an MCAP log: a frame every ``every`` simulated seconds (default: the
        scene's ``output.frame_interval``), a checkpoint every ``checkpoint_every``
        (``output.checkpoint_interval``), ``compression`` "lz4" | "zstd" | "none", point
        cloud ``fields`` from ["velocity", "density"]. Frames are written as the
        simulation steps; :meth:`stop_recording` (or dropping the simulation) closes it."""

    def stop_recording(self) -> None:
        """Writes a last frame and checkpoint and closes the log (no-op if none is open)."""

    @property
    def recording(self) -> bool: ...
    @property
    def dimension(self) -> int: ...
    @property
    def time(self) -> float:
        """Simulated time (s)."""

    @property
    def steps(self) -> int:
        """Steps taken (including those before a resumed checkpoint)."""

    @property
    def fluid_count(self) -> int: ...
    @property
    def boundary_count(self) -> int: ...
    @property
    def scene(self) -> "splashdown.Scene":
        """The scene, every default filled in."""

    @property
    def stats(self) -> Dict[str, Any]:
        """Statistics of the last step: step, time, dt, iterations, solver_density_error,
        capped (a pressure solve stopped at its cap with its stop test unmet),
        divergence_iterations, divergence_error, fluid_fluid_pairs, fluid_boundary_pairs, active_boundary, body_pair_evaluations,
        max_density_error,
        mean_density_error, near_wall_particles, near_wall_density_error, kinetic_energy,
        linear_momentum, angular_momentum, escaped_particles, penetrating_particles."""

    def summary(self) -> Dict[str, Any]:
        """The command line's ``--json`` summary of the steps since the build or resume."""

    @property
    def ids(self) -> npt.NDArray[np.uint32]:
        """Particle ids, ascending: the row order of every field."""

    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """(N, dimension) positions (m); settable (densities are re-evaluated at once)."""

    @positions.setter
    def positions(self, value: _ArrayLike) -> None: ...
    @property
    def velocities(self) -> npt.NDArray[np.float64]:
        """(N, dimension) velocities (m/s); settable."""

    @velocities.setter
    def velocities(self, value: _ArrayLike) -> None: ...
    @property
    def densities(self) -> npt.NDArray[np.float64]:
        """(N,) densities (kg/m^dimension), eq. (15)."""

    @property
    def pressures(self) -> npt.NDArray[np.float64]:
        """(N,) pressures (Pa)."""

    @property
    def bodies(self) -> List[Dict[str, Any]]:
        """Every body, in scene order: see :meth:`body`."""

    def body(self, name: str) -> Dict[str, Any]:
        """A body's state: name, kind, position, rotation (2D: [angle]; 3D: scaled rotation
        axis), linear_velocity, angular_velocity (one value in 2D), and the fluid's force
        and torque (about the centre of mass) of the last step, as float64 arrays;
        penetrating (fluid particles inside it). ``KeyError`` for an unknown name."""

    def set_body_motion(self, name: str, linear_velocity: _ArrayLike, angular_velocity: Optional[_ArrayLike] = None) -> None:
        """Prescribes the velocities of a kinematic body from the next step on (replacing
        any path). ``ValueError`` for other kinds, wrong lengths or non-finite values."""

import splashdown
def study_tasks(mode: str, scenes_dir: _Path) -> List[str]:
    """The runtime-vs-error study's runs in `mode` ("quick" or "full") from the scenes in
    `scenes_dir`, in the order of the study's CSV, each a task as JSON text."""
def study_run(task: str) -> str:
    """Runs one task (JSON text from `study_tasks`) and returns its scored row as JSON text."""
def study_finish(rows: List[str], path: Optional[_Path] = None) -> List[str]:
    """Marks the Pareto fronts of `rows`, writes the study's CSV to `path` if given, and
    returns the rows (JSON texts) with their marks."""
def study_failed(task: str, failure: str) -> str:
    """The row (JSON text) of a task whose run never came back, with its `failure`."""
def reconstruct_surface_raw(
    positions: np.ndarray,
    spacing: float,
    smoothing_length: float,
    cube_size: float,
    iso_level: float,
    path: Optional[str] = None,
    format: Optional[str] = None,
) -> Tuple[np.ndarray, np.ndarray]:
    """The free surface of `positions` ((N, 3) float64) as (vertices (V, 3), triangles (T, 3))."""

def export_vtk_raw(path: _Path, dir: _Path) -> Tuple[str, Optional[str], Optional[str], int]:
    """Writes the log's frames into `dir` as VTK series; returns (fluid.pvd, bodies.pvd or
    None, walls.vtu or None, frames)."""
