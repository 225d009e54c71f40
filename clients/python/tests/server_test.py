"""The client against a real circumplex-server, with the shipped samples:
analyze, stylize, typed errors, the example script, bearer tokens and TLS.
(data_test.py has the calls on the shared data set's clips.)"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import grpc

import circumplex_client as cc
from support import NON_HUMANOID, SAMPLE, SOURCE_DIR, ServerTest, assert_in_disk

class ServerCallsTest(ServerTest):
    SERVER_FLAGS = ("--workers", "2")

    def setUp(self) -> None:
        self.client = cc.Client(self.server.address, deadline_s=120)
        self.addCleanup(self.client.close)

    def test_model_info(self) -> None:
        info = self.client.model_info()
        self.assertIn("sad", [w.name for w in info.emotion_words])
        self.assertEqual(info.limits.workers, 2)

    def test_analyze_the_shipped_sample(self) -> None:
        report, = self.client.analyze(SAMPLE)
        self.assertEqual(report.clip_id, "131_01.bvh")
        self.assertEqual(report.source_frames, 994)
        assert_in_disk(self, report.point)
        self.assertGreater(len(report.timeline), 0)
        for window in report.timeline:
            assert_in_disk(self, window.point)
        # 50 frames per batch (20 batches) analyse as the default one batch.
        split, = self.client.analyze(SAMPLE, frames_per_batch=50)
        self.assertEqual(split.point, report.point)

    def test_stylize_towards_a_point_keeping_the_tempo(self) -> None:
        source = cc.read_bvh(SAMPLE)
        result = cc.stylize(SAMPLE, to=(0.5, -0.4), server=self.client, strength=0.8,
                            edit_tempo=False, frames_per_batch=100)
        edited = cc.parse_bvh(result.bvh_text)
        self.assertEqual(edited.num_frames, source.num_frames)
        self.assertEqual(edited.joint_names, source.joint_names)
        self.assertAlmostEqual(result.summary.target.valence, 0.5)
        self.assertEqual(result.summary.tempo, 1.0)

    def test_a_bad_target_word_is_an_invalid_request(self) -> None:
        with self.assertRaises(cc.InvalidRequestError) as caught:
            self.client.stylize(SAMPLE, to="nonsense")
        e = caught.exception
        self.assertEqual(e.code, grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("'nonsense' is not an emotion word", e.message)
        self.assertTrue(e.request_id)
        self.assertEqual(e.reason, "INVALID_FIELD")
        self.assertEqual([v.field for v in e.field_violations], ["header.target_word"])

    def test_a_non_humanoid_clip_is_a_precondition_error(self) -> None:
        with self.assertRaises(cc.PreconditionError) as caught:
            self.client.analyze(NON_HUMANOID)
        e = caught.exception
        self.assertEqual(e.code, grpc.StatusCode.FAILED_PRECONDITION)
        self.assertIn("left_hand", e.message)
        self.assertEqual(e.reason, "MISSING_BODY_PART")
        self.assertIn(("BODY_PART", "left_hand"),
                      [(v.type, v.subject) for v in e.precondition_violations])

    def test_a_malformed_file_fails_locally_naming_the_line(self) -> None:
        with tempfile.NamedTemporaryFile("w", suffix=".bvh", delete=False) as f:
            f.write(Path(SAMPLE).read_text().replace("CHANNELS 3 Zrotation", "CHANNELS 3 Zrot",
                                                     1))
        self.addCleanup(os.unlink, f.name)
        with self.assertRaisesRegex(cc.BvhError, rf"^{f.name}:\d+: expected a channel name"):
            self.client.analyze([SAMPLE, f.name])  # the first file's call runs, then this

    def test_the_example_script(self) -> None:
        out = tempfile.mktemp(suffix=".bvh")
        self.addCleanup(lambda: os.path.exists(out) and os.unlink(out))
        run = subprocess.run(
            [sys.executable, str(SOURCE_DIR / "clients" / "python" / "examples" /
                                 "stylize_file.py"), str(SAMPLE), "--to", "sad", "-o", out,
             "--server", self.server.address], capture_output=True, text=True, timeout=300)
        self.assertEqual(run.returncode, 0, run.stderr)
        self.assertIn("target sad", run.stdout)
        self.assertEqual(cc.read_bvh(out).joint_names, cc.read_bvh(SAMPLE).joint_names)
        bad = subprocess.run(
            [sys.executable, str(SOURCE_DIR / "clients" / "python" / "examples" /
                                 "stylize_file.py"), str(SAMPLE), "--to", "nonsense", "-o", out,
             "--server", self.server.address], capture_output=True, text=True, timeout=300)
        self.assertEqual(bad.returncode, 1)
        self.assertIn("INVALID_ARGUMENT", bad.stderr)


class BearerTokenTest(ServerTest):
    SERVER_FLAGS = ("--workers", "1")
    SERVER_ENV = {"CIRCUMPLEX_AUTH_TOKEN": "s3cret-token"}

    def test_the_token_is_sent_as_a_bearer_header(self) -> None:
        with cc.Client(self.server.address, token="s3cret-token") as client:
            report, = client.analyze(SAMPLE)
            self.assertTrue(math.isfinite(report.point.valence))
        for token in (None, "wrong"):
            with cc.Client(self.server.address, token=token) as client:
                with self.assertRaises(cc.AuthError) as caught:
                    client.model_info()
                self.assertEqual(caught.exception.code, grpc.StatusCode.UNAUTHENTICATED)


class TlsTest(ServerTest):
    """A server with a self-signed certificate for 127.0.0.1; the client
    trusts it through root_cert."""

    @classmethod
    def setUpClass(cls) -> None:
        if shutil.which("openssl") is None:
            raise unittest.SkipTest("openssl is not installed (scripts/setup-deps)")
        cls.dir = tempfile.mkdtemp(prefix="circumplex-tls-")
        cls.cert, key = os.path.join(cls.dir, "cert.pem"), os.path.join(cls.dir, "key.pem")
        subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1",
                        "-subj", "/CN=127.0.0.1", "-addext", "subjectAltName=IP:127.0.0.1",
                        "-keyout", key, "-out", cls.cert], check=True, capture_output=True)
        cls.SERVER_FLAGS = ("--workers", "1", "--tls-cert", cls.cert, "--tls-key", key)
        super().setUpClass()

    @classmethod
    def tearDownClass(cls) -> None:
        super().tearDownClass()
        shutil.rmtree(cls.dir)

    def test_root_cert(self) -> None:
        with cc.Client(self.server.address, root_cert=self.cert) as client:
            self.assertGreater(len(client.model_info().emotion_words), 0)
        with open(self.cert, "rb") as f:
            pem = f.read()
        with cc.Client(self.server.address, root_cert=pem) as client:
            report, = client.analyze(SAMPLE)
            self.assertEqual(report.source_frames, 994)
        with cc.Client(self.server.address, deadline_s=10) as plaintext:
            with self.assertRaises(cc.RetryableError) as caught:  # no TLS: cannot connect
                plaintext.model_info()
            self.assertEqual(caught.exception.code, grpc.StatusCode.UNAVAILABLE)


if __name__ == "__main__":
    unittest.main()
