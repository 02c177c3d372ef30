"""What the Python tests of scripts/ share: the repository root, scripts/ on the import path,
and a list of failed checks that ends the test with a non-zero exit."""

import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)


def finish(name):
    """Prints each failure and the count, and exits non-zero when there was one."""
    for f in failures:
        print("FAIL:", f, file=sys.stderr)
    print(f"{name}: {len(failures)} failure(s)")
    sys.exit(1 if failures else 0)
