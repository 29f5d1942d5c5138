"""softgrasp: optimal grasps of compliant objects, from Python.

The documents are the command line's (``softgrasp eval|plan|sim``): a dict with the same keys
as the YAML/JSON files, or the path of such a file, read and checked by the same C++ readers.
A bad document raises :class:`InputError` (a ``ValueError``) whose ``field`` is the dotted path
of the offending field, e.g. ``"object.mass_kg"`` or ``"loads[1].family"``. The results are the
CLI's JSON documents as dicts (``softgrasp eval --json``, ``softgrasp plan --json``,
``softgrasp sim --json``, ``softgrasp sim --hold PLAN --json``).

The fast paths work on numpy arrays in-process, without the GIL: :class:`ForceSolver` (the
dedicated force-distribution solver, a batch of loads or grasps per call) and :class:`Surface`
(points, normals and curvatures of superquadric, mesh and composite objects).

Units are SI throughout and named in the keys (``_m``, ``_N``, ``_Nm``, ``_kg``, ``_per_m``).
"""

import json as _json
import os as _os
import warnings as _warnings

import numpy as _np

from . import _softgrasp
from ._softgrasp import InputError, SOLVE_STATUS

InputError.field = ""  # the dotted path of the offending field ("" for the whole document)

__all__ = ["eval", "plan", "sim", "hold", "ForceSolver", "Surface", "InputError", "ImplausibleWarning", "SOLVE_STATUS"]
__version__ = "0.1.0"


def _document(doc, base_dir):
    """(path, json_text, base_dir) for the C++ side: a path is read by the CLI's own reader."""
    if isinstance(doc, (str, _os.PathLike)):
        return _os.fspath(doc), "", ""
    if not isinstance(doc, dict):
        raise InputError("a document is a dict (the YAML/JSON file's content) or a file path, got " +
                         type(doc).__name__)
    try:
        text = _json.dumps(doc, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise InputError("the document is not JSON data: " + str(e)) from None
    return "", text, _os.fspath(base_dir) if base_dir is not None else ""


class ImplausibleWarning(UserWarning):
    """An input outside its plausible range, accepted because of ``allow_implausible=True``
    (the CLI's ``--allow-implausible``): sizes 5 mm - 1 m, moduli 1 kPa - 100 GPa, mu 0.01 - 3,
    masses against the volume, contacts on the surface, push directions inward."""


def _warn_implausible(findings):
    for f in findings:
        _warnings.warn(f, ImplausibleWarning, stacklevel=3)


def eval(doc, *, criterion=None, base_dir=None, allow_implausible=False):
    """Analyse a grasp (``softgrasp eval FILE --json``).

    doc: the eval document (object, fingertip, contacts, loads, ...) or a plan document (its
    ``input`` is the planned grasp), as a dict or a file path. criterion: ``"linf"`` or ``"l2"``
    (overrides the document's). base_dir: directory of relative file names in a dict document
    (default: the working directory). Returns the CLI's JSON document as a dict; its
    ``feasible`` says whether every load is resisted (the CLI's exit status 0 or 1).
    An input outside its plausible range (``E_Pa: 2``: did you mean 2e6?) raises
    :class:`InputError` naming the field, unless ``allow_implausible=True``, when each is an
    :class:`ImplausibleWarning` instead.
    """
    out, _, findings = _softgrasp._eval(*_document(doc, base_dir), criterion or "", bool(allow_implausible))
    _warn_implausible(findings)
    return _json.loads(out)


def plan(doc, *, method=None, starts=None, criterion=None, nodes=None, k=None, seed=None, base_dir=None,
         allow_implausible=False):
    """Plan where k contacts should touch the object (``softgrasp plan FILE --json``).

    method: ``"continuous"`` (default), ``"exhaustive"``, ``"fd"`` or ``"stochastic"``;
    starts: local optimisations (continuous, fd, stochastic); nodes: surface nodes (exhaustive);
    criterion: ``"linf"``, ``"l2"``, ``"stiffness"`` or ``"preload"``; k: number of contacts;
    seed: the stochastic method's random sequence. Each overrides the document's value, as the
    CLI's flags do. Returns the plan document (``found`` false when no grasp exists); pass it to
    :func:`eval` or :func:`hold`, or save it as JSON for ``softgrasp eval``.
    Implausible inputs: as :func:`eval` (``allow_implausible``).
    """
    out, _, findings = _softgrasp._plan(*_document(doc, base_dir), method or "", criterion or "", starts or 0,
                                        nodes or 0, k or 0, seed, bool(allow_implausible))
    _warn_implausible(findings)
    return _json.loads(out)


def sim(doc, *, duration_s=None, base_dir=None):
    """Simulate a scenario dynamically (``softgrasp sim SCENARIO --json``).

    Returns the CLI's summary document, plus ``timeseries``: a dict of numpy arrays, one per
    column of the CLI's ``timeseries.csv`` (``t_s``, ``object_x_m``, ...). duration_s overrides
    the scenario's duration.
    """
    out, columns, rows = _softgrasp._sim(*_document(doc, base_dir), duration_s or 0.0)
    summary = _json.loads(out)
    data = _np.asarray(rows, dtype=float).reshape(len(rows), len(columns))
    summary["timeseries"] = {c: data[:, i].copy() for i, c in enumerate(columns)}
    return summary


def hold(plan, *, basin=False, base_dir=None):
    """Hold-test a plan dynamically, each load in turn (``softgrasp sim --hold PLAN --json``).

    plan: a plan document (as :func:`plan` returns it) or its file. basin: also the basin of
    attraction (``--basin``). Returns the hold report; ``all_held`` and ``all_within_damage``
    give the CLI's exit status.
    """
    out, _ = _softgrasp._hold(*_document(plan, base_dir), bool(basin))
    return _json.loads(out)


class ForceSolver(_softgrasp.ForceSolver):
    """The dedicated force-distribution solver (second-order-cone interior point method).

    ``ForceSolver(criterion="linf", max_iterations=60, tol=1e-9)``; criterion ``"linf"``
    minimises the largest normal force, ``"l2"`` the sum of the contact force norms.

    ``solve(points_m, push_dirs, mu, wrenches, mu_torsion_m=0, fn_max_N=inf)`` solves one problem
    per row of the batch axis: points_m and push_dirs (the unit direction in which each finger
    pushes: the inward surface normal) are (k, 3) or (n, k, 3); mu, mu_torsion_m and fn_max_N are
    a number, (k,) or (n, k); wrenches (the external load on the object: force [N], torque [N m]
    about the object frame's origin) are (6,) or (n, 6). Inputs without a batch axis share it
    (one grasp under n loads: points (k, 3), wrenches (n, 6)). Returns a dict of arrays:
    ``forces_N`` (n, k, 3) contact forces on the object, ``fn_N`` (n, k) normal components,
    ``torsion_Nm`` (n, k), ``value`` (n,) the criterion [N], ``status`` (n,) codes into
    :data:`SOLVE_STATUS` (0 optimal, 1 infeasible: NaN forces) and ``iterations`` (n,); without
    any batch axis the leading axis is dropped. Runs without the GIL; one solver per thread.

    ``max_scale(...)`` (same arguments): the largest s with s * wrench resisted, ``scale`` (n,).
    """


class Surface:
    """An object's surface: a superquadric, a triangle mesh or a composite of superquadrics.

    Build one with :meth:`superquadric`, :meth:`mesh` or :meth:`from_object` (any ``object:``
    of a document, presets included). Queries take points as (3,) or (n, 3) arrays [m].
    """

    def __init__(self, _impl):
        self._s = _impl

    @classmethod
    def from_object(cls, obj, *, base_dir=None):
        """From an ``object:`` part of a document: ``{"preset": "apple"}``,
        ``{"superquadric": {...}}``, ``{"mesh": {"file": ..., "units": "mm"}}``,
        ``{"composite": [...]}`` (the schema of ``softgrasp eval``)."""
        if not isinstance(obj, dict):
            raise InputError("an object description is a dict, got " + type(obj).__name__)
        return cls(_softgrasp.Surface._from_object_json(
            _json.dumps(obj, allow_nan=False), _os.fspath(base_dir) if base_dir is not None else ""))

    @classmethod
    def superquadric(cls, semi_axes_m, exponents=(1.0, 1.0)):
        """A superquadric of semi-axes (a, b, c) [m] and exponents (e1, e2) in [0.1, 2]."""
        return cls.from_object({"superquadric": {"semi_axes_m": [float(x) for x in semi_axes_m],
                                                 "exponents": [float(x) for x in exponents]}})

    @classmethod
    def mesh(cls, file, units="m"):
        """A closed triangle mesh from an OBJ, STL or PLY file (units: m, mm, cm, in)."""
        return cls.from_object({"mesh": {"file": _os.path.abspath(_os.fspath(file)), "units": units}})

    kind = property(lambda self: self._s.kind, doc='"superquadric", "mesh" or "composite"')
    volume_m3 = property(lambda self: self._s.volume_m3, doc="enclosed volume [m^3]")
    extent_m = property(lambda self: self._s.extent_m, doc="largest |p| over the surface [m]")
    mass_kg = property(lambda self: self._s.mass_kg, doc="the object's mass when its description gives one")

    def inertia_kg_m2(self, mass_kg):
        """Inertia (3, 3) about the object frame's origin of a uniform solid of this mass."""
        return self._s.inertia_kg_m2(mass_kg)

    def point_at(self, points_m):
        """Differential geometry at surface points (off-surface points are projected first):
        ``points_m``, outward unit ``normals``, ``curvatures_per_m`` (kappa1 >= kappa2, > 0
        where convex) and principal ``directions`` (n, 2, 3)."""
        return self._s.point_at(points_m)

    def normals(self, points_m):
        """Outward unit normals (n, 3) at surface points."""
        return self._s.point_at(points_m)["normals"]

    def curvatures(self, points_m):
        """Principal curvatures (n, 2) [1/m] at surface points."""
        return self._s.point_at(points_m)["curvatures_per_m"]

    def closest(self, points_m):
        """Closest surface points to query points: ``points_m``, ``normals`` and
        ``signed_distance_m`` (> 0 outside)."""
        return self._s.closest(points_m)

    def candidates(self, count):
        """About `count` near-uniform points on the surface, (m, 3) [m]."""
        return self._s.candidates(count)

    def triangles(self):
        """(vertices (v, 3) [m], triangles (t, 3) indices), outward-facing."""
        return self._s.triangles()

    def schema(self):
        """The shape's fields of the object schema (a dict)."""
        return _json.loads(self._s._schema_json())

    def __repr__(self):
        return "softgrasp.Surface(%s, extent %.4g m)" % (self.kind, self.extent_m)
