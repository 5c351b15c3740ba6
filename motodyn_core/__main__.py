"""Entry point of ``python -m motodyn_core``."""

import sys

from .cli import main

sys.exit(main())
