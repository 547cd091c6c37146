"""The public Python API documents itself: a docstring on every public class, function,
method and property (what `help()` shows), and the type stub `_native.pyi` declares what
the native module has, no more and no less."""

import ast
import inspect
import pathlib

import splashdown
from splashdown import _native

STUB = pathlib.Path(splashdown.__file__).with_name("_native.pyi")


def _public(obj):
    return [n for n in dir(obj) if not n.startswith("_")]


def test_every_public_name_has_a_docstring():
    missing = []
    for name in splashdown.__all__:
        obj = getattr(splashdown, name)
        if isinstance(obj, str):  # __version__
            continue
        if not inspect.getdoc(obj):
            missing.append(name)
        if inspect.isclass(obj):
            for attr in _public(obj):
                member = inspect.getattr_static(obj, attr)
                if callable(member) or isinstance(member, (property, staticmethod, classmethod)) or type(member).__name__ == "getset_descriptor":
                    if not inspect.getdoc(getattr(obj, attr)):
                        missing.append(f"{name}.{attr}")
    assert not missing, f"no docstring: {missing}"


def _stub_names():
    tree = ast.parse(STUB.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            top.add(node.name)
        elif isinstance(node, ast.ClassDef):
            top.add(node.name)
            members[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")
            }
    return top, members


def test_the_stub_matches_the_native_module():
    top, members = _stub_names()
    native = {n for n in _public(_native) if n not in ("splashdown",)}
    assert top == native, f"stub only: {top - native}, module only: {native - top}"
    for cls, names in members.items():
        have = set(_public(getattr(_native, cls)))
        assert names == have, f"{cls}: stub only {names - have}, module only {have - names}"
