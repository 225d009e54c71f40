# SPDX-License-Identifier: GPL-2.0-or-later
# (Runs inside Blender, on its GPL API, like the add-on: clients/blender/README.md.)
"""Edited clips import into a real DCC: one clip of every rig we test with,
stylised by circumplex-offline (its --json summary gives the frames) and by
a real circumplex-server (return_bvh_text, through the Python client), each
result imported with Blender's own BVH importer and checked: the input's
bones (names, count, order), the input's frame rate, the frame count the
summary reported, no NaN in any fcurve, the root (and, under a floor-level
root, the pelvis) within the input's height range.

And the checks themselves: broken copies of an edited clip must fail them,
each for its own reason.

Run in headless Blender by ctest (tests/blender/run.py import_test.py);
CIRCUMPLEX_OFFLINE_BINARY, CIRCUMPLEX_SERVER_BINARY and
CIRCUMPLEX_PYTHONPATH (the Python client and its stubs) come from ctest.
Clips other than the shipped CMU sample come from CIRCUMPLEX_DATA_DIR
(default ../shared/data) and skip, saying so, when it is absent.
"""

import json
import os
import re
import subprocess
import sys
import tempfile
import time
import unittest
from pathlib import Path
from typing import Dict, Optional

sys.path.insert(0, str(Path(__file__).resolve().parent))
import blender_support as bs  # noqa: E402

for _path in reversed(os.environ.get("CIRCUMPLEX_PYTHONPATH", "").split(os.pathsep)):
    if _path and _path not in sys.path:
        sys.path.insert(0, _path)

# (name, the clip's path under the data folder or None for the sample, target)
CLIPS = (
    ("cmu_sample", None, "sad"),  # samples/131_01.bvh: 31 joints, 120 Hz, CMU units
    ("cmu_metres", ("cmu-131", "131_03_scaled_metres.bvh"), "sad"),  # the same rig in metres
    ("bandai1_walk", ("bandai-namco-1", "bvh", "dataset-1_walk_normal_001.bvh"), "sad"),
    ("bandai2_dev_walk", ("bandai-namco-2-dev", "bvh",
                          "dataset-2_walk-turn-left_normal_001.bvh"), "angry"),
)


def clip_path(parts: Optional[tuple]) -> Path:
    if parts is None:
        return bs.support.SAMPLE
    path = bs.data_clip(*parts)
    if path is None:
        raise unittest.SkipTest(f"{bs.support.data_dir().joinpath(*parts)} is absent "
                                "(set CIRCUMPLEX_DATA_DIR to the shared data)")
    return path


def bundle() -> str:
    return os.environ.get("CIRCUMPLEX_TEST_BUNDLE") or str(bs.SOURCE_DIR / "models" /
                                                           "default.bundle")


def offline_stylize(source: Path, target: str, out: Path) -> int:
    """circumplex-offline stylize SOURCE --to TARGET -o OUT --json; the
    frames its summary reports."""
    binary = os.environ.get("CIRCUMPLEX_OFFLINE_BINARY")
    if not binary:
        raise unittest.SkipTest("CIRCUMPLEX_OFFLINE_BINARY is not set (run the tests with ctest)")
    env = {k: v for k, v in os.environ.items() if not k.startswith("CIRCUMPLEX_")}
    run = subprocess.run([binary, "stylize", str(source), "--to", target, "-o", str(out),
                          "--json", "--model", bundle()],
                         capture_output=True, text=True, env=env, timeout=120)
    if run.returncode != 0:
        raise AssertionError(f"circumplex-offline stylize {source.name} exited "
                             f"{run.returncode}: {run.stderr}")
    return int(json.loads(run.stdout)["frames"])


class ImportTest(unittest.TestCase):
    server: Optional[bs.support.ServerProcess] = None
    profiles: Dict[Path, bs.Profile] = {}

    @classmethod
    def setUpClass(cls) -> None:
        cls.tmp = tempfile.TemporaryDirectory(prefix="circumplex-blender-import-")
        cls.out = Path(cls.tmp.name)

    @classmethod
    def tearDownClass(cls) -> None:
        if cls.server is not None:
            cls.server.stop()
        cls.tmp.cleanup()

    @classmethod
    def client_server(cls) -> str:
        """A circumplex-server on a loopback port, started on first use."""
        if cls.server is None:
            start = time.monotonic()
            cls.server = bs.support.ServerProcess()
            print(f"server at {cls.server.address} in {time.monotonic() - start:.2f} s",
                  file=sys.stderr)
        return cls.server.address

    def profile(self, path: Path) -> bs.Profile:
        if path not in self.profiles:
            self.profiles[path] = bs.profile(path)
        return self.profiles[path]

    def assert_imports(self, output: Path, source: Path, frames: int) -> None:
        problems = bs.check_import(output, self.profile(source), frames)
        self.assertEqual([], problems, f"{output.name} (from {source.name})")
        print(f"  {output.name}: {frames} frames, {len(self.profile(source).bones)} bones, "
              f"{self.profile(source).rate_hz:.3f} Hz", file=sys.stderr)

    def check_offline(self, parts: Optional[tuple], target: str, name: str) -> None:
        source = clip_path(parts)
        out = self.out / f"{name}_offline_{target}.bvh"
        self.assert_imports(out, source, offline_stylize(source, target, out))

    def check_server(self, parts: Optional[tuple], target: str, name: str) -> None:
        source = clip_path(parts)
        import circumplex_client  # CIRCUMPLEX_PYTHONPATH
        with circumplex_client.Client(self.client_server(), deadline_s=120) as client:
            result = client.stylize(source, to=target)
        out = self.out / f"{name}_server_{target}.bvh"
        out.write_text(result.bvh_text, encoding="utf-8")
        # The summary's output duration is (frames - 1) * frame time, the
        # input's frame time.
        frames = round(result.summary.output_duration_s * self.profile(source).rate_hz) + 1
        self.assert_imports(out, source, frames)

    def test_broken_outputs_fail_the_checks(self) -> None:
        """An edited clip, cut to 120 frames, passes; each broken copy fails
        for its own reason only."""
        source = bs.support.SAMPLE
        edited = self.out / "sample_offline_sad.bvh"
        offline_stylize(source, "sad", edited)
        text = edited.read_text(encoding="utf-8")
        head, motion = text.split("Frame Time:", 1)
        frame_time, *lines = motion.strip("\n").split("\n")
        lines = lines[:120]
        head = re.sub(r"Frames:\s*\d+", "Frames: 120", head)

        def write(name: str, head: str = head, frame_time: str = frame_time,
                  lines: list = lines) -> Path:
            path = self.out / f"broken_{name}.bvh"
            path.write_text(head + "Frame Time:" + frame_time + "\n" + "\n".join(lines) + "\n",
                            encoding="utf-8")
            return path

        root_channels = re.search(r"ROOT[^{]*\{\s*OFFSET[^\n]*\n\s*CHANNELS\s+\d+([^\n]*)",
                                  head).group(1).split()
        y = root_channels.index("Yposition")
        profile = self.profile(source)
        top = max(high for _, high in profile.heights.values())
        lifted = []
        for line in lines:  # the root 60% of its top height higher
            values = line.split()
            values[y] = f"{float(values[y]) + 0.6 * top:.6f}"
            lifted.append(" ".join(values))
        nan_rotation, nan_position = list(lines), list(lines)
        values = nan_rotation[60].split()
        values[len(root_channels)] = "nan"  # the first joint's first channel
        nan_rotation[60] = " ".join(values)
        values = nan_position[60].split()
        values[y] = "nan"  # the root's height
        nan_position[60] = " ".join(values)
        cases = {
            "control": (write("control"), set()),
            "nan_rotation": (write("nan_rotation", lines=nan_rotation), {"nan"}),
            "nan_position": (write("nan_position", lines=nan_position), {"nan"}),
            "renamed_bone": (write("renamed_bone", head=head.replace("JOINT LeftKnee",
                                                                      "JOINT LeftKneeX")),
                             {"bones"}),
            "fewer_frames": (write("fewer_frames", head=head.replace("Frames: 120",
                                                                      "Frames: 119"),
                                   lines=lines[:119]), {"frames"}),
            "frame_rate": (write("frame_rate", frame_time=" 0.0333333"), {"rate"}),
            "root_height": (write("root_height", lines=lifted), {"height"}),
        }
        for name, (path, expected) in cases.items():
            with self.subTest(name):
                problems = bs.check_import(path, profile, 120)
                self.assertEqual(expected, {p.kind for p in problems}, problems)


def _add(kind: str, name: str, parts: Optional[tuple], target: str) -> None:
    def test(self: ImportTest) -> None:
        getattr(self, f"check_{kind}")(parts, target, name)

    by = "circumplex-offline" if kind == "offline" else "the server"
    test.__doc__ = f"{name} -> {target} by {by}"
    setattr(ImportTest, f"test_{kind}_{name}", test)


for _name, _parts, _target in CLIPS:
    _add("offline", _name, _parts, _target)
    _add("server", _name, _parts, _target)

if __name__ == "__main__":
    bs.run_module(__name__)
