# SPDX-License-Identifier: GPL-2.0-or-later
# (Blender add-ons must be GPL-compatible; see clients/blender/README.md.)
"""Analyze and Stylize: the active action of the active armature, exported
as BVH, sent to circumplex-server, and the answer shown or imported.

Every failure ends as one ERROR report and CANCELLED: the service's errors
(unreachable server, refused clip, deadline) and Blender's own (exporter,
importer); unexpected ones also print their traceback to the console.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import traceback
from typing import Any, Iterator, List, Tuple

import bpy

from . import bvh_io, service

# Timeline markers that Analyze placed (and replaces on the next run).
MARKER_PREFIX = "cx: "


def addon_preferences(context: bpy.types.Context) -> Any:
    """The add-on's preferences, or None when registered without being
    enabled as an add-on (e.g. register() called from a script)."""
    addon = context.preferences.addons.get(__package__)
    return addon.preferences if addon else None


def _client_path(context: bpy.types.Context) -> str:
    prefs = addon_preferences(context)
    return prefs.client_path if prefs else ""


def _timeout_s(context: bpy.types.Context) -> float:
    prefs = addon_preferences(context)
    return prefs.timeout_s if prefs else 120.0


def target_of(settings: Any) -> service.Target:
    if settings.target_mode == 'WORD':
        return settings.word.strip().lower()
    return (settings.valence, settings.arousal)


def target_label(settings: Any) -> str:
    """How the new action's name says the target: the word, or the point."""
    target = target_of(settings)
    if isinstance(target, str):
        return target
    return f"v{target[0]:+.2f}_a{target[1]:+.2f}"


@contextlib.contextmanager
def _object_mode(context: bpy.types.Context, obj: bpy.types.Object) -> Iterator[None]:
    """Object mode (the importer needs it) with obj active; afterwards obj
    active and selected again, in its mode."""
    mode = obj.mode
    if mode != 'OBJECT':
        bpy.ops.object.mode_set(mode='OBJECT')
    try:
        yield
    finally:
        for other in context.view_layer.objects:
            other.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        if mode != 'OBJECT':
            bpy.ops.object.mode_set(mode=mode)


class _ServiceOperator:
    """What Analyze and Stylize share: the poll, the checks and the errors."""

    what = ""

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        obj = context.object
        if obj is None or obj.type != 'ARMATURE':
            cls.poll_message_set("Select an armature")
            return False
        return True

    def execute(self, context: bpy.types.Context) -> set:
        obj = context.object
        action = obj.animation_data.action if obj.animation_data else None
        settings = obj.circumplex
        if action is None:
            return self._fail(settings, f"{self.what}: '{obj.name}' has no active action to send")
        if not action.fcurves:
            return self._fail(settings, f"{self.what}: action '{action.name}' has no keys")
        problem = self.check(settings)
        if problem:
            return self._fail(settings, problem)
        try:
            with tempfile.TemporaryDirectory(prefix="circumplex-blender-") as tmp:
                with _object_mode(context, obj):
                    frames = bvh_io.action_frames(action)
                    path = os.path.join(tmp, f"{bpy.path.clean_name(action.name)}.bvh")
                    bvh_io.export_action(context, obj, path, frames)
                    message = self.run(context, obj, action, frames, path, tmp)
        except service.ServiceError as e:
            return self._fail(settings, str(e))
        except Exception as e:  # Blender's exporter or importer: still a report
            traceback.print_exc()
            return self._fail(settings, f"{self.what}: {type(e).__name__}: {e}")
        settings.last_error = ""
        self.report({'INFO'}, message)
        return {'FINISHED'}

    def _fail(self, settings: Any, message: str) -> set:
        settings.last_error = message
        self.report({'ERROR'}, message)
        return {'CANCELLED'}

    def check(self, settings: Any) -> str:
        """What is wrong with the settings before any call ("": nothing)."""
        return ""

    def run(self, context: bpy.types.Context, obj: bpy.types.Object, action: bpy.types.Action,
            frames: Tuple[int, int], path: str, tmp: str) -> str:
        """The call on the exported clip at `path`; the INFO report's text."""
        raise NotImplementedError


def _runs(timeline: List[Tuple[float, float, float, str]], frame_start: int,
          fps: float) -> List[Tuple[int, str]]:
    """(first frame, word) wherever the windows' nearest word changes."""
    out: List[Tuple[int, str]] = []
    for time_s, _, _, word in timeline:
        if not out or out[-1][1] != word:
            out.append((frame_start + int(round(time_s * fps)), word))
    return out


class CIRCUMPLEX_OT_analyze(_ServiceOperator, bpy.types.Operator):
    """Send the active action to circumplex-server and show where it sits on
    the circumplex (valence, arousal, the nearest emotion word) and how that
    changes along the clip"""

    bl_idname = "circumplex.analyze"
    bl_label = "Analyze"
    bl_options = {'REGISTER'}
    what = "Analyze"

    def run(self, context, obj, action, frames, path, tmp):  # type: ignore[no-untyped-def]
        settings = obj.circumplex
        scene = context.scene
        result = service.analyze(path, scene.circumplex_server, _timeout_s(context),
                                 _client_path(context))
        settings.result_valence = result.valence
        settings.result_arousal = result.arousal
        settings.result_word = result.nearest_word
        settings.result_confidence = -1.0 if result.confidence is None else result.confidence
        settings.result_action = action.name
        fps = scene.render.fps / scene.render.fps_base
        runs = _runs(result.timeline, frames[0], fps)
        settings.timeline.clear()
        for frame, word in runs:
            item = settings.timeline.add()
            item.frame, item.word = frame, word
        if settings.mark_timeline:
            for marker in [m for m in scene.timeline_markers if m.name.startswith(MARKER_PREFIX)]:
                scene.timeline_markers.remove(marker)
            for frame, word in runs:
                scene.timeline_markers.new(MARKER_PREFIX + word, frame=frame)
        confidence = "" if result.confidence is None else f", confidence {result.confidence:.2f}"
        return (f"Analyze '{action.name}': valence {result.valence:+.2f}, arousal "
                f"{result.arousal:+.2f}: {result.nearest_word}{confidence}")


class CIRCUMPLEX_OT_stylize(_ServiceOperator, bpy.types.Operator):
    """Re-perform the active action towards the target emotion through
    circumplex-server: the answer becomes a new action <action>_<target> on
    this armature; the original action is kept"""

    bl_idname = "circumplex.stylize"
    bl_label = "Stylize"
    bl_options = {'REGISTER', 'UNDO'}
    what = "Stylize"

    def check(self, settings: Any) -> str:
        if settings.target_mode == 'WORD' and not target_of(settings):
            return "Stylize: type a target word (e.g. sad) or pick a valence and arousal"
        return ""

    def run(self, context, obj, action, frames, path, tmp):  # type: ignore[no-untyped-def]
        settings = obj.circumplex
        result = service.stylize(path, context.scene.circumplex_server, target_of(settings),
                                 settings.strength, _timeout_s(context), _client_path(context))
        answer = os.path.join(tmp, "stylized.bvh")
        with open(answer, "w", encoding="utf-8", newline="\n") as f:
            f.write(result.bvh_text)
        imported = bvh_io.import_armature(context, answer)
        try:
            new = bvh_io.transfer_action(imported, obj, f"{action.name}_{target_label(settings)}",
                                         frames[0])
        finally:
            bvh_io.remove_armature(imported)
        action.use_fake_user = True  # kept in the file although no longer assigned
        obj.animation_data.action = new
        start, end = bvh_io.action_frames(new)
        summary = result.summary
        return (f"Stylize: new action '{new.name}', frames {start}-{end} "
                f"(achieved {summary.achieved_word}, tempo {summary.tempo:.2f}); "
                f"'{action.name}' kept")


classes = (CIRCUMPLEX_OT_analyze, CIRCUMPLEX_OT_stylize)
