"""The type stubs (__init__.pyi) name everything the module exports, and everything has a docstring."""
import ast
import os

import chiaro


def stub_tree():
    path = os.path.join(os.path.dirname(chiaro.__file__), "__init__.pyi")
    with open(path) as f:
        return ast.parse(f.read())


def test_every_export_is_in_the_stubs_with_its_members():
    tree = stub_tree()
    top = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    top |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target]}
    classes = {n.name: {m.name for m in n.body if isinstance(m, ast.FunctionDef)} |
               {m.target.id for m in n.body if isinstance(m, ast.AnnAssign)}
               for n in tree.body if isinstance(n, ast.ClassDef)}
    missing = [name for name in chiaro.__all__ if name not in top]
    assert not missing, missing
    for cls in ("PatternOptimizer", "Scene", "Renderer", "LightMask"):
        members = {m for m in dir(getattr(chiaro, cls)) if not m.startswith("_")}
        absent = sorted(members - classes[cls])
        assert not absent, (cls, absent)


def test_every_public_callable_has_a_docstring():
    undocumented = []
    for name in chiaro.__all__:
        obj = getattr(chiaro, name)
        if callable(obj) and not (obj.__doc__ or "").strip():
            undocumented.append(name)
        if isinstance(obj, type) and name in ("PatternOptimizer", "Scene", "Renderer", "LightMask"):
            for m in dir(obj):
                if not m.startswith("_") and not (getattr(obj, m).__doc__ or "").strip():
                    undocumented.append(f"{name}.{m}")
    assert not undocumented, undocumented
