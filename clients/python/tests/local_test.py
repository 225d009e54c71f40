"""The client's local parts, no circumplex-server: the BVH reader,
batching, the messages, error classification from google.rpc details, retry
delays, and the same through real gRPC against an in-process fake server
that sends the error details the real one is about to."""

from __future__ import annotations

import os
import tempfile
import unittest
from concurrent import futures
from typing import Iterator, List

import grpc
from google.protobuf import any_pb2, duration_pb2

import circumplex_client as cc
from circumplex_client._stubs import error_details_pb2, status_pb2, stylizer_pb2_grpc
from support import NON_HUMANOID, SAMPLE

# Line numbers below refer to this text (line 1 is HIERARCHY).
GOOD = """HIERARCHY
ROOT Base
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Mid {
    OFFSET 0 10.5 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 2 0
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.0333333
0 1 2 3 4 5 6 7 8
1 1 2 3 4 5 6 7 8
2 1 2 3 4 5 6 7 -8e-1
"""


class BvhReaderTest(unittest.TestCase):

    def write(self, text: str) -> str:
        fd, path = tempfile.mkstemp(suffix=".bvh")
        with os.fdopen(fd, "w") as f:
            f.write(text)
        self.addCleanup(os.unlink, path)
        return path

    def assertRefused(self, text: str, line: int, words: str) -> None:
        path = self.write(text)
        with self.assertRaises(cc.BvhError) as caught:
            cc.read_bvh(path)
        self.assertEqual(caught.exception.line, line, str(caught.exception))
        self.assertTrue(str(caught.exception).startswith(f"{path}:{line}: "),
                        str(caught.exception))
        self.assertIn(words, str(caught.exception))

    def test_small_file(self) -> None:
        clip = cc.read_bvh(self.write(GOOD))
        self.assertEqual(clip.joint_names, ["Base", "Mid"])
        self.assertEqual([j.parent for j in clip.joints], [-1, 0])
        self.assertEqual(clip.joints[1].offset, (0.0, 10.5, 0.0))
        self.assertIsNone(clip.joints[0].end_site)
        self.assertEqual(clip.joints[1].end_site, (0.0, 2.0, 0.0))
        self.assertEqual(clip.num_channels, 9)
        self.assertEqual(clip.num_frames, 3)
        self.assertAlmostEqual(clip.frame_time_s, 0.0333333)
        self.assertEqual(len(clip.values), 27)
        self.assertEqual(clip.values[18:], [2, 1, 2, 3, 4, 5, 6, 7, -0.8])

    def test_shipped_samples(self) -> None:
        clip = cc.read_bvh(SAMPLE)
        self.assertEqual((len(clip.joints), clip.num_frames, clip.num_channels), (31, 994, 96))
        self.assertEqual(len(clip.values), 994 * 96)
        chain = cc.read_bvh(NON_HUMANOID)
        self.assertEqual(chain.joint_names, ["Base", "Mid", "Tip"])
        self.assertEqual(chain.num_frames, 10)

    def test_malformed_files_name_file_and_line(self) -> None:
        lines = GOOD.split("\n")

        def edit(number: int, text: str) -> str:  # replaces line `number` (from 1)
            return "\n".join(lines[:number - 1] + [text] + lines[number:])

        self.assertRefused("", 1, "empty file, expected HIERARCHY")
        self.assertRefused(edit(5, "  CHANNELS 6 Xposition Yposition Zposition Zrotation "
                                   "Xrotation Wrotation"), 5, "got 'Wrotation'")
        self.assertRefused(edit(7, "    OFFSET 0 ten 0"), 7, "a number for OFFSET y, got 'ten'")
        self.assertRefused(edit(8, "    CHANNELS 7 Zrotation"), 8, "a channel count from 0 to 6")
        self.assertRefused(edit(8, "    CHANNELS 2 Zrotation Zrotation"), 8,
                           "channel Zrotation repeated")
        self.assertRefused(edit(6, "  JOINT Base"), 6, "joint name 'Base' repeated (first at "
                                                     "line 2)")
        self.assertRefused(edit(14, ""), 15, "'}' closing joint 'Base' (opened at line 2)")
        self.assertRefused(edit(15, "MOTON"), 15, "expected MOTION, got 'MOTON'")
        self.assertRefused(edit(16, "Frames: three"), 16, "a non-negative frame count")
        self.assertRefused(edit(17, "Frame Time: 0"), 17, "frame time 0.0 s is out of range")
        self.assertRefused(edit(19, "1 1 2 3 4 5 6 7"), 19, "frame 1: expected 9 values, got 8")
        self.assertRefused(edit(19, "1 1 2 3 nan 5 6 7 8"), 19,
                           "a finite number in frame 1, got 'nan'")
        self.assertRefused(edit(19, "1 1 2 3 1_0 5 6 7 8"), 19, "got '1_0'")
        self.assertRefused(edit(20, ""), 19, "expected 3 frames ('Frames:' at line 16), got 2: "
                                             "the file is truncated")
        self.assertRefused(GOOD + "3 1 2 3 4 5 6 7 8\n", 21, "more frame lines than the 3")
        path = self.write("")
        with open(path, "wb") as f:  # Latin-1, not UTF-8
            f.write(b"HIERARCHY\nROOT B\xe4se\n")
        with self.assertRaisesRegex(cc.BvhError, r":2: not UTF-8 text"):
            cc.read_bvh(path)


class MessagesTest(unittest.TestCase):

    def test_skeleton_message(self) -> None:
        skeleton = cc.skeleton_message(cc.parse_bvh(GOOD))
        self.assertEqual([j.name for j in skeleton.joints], ["Base", "Mid"])
        self.assertEqual(list(skeleton.joints[1].channels),
                         [cc.pb.CHANNEL_Z_ROTATION, cc.pb.CHANNEL_X_ROTATION,
                          cc.pb.CHANNEL_Y_ROTATION])
        self.assertEqual(skeleton.joints[0].parent, -1)
        self.assertFalse(skeleton.joints[0].HasField("end_site"))
        self.assertEqual(skeleton.joints[1].end_site.y, 2.0)
        self.assertEqual(skeleton.joints[1].offset.y, 10.5)

    def test_batches_split_the_frames_in_order(self) -> None:
        clip = cc.read_bvh(NON_HUMANOID)  # 10 frames of 12 channels
        batches = list(cc.frame_batches(clip, 3))
        self.assertEqual([b.first_frame for b in batches], [0, 3, 6, 9])
        self.assertEqual([len(b.values) for b in batches], [36, 36, 36, 12])
        self.assertEqual([v for b in batches for v in b.values], clip.values)
        self.assertEqual(len(list(cc.frame_batches(clip, 10))), 1)
        with self.assertRaises(ValueError):
            list(cc.frame_batches(clip, 0))

    def test_default_batches_stay_near_one_mebibyte(self) -> None:
        clip = cc.read_bvh(SAMPLE)
        big = cc.pb.FrameBatch(values=[1.0] * (cc.bvh.default_frames_per_batch(clip) *
                                               clip.num_channels))
        self.assertLessEqual(big.ByteSize(), (1 << 20) + 64)
        self.assertGreater(big.ByteSize(), 1 << 19)


def trailers(code: int, message: str, *details: object, request_id: str = "abc123") -> list:
    status = status_pb2.Status(code=code, message=message)
    for d in details:
        packed = any_pb2.Any()
        packed.Pack(d)
        status.details.append(packed)
    return [("x-request-id", request_id), ("grpc-status-details-bin", status.SerializeToString())]


def info(reason: str) -> error_details_pb2.ErrorInfo:
    return error_details_pb2.ErrorInfo(reason=reason, domain="circumplex.v1")


class ErrorClassificationTest(unittest.TestCase):

    def test_load_reasons_are_retryable_with_their_delay(self) -> None:
        for reason in ("QUEUE_FULL", "MEMORY_BUDGET_FULL", "CLIENT_SHARE_FULL", "MODEL_LOADING"):
            retry = error_details_pb2.RetryInfo(retry_delay=duration_pb2.Duration(nanos=250_000_000))
            e = cc.error_from_status(grpc.StatusCode.RESOURCE_EXHAUSTED, "busy",
                                     trailers(8, "all workers busy", info(reason), retry))
            self.assertIsInstance(e, cc.RetryableError)
            self.assertEqual((e.reason, e.retry_delay, e.request_id), (reason, 0.25, "abc123"))
            self.assertEqual(e.message, "all workers busy")  # the Status's message

    def test_without_details_the_code_decides(self) -> None:
        for code, cls in ((grpc.StatusCode.RESOURCE_EXHAUSTED, cc.InvalidRequestError),
                          (grpc.StatusCode.UNAVAILABLE, cc.RetryableError),
                          (grpc.StatusCode.INVALID_ARGUMENT, cc.InvalidRequestError),
                          (grpc.StatusCode.OUT_OF_RANGE, cc.InvalidRequestError),
                          (grpc.StatusCode.FAILED_PRECONDITION, cc.PreconditionError),
                          (grpc.StatusCode.UNAUTHENTICATED, cc.AuthError),
                          (grpc.StatusCode.DEADLINE_EXCEEDED, cc.DeadlineError),
                          (grpc.StatusCode.CANCELLED, cc.CallCancelledError),
                          (grpc.StatusCode.INTERNAL, cc.ServerError)):
            e = cc.error_from_status(code, "why", [("x-request-id", "r1")])
            self.assertIs(type(e), cls, code)
            self.assertIsNone(e.reason)
            self.assertEqual(e.request_id, "r1")
            self.assertIsNone(e.retry_delay)

    def test_field_and_precondition_violations(self) -> None:
        bad = error_details_pb2.BadRequest(field_violations=[
            error_details_pb2.BadRequest.FieldViolation(field="frames.first_frame",
                                                        description="expected 30, got 31")])
        e = cc.error_from_status(grpc.StatusCode.INVALID_ARGUMENT, "bad stream",
                                 trailers(3, "bad stream", info("BAD_STREAM"), bad))
        self.assertIsInstance(e, cc.InvalidRequestError)
        self.assertEqual(e.reason, "BAD_STREAM")
        self.assertEqual(e.field_violations, [("frames.first_frame", "expected 30, got 31")])
        self.assertIn("frames.first_frame: expected 30, got 31", str(e))

        pre = error_details_pb2.PreconditionFailure(violations=[
            error_details_pb2.PreconditionFailure.Violation(
                type="BODY_PART", subject="left_hand", description="add an override")])
        e = cc.error_from_status(grpc.StatusCode.FAILED_PRECONDITION, "no hand",
                                 trailers(9, "no hand", info("MISSING_BODY_PART"), pre))
        self.assertIsInstance(e, cc.PreconditionError)
        self.assertEqual(e.precondition_violations, [("BODY_PART", "left_hand", "add an override")])

    def test_a_limit_is_not_retried(self) -> None:
        for code in (grpc.StatusCode.OUT_OF_RANGE, grpc.StatusCode.RESOURCE_EXHAUSTED):
            e = cc.error_from_status(code, "too long", trailers(11, "too long",
                                                                info("CLIP_TOO_LONG")))
            self.assertIsInstance(e, cc.InvalidRequestError)

    def test_garbled_details_keep_the_status(self) -> None:
        e = cc.error_from_status(grpc.StatusCode.INTERNAL, "oops",
                                 [("grpc-status-details-bin", b"\xff\xff not a status")])
        self.assertIsInstance(e, cc.ServerError)
        self.assertEqual(e.message, "oops")


class RetryPolicyTest(unittest.TestCase):

    def test_delays(self) -> None:
        policy = cc.RetryPolicy(max_attempts=5, initial_backoff_s=0.1, max_backoff_s=0.3)
        plain = cc.RetryableError(grpc.StatusCode.UNAVAILABLE, "down")
        self.assertTrue(0.05 <= policy.delay_s(1, plain) <= 0.1)
        self.assertTrue(0.15 <= policy.delay_s(3, plain) <= 0.3)  # capped
        told = cc.RetryableError(grpc.StatusCode.RESOURCE_EXHAUSTED, "busy", retry_delay=2.0)
        self.assertTrue(2.0 <= policy.delay_s(1, told) <= 2.2)  # the server's delay wins

    def test_curve_is_not_supported_yet(self) -> None:
        with cc.Client("127.0.0.1:1") as client:  # never contacted: the channel is lazy
            with self.assertRaises(NotImplementedError):
                client.stylize(SAMPLE, to="sad", curve=[(0.0, "sad"), (1.0, "happy")])
            with self.assertRaises(ValueError):
                client.stylize(SAMPLE, to="sad", return_bvh_text=False)
            with self.assertRaisesRegex(ValueError, "no_such_field"):
                client.stylize(SAMPLE, to="sad", no_such_field=1)


class FakeStylizer(stylizer_pb2_grpc.StylizerServiceServicer):
    """Refuses the first `refusals` AnalyzeEmotion calls as the server does
    when full (QUEUE_FULL with a RetryInfo, in grpc-status-details-bin),
    then answers with the frame count it received."""

    def __init__(self, refusals: int) -> None:
        self.refusals = refusals
        self.calls = 0
        self.requests: List[cc.pb.AnalyzeEmotionRequest] = []
        self.metadata: List[tuple] = []

    def AnalyzeEmotion(self, request_iterator: Iterator[cc.pb.AnalyzeEmotionRequest],
                       context: grpc.ServicerContext) -> cc.pb.AnalyzeEmotionResponse:
        self.calls += 1
        self.metadata = list(context.invocation_metadata())
        self.requests = list(request_iterator)
        header = self.requests[0].header
        if self.calls <= self.refusals:
            retry = error_details_pb2.RetryInfo(retry_delay=duration_pb2.Duration(nanos=20_000_000))
            context.set_trailing_metadata(trailers(8, "all 1 workers and 0 queue places are busy",
                                                   info("QUEUE_FULL"), retry,
                                                   request_id=f"call-{self.calls}"))
            context.abort(grpc.StatusCode.RESOURCE_EXHAUSTED, "busy")
        frames = sum(len(r.frames.values) for r in self.requests[1:]) // sum(
            len(j.channels) for j in header.clip.skeleton.joints)
        return cc.pb.AnalyzeEmotionResponse(clip_id=header.clip.clip_id, source_frames=frames)


class FakeServerTest(unittest.TestCase):

    def serve(self, servicer: FakeStylizer) -> str:
        server = grpc.server(futures.ThreadPoolExecutor(max_workers=2))
        stylizer_pb2_grpc.add_StylizerServiceServicer_to_server(servicer, server)
        port = server.add_insecure_port("127.0.0.1:0")
        server.start()
        self.addCleanup(server.stop, None)
        return f"127.0.0.1:{port}"

    def test_details_through_grpc(self) -> None:
        fake = FakeStylizer(refusals=1)
        with cc.Client(self.serve(fake)) as client:
            with self.assertRaises(cc.RetryableError) as caught:
                client.analyze(NON_HUMANOID)
        e = caught.exception
        self.assertEqual((e.code, e.reason, e.retry_delay, e.request_id),
                         (grpc.StatusCode.RESOURCE_EXHAUSTED, "QUEUE_FULL", 0.02, "call-1"))
        self.assertEqual(e.message, "all 1 workers and 0 queue places are busy")
        self.assertIsInstance(e.__cause__, grpc.RpcError)

    def test_retries_honour_the_delay_and_resend_the_clip(self) -> None:
        fake = FakeStylizer(refusals=3)
        seen: List[tuple] = []
        with cc.Client(self.serve(fake), retry=5, token="t0k",
                       on_retry=lambda e, n, d: seen.append((e.reason, n, d))) as client:
            report, = client.analyze(NON_HUMANOID, frames_per_batch=4)
        self.assertEqual(fake.calls, 4)
        self.assertEqual([(r, n) for r, n, _ in seen],
                         [("QUEUE_FULL", 1), ("QUEUE_FULL", 2), ("QUEUE_FULL", 3)])
        self.assertTrue(all(0.02 <= d <= 0.022 for _, _, d in seen), seen)
        # The last attempt sent the whole clip again: header, then 4 + 4 + 2 frames.
        self.assertEqual(report.source_frames, 10)
        self.assertEqual([r.frames.first_frame for r in fake.requests[1:]], [0, 4, 8])
        self.assertEqual(report.clip_id, "two_bone_chain.bvh")
        self.assertIn(("authorization", "Bearer t0k"), fake.metadata)

    def test_attempts_stop_at_max_attempts(self) -> None:
        fake = FakeStylizer(refusals=10)
        with cc.Client(self.serve(fake), retry=3) as client:
            with self.assertRaises(cc.RetryableError) as caught:
                client.analyze(NON_HUMANOID)
        self.assertEqual(fake.calls, 3)
        self.assertEqual(caught.exception.request_id, "call-3")


if __name__ == "__main__":
    unittest.main()
