"""What the Python client's tests share: a real circumplex-server as a child
process, and the clips they read.

The server is the built binary (CIRCUMPLEX_SERVER_BINARY, which ctest sets
to $<TARGET_FILE:circumplex-server>) on 127.0.0.1 port 0 with the committed
bundle (or CIRCUMPLEX_TEST_BUNDLE), as tests/client/server_process.h starts
it for the C++ tests: the port comes from the "listening on host:port" line
it prints once its bundle is loaded and it serves; SIGTERM stops it.
"""

from __future__ import annotations

import math
import os
import selectors
import signal
import subprocess
import sys
import tempfile
import time
import unittest
from pathlib import Path
from typing import Dict, Optional, Sequence

SOURCE_DIR = Path(os.environ.get("CIRCUMPLEX_SOURCE_DIR")
                  or Path(__file__).resolve().parents[3])
SAMPLE = SOURCE_DIR / "samples" / "131_01.bvh"  # shipped with the repo: always there
NON_HUMANOID = SOURCE_DIR / "samples" / "two_bone_chain.bvh"


def data_dir() -> Path:
    """CIRCUMPLEX_DATA_DIR, else ../shared/data beside the checkout."""
    return Path(os.environ.get("CIRCUMPLEX_DATA_DIR") or SOURCE_DIR.parent / "shared" / "data")


def bandai_clip(name: str) -> Path:
    """A Bandai-Namco clip, or a visible skip when the data is absent."""
    path = data_dir() / "bandai-namco-1" / "bvh" / name
    if not path.is_file():
        raise unittest.SkipTest(f"{path} is absent (set CIRCUMPLEX_DATA_DIR to the shared data)")
    return path


def assert_in_disk(test: unittest.TestCase, point: object) -> None:
    """A finite point of the circumplex: inside the unit disk."""
    v, a = point.valence, point.arousal  # type: ignore[attr-defined]
    test.assertTrue(math.isfinite(v) and math.isfinite(a), point)
    test.assertLessEqual(math.hypot(v, a), 1 + 1e-9, point)


class ServerProcess:
    """circumplex-server with `flags`, listening on a free loopback port."""

    def __init__(self, flags: Sequence[str] = (), env: Optional[Dict[str, str]] = None,
                 timeout_s: float = 60.0) -> None:
        binary = os.environ.get("CIRCUMPLEX_SERVER_BINARY")
        if not binary:
            raise unittest.SkipTest("CIRCUMPLEX_SERVER_BINARY is not set (run the tests with ctest)")
        bundle = os.environ.get("CIRCUMPLEX_TEST_BUNDLE") or str(SOURCE_DIR / "models" /
                                                                 "default.bundle")
        # The server reads its settings from CIRCUMPLEX_* variables too; a
        # developer's (say CIRCUMPLEX_AUTH_TOKEN) must not change the tests.
        child_env = {k: v for k, v in os.environ.items() if not k.startswith("CIRCUMPLEX_")}
        child_env.update(env or {})
        self._log = tempfile.NamedTemporaryFile(prefix="circumplex-server-", suffix=".log",
                                                delete=False)
        self.process = subprocess.Popen(
            [binary, "--listen", "127.0.0.1:0", "--bundle", bundle, *flags],
            stdout=subprocess.PIPE, stderr=self._log, env=child_env, text=True)
        line = self._first_line(timeout_s)
        port = line.rsplit(":", 1)[-1].strip() if line.startswith("listening on ") else ""
        if not port.isdigit():
            self.stop()
            raise RuntimeError(f"circumplex-server did not start: stdout {line!r}, log:\n"
                               f"{self.log()}")
        self.address = f"127.0.0.1:{port}"

    def _first_line(self, timeout_s: float) -> str:
        assert self.process.stdout is not None
        with selectors.DefaultSelector() as selector:
            selector.register(self.process.stdout, selectors.EVENT_READ)
            if not selector.select(timeout_s):
                return ""
        return self.process.stdout.readline()

    def log(self) -> str:
        return Path(self._log.name).read_text(errors="replace")

    def stop(self) -> int:
        """SIGTERM, then wait (SIGKILL after 30 s); the exit code."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if self.process.stdout is not None:
            self.process.stdout.close()
        code = self.process.returncode
        if code != 0:
            print(f"circumplex-server exited with {code}; log:\n{self.log()}", file=sys.stderr)
        os.unlink(self._log.name)
        return code


class ServerTest(unittest.TestCase):
    """A test class sharing one server, started with SERVER_FLAGS."""

    SERVER_FLAGS: Sequence[str] = ()
    SERVER_ENV: Optional[Dict[str, str]] = None
    server: ServerProcess

    @classmethod
    def setUpClass(cls) -> None:
        start = time.monotonic()
        cls.server = ServerProcess(cls.SERVER_FLAGS, cls.SERVER_ENV)
        print(f"\n{cls.__name__}: server at {cls.server.address} in "
              f"{time.monotonic() - start:.2f} s", file=sys.stderr)

    @classmethod
    def tearDownClass(cls) -> None:
        cls.server.stop()
