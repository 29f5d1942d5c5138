# Type stubs of softgrasp (python/softgrasp/__init__.py; the compiled part is _softgrasp).
import os
from typing import Any, Dict, Optional, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str
Document = Union[Dict[str, Any], str, os.PathLike]
ArrayLike = npt.ArrayLike
SOLVE_STATUS: Tuple[str, ...]

class InputError(ValueError):
    field: str

class ImplausibleWarning(UserWarning): ...

def eval(doc: Document, *, criterion: Optional[str] = ..., base_dir: Optional[Union[str, os.PathLike]] = ...,
         allow_implausible: bool = ...) -> Dict[str, Any]: ...
def plan(doc: Document, *, method: Optional[str] = ..., starts: Optional[int] = ..., criterion: Optional[str] = ...,
         nodes: Optional[int] = ..., k: Optional[int] = ..., seed: Optional[int] = ...,
         base_dir: Optional[Union[str, os.PathLike]] = ..., allow_implausible: bool = ...) -> Dict[str, Any]: ...
def sim(doc: Document, *, duration_s: Optional[float] = ..., base_dir: Optional[Union[str, os.PathLike]] = ...) -> Dict[str, Any]: ...
def hold(plan: Document, *, basin: bool = ..., base_dir: Optional[Union[str, os.PathLike]] = ...) -> Dict[str, Any]: ...

class ForceResult(TypedDict):
    forces_N: np.ndarray      # (n, k, 3) or (k, 3)
    fn_N: np.ndarray          # (n, k) or (k,)
    torsion_Nm: np.ndarray    # (n, k) or (k,)
    value: Union[np.ndarray, float]
    status: Union[np.ndarray, int]
    iterations: Union[np.ndarray, int]

class ScaleResult(TypedDict):
    scale: Union[np.ndarray, float]
    status: Union[np.ndarray, int]
    iterations: Union[np.ndarray, int]

class ForceSolver:
    def __init__(self, criterion: str = ..., max_iterations: int = ..., tol: float = ...) -> None: ...
    @property
    def criterion(self) -> str: ...
    def solve(self, points_m: ArrayLike, push_dirs: ArrayLike, mu: ArrayLike, wrenches: ArrayLike,
              mu_torsion_m: ArrayLike = ..., fn_max_N: ArrayLike = ...) -> ForceResult: ...
    def max_scale(self, points_m: ArrayLike, push_dirs: ArrayLike, mu: ArrayLike, wrenches: ArrayLike,
                  mu_torsion_m: ArrayLike = ..., fn_max_N: ArrayLike = ...) -> ScaleResult: ...

class SurfaceGeometry(TypedDict):
    points_m: np.ndarray
    normals: np.ndarray
    curvatures_per_m: np.ndarray
    directions: np.ndarray

class ClosestPoints(TypedDict):
    points_m: np.ndarray
    normals: np.ndarray
    signed_distance_m: Union[np.ndarray, float]

class Surface:
    @classmethod
    def from_object(cls, obj: Dict[str, Any], *, base_dir: Optional[Union[str, os.PathLike]] = ...) -> "Surface": ...
    @classmethod
    def superquadric(cls, semi_axes_m: ArrayLike, exponents: ArrayLike = ...) -> "Surface": ...
    @classmethod
    def mesh(cls, file: Union[str, os.PathLike], units: str = ...) -> "Surface": ...
    @property
    def kind(self) -> str: ...
    @property
    def volume_m3(self) -> float: ...
    @property
    def extent_m(self) -> float: ...
    @property
    def mass_kg(self) -> Optional[float]: ...
    def inertia_kg_m2(self, mass_kg: float) -> np.ndarray: ...
    def point_at(self, points_m: ArrayLike) -> SurfaceGeometry: ...
    def normals(self, points_m: ArrayLike) -> np.ndarray: ...
    def curvatures(self, points_m: ArrayLike) -> np.ndarray: ...
    def closest(self, points_m: ArrayLike) -> ClosestPoints: ...
    def candidates(self, count: int) -> np.ndarray: ...
    def triangles(self) -> Tuple[np.ndarray, np.ndarray]: ...
    def schema(self) -> Dict[str, Any]: ...
