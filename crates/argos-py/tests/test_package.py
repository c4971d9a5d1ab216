"""The package itself: exports, version, and the type stub kept in sync with the module."""

import ast
import importlib.metadata
import inspect
from pathlib import Path

import argos
import argos._argos as native

STUB = Path(argos.__file__).with_name("_argos.pyi")


def test_version_and_exports():
    assert argos.__version__ == native.__version__ == importlib.metadata.version("argos")
    assert sorted(argos.__all__) == sorted(set(argos.__all__))
    for name in argos.__all__:
        assert getattr(argos, name) is getattr(native, name)
    public = {n for n in dir(native) if not n.startswith("_")} | {"__version__"}
    assert public == set(argos.__all__)
    assert Path(argos.__file__).with_name("py.typed").is_file()


def _is_setter(node: ast.FunctionDef) -> bool:
    """``@name.setter``: the property's docstring is on its getter."""
    return any(isinstance(d, ast.Attribute) and d.attr == "setter" for d in node.decorator_list)


def _stub_items():
    tree = ast.parse(STUB.read_text())
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            yield node.name, node, None
            if isinstance(node, ast.ClassDef):
                for sub in node.body:
                    if (
                        isinstance(sub, ast.FunctionDef)
                        and not sub.name.startswith("__")
                        and not _is_setter(sub)
                    ):
                        yield f"{node.name}.{sub.name}", sub, node.name


def test_stub_covers_the_module_and_mirrors_its_docstrings():
    seen = set()
    for qualname, node, owner in _stub_items():
        if owner is None and not hasattr(native, node.name):
            # Typing-only helpers (TypedDicts of the statics result).
            continue
        obj = getattr(native, owner) if owner else native
        obj = inspect.getattr_static(obj, node.name) if owner else getattr(obj, node.name)
        if isinstance(obj, staticmethod):
            obj = obj.__func__
        doc = ast.get_docstring(node)
        assert doc is not None, f"{qualname} has no docstring in the stub"
        assert inspect.cleandoc(obj.__doc__ or "") == doc, f"docstring of {qualname} differs"
        seen.add(qualname)
    for name in dir(native):
        obj = getattr(native, name)
        if name.startswith("_"):
            continue
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            assert name in seen, f"class {name} missing from the stub"
            for attr in vars(obj):
                if not attr.startswith("_"):
                    assert f"{name}.{attr}" in seen, f"{name}.{attr} missing from the stub"
        elif callable(obj):
            assert name in seen, f"function {name} missing from the stub"


def test_every_native_callable_has_a_docstring():
    for name in dir(native):
        obj = getattr(native, name)
        if name.startswith("_") or not callable(obj):
            continue
        assert obj.__doc__, name
        if inspect.isclass(obj):
            for attr, value in vars(obj).items():
                if not attr.startswith("_"):
                    assert getattr(value, "__doc__", None), f"{name}.{attr}"


def test_nlp_submodule_exports_and_docstrings():
    # argos.nlp is a Python module over private native functions (``_nlp_*``, in the stub).
    import argos.nlp
    from argos import nlp

    assert nlp is argos.nlp
    assert sorted(nlp.__all__) == sorted(set(nlp.__all__))
    for name in nlp.__all__:
        obj = getattr(nlp, name)
        if callable(obj):
            assert obj.__doc__, f"argos.nlp.{name} has no docstring"
    assert nlp.NlpError is argos.NlpError is native.NlpError
    for name in (
        "_nlp_solve",
        "_nlp_solve_test_problem",
        "_nlp_test_problem_names",
        "_nlp_two_link",
    ):
        assert callable(getattr(native, name)), name
    # The Python signatures of solve and two_link are the native ones.
    assert list(inspect.signature(nlp.solve).parameters) == list(
        inspect.signature(native._nlp_solve).parameters
    )
    assert list(inspect.signature(nlp.two_link).parameters) == list(
        inspect.signature(native._nlp_two_link).parameters
    )
