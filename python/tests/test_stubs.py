"""The type stubs name every public function, class, method and property of the extension module, and
every public name of the package has a docstring."""

import ast
import inspect
import pathlib
import re
import types
from typing import Iterator

import pytest

import nexting
from nexting import _nexting

STUBS = pathlib.Path(__file__).resolve().parents[1] / "nexting" / "_nexting"


def stub_names(path: pathlib.Path) -> dict[str, set[str] | None]:
    tree = ast.parse(path.read_text())
    names: dict[str, set[str] | None] = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            names[node.name] = {n.name for n in node.body if isinstance(n, (ast.FunctionDef, ast.AnnAssign))
                                and not isinstance(n, ast.AnnAssign)} | {
                n.target.id for n in node.body if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)}
        elif isinstance(node, ast.FunctionDef):
            names[node.name] = None
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = None
    return names


@pytest.mark.parametrize("module, stub", [(_nexting, "__init__.pyi"), (_nexting.critterbot, "critterbot.pyi"),
                                          (_nexting.eval, "eval.pyi")])
def test_stubs_cover_the_module(module: types.ModuleType, stub: str) -> None:
    declared = stub_names(STUBS / stub)
    for name, value in vars(module).items():
        if name.startswith("__") or inspect.ismodule(value):
            continue
        assert name in declared, f"{module.__name__}.{name} is missing from {stub}: rerun scripts/python_stubs.py"
        if inspect.isclass(value):
            members = declared[name]
            assert members is not None, f"{name} is a class, declared in {stub} as no class"
            for member in vars(value):
                if member.startswith("_") and member not in ("__len__", "__eq__", "__repr__"):
                    continue
                assert member in members, f"{name}.{member} is missing from {stub}"


def public_objects() -> Iterator[tuple[str, object]]:
    for module in (nexting, nexting.critterbot, nexting.eval):
        for name in module.__all__:
            value = getattr(module, name)
            if callable(value):
                yield f"{module.__name__}.{name}", value


def described(name: str, doc: str | None) -> bool:
    """Whether doc says something beyond the signature lines pybind11 writes (`name(...) -> ...`)."""
    lines = [line for line in (doc or "").splitlines() if line.strip()]
    return any(not re.match(rf"\s*(\d+\.\s*)?{name}\(", line) for line in lines)


@pytest.mark.parametrize("name, value", list(public_objects()))
def test_every_public_callable_has_a_docstring(name: str, value: object) -> None:
    assert described(name.rsplit(".", 1)[1], inspect.getdoc(value)), f"{name} has no docstring"
    if inspect.isclass(value):
        for member, attribute in vars(value).items():
            if member.startswith("_"):
                continue
            assert described(member, getattr(attribute, "__doc__", None)), f"{name}.{member} has no docstring"


def test_reprs_are_informative() -> None:
    c = nexting.TileCoder([(0, 1)], [nexting.strip(4, 2, [0])])
    assert "dimension=8" in repr(c) or "dimension=9" in repr(c)
    assert repr(nexting.strip(4, 2, [0])) == "strip(resolution=4, tilings=2, inputs=[0])"
    assert repr(nexting.TraceGroup(0.5, 0.9)) == "TraceGroup(gamma=0.5, lambda_=0.9)"
