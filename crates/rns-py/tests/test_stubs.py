"""The type stubs (rns_control.pyi) describe the runtime module, and everything has a docstring."""

import ast
import inspect
import pathlib

import rns_control as rc

STUBS = pathlib.Path(__file__).resolve().parents[1] / "rns_control.pyi"


def stub_names():
    tree = ast.parse(STUBS.read_text())
    functions, classes = {}, {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            functions[node.name] = [a.arg for a in node.args.args]
        elif isinstance(node, ast.ClassDef):
            members = {}
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    kind = "property" if any(getattr(d, "id", None) == "property" for d in item.decorator_list) else "method"
                    members[item.name] = (kind, [a.arg for a in item.args.args])
            classes[node.name] = members
    return functions, classes


def public(obj):
    return {n for n in dir(obj) if not n.startswith("_")}


def test_the_stubs_name_exactly_the_runtime_api():
    functions, classes = stub_names()
    runtime_functions = {n for n in public(rc) if inspect.isbuiltin(getattr(rc, n))}
    runtime_classes = {n for n in public(rc) if inspect.isclass(getattr(rc, n))}
    assert set(functions) == runtime_functions
    assert set(classes) == runtime_classes
    for name, params in functions.items():
        sig = inspect.signature(getattr(rc, name))
        assert list(sig.parameters) == params, name
    for cls, members in classes.items():
        runtime = getattr(rc, cls)
        stubbed = {m for m in members if m != "__init__"}
        assert stubbed == public(runtime), cls
        for m, (kind, params) in members.items():
            if m == "__init__":
                sig = inspect.signature(runtime)
                assert ["self"] + list(sig.parameters) == params, cls
                continue
            attr = inspect.getattr_static(runtime, m)
            is_property = type(attr).__name__ == "getset_descriptor"
            assert is_property == (kind == "property"), f"{cls}.{m}"
            if kind == "method":
                sig = inspect.signature(getattr(runtime, m))
                assert list(sig.parameters) == params, f"{cls}.{m}"


def test_every_function_class_and_member_has_a_docstring():
    assert rc.__doc__
    for name in public(rc):
        obj = getattr(rc, name)
        if name == "__version__" or isinstance(obj, str):
            continue
        assert obj.__doc__ and obj.__doc__.strip(), name
        if inspect.isclass(obj):
            for m in public(obj):
                assert inspect.getattr_static(obj, m).__doc__, f"{name}.{m}"
