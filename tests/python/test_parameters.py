"""chiaro.parameters: the library's parameter registry, and the signatures made from it."""
import inspect
import re

import pytest

import chiaro


def test_the_sections_and_their_keys_are_the_librarys():
    assert chiaro.parameters() == ("pattern", "soften", "motion", "render", "sun")
    cell = {p.name: p for p in chiaro.parameters("pattern")}["cell_size"]
    assert (cell.type, cell.default, cell.min, cell.max, cell.min_open, cell.max_open) == ("float", 1 / 64, 0, 1, True, False)
    assert (cell.range, cell.unit) == ("(0, 1]", "plane widths") and cell.doc
    create = {p.name: p for p in chiaro.parameters("pattern")}["lambda_create"]
    assert (create.min, create.max, create.min_open, create.max_open, create.range) == (0, 1, False, True, "[0, 1)")
    orient = {p.name: p for p in chiaro.parameters("pattern")}["orient"]
    assert orient.choices == ("auto", "none") and orient.default == "auto"
    with pytest.raises(chiaro.InputError, match="no section 'nope'"):
        chiaro.parameters("nope")


def test_every_declared_range_is_the_readers():
    # A value just past an end of a [pattern] range is refused with the range in the message,
    # and the default is accepted: the keyword arguments go through the same reader.
    for p in chiaro.parameters("pattern"):
        if p.type not in ("int", "float") or p.name in ("width", "height"):
            continue
        chiaro.PatternOptimizer(width=16, **{p.name: p.default})
        if p.max is not None and p.max < 1e8:
            bad = p.max if p.max_open else p.max + (1 if p.type == "int" else 1e-3 * max(1, abs(p.max)))
            bad = int(bad) if p.type == "int" else bad
            with pytest.raises(chiaro.InputError, match=re.escape("pattern.%s = " % p.name)):
                chiaro.PatternOptimizer(width=16, **{p.name: bad})


def test_signatures_list_every_key_with_its_default():
    sig = inspect.signature(chiaro.PatternOptimizer)
    keys = [p.name for p in chiaro.parameters("pattern")]
    assert list(sig.parameters)[-len(keys):] == keys
    assert sig.parameters["cell_size"].default == 1 / 64
    assert sig.parameters["cell_size"].kind is inspect.Parameter.KEYWORD_ONLY
    assert sig.parameters["guide"].default == "builtin:ellipse"
    soft = inspect.signature(chiaro.soften)
    assert soft.parameters["sun_diameter"].default == pytest.approx(0.53)
    assert soft.parameters["arrays"].kind is inspect.Parameter.VAR_KEYWORD
    breeze = inspect.signature(chiaro.Breeze)
    assert breeze.parameters["fps"].default == 30.0 and "frames" in breeze.parameters


def binding_arguments(doc):
    """The argument names of a pybind11 docstring's first signature line."""
    line = next(l for l in doc.splitlines() if "(" in l)
    inside = line[line.index("(") + 1:line.rindex(")")]
    names = []
    for part in inside.split(", "):
        name = part.split(":")[0].split("=")[0].strip().lstrip("*")
        if name and name not in ("self", "args", "kwargs") and part.strip() != "*":
            names.append(name)
    return names


@pytest.mark.parametrize("name, section", [("PatternOptimizer", "pattern"), ("soften", "soften"), ("Breeze", "motion")])
def test_the_signatures_own_arguments_are_the_bindings(name, section):
    obj = getattr(chiaro, name)
    binding = getattr(chiaro._chiaro, name)
    doc = (binding.__init__ if isinstance(binding, type) else binding).__doc__
    keys = {p.name for p in chiaro.parameters(section)}
    own = [n for n, p in inspect.signature(obj).parameters.items()
           if n not in keys and p.kind is not inspect.Parameter.VAR_KEYWORD]
    assert own == binding_arguments(doc), (own, doc.splitlines()[0])


def test_a_call_by_the_signature_works():
    opt = chiaro.PatternOptimizer(width=24, **{"cell_size": 1 / 6, "max_iterations": 2})
    opt.run()
    mask = chiaro.soften(opt.pattern(), plane_width=8.0)
    assert mask.shape == (24, 24)
