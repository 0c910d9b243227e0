"""Type stubs of ``floatgrasp._native``, the compiled module (pyo3). Use the documented
wrappers of ``floatgrasp`` and ``floatgrasp.dataset``; ``Hand`` and ``ResultLog`` are
re-exported there."""

from os import PathLike
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]

__version__: str

class FloatgraspError(Exception):
    """An error of floatgrasp: the Rust library's message, naming the field and the fix."""

def quality_json(request_json: str, measures: Optional[str] = None) -> str: ...
def quality_batch(
    positions: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    centers: npt.NDArray[np.float64],
    *,
    contact_model: str,
    friction: float,
    torsional_friction: float,
    cone_edges: int,
    planar: bool,
    plane_normal: Sequence[float],
    measures: Optional[str] = None,
) -> Dict[str, object]: ...
def plan_json(request_json: str, out: _Path) -> str: ...
def reconstruct_json(request_json: str, out: _Path) -> str: ...
def manifest_entries(path: _Path) -> List[Tuple[int, int, str, str]]: ...
def plan_manifest_line(line: str, index: int, base_dir: _Path, out: _Path) -> str: ...
def done_keys(out: _Path) -> List[str]: ...
def merge_json(out: _Path, manifest: Optional[_Path] = None) -> str: ...

class Hand:
    """A multi-fingered hand from URDF. ``q`` is the vector of the independent joints
    (``joint_names``; mimic joints follow their masters). Poses are 4×4 ``T_palm_tip`` in
    the palm link's frame (m); Jacobians are 6×len(q), rows linear then angular velocity in
    the palm frame, zero columns for joints that do not move the finger."""

    @staticmethod
    def from_urdf(
        path: _Path,
        package_dirs: Optional[Dict[str, _Path]] = None,
        palm: Optional[str] = None,
        tips: Optional[Sequence[str]] = None,
    ) -> "Hand": ...
    @staticmethod
    def dexmart_like(palm: Optional[str] = None, tips: Optional[Sequence[str]] = None) -> "Hand": ...
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def joint_limits(self) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    @property
    def palm_link(self) -> str: ...
    @property
    def fingers(self) -> List[Dict[str, object]]:
        """Dicts with ``name``, ``tip_link``, ``joints`` (chain joint names, palm to tip)
        and ``q_indices`` (the entries of ``q`` that move the finger)."""
    def mid_configuration(self) -> npt.NDArray[np.float64]: ...
    def fingertip_poses(self, q: Sequence[float]) -> List[npt.NDArray[np.float64]]: ...
    def jacobians(self, q: Sequence[float]) -> List[npt.NDArray[np.float64]]: ...
    def ik(
        self,
        finger: Union[str, int],
        target_position: Sequence[float],
        q0: Sequence[float],
        *,
        tolerance: float = 1e-7,
        max_iterations: int = 200,
    ) -> Tuple[npt.NDArray[np.float64], bool]: ...

class ResultLog:
    """One writer's result log (``out/part-WRITER.jsonl``), locked while open."""

    def __init__(self, out: _Path, writer: str) -> None: ...
    @property
    def keys(self) -> List[str]: ...
    @property
    def path(self) -> str: ...
    def append_line(self, line: str) -> None: ...
    def close(self) -> None: ...
