#!/usr/bin/env python3
"""deploy/k8s/*.yaml parse and say what deploy/README.md promises: a
Deployment whose readiness and liveness probes are native gRPC probes on the
server's port (readiness on the circumplex.v1.StylizerService health service), a
Service selecting its pods on that port, and a HorizontalPodAutoscaler
scaling that Deployment. No cluster is needed (nor available): this checks
the documents against each other, not against an API server.

Usage: k8s_manifests_test.py REPO_DIR. Exits 77 (skipped) without PyYAML.
"""
import glob
import os
import sys
import unittest

try:
    import yaml
except ImportError:  # pragma: no cover
    print("SKIP: python3-yaml is not installed")
    sys.exit(77)

REPO = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")


def load_all():
    docs = {}
    for path in sorted(glob.glob(os.path.join(REPO, "deploy", "k8s", "*.yaml"))):
        with open(path) as f:
            for doc in yaml.safe_load_all(f):
                if doc is None:
                    continue
                for key in ("apiVersion", "kind", "metadata"):
                    assert key in doc, "%s: a document without %s" % (path, key)
                docs.setdefault(doc["kind"], []).append(doc)
    return docs


class K8sManifests(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.docs = load_all()
        for kind in ("Deployment", "Service", "HorizontalPodAutoscaler"):
            assert len(cls.docs.get(kind, [])) == 1, "want one %s, have %s" % (
                kind, {k: len(v) for k, v in cls.docs.items()})
        cls.deployment = cls.docs["Deployment"][0]
        cls.container = cls.deployment["spec"]["template"]["spec"]["containers"][0]
        cls.grpc_port = next(p["containerPort"] for p in cls.container["ports"]
                             if p.get("name") == "grpc")

    def test_deployment_selects_its_own_pods(self):
        spec = self.deployment["spec"]
        self.assertEqual(self.deployment["apiVersion"], "apps/v1")
        labels = spec["template"]["metadata"]["labels"]
        for k, v in spec["selector"]["matchLabels"].items():
            self.assertEqual(labels.get(k), v)
        env = {e["name"]: e.get("value") for e in self.container["env"]}
        self.assertEqual(env["CIRCUMPLEX_LISTEN"], "0.0.0.0:%d" % self.grpc_port)
        self.assertIn("CIRCUMPLEX_BUNDLE", env)

    def test_probes_are_grpc_health_checks(self):
        ready = self.container["readinessProbe"]
        live = self.container["livenessProbe"]
        for probe in (ready, live):
            self.assertIn("grpc", probe)
            self.assertNotIn("exec", probe)
            self.assertNotIn("tcpSocket", probe)
            self.assertEqual(probe["grpc"]["port"], self.grpc_port)
            self.assertGreater(probe["periodSeconds"], probe["timeoutSeconds"])
        # Readiness follows the service's own status (NOT_SERVING while the
        # bundle loads or the server drains).
        self.assertEqual(ready["grpc"]["service"], "circumplex.v1.StylizerService")
        # A pod must not be killed while it is loading: liveness waits longer
        # than readiness, or a startup probe guards it.
        self.assertTrue("startupProbe" in self.container or
                        live["initialDelaySeconds"] >= ready.get("initialDelaySeconds", 0))

    def test_runs_unprivileged(self):
        pod = self.deployment["spec"]["template"]["spec"]
        self.assertTrue(pod["securityContext"]["runAsNonRoot"])
        self.assertNotEqual(pod["securityContext"].get("runAsUser", 0), 0)
        sc = self.container["securityContext"]
        self.assertFalse(sc["allowPrivilegeEscalation"])
        self.assertTrue(sc["readOnlyRootFilesystem"])
        self.assertIn("ALL", sc["capabilities"]["drop"])
        # The grace period outlasts the server's own shutdown grace.
        env = {e["name"]: e.get("value") for e in self.container["env"]}
        grace_ms = int(env.get("CIRCUMPLEX_SHUTDOWN_GRACE_MS", "5000"))
        self.assertGreater(pod["terminationGracePeriodSeconds"] * 1000, grace_ms)

    def test_service_reaches_the_grpc_port(self):
        svc = self.docs["Service"][0]
        pod_labels = self.deployment["spec"]["template"]["metadata"]["labels"]
        for k, v in svc["spec"]["selector"].items():
            self.assertEqual(pod_labels.get(k), v, "Service selector does not match the pods")
        port = svc["spec"]["ports"][0]
        self.assertIn(port["targetPort"], (self.grpc_port, "grpc"))
        self.assertEqual(port["port"], 50051)

    def test_autoscaler_scales_the_deployment_on_cpu(self):
        hpa = self.docs["HorizontalPodAutoscaler"][0]
        self.assertEqual(hpa["apiVersion"], "autoscaling/v2")
        ref = hpa["spec"]["scaleTargetRef"]
        self.assertEqual((ref["kind"], ref["name"]), ("Deployment", self.deployment["metadata"]["name"]))
        self.assertGreaterEqual(hpa["spec"]["minReplicas"], 2)
        self.assertGreater(hpa["spec"]["maxReplicas"], hpa["spec"]["minReplicas"])
        cpu = [m for m in hpa["spec"]["metrics"]
               if m["type"] == "Resource" and m["resource"]["name"] == "cpu"]
        self.assertEqual(len(cpu), 1)
        # Utilisation is relative to the request: the container must set one.
        self.assertIn("cpu", self.container["resources"]["requests"])


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
