"""The type stubs (python/quadsmc/_core.pyi) against the compiled module they describe.

The stubs are written by hand because pybind11-stubgen cannot see the keyword constructors'
names (they are ``**kwargs`` to it); this test keeps them honest instead: every public name,
class member and constructor keyword of ``quadsmc._core`` is in the stubs, and the stubs name
nothing the module lacks."""

import ast
import inspect
from pathlib import Path

import pytest

from quadsmc import _core

STUB = Path(__file__).resolve().parents[2] / "python" / "quadsmc" / "_core.pyi"
ALIASES = {"Gain", "Vec", "PlantName", "LawName", "PresetName", "Law", "Surface", "ReachingLaw"}  # typing helpers of the stubs
PROTOCOL = {"__init__", "__call__", "__iter__", "__len__", "__getitem__"}


def stub_tree():
    out = {}
    for node in ast.parse(STUB.read_text()).body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            out[node.name] = node
        elif isinstance(node, ast.AnnAssign):
            out[node.target.id] = node
        elif isinstance(node, ast.Assign):
            out.update({t.id: node for t in node.targets})
    return out


def members(node: ast.ClassDef) -> set:
    names = set()
    for b in node.body:
        if isinstance(b, ast.FunctionDef):
            names.add(b.name)
        elif isinstance(b, ast.AnnAssign):
            names.add(b.target.id)
        elif isinstance(b, ast.Assign):
            names |= {t.id for t in b.targets}
    return names


def keywords(node: ast.ClassDef):
    init = next((b for b in node.body if isinstance(b, ast.FunctionDef) and b.name == "__init__"), None)
    return None if init is None else [a.arg for a in init.args.kwonlyargs]


STUBS = stub_tree()
CLASSES = sorted(k for k in dir(_core) if not k.startswith("_") and inspect.isclass(getattr(_core, k)))


def test_every_public_name_of_the_module_is_in_the_stubs_and_no_other():
    runtime = {k for k in dir(_core) if not k.startswith("_")} | {"__version__"}
    stubbed = {k for k in STUBS if not k.startswith("_") or k == "__version__"} - ALIASES
    assert runtime - stubbed == set(), "in quadsmc._core but not in _core.pyi"
    assert stubbed - runtime == set(), "in _core.pyi but not in quadsmc._core"


@pytest.mark.parametrize("name", CLASSES)
def test_every_member_of_a_class_is_in_its_stub(name):
    cls = getattr(_core, name)
    assert isinstance(STUBS.get(name), ast.ClassDef), f"{name} is not a class in _core.pyi"
    runtime = {k for k in dir(cls) if not k.startswith("_")}
    stubbed = members(STUBS[name])
    assert runtime - stubbed == set(), f"{name}: in the module, not in the stub"
    assert stubbed - runtime - PROTOCOL == set(), f"{name}: in the stub, not in the module"


@pytest.mark.parametrize("name", [c for c in CLASSES if hasattr(getattr(_core, c), "to_dict")])
def test_a_stubs_constructor_keywords_are_the_ones_the_class_takes(name):
    """The keyword constructors take exactly the fields ``to_dict`` gives back, and each one is
    accepted by the compiled constructor."""
    cls = getattr(_core, name)
    try:
        default = cls()
    except (TypeError, ValueError):
        pytest.skip(f"{name} has no default instance to read its fields from")
    fields = list(default.to_dict())
    kw = keywords(STUBS[name])
    assert kw is not None, f"{name}: the stub has no __init__"
    assert set(kw) == set(fields), f"{name}: stub keywords {sorted(set(kw) ^ set(fields))} differ from to_dict()"
    for key in fields:  # the compiled constructor takes each one back
        cls(**{key: default.to_dict()[key]})


@pytest.mark.parametrize("name", [c for c in CLASSES if hasattr(getattr(_core, c), "parameters")])
def test_a_laws_stub_names_every_parameter_of_its_description(name):
    described = {p["name"] for p in getattr(_core, name).parameters()}
    assert described <= set(keywords(STUBS[name]) or []), f"{name}: parameters() names not in the stub's __init__"
