# SPDX-License-Identifier: GPL-2.0-or-later
# (Runs inside Blender, on its GPL API, like the add-on: clients/blender/README.md.)
"""What the Blender tests share, inside headless Blender: importing a BVH
file with Blender's own importer, measuring the armature it makes, and the
checks an edited clip must pass there.

The checks do not use the add-on: they prove that our files import into a
stock Blender as an animator would import them (File > Import > BVH,
default axes, "Update Scene FPS" on).
"""

from __future__ import annotations

import importlib.util
import math
import os
import sys
import unittest
from pathlib import Path
from typing import Dict, List, NamedTuple, Optional, Sequence, Tuple

import addon_utils
import bpy

SOURCE_DIR = Path(os.environ.get("CIRCUMPLEX_SOURCE_DIR") or Path(__file__).resolve().parents[2])
# The Python client's test support (ServerProcess, data_dir, SAMPLE), shared
# rather than copied: it needs no bpy and runs in Blender's Python too.
sys.path.insert(0, str(SOURCE_DIR / "clients" / "python" / "tests"))
import support  # noqa: E402  (clients/python/tests/support.py)

# Root height: how far outside the input's range an edited clip may go, as
# a share of the input's top root (or pelvis) height. The edit lowers or
# raises the pelvis a little (about 1% in the clips tested: a sad or proud
# posture), never by this much.
HEIGHT_TOLERANCE = 0.10


def _load_addon_bvh_io():  # type: ignore[no-untyped-def]
    """The add-on's bvh_io module, loaded from its file alone: the checks
    share its one workaround (open_without_universal_newlines) without
    importing the add-on package, which would register nothing here but
    would pull in its client and operators."""
    path = SOURCE_DIR / "clients" / "blender" / "circumplex_blender" / "bvh_io.py"
    spec = importlib.util.spec_from_file_location("circumplex_blender_bvh_io", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    return module


# Debian's Blender 3.4 runs Python 3.11, whose open() refuses the 'rU' mode
# that Blender 3.4's BVH importer asks for; the add-on's bvh_io drops the
# 'U' while importing, and the checks import through the same wrapper.
open_without_universal_newlines = _load_addon_bvh_io().open_without_universal_newlines


class BvhText(NamedTuple):
    """What the file says about itself, read as text."""
    joints: List[str]
    frames: int  # the MOTION section's "Frames:" line
    motion_lines: int  # frame lines actually there
    frame_time_s: float
    # Frame values that are NaN or infinite. Blender's importer does not
    # keep every such value: a NaN rotation comes out of its Euler ->
    # matrix -> Euler conversion as 0, so the fcurves alone would not show it.
    non_finite: int


def read_bvh_text(path: Path) -> BvhText:
    joints: List[str] = []
    frames, frame_time, motion_lines, in_motion, non_finite = -1, float("nan"), 0, False, 0
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            words = line.split()
            if not words:
                continue
            if in_motion:
                motion_lines += 1
                non_finite += sum(not math.isfinite(float(w)) for w in words)
            elif words[0] in ("ROOT", "JOINT") and len(words) > 1:
                joints.append("_".join(words[1:]))  # as the importer names bones
            elif words[0] == "Frames:":
                frames = int(words[1])
            elif words[0] == "Frame" and len(words) > 2 and words[1] == "Time:":
                frame_time = float(words[2])
                in_motion = True
    return BvhText(joints, frames, motion_lines, frame_time, non_finite)


def reset_scene() -> None:
    """An empty scene at Blender's default 24 fps, so a checked import must
    set the rate itself."""
    bpy.ops.wm.read_homefile(use_factory_startup=True, use_empty=True)
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 24, 1.0


def import_bvh(path: Path, **options: object) -> bpy.types.Object:
    """Blender's BVH importer with its defaults (Y up, -Z forward, scale 1,
    from frame 1) and the scene's rate set from the file; the new armature."""
    if not addon_utils.check("io_anim_bvh")[1]:
        addon_utils.enable("io_anim_bvh", default_set=True)
    before = set(bpy.data.objects)
    settings = dict(filepath=str(path), update_scene_fps=True, update_scene_duration=True)
    settings.update(options)
    with open_without_universal_newlines():
        result = bpy.ops.import_anim.bvh(**settings)
    if result != {'FINISHED'}:
        raise RuntimeError(f"import_anim.bvh({path}) returned {result}")
    new = [o for o in bpy.data.objects if o not in before and o.type == 'ARMATURE']
    if len(new) != 1:
        raise RuntimeError(f"importing {path} made {len(new)} armatures")
    return new[0]


def action_frames(action: bpy.types.Action) -> Tuple[int, int]:
    start, end = action.frame_range
    return int(round(start)), int(round(end))


def key_count(action: bpy.types.Action) -> int:
    """Keys of the action's fcurves (all the same: one key per frame)."""
    counts = {len(c.keyframe_points) for c in action.fcurves}
    return counts.pop() if len(counts) == 1 else -1


def non_finite_curves(action: bpy.types.Action) -> List[str]:
    """'data_path[index]' of every fcurve with a NaN or infinite key."""
    bad = []
    for curve in action.fcurves:
        co = [0.0] * (2 * len(curve.keyframe_points))
        curve.keyframe_points.foreach_get("co", co)
        if not all(math.isfinite(v) for v in co):
            bad.append(f"{curve.data_path}[{curve.array_index}]")
    return bad


def root_bones(obj: bpy.types.Object) -> List[bpy.types.Bone]:
    return [b for b in obj.data.bones if b.parent is None]


def heights(obj: bpy.types.Object, bones: Sequence[str]) -> Dict[str, Tuple[float, float]]:
    """Per bone (of those obj has), the lowest and highest world Z of its
    head over the action's frames, the scene evaluated frame by frame
    (NaN when a frame's is not finite)."""
    scene = bpy.context.scene
    start, end = action_frames(obj.animation_data.action)
    present = [name for name in bones if name in obj.pose.bones]
    zs: Dict[str, List[float]] = {name: [] for name in present}
    world = obj.matrix_world
    for frame in range(start, end + 1):
        scene.frame_set(frame)
        for name in present:
            zs[name].append((world @ obj.pose.bones[name].head).z)
    return {name: (min(z), max(z)) if all(math.isfinite(v) for v in z) else (math.nan, math.nan)
            for name, z in zs.items()}


class Profile(NamedTuple):
    """An input clip as Blender imports it."""
    path: Path
    bones: List[str]  # in the armature's order
    rate_hz: float  # 1 / the file's frame time
    heights: Dict[str, Tuple[float, float]]


def profile(path: Path) -> Profile:
    """The input imported: its bones, rate, and the height range of its
    root, or of the root's children when the root never rises (the
    Bandai-Namco rigs have a reference root on the floor under the pelvis)."""
    reset_scene()
    obj = import_bvh(path)
    text = read_bvh_text(path)
    bones = [b.name for b in obj.data.bones]
    roots = root_bones(obj)
    ranges = heights(obj, [b.name for b in roots])
    if all(high - low == 0 for low, high in ranges.values()):
        ranges.update(heights(obj, [c.name for r in roots for c in r.children]))
    return Profile(path, bones, 1.0 / text.frame_time_s, ranges)


class Problem(NamedTuple):
    kind: str  # import, bones, rate, frames, nan, height
    message: str


def check_import(output: Path, source: Profile, expected_frames: int) -> List[Problem]:
    """Everything wrong with `output` (an edit of source's clip, which its
    summary says has expected_frames frames) once imported in Blender."""
    problems: List[Problem] = []
    reset_scene()
    try:
        obj = import_bvh(output)
    except Exception as e:  # a file the importer cannot read is a finding
        return [Problem("import", f"{output.name} does not import: {type(e).__name__}: {e}")]
    scene = bpy.context.scene
    bones = [b.name for b in obj.data.bones]
    if bones != source.bones:
        missing = sorted(set(source.bones) - set(bones))
        extra = sorted(set(bones) - set(source.bones))
        problems.append(Problem("bones", f"{len(bones)} bones, the input has "
                                         f"{len(source.bones)}; missing {missing}, extra {extra}"
                                         if missing or extra else "bones in another order"))
    rate = scene.render.fps / scene.render.fps_base
    if not math.isclose(rate, source.rate_hz, rel_tol=1e-3):
        problems.append(Problem("rate", f"scene at {rate:.4f} fps ({scene.render.fps} / "
                                        f"{scene.render.fps_base:.6f}), the input at "
                                        f"{source.rate_hz:.4f} Hz"))
    action = obj.animation_data.action if obj.animation_data else None
    if action is None:
        return problems + [Problem("frames", "no action imported")]
    start, end = action_frames(action)
    text = read_bvh_text(output)
    # The importer keys BVH frame i at start + i, so N frames make the
    # range 1..N; "Frames:" must say N too.
    if (end - start + 1, key_count(action), text.frames) != (expected_frames,) * 3:
        problems.append(Problem("frames", f"action frames {start}..{end} "
                                          f"({key_count(action)} keys), 'Frames: {text.frames}'; "
                                          f"the summary says {expected_frames}"))
    bad = non_finite_curves(action)
    if bad or text.non_finite:
        problems.append(Problem("nan", f"{text.non_finite} NaN or infinite values in the file, "
                                       f"non-finite keys in {len(bad)} fcurves {bad[:4]}"))
    if bones == source.bones and not bad and not text.non_finite:
        # A share of the input's highest height among these bones (the
        # pelvis): a floor-level root gets the same margin in body units.
        margin = HEIGHT_TOLERANCE * max(max(abs(v) for v in r) for r in source.heights.values())
        for name, (low, high) in heights(obj, list(source.heights)).items():
            in_low, in_high = source.heights[name]
            if not (in_low - margin <= low and high <= in_high + margin):
                problems.append(Problem("height", f"{name} height {low:.4g}..{high:.4g}, the "
                                                  f"input's {in_low:.4g}..{in_high:.4g} "
                                                  f"(tolerance {margin:.3g})"))
    return problems


def run_module(module_name: str) -> None:
    """unittest, verbosely, for ctest: exit 0 passed, 1 failed, 77 (the
    tests' SKIP_RETURN_CODE) when every test skipped (as
    clients/python/tests/run.py)."""
    suite = unittest.defaultTestLoader.loadTestsFromModule(sys.modules[module_name])
    result = unittest.TextTestRunner(verbosity=2, stream=sys.stdout).run(suite)
    sys.stdout.flush()
    if not result.wasSuccessful():
        sys.exit(1)
    ran = result.testsRun - sum(isinstance(t, unittest.TestCase) for t, _ in result.skipped)
    sys.exit(77 if result.skipped and ran == len(result.skipped) else 0)


def data_clip(*parts: str) -> Optional[Path]:
    path = support.data_dir().joinpath(*parts)
    return path if path.is_file() else None
