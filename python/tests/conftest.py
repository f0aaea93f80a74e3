# The suite runs against the package built in <build>/python (PYTHONPATH), with
# the interpreter it was built for (scripts/test.sh reads <build>/python/PYTHON).
import os
import sys

import pytest

try:
    import normpack  # noqa: F401
except ImportError as e:  # not built, or not on sys.path
    pytest.skip("normpack is not importable (%s) with %s: build it (CMake finds pybind11 and NumPy) and run "
                "with PYTHONPATH=<build>/python" % (e, sys.executable), allow_module_level=True)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(autouse=True)
def default_threads():
    import normpack
    normpack.set_batch_threads(0)
    yield
    normpack.set_batch_threads(0)
