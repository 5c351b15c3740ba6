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
