"""Retries on a full server: one worker, no queue, and a Stylize call that
holds the only place.

A call holds its worker place from its header on (server/README.md, "Limits
a stranger controls"), so the blocking Stylize sends its header, then waits
for the test before it sends its frames: the server stays full exactly as
long as the test needs, however fast or slow the machine is, and the work
then runs as an ordinary stylize.
"""

from __future__ import annotations

import threading
import time
import unittest
from typing import Iterator, List, Tuple

import grpc

import circumplex_client as cc
from circumplex_client._stubs import stylizer_pb2_grpc
from support import SAMPLE, ServerTest


class QueueFullTest(ServerTest):
    SERVER_FLAGS = ("--workers", "1", "--queue-length", "0")

    def start_blocker(self) -> Tuple[threading.Event, threading.Thread, List[object]]:
        """A Stylize in a thread that holds the worker until release is set;
        its outcome (the summary or the error) lands in the list. Returns
        once the header is out and the server had a moment to admit it."""
        release, header_sent = threading.Event(), threading.Event()
        outcome: List[object] = []
        clip = cc.read_bvh(SAMPLE)
        header = cc.pb.StylizeHeader(target_word="sad", return_bvh_text=True)
        header.clip.CopyFrom(cc.pb.ClipHeader(clip_id="blocker",
                                              skeleton=cc.skeleton_message(clip),
                                              frame_time_s=clip.frame_time_s,
                                              num_frames=clip.num_frames))

        def requests() -> Iterator[cc.pb.StylizeRequest]:
            yield cc.pb.StylizeRequest(header=header)
            header_sent.set()  # gRPC asks for the next message once the header is out
            release.wait(25)  # under the server's 30 s stream idle limit
            for batch in cc.frame_batches(clip):
                yield cc.pb.StylizeRequest(frames=batch)

        def run() -> None:
            options = [("grpc.max_receive_message_length", 64 << 20)]
            with grpc.insecure_channel(self.server.address, options=options) as channel:
                try:
                    responses = stylizer_pb2_grpc.StylizerServiceStub(channel).Stylize(requests(),
                                                                                timeout=120)
                    outcome.extend(r.summary for r in responses if r.HasField("summary"))
                except grpc.RpcError as e:
                    outcome.append(e)

        thread = threading.Thread(target=run, daemon=True)
        thread.start()
        self.addCleanup(thread.join, 120)
        self.addCleanup(release.set)  # also when an assertion fails first
        header_sent.wait(30)
        time.sleep(0.2)
        return release, thread, outcome

    def hold_the_worker(self) -> Tuple[threading.Event, threading.Thread, List[object],
                                       cc.CircumplexError]:
        """Starts a blocker and returns it with the refusal of a probe call
        without retries. A probe that got in first (the server had not yet
        seen the blocker's header, or its last call's place was still held)
        means another try."""
        with cc.Client(self.server.address, deadline_s=60) as probe:  # 1 attempt
            for _ in range(5):
                release, thread, outcome = self.start_blocker()
                try:
                    probe.analyze(SAMPLE)
                except cc.RetryableError as e:
                    if not outcome:  # the blocker holds the place
                        return release, thread, outcome, e
                release.set()
                thread.join(120)
        self.fail("the server never refused a call while a Stylize held its only worker")

    def assertQueueFull(self, error: cc.CircumplexError) -> None:
        self.assertIsInstance(error, cc.RetryableError)
        self.assertEqual(error.code, grpc.StatusCode.RESOURCE_EXHAUSTED, str(error))
        self.assertEqual(error.reason, "QUEUE_FULL")
        self.assertEqual(error.retry_delay, 0.2)
        self.assertTrue(error.request_id)

    def test_without_retries_the_refusal_is_raised(self) -> None:
        release, thread, outcome, refusal = self.hold_the_worker()
        self.assertQueueFull(refusal)
        release.set()
        thread.join(120)
        self.assertEqual(len(outcome), 1)
        self.assertIsInstance(outcome[0], cc.pb.StylizeSummary, outcome)

    def test_retries_succeed_once_the_worker_is_free(self) -> None:
        release, thread, outcome, _ = self.hold_the_worker()
        refusals: List[cc.CircumplexError] = []

        def on_retry(error: cc.CircumplexError, attempt: int, delay: float) -> None:
            refusals.append(error)
            self.assertEqual(attempt, len(refusals))
            if attempt == 2:
                release.set()  # the blocker may finish: a later attempt can succeed

        policy = cc.RetryPolicy(max_attempts=30, initial_backoff_s=0.05, max_backoff_s=0.5)
        with cc.Client(self.server.address, retry=policy, on_retry=on_retry,
                       deadline_s=120) as client:
            start = time.monotonic()
            report, = client.analyze(SAMPLE)
            elapsed = time.monotonic() - start
        self.assertEqual(report.source_frames, 994)
        self.assertGreaterEqual(len(refusals), 2)  # attempts: len(refusals) + 1
        for error in refusals:
            self.assertQueueFull(error)
        print(f"\n  succeeded at attempt {len(refusals) + 1} after {elapsed:.2f} s", flush=True)
        thread.join(120)
        self.assertIsInstance(outcome[0], cc.pb.StylizeSummary, outcome)


if __name__ == "__main__":
    unittest.main()
