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


def _stub_signature(fn):
    """(name, kind, default) of a stub function's parameters; default None when the stub says `...`."""
    a = fn.args
    out = []
    positional = a.posonlyargs + a.args
    defaults = [None] * (len(positional) - len(a.defaults)) + list(a.defaults)
    for arg, d in zip(positional, defaults):
        out.append((arg.arg, "positional", d))
    if a.vararg:
        out.append((a.vararg.arg, "var_positional", None))
    for arg, d in zip(a.kwonlyargs, a.kw_defaults):
        out.append((arg.arg, "keyword", d))
    if a.kwarg:
        out.append((a.kwarg.arg, "var_keyword", None))
    return out


def _kind(p):
    import inspect
    return {inspect.Parameter.POSITIONAL_OR_KEYWORD: "positional", inspect.Parameter.POSITIONAL_ONLY: "positional",
            inspect.Parameter.KEYWORD_ONLY: "keyword", inspect.Parameter.VAR_POSITIONAL: "var_positional",
            inspect.Parameter.VAR_KEYWORD: "var_keyword"}[p.kind]


def _compare(where, stub_fn, runtime, errors):
    import inspect
    try:
        sig = inspect.signature(runtime)
    except (TypeError, ValueError) as e:
        errors.append(f"{where}: inspect.signature fails: {e}")
        return
    stub = _stub_signature(stub_fn)
    run = [(n, _kind(p), p.default) for n, p in sig.parameters.items()]
    # The registry's keys are the runtime's keyword-only parameters that the stub folds into **params.
    stub_names = [n for n, k, _ in stub if k != "var_keyword"]
    run_names = [n for n, k, _ in run if k != "var_keyword"]
    if any(k == "var_keyword" for _, k, _ in stub):
        run_names = [n for n in run_names if n in stub_names]
    if stub_names != run_names:
        errors.append(f"{where}: stub {stub_names} != runtime {run_names}")
        return
    kinds = {n: k for n, k, _ in run}
    defaults = {n: d for n, _, d in run}
    for n, k, d in stub:
        if k == "var_keyword":
            continue
        if kinds[n] != k:
            errors.append(f"{where}: {n} is {k} in the stub, {kinds[n]} at run time")
        if d is not None and not (isinstance(d, ast.Constant) and d.value is Ellipsis):
            try:
                value = ast.literal_eval(d)
            except ValueError:
                continue
            got = defaults[n]
            if isinstance(value, float) and isinstance(got, float) and abs(value - got) <= 1e-7 * max(1.0, abs(value)):
                continue  # a float32 default (0.1f) as a double
            if got is not inspect.Parameter.empty and got != value:
                errors.append(f"{where}: {n} defaults to {value!r} in the stub, {defaults[n]!r} at run time")


def test_the_stub_matches_the_runtime_signatures():
    """inspect.signature works on every public callable and names what the stub names."""
    tree = stub_tree()
    errors = []
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name in chiaro.__all__ and node.name != "parameters":
            _compare(node.name, node, getattr(chiaro, node.name), errors)
        elif isinstance(node, ast.ClassDef) and node.name in chiaro.__all__:
            cls = getattr(chiaro, node.name)
            if issubclass(cls, BaseException) or node.name == "Parameter":
                continue
            for m in node.body:
                if not isinstance(m, ast.FunctionDef) or any(
                        isinstance(d, ast.Name) and d.id == "property" for d in m.decorator_list):
                    continue
                if m.name == "__init__":
                    m2 = ast.FunctionDef(name=m.name, args=ast.arguments(
                        posonlyargs=[], args=m.args.args[1:], vararg=m.args.vararg, kwonlyargs=m.args.kwonlyargs,
                        kw_defaults=m.args.kw_defaults, kwarg=m.args.kwarg,
                        defaults=m.args.defaults[-len(m.args.args[1:]):] if m.args.args[1:] and m.args.defaults else []),
                        body=m.body, decorator_list=[])
                    _compare(node.name, m2, cls, errors)
                elif m.name.startswith("__"):
                    continue
                else:
                    _compare(f"{node.name}.{m.name}", m, getattr(cls, m.name), errors)
    assert not errors, "\n".join(errors)
