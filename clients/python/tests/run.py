"""Runs one test module of this folder with unittest, verbosely, for ctest:
exit 0 when it passed, 1 when it failed, 77 (the tests' SKIP_RETURN_CODE)
when every test in it was skipped, so a machine without the data shows the
test as skipped rather than passed."""

import sys
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # support.py

if len(sys.argv) != 2:
    sys.exit("usage: run.py MODULE (e.g. local_test)")
suite = unittest.defaultTestLoader.loadTestsFromName(sys.argv[1])
result = unittest.TextTestRunner(verbosity=2).run(suite)
if not result.wasSuccessful():
    sys.exit(1)
# A skip in setUpClass is recorded once, for the class, and its tests are
# not counted as run; skips of single tests are.
ran = result.testsRun - sum(isinstance(t, unittest.TestCase) for t, _ in result.skipped)
sys.exit(77 if result.skipped and ran == 0 else 0)
