# SPDX-License-Identifier: GPL-2.0-or-later
# (Runs inside Blender, on its GPL API, like the add-on: clients/blender/README.md.)
"""The Blender add-on (clients/blender/circumplex_blender) against a real
circumplex-server on a loopback port, in headless Blender: installed from a
zip and enabled as a user would, the client found through the add-on's
preference, both operators run on the imported CMU sample, and failures
(a stopped server, an unknown word, no client) shown as reports.

bpy.ops turns an operator's ERROR report into a RuntimeError carrying the
report's text (and an exception inside the operator into one carrying the
traceback), so a failure test expects RuntimeError with our message and no
"Traceback", and checks that nothing changed (what CANCELLED means here:
no new action, the original still assigned).

Run by ctest (tests/blender/run.py addon_test.py), which sets
CIRCUMPLEX_SERVER_BINARY and CIRCUMPLEX_PYTHONPATH.
"""

import importlib.util
import math
import os
import sys
import tempfile
import unittest
import zipfile
from pathlib import Path

import bpy
from mathutils import Matrix

sys.path.insert(0, str(Path(__file__).resolve().parent))
import blender_support as bs  # noqa: E402

ADDON = "circumplex_blender"
ADDON_DIR = bs.SOURCE_DIR / "clients" / "blender" / ADDON
CLIENT_PATH = os.environ.get("CIRCUMPLEX_PYTHONPATH", "")


def install_addon(home: Path) -> None:
    """Preferences > Add-ons > Install... from a zip of the package, then
    enable it: into BLENDER_USER_SCRIPTS, which run.py points at a
    temporary folder."""
    archive = home / f"{ADDON}.zip"
    with zipfile.ZipFile(archive, "w") as z:
        for path in sorted(ADDON_DIR.rglob("*.py")):
            z.write(path, Path(ADDON) / path.relative_to(ADDON_DIR))
    bpy.ops.preferences.addon_install(filepath=str(archive), overwrite=True)
    bpy.ops.preferences.addon_enable(module=ADDON)


def frames_of(bvh_text: str) -> int:
    for line in bvh_text.splitlines():
        if line.startswith("Frames:"):
            return int(line.split()[1])
    raise AssertionError("no Frames: line")


class RecordingLayout:
    """Stands in for a panel's UILayout (headless Blender draws no UI):
    checks that every property, operator and icon the panel names exists,
    and keeps the labels' text."""

    ICONS = set(bpy.types.UILayout.bl_rna.functions["label"].parameters["icon"].enum_items.keys())

    def __init__(self, labels: list) -> None:
        self.labels = labels

    def prop(self, data, name: str, **_: object) -> None:  # type: ignore[no-untyped-def]
        assert name in data.bl_rna.properties, f"{data} has no property {name}"

    def operator(self, idname: str, icon: str = 'NONE', **_: object) -> None:
        category, name = idname.split(".")
        assert hasattr(getattr(bpy.ops, category), name), idname
        assert icon in self.ICONS, icon

    def label(self, text: str = "", icon: str = 'NONE', **_: object) -> None:
        assert icon in self.ICONS, icon
        self.labels.append((icon, text))

    def row(self, **_: object) -> "RecordingLayout":
        return self

    column = box = row


def panel_labels() -> list:
    labels: list = []
    sys.modules[ADDON].draw_settings(RecordingLayout(labels), bpy.context)
    return labels


class AddonTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        if not os.environ.get("CIRCUMPLEX_SERVER_BINARY"):
            raise unittest.SkipTest("CIRCUMPLEX_SERVER_BINARY is not set (run with ctest)")
        if not CLIENT_PATH:
            raise unittest.SkipTest("CIRCUMPLEX_PYTHONPATH is not set (run with ctest)")
        cls.tmp = tempfile.TemporaryDirectory(prefix="circumplex-blender-addon-")
        cls.home = Path(cls.tmp.name)
        bs.reset_scene()
        install_addon(cls.home)
        module = sys.modules[ADDON]
        assert Path(module.__file__).is_relative_to(os.environ["BLENDER_USER_SCRIPTS"]), \
            module.__file__
        # The add-on finds the client through its preference here, not the
        # environment variable (the other way it has).
        os.environ.pop("CIRCUMPLEX_PYTHONPATH", None)
        cls.server = bs.support.ServerProcess()
        bpy.context.scene.circumplex_server = cls.server.address
        cls.obj = bs.import_bvh(bs.support.SAMPLE)  # the scene at the sample's 120 fps
        cls.original = cls.obj.animation_data.action
        # The test's own client, for the expected answers.
        for path in reversed(CLIENT_PATH.split(os.pathsep)):
            sys.path.insert(0, path)
        import circumplex_client
        cls.cx = circumplex_client

    @classmethod
    def tearDownClass(cls) -> None:
        cls.server.stop()
        cls.tmp.cleanup()

    def setUp(self) -> None:
        prefs = bpy.context.preferences.addons[ADDON].preferences
        prefs.client_path = CLIENT_PATH
        obj = self.obj
        if obj.mode != 'OBJECT':
            bpy.ops.object.mode_set(mode='OBJECT')
        for other in bpy.context.view_layer.objects:
            other.select_set(False)
        obj.select_set(True)
        bpy.context.view_layer.objects.active = obj
        # Back to the original action, from the rest pose: Blender keeps
        # the last value of a channel the new action keyed and the original
        # does not.
        for pose_bone in obj.pose.bones:
            pose_bone.matrix_basis = Matrix.Identity(4)
        obj.animation_data.action = self.original
        settings = obj.circumplex
        settings.target_mode, settings.word, settings.strength = 'WORD', "sad", 1.0
        bpy.context.scene.circumplex_server = self.server.address

    def export_original(self) -> Path:
        """The original action through Blender's exporter, as the add-on sends it."""
        path = self.home / "original.bvh"
        start, end = bs.action_frames(self.original)
        assigned = self.obj.animation_data.action
        self.obj.animation_data.action = self.original
        try:
            bpy.ops.export_anim.bvh(filepath=str(path), frame_start=start, frame_end=end)
        finally:
            self.obj.animation_data.action = assigned
        return path

    def assert_refused(self, operator, *needles: str) -> str:  # type: ignore[no-untyped-def]
        actions, objects = set(bpy.data.actions), set(bpy.data.objects)
        with self.assertRaises(RuntimeError) as caught:
            operator()
        message = str(caught.exception)
        for needle in needles:
            self.assertIn(needle, message)
        self.assertNotIn("Traceback", message)
        self.assertTrue(message.startswith("Error: "), message)  # an ERROR report
        self.assertEqual(actions, set(bpy.data.actions))
        self.assertEqual(objects, set(bpy.data.objects))
        self.assertEqual(self.original, self.obj.animation_data.action)
        self.assertIn(needles[0], self.obj.circumplex.last_error)
        self.assertIn('ERROR', [icon for icon, _ in panel_labels()])  # the panel shows it too
        print(f"  report: {message.strip()}", file=sys.stderr)
        return message

    def test_analyze(self) -> None:
        self.assertEqual({'FINISHED'}, bpy.ops.circumplex.analyze())
        settings = self.obj.circumplex
        with self.cx.Client(self.server.address) as client:
            expected, = client.analyze(self.export_original())
        self.assertEqual(expected.nearest_word, settings.result_word)
        self.assertAlmostEqual(expected.point.valence, settings.result_valence, places=4)
        self.assertAlmostEqual(expected.point.arousal, settings.result_arousal, places=4)
        self.assertLessEqual(math.hypot(settings.result_valence, settings.result_arousal), 1.0)
        self.assertEqual(self.original.name, settings.result_action)
        self.assertGreaterEqual(len(settings.timeline), 1)
        markers = [m for m in bpy.context.scene.timeline_markers if m.name.startswith("cx: ")]
        self.assertEqual([(r.frame, "cx: " + r.word) for r in settings.timeline],
                         [(m.frame, m.name) for m in markers])
        start, end = bs.action_frames(self.original)
        self.assertTrue(all(start <= m.frame <= end for m in markers))
        self.assertEqual("", settings.last_error)
        texts = " | ".join(text for _, text in panel_labels())
        self.assertIn(f"'{self.original.name}': {expected.nearest_word}", texts)
        self.assertIn(f"valence {expected.point.valence:+.2f}", texts)
        self.assertIn(f"from frame {settings.timeline[0].frame}: {settings.timeline[0].word}",
                      texts)

    def test_stylize_word(self) -> None:
        """A new action <action>_sad on the same armature: the server's
        frames, every bone, the server's poses; the original kept."""
        bones = {b.name for b in self.obj.data.bones}
        self.assertEqual({'FINISHED'}, bpy.ops.circumplex.stylize())
        new = self.obj.animation_data.action
        self.assertEqual(f"{self.original.name}_sad", new.name)
        self.assertIn(self.original.name, bpy.data.actions)
        self.assertTrue(self.original.use_fake_user)
        self.assertEqual(1, sum(o.type == 'ARMATURE' for o in bpy.data.objects))
        with self.cx.Client(self.server.address) as client:
            expected = client.stylize(self.export_original(), to="sad")
        frames = frames_of(expected.bvh_text)
        rate = bpy.context.scene.render.fps / bpy.context.scene.render.fps_base
        self.assertEqual(frames, round(expected.summary.output_duration_s * rate) + 1)
        start, _ = bs.action_frames(self.original)
        self.assertEqual((start, start + frames - 1), bs.action_frames(new))
        self.assertEqual(frames, bs.key_count(new))
        self.assertEqual(bones, {g.name for g in new.groups})
        self.assertEqual([], bs.non_finite_curves(new))
        self.assert_same_poses(new, expected.bvh_text)
        self.assertEqual("", self.obj.circumplex.last_error)

    def assert_same_poses(self, new, bvh_text: str) -> None:  # type: ignore[no-untyped-def]
        """The armature playing `new` poses every joint where the server's
        clip, imported on its own (no axis change: the add-on sent armature
        space), puts it: the move onto the original's bone rolls is exact."""
        answer = self.home / "answer.bvh"
        answer.write_text(bvh_text, encoding="utf-8")
        reference = bs.import_bvh(answer, axis_forward='Y', axis_up='Z', update_scene_fps=False,
                                  update_scene_duration=False)
        try:
            scene = bpy.context.scene
            start, end = bs.action_frames(new)
            size = max(b.head_local.length for b in self.obj.data.bones)
            for frame in (start, (start + end) // 2, end):
                scene.frame_set(frame)
                for bone in self.obj.pose.bones:
                    other = reference.pose.bones[bone.name]
                    pairs = [(bone.head, other.head)]  # every joint
                    if not bone.children:  # and every End Site (a joint's tail
                        pairs.append((bone.tail, other.tail))  # is its child's head)
                    for ours, theirs in pairs:
                        self.assertLess((ours - theirs).length, 1e-3 * size,
                                        f"{bone.name} at frame {frame}")
        finally:
            action = reference.animation_data.action
            data = reference.data
            bpy.data.objects.remove(reference)
            bpy.data.armatures.remove(data)
            bpy.data.actions.remove(action)
            bpy.context.view_layer.objects.active = self.obj

    def test_stylize_point_from_pose_mode(self) -> None:
        settings = self.obj.circumplex
        settings.target_mode, settings.valence, settings.arousal = 'POINT', 0.6, 0.6
        settings.strength = 0.5
        panel_labels()  # the panel's valence/arousal form draws
        bpy.ops.object.mode_set(mode='POSE')
        self.assertEqual({'FINISHED'}, bpy.ops.circumplex.stylize())
        self.assertEqual('POSE', self.obj.mode)
        new = self.obj.animation_data.action
        self.assertEqual(f"{self.original.name}_v+0.60_a+0.60", new.name)
        self.assertGreater(bs.key_count(new), 1)
        self.assertEqual([], bs.non_finite_curves(new))

    def test_stopped_server_is_a_report(self) -> None:
        stopped = bs.support.ServerProcess()
        address = stopped.address
        stopped.stop()
        bpy.context.scene.circumplex_server = address
        for operator in (bpy.ops.circumplex.stylize, bpy.ops.circumplex.analyze):
            with self.subTest(operator.idname_py()):
                self.assert_refused(operator, f"cannot reach circumplex-server at {address}")

    def test_unknown_word_is_a_report(self) -> None:
        self.obj.circumplex.word = "flibbertigibbet"
        self.assert_refused(bpy.ops.circumplex.stylize, "refused the clip",
                            "INVALID_ARGUMENT")

    def test_no_action_is_a_report(self) -> None:
        self.obj.animation_data.action = None
        self.original, saved = None, self.original  # what assert_refused compares
        try:
            self.assert_refused(bpy.ops.circumplex.stylize, "has no active action")
        finally:
            self.original = saved

    def test_missing_client_is_a_report(self) -> None:
        """Without the preference (or CIRCUMPLEX_PYTHONPATH) the client is
        not found, and the report says where to point it."""
        saved_path, saved_modules = list(sys.path), dict(sys.modules)
        client_dirs = {os.path.abspath(p) for p in CLIENT_PATH.split(os.pathsep) if p}
        sys.path[:] = [p for p in sys.path if os.path.abspath(p) not in client_dirs]
        for name in list(sys.modules):
            if name.split(".")[0] in ("circumplex_client", "circumplex") or \
                    name.startswith("google.rpc"):
                del sys.modules[name]
        try:
            if importlib.util.find_spec("circumplex_client") is not None:
                self.skipTest("circumplex_client is importable without the preference here")
            bpy.context.preferences.addons[ADDON].preferences.client_path = ""
            self.assert_refused(bpy.ops.circumplex.analyze,
                                "cannot import the circumplex Python client",
                                "CIRCUMPLEX_PYTHONPATH")
        finally:
            sys.path[:] = saved_path
            sys.modules.update(saved_modules)


if __name__ == "__main__":
    bs.run_module(__name__)
