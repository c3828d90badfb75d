"""ctest's entry point for one pytest file: skips (exit 77, ctest's SKIP_RETURN_CODE) with the
reason when NumPy or pytest is missing, instead of failing."""

import sys

for module, package in (("numpy", "python3-numpy"), ("pytest", "python3-pytest")):
    try:
        __import__(module)
    except ImportError:
        print(f"skipped: {module} is not importable by {sys.executable} (Debian: apt-get install {package})")
        sys.exit(77)

import pytest  # noqa: E402

sys.exit(pytest.main(["-q", "-rs", "-p", "no:cacheprovider", *sys.argv[1:]]))
