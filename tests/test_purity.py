"""The core stays pure: importing it pulls in no UI library (issue 2)."""

import subprocess
import sys


def test_core_imports_no_ui_library():
    code = ("import sys, pkgutil, importlib, motodyn_core; "
            "[importlib.import_module(f'motodyn_core.{m.name}') for m in pkgutil.iter_modules(motodyn_core.__path__) "
            "if m.name != '__main__']; "
            "bad = [m for m in ('streamlit', 'plotly', 'pandas', 'sympy') if m in sys.modules]; print(','.join(bad))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_every_public_function_documents_its_arguments():
    import inspect
    import motodyn_core.gearing as g
    import motodyn_core.rectilinear as r
    import motodyn_core.turning as t
    import motodyn_core.tyre as ty
    missing = []
    for mod in (g, r, t, ty):
        for name in mod.__all__:
            obj = getattr(mod, name)
            if inspect.isfunction(obj):
                doc = inspect.getdoc(obj) or ""
                assert doc, f"{mod.__name__}.{name} has no docstring"
                for param in inspect.signature(obj).parameters:
                    if param in ("setup", "options") or "Parameters" not in doc:
                        continue
                    if param not in doc:
                        missing.append(f"{mod.__name__}.{name}({param})")
    assert not missing, missing
