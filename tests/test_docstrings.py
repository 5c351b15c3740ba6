"""Every public function of the core documents every parameter, and every number its unit (STYLE.md)."""

import importlib
import inspect
import pkgutil
import re

import pytest

import motodyn_core

MODULES = sorted(m.name for m in pkgutil.iter_modules(motodyn_core.__path__)
                 if not m.name.startswith("_") and m.name != "cli")
NUMERIC = re.compile(r"\b(float|int|array_like|ndarray)\b")


def public_callables():
    for name in MODULES:
        mod = importlib.import_module(f"motodyn_core.{name}")
        for attr in getattr(mod, "__all__", []):
            obj = getattr(mod, attr)
            if inspect.isfunction(obj) and obj.__module__ == mod.__name__:
                yield f"{name}.{attr}", obj
            elif inspect.isclass(obj) and obj.__module__ == mod.__name__:
                for meth, fn in vars(obj).items():
                    if inspect.isfunction(fn) and not meth.startswith("_"):
                        yield f"{name}.{attr}.{meth}", fn


def parameters_section(doc: str) -> dict:
    """{name: (type text, description)} of a numpydoc Parameters section."""
    m = re.search(r"^Parameters\n-+\n(.*?)(?:\n\n(?=[A-Z][a-z]+\n-+)|\Z)", doc, re.S | re.M)
    out = {}
    if not m:
        return out
    current = None
    for line in m.group(1).splitlines():
        head = re.match(r"^(\w[\w, ]*?)\s*(?::\s*(.*))?$", line)
        if head and not line.startswith(" "):
            names = [n.strip() for n in head.group(1).split(",")]
            for n in names:
                out[n] = [head.group(2) or "", ""]
            current = names
        elif current:
            for n in current:
                out[n][1] += line.strip() + " "
    return out


CASES = list(public_callables())


@pytest.mark.parametrize("name, fn", CASES, ids=[c[0] for c in CASES])
def test_documents_every_parameter_and_its_unit(name, fn):
    doc = inspect.getdoc(fn) or ""
    assert doc, f"{name} has no docstring"
    params = [p for p in inspect.signature(fn).parameters.values()
              if p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    if not params:
        return
    documented = parameters_section(doc)
    missing = [p.name for p in params if p.name not in documented]
    assert not missing, f"{name}: parameters not documented: {missing}"
    for p in params:
        kind, text = documented[p.name]
        if NUMERIC.search(kind) and "bool" not in kind:
            assert re.search(r"\[[^\]]*\]", text + kind), f"{name}({p.name}): a number without a [unit]"


def test_the_check_sees_every_core_module():
    assert {"machine", "setup", "rectilinear", "turning", "sharp", "whipple", "stability", "tracks",
            "braking", "envelope", "laptime", "driveline"} <= set(MODULES)
    assert len(CASES) > 60
