"""The type stubs (softgrasp/__init__.pyi) describe the package as it is: every public name is
in them, the functions' parameters are the implementation's (names, order, keyword-only), the
methods of ForceSolver and Surface are stubbed, and every public object has a docstring."""

import ast
import inspect
import os

import softgrasp

STUB = os.path.join(os.path.dirname(softgrasp.__file__), "__init__.pyi")


def stub_tree():
    with open(STUB) as f:
        return ast.parse(f.read(), STUB)


def stub_params(fn):
    a = fn.args
    return ([p.arg for p in a.posonlyargs + a.args], [p.arg for p in a.kwonlyargs])


def impl_params(obj):
    pos, kw = [], []
    for p in inspect.signature(obj).parameters.values():
        (kw if p.kind == p.KEYWORD_ONLY else pos).append(p.name)
    return pos, kw


def test_every_public_name_is_stubbed():
    tree = stub_tree()
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            names.add(node.target.id)
    assert set(softgrasp.__all__) - names == set()
    assert "__version__" in names


def test_function_signatures_match_the_stubs():
    funcs = {n.name: n for n in stub_tree().body if isinstance(n, ast.FunctionDef)}
    for name in ("eval", "plan", "sim", "hold"):
        assert stub_params(funcs[name]) == impl_params(getattr(softgrasp, name)), name


def test_class_methods_are_stubbed():
    classes = {n.name: n for n in stub_tree().body if isinstance(n, ast.ClassDef)}
    for cls, methods in (("ForceSolver", ("solve", "max_scale", "criterion")),
                         ("Surface", ("from_object", "superquadric", "mesh", "point_at", "normals", "curvatures",
                                      "closest", "candidates", "triangles", "inertia_kg_m2", "kind", "volume_m3",
                                      "extent_m", "mass_kg", "schema"))):
        stubbed = {n.name: n for n in classes[cls].body if isinstance(n, ast.FunctionDef)}
        for m in methods:
            assert m in stubbed, "%s.%s missing from the stubs" % (cls, m)
            assert hasattr(getattr(softgrasp, cls), m), "%s.%s stubbed but not implemented" % (cls, m)
    # Surface's Python methods: the stub's parameters are the implementation's
    stubbed = {n.name: n for n in classes["Surface"].body if isinstance(n, ast.FunctionDef)}
    for m in ("point_at", "closest", "candidates", "inertia_kg_m2", "mesh", "superquadric", "from_object"):
        pos, kw = stub_params(stubbed[m])
        ipos, ikw = impl_params(getattr(softgrasp.Surface, m))
        # a classmethod's bound signature drops cls; an unbound method keeps self
        assert (pos[1:], kw) == ((ipos[1:] if ipos and ipos[0] == "self" else ipos), ikw), m


def test_docstrings():
    assert softgrasp.__doc__ and "InputError" in softgrasp.__doc__
    for name in ("eval", "plan", "sim", "hold", "ForceSolver", "Surface"):
        assert (getattr(softgrasp, name).__doc__ or "").strip(), name
    for m in ("solve", "max_scale"):
        assert "dict" in softgrasp.ForceSolver.__dict__.get(m, getattr(softgrasp.ForceSolver, m)).__doc__
    for m in ("from_object", "superquadric", "mesh", "point_at", "normals", "curvatures", "closest", "candidates",
              "triangles", "inertia_kg_m2", "schema"):
        assert (getattr(softgrasp.Surface, m).__doc__ or "").strip(), "Surface." + m
