"""Test layout: one folder per package of sts_pipeline (tests/<package>/test_<module>.py).

The fixture factories (``c3d_factory``, ``report_fixture``) live beside this file and are
imported by name, so this folder goes on ``sys.path`` (pytest runs in importlib mode,
which allows the same test-file name in two folders).
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
