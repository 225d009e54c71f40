#!/usr/bin/env python3
"""The image's HEALTHCHECK works with the TLS overlay on: the environment
`docker-compose config` resolves for deploy/docker-compose.yml plus
docker-compose.tls.yml (and the Dockerfile's ENV), with the mounted paths
mapped to a directory of certificates made here, starts the real
circumplex-server natively, and the Dockerfile's HEALTHCHECK command (the
circumplex client) run in that same environment exits 0. The server's
certificate names only circumplex.test, as a deployment's would name its
service; the check reaches it at 127.0.0.1 and must verify that name.

A control run without the overlay's client variables must fail: that is
what the health check did before the overlay set them.

Usage: healthcheck_tls_test.py REPO_DIR SERVER_BINARY CLIENT_BINARY. Exits 77
(ctest: skipped), saying why, without docker-compose, PyYAML or openssl.
"""
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import unittest

try:
    import yaml
except ImportError:  # pragma: no cover
    print("SKIP: python3-yaml is not installed")
    sys.exit(77)

REPO = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
SERVER = sys.argv[2] if len(sys.argv) > 2 else ""
CLIENT = sys.argv[3] if len(sys.argv) > 3 else ""
DEPLOY = os.path.join(REPO, "deploy")
COMPOSE = shutil.which("docker-compose")
OPENSSL = shutil.which("openssl")
MOUNTED_TLS = "/etc/circumplex/tls"
IMAGE_BUNDLE = "/usr/share/circumplex/default.bundle"
SERVER_NAME = "circumplex.test"

if not COMPOSE or not OPENSSL or not SERVER or not CLIENT:
    print("SKIP: needs docker-compose, openssl and the two binaries")
    sys.exit(77)


def run(args, **kw):
    return subprocess.run(args, capture_output=True, text=True, timeout=120, **kw)


def resolved_environment():
    """The service's environment from the compose files, over the
    Dockerfile's ENV lines (what the container's processes see)."""
    env = {}
    with open(os.path.join(DEPLOY, "Dockerfile")) as f:
        text = f.read().replace("\\\n", " ")
    for line in text.splitlines():
        words = line.split()
        if words[:1] == ["ENV"]:
            for pair in words[1:]:
                key, _, value = pair.partition("=")
                env[key] = value
    clean = {k: v for k, v in os.environ.items() if not k.startswith("CIRCUMPLEX_")}
    clean["CIRCUMPLEX_TLS_SERVER_NAME"] = SERVER_NAME
    r = run([COMPOSE, "-f", "docker-compose.yml", "-f", "docker-compose.tls.yml", "config"],
            cwd=DEPLOY, env=clean)
    if r.returncode != 0:
        raise AssertionError("docker-compose config failed:\n" + r.stdout + r.stderr)
    service = yaml.safe_load(r.stdout)["services"]["circumplex"]
    env.update({k: str(v) for k, v in service.get("environment", {}).items()})
    return env


def healthcheck_command():
    """The Dockerfile's HEALTHCHECK CMD, in exec form."""
    with open(os.path.join(DEPLOY, "Dockerfile")) as f:
        text = f.read().replace("\\\n", " ")
    for line in text.splitlines():
        if line.startswith("HEALTHCHECK"):
            return json.loads(line[line.index("CMD") + 3:].strip())
    raise AssertionError("no HEALTHCHECK in deploy/Dockerfile")


def make_certificates(d):
    """ca.crt, and server.crt/.key it signs for SERVER_NAME only."""
    steps = [
        [OPENSSL, "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "2", "-subj",
         "/CN=test-ca", "-keyout", "ca.key", "-out", "ca.crt"],
        [OPENSSL, "req", "-newkey", "rsa:2048", "-nodes", "-subj", "/CN=" + SERVER_NAME,
         "-keyout", "server.key", "-out", "server.csr"],
        [OPENSSL, "x509", "-req", "-in", "server.csr", "-CA", "ca.crt", "-CAkey", "ca.key",
         "-CAcreateserial", "-days", "2", "-extfile", "server.ext", "-out", "server.crt"],
    ]
    with open(os.path.join(d, "server.ext"), "w") as f:
        f.write("subjectAltName=DNS:%s\nextendedKeyUsage=serverAuth\n" % SERVER_NAME)
    for step in steps:
        r = run(step, cwd=d)
        if r.returncode != 0:
            raise AssertionError("openssl failed: %s\n%s%s" % (step, r.stdout, r.stderr))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class HealthcheckWithTls(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="circumplex-tls-health-")
        make_certificates(self.dir)
        port = free_port()
        env = resolved_environment()
        self.assertIn("CIRCUMPLEX_TLS_CA", env, "the TLS overlay must give the client its CA")
        # Container paths -> this machine's: the mounted TLS directory, the
        # image's bundle, and a free loopback port for listen and server.
        for k, v in list(env.items()):
            v = v.replace(MOUNTED_TLS, self.dir).replace(IMAGE_BUNDLE,
                                                          os.path.join(REPO, "models", "default.bundle"))
            env[k] = v
        env["CIRCUMPLEX_LISTEN"] = "127.0.0.1:%d" % port
        env["CIRCUMPLEX_SERVER"] = "127.0.0.1:%d" % port
        env["CIRCUMPLEX_LOG_FORMAT"] = "text"
        self.env = dict({k: v for k, v in os.environ.items() if not k.startswith("CIRCUMPLEX_")},
                        **env)
        self.log = open(os.path.join(self.dir, "server.log"), "w")
        self.server = subprocess.Popen([SERVER], env=self.env, stdout=self.log,
                                       stderr=subprocess.STDOUT)

    def tearDown(self):
        self.server.terminate()
        try:
            self.server.wait(timeout=30)
        except subprocess.TimeoutExpired:  # pragma: no cover
            self.server.kill()
        self.log.close()
        shutil.rmtree(self.dir, ignore_errors=True)

    def health(self, env):
        cmd = healthcheck_command()
        self.assertEqual(cmd[0], "circumplex")
        return run([CLIENT] + cmd[1:], env=env)

    def test_the_image_healthcheck_passes_against_the_tls_server(self):
        deadline = time.monotonic() + 60
        while True:
            r = self.health(self.env)
            if r.returncode == 0 or time.monotonic() > deadline or self.server.poll() is not None:
                break
            time.sleep(0.5)
        with open(os.path.join(self.dir, "server.log")) as f:
            log = f.read()
        self.assertEqual(r.returncode, 0, "health check failed:\n%s%s\nserver log:\n%s"
                         % (r.stdout, r.stderr, log))
        # Control: without the overlay's client settings the same check
        # speaks plaintext to a TLS port (or fails to verify) and fails.
        bare = {k: v for k, v in self.env.items()
                if k not in ("CIRCUMPLEX_TLS", "CIRCUMPLEX_TLS_CA", "CIRCUMPLEX_TLS_SERVER_NAME")}
        self.assertNotEqual(self.health(bare).returncode, 0)
        wrong_name = dict(self.env, CIRCUMPLEX_TLS_SERVER_NAME="other.test")
        self.assertNotEqual(self.health(wrong_name).returncode, 0)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
