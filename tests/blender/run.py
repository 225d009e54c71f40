"""Runs one test script of this folder inside headless Blender, for ctest:

    run.py import_test.py

blender -b --factory-startup --python-exit-code 1 --python SCRIPT, with
Blender's user folders (scripts, config) in a fresh temporary folder, so a
developer's add-ons and preferences neither change the test nor get
changed by it. The script's exit code is the test's: 0 passed, 1 failed,
77 skipped. Exits 77 itself when there is no Blender (CIRCUMPLEX_BLENDER,
else `blender` on PATH; Debian's package: scripts/setup-deps).
"""

import os
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

if len(sys.argv) < 2:
    sys.exit("usage: run.py SCRIPT [ARGS...] (e.g. import_test.py)")
blender = os.environ.get("CIRCUMPLEX_BLENDER") or shutil.which("blender")
if not blender:
    print("SKIP: no blender on PATH (apt-get install blender, or set CIRCUMPLEX_BLENDER)")
    sys.exit(77)
script = Path(__file__).resolve().parent / sys.argv[1]
with tempfile.TemporaryDirectory(prefix="circumplex-blender-test-") as home:
    env = dict(os.environ)
    env.update(BLENDER_USER_SCRIPTS=os.path.join(home, "scripts"),
               BLENDER_USER_CONFIG=os.path.join(home, "config"),
               BLENDER_USER_DATAFILES=os.path.join(home, "datafiles"))
    # Debian's Blender embeds the system libpython3.11, which finds its
    # standard library (and so /usr/lib/python3/dist-packages, where grpc
    # is) from the first python3.11 on PATH. Under `pyenv exec` or a venv,
    # that is another interpreter's, and Blender would get its library
    # instead: PATH starts with the blender binary's folder (/usr/bin).
    env["PATH"] = os.pathsep.join([os.path.dirname(os.path.realpath(blender)),
                                   env.get("PATH", "")])
    command = [blender, "-b", "--factory-startup", "--python-exit-code", "1",
               "--python", str(script), "--", *sys.argv[2:]]
    print(" ".join(command), flush=True)
    # Its own process group, so that a hung run goes with the servers it
    # started (before ctest's TIMEOUT, 300 s).
    process = subprocess.Popen(command, env=env, start_new_session=True)
    try:
        sys.exit(process.wait(timeout=280))
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        print("FAIL: blender did not finish in 280 s")
        sys.exit(1)
