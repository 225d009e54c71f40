"""The client against a real circumplex-server on clips of the shared data
set (Bandai-Namco, 30 Hz): several files, batching, stylize. Skipped as a
whole (ctest shows "Skipped") when the data is absent."""

from __future__ import annotations

import unittest
from typing import List

import circumplex_client as cc
from support import ServerTest, assert_in_disk, bandai_clip

WALK = "dataset-1_walk_normal_002.bvh"


class RealClipsTest(ServerTest):
    SERVER_FLAGS = ("--workers", "2")

    @classmethod
    def setUpClass(cls) -> None:
        bandai_clip(WALK)  # skips before starting a server when the data is absent
        super().setUpClass()

    def setUp(self) -> None:
        self.client = cc.Client(self.server.address, deadline_s=120)
        self.addCleanup(self.client.close)

    def test_parse(self) -> None:
        clip = cc.read_bvh(bandai_clip(WALK))
        self.assertEqual(clip.joints[0].name, "joint_Root")
        self.assertEqual(len(clip.values), clip.num_frames * clip.num_channels)
        self.assertAlmostEqual(clip.frame_time_s, 1 / 30, places=5)

    def test_analyze_real_clips_one_call_each(self) -> None:
        names = [WALK, "dataset-1_bow_angry_001.bvh", "dataset-1_run_normal_001.bvh"]
        paths = [bandai_clip(n) for n in names]
        reports = cc.analyze(paths, server=self.client)
        self.assertEqual([r.clip_id for r in reports], names)
        for path, report in zip(paths, reports):
            self.assertEqual(report.source_frames, cc.read_bvh(path).num_frames)
            self.assertAlmostEqual(report.source_rate_hz, 30, delta=0.01)
            assert_in_disk(self, report.point)
            self.assertNotEqual(report.nearest_word, "")

    def test_batch_size_does_not_change_the_analysis(self) -> None:
        clip = cc.read_bvh(bandai_clip(WALK))
        one, = self.client.analyze(clip, frames_per_batch=clip.num_frames)
        # 7 frames per batch: several batches, the last one short.
        self.assertGreater(clip.num_frames % 7, 0)
        split, = self.client.analyze(clip, frames_per_batch=7)
        self.assertEqual(split.point, one.point)
        self.assertEqual(list(split.timeline), list(one.timeline))
        self.assertEqual(list(split.cluster_occupancy), list(one.cluster_occupancy))

    def test_stylize_returns_bvh_of_the_same_skeleton(self) -> None:
        path = bandai_clip(WALK)
        source = cc.read_bvh(path)
        progress: List[cc.pb.Progress] = []
        result = self.client.stylize(path, to="sad", on_progress=progress.append)
        self.assertTrue(result.request_id)
        self.assertGreater(len(progress), 0)
        self.assertTrue(all(0 <= p.fraction <= 1 for p in progress))
        edited = cc.parse_bvh(result.bvh_text, "<stylized>")
        self.assertEqual(edited.joint_names, source.joint_names)
        self.assertEqual([j.channels for j in edited.joints], [j.channels for j in source.joints])
        self.assertAlmostEqual(edited.frame_time_s, source.frame_time_s, places=6)
        s = result.summary
        self.assertEqual(s.target_word, "sad")
        assert_in_disk(self, s.achieved)
        # The tempo rule changes the duration by 1 / tempo; frames follow.
        self.assertAlmostEqual(s.output_duration_s, s.input_duration_s / s.tempo, delta=1.5 *
                               source.frame_time_s)
        self.assertAlmostEqual((edited.num_frames - 1) * edited.frame_time_s, s.output_duration_s,
                               delta=1e-3)
        self.assertAlmostEqual((edited.num_frames - 1) / (source.num_frames - 1), 1 / s.tempo,
                               delta=1.5 / (source.num_frames - 1))


if __name__ == "__main__":
    unittest.main()
