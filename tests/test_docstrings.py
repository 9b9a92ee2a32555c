import importlib
import inspect
import pkgutil

import octospar


def public_objects():
    for info in pkgutil.walk_packages(octospar.__path__, "octospar."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
                continue
            if inspect.isfunction(obj) or inspect.isclass(obj):
                yield f"{module.__name__}.{name}", obj


def test_every_public_function_and_class_has_a_docstring():
    missing = [name for name, obj in public_objects() if not (obj.__doc__ or "").strip()]
    assert missing == []


def test_every_module_has_a_docstring():
    missing = []
    for info in pkgutil.walk_packages(octospar.__path__, "octospar."):
        if not info.name.endswith("__main__") and not (importlib.import_module(info.name).__doc__ or "").strip():
            missing.append(info.name)
    assert missing == []
