"""``python -m gravalign`` -- see :mod:`gravalign.cli`."""
import sys

from .cli import main

sys.exit(main())
