#!/usr/bin/env python3
"""The compose files are valid: `docker-compose config` (Debian's
docker-compose 1.29; no Docker engine needed) accepts each file and overlay,
and what it resolves has the topology deploy/README.md promises. No stack
pulls an image from a registry: every image is built from this repository
(on debian:bookworm). scripts/test-deploy runs the stacks for real.

Usage: compose_config_test.py REPO_DIR. Exits 77 (ctest: skipped), saying
why, without docker-compose or PyYAML.
"""
import os
import shutil
import subprocess
import sys
import unittest

try:
    import yaml
except ImportError:  # pragma: no cover
    print("SKIP: python3-yaml is not installed")
    sys.exit(77)

REPO = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
DEPLOY = os.path.join(REPO, "deploy")
COMPOSE = shutil.which("docker-compose")


def config(*files, env=None):
    """Runs `docker-compose -f F... config` from deploy/ with a clean
    CIRCUMPLEX_* environment; returns the parsed result."""
    run_env = {k: v for k, v in os.environ.items() if not k.startswith("CIRCUMPLEX_")}
    run_env.update(env or {})
    args = [COMPOSE]
    for f in files:
        args += ["-f", os.path.join(DEPLOY, f)]
    r = subprocess.run(args + ["config"], cwd=DEPLOY, env=run_env,
                       capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        raise AssertionError("docker-compose %s config failed (%d):\n%s%s"
                             % (" ".join(files), r.returncode, r.stdout, r.stderr))
    return yaml.safe_load(r.stdout)


def published_ports(service):
    ports = []
    for p in service.get("ports", []):
        ports.append(int(p["published"]) if isinstance(p, dict) else int(str(p).split(":")[0]))
    return ports


class ComposeConfig(unittest.TestCase):
    def test_single_server_on_50051_with_default_bundle(self):
        c = config("docker-compose.yml")
        self.assertEqual(list(c["services"]), ["circumplex"])
        s = c["services"]["circumplex"]
        self.assertEqual(s["build"]["dockerfile"], "deploy/Dockerfile")
        self.assertEqual(os.path.realpath(s["build"]["context"]), os.path.realpath(REPO))
        self.assertTrue(os.path.isfile(os.path.join(REPO, s["build"]["dockerfile"])))
        self.assertEqual(published_ports(s), [50051])
        self.assertEqual(s["environment"]["CIRCUMPLEX_LISTEN"], "0.0.0.0:50051")
        self.assertEqual(s["environment"]["CIRCUMPLEX_BUNDLE"],
                         "/usr/share/circumplex/default.bundle")
        mounts = {v.split(":")[1]: v for v in s["volumes"]}
        self.assertIn("/etc/circumplex/bundles", mounts)
        self.assertIn("/etc/circumplex/tls", mounts)
        self.assertTrue(all(v.endswith(":ro") for v in s["volumes"]), s["volumes"])

    def test_environment_overrides_the_defaults(self):
        c = config("docker-compose.yml", env={
            "CIRCUMPLEX_PORT": "6000", "CIRCUMPLEX_WORKERS": "3",
            "CIRCUMPLEX_BUNDLE": "/etc/circumplex/bundles/studio.bundle"})
        s = c["services"]["circumplex"]
        self.assertEqual(published_ports(s), [6000])
        self.assertEqual(str(s["environment"]["CIRCUMPLEX_WORKERS"]), "3")
        self.assertEqual(s["environment"]["CIRCUMPLEX_BUNDLE"],
                         "/etc/circumplex/bundles/studio.bundle")
        # HOST:PORT publishes on that address only (scripts/test-deploy: loopback).
        for f in ("docker-compose.yml", "docker-compose.scale.yml"):
            c = config(f, env={"CIRCUMPLEX_PORT": "127.0.0.1:6000"})
            ports = [p for s in c["services"].values() for p in s.get("ports", [])]
            self.assertEqual([str(p) for p in ports], ["127.0.0.1:6000:50051/tcp"], f)

    def test_tls_overlay_points_the_server_at_the_mounted_files(self):
        c = config("docker-compose.yml", "docker-compose.tls.yml")
        env = c["services"]["circumplex"]["environment"]
        for key in ("CIRCUMPLEX_TLS_CERT", "CIRCUMPLEX_TLS_KEY"):
            self.assertTrue(env[key].startswith("/etc/circumplex/tls/"), env)
        self.assertEqual(env["CIRCUMPLEX_BUNDLE"], "/usr/share/circumplex/default.bundle")

    def test_scale_out_runs_replicas_behind_nginx(self):
        c = config("docker-compose.scale.yml")
        services = c["services"]
        replicas = sorted(n for n in services if n.startswith("circumplex-"))
        self.assertGreaterEqual(len(replicas), 2, list(services))
        for name in replicas:
            s = services[name]
            self.assertEqual(s["image"], "circumplex:latest")
            self.assertEqual(published_ports(s), [], name + " must not be published")
            self.assertEqual(s["environment"]["CIRCUMPLEX_LISTEN"], "0.0.0.0:50051")
        nginx = services["nginx"]
        self.assertEqual(published_ports(nginx), [50051])
        upstreams = nginx["environment"]["CIRCUMPLEX_UPSTREAM_SERVERS"]
        # One upstream server per replica, each with passive failure
        # detection, and nginx starting only once they are healthy.
        for name in replicas:
            self.assertIn("server %s:50051 max_fails=" % name, upstreams)
            self.assertEqual(nginx["depends_on"][name]["condition"], "service_healthy")
        template = [v for v in nginx["volumes"] if "/etc/nginx/templates/" in v]
        self.assertEqual(len(template), 1, nginx["volumes"])
        host_path = template[0].split(":")[0]
        self.assertTrue(os.path.isfile(host_path), host_path)
        with open(host_path) as f:
            text = f.read()
        self.assertIn("${CIRCUMPLEX_UPSTREAM_SERVERS}", text)
        self.assertIn("grpc_pass grpc://", text)
        self.assertRegex(text, r"grpc_next_upstream\s[^;]*\berror\b")

    def test_every_image_is_built_here(self):
        for files in (["docker-compose.yml"], ["docker-compose.yml", "docker-compose.tls.yml"],
                      ["docker-compose.scale.yml"]):
            services = config(*files)["services"]
            built = {s["image"] for s in services.values() if "build" in s}
            for name, s in services.items():
                self.assertIn(s.get("image"), built,
                              "%s in %s runs an image no service builds" % (name, files))
                if "build" in s:
                    context = s["build"]["context"]
                    dockerfile = s["build"].get("dockerfile", "Dockerfile")
                    self.assertTrue(os.path.isfile(os.path.join(context, dockerfile)),
                                    (name, context, dockerfile))


if __name__ == "__main__":
    if COMPOSE is None:
        print("SKIP: docker-compose is not installed (scripts/setup-deps installs it)")
        sys.exit(77)
    unittest.main(argv=sys.argv[:1], verbosity=2)
