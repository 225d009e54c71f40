# SPDX-License-Identifier: GPL-2.0-or-later
# (Blender add-ons must be GPL-compatible; see clients/blender/README.md.)
"""An action out as BVH with Blender's exporter, a BVH answer back in with
Blender's importer, and the imported motion moved onto the original
armature as a new action."""

from __future__ import annotations

import builtins
import contextlib
from typing import Iterator, List, Optional, Tuple

import addon_utils
import bpy
from mathutils import Euler, Matrix, Quaternion, Vector


def ensure_bvh_addon() -> None:
    """Blender's BVH import/export add-on (io_anim_bvh, on by default) on."""
    if not addon_utils.check("io_anim_bvh")[1]:
        addon_utils.enable("io_anim_bvh", default_set=True)


@contextlib.contextmanager
def open_without_universal_newlines() -> Iterator[None]:
    """Debian's Blender 3.4 runs Python 3.11, whose open() refuses the 'U'
    mode that Blender 3.4's BVH importer asks for (open(path, 'rU')):
    ValueError: invalid mode. While importing, open() drops 'U' (text mode
    already reads every newline convention)."""
    real_open = builtins.open

    def open_(file, mode="r", *args, **kwargs):  # type: ignore[no-untyped-def]
        if isinstance(mode, str) and "U" in mode:
            mode = mode.replace("U", "") or "r"
        return real_open(file, mode, *args, **kwargs)

    builtins.open = open_
    try:
        yield
    finally:
        builtins.open = real_open


def action_frames(action: bpy.types.Action) -> Tuple[int, int]:
    """The action's first and last frame, whole frames."""
    start, end = action.frame_range
    return int(round(start)), int(round(end))


def export_action(context: bpy.types.Context, obj: bpy.types.Object, path: str,
                  frames: Tuple[int, int]) -> None:
    """obj's animation over `frames` as BVH at the scene's rate, in armature
    space (Blender's exporter writes no axis conversion: Z up; the service
    detects the up axis)."""
    ensure_bvh_addon()
    with context.temp_override(object=obj, active_object=obj, selected_objects=[obj]):
        bpy.ops.export_anim.bvh(filepath=path, frame_start=frames[0], frame_end=frames[1],
                                global_scale=1.0, rotate_mode='NATIVE',
                                root_transform_only=False)


def import_armature(context: bpy.types.Context, path: str) -> bpy.types.Object:
    """A BVH file, as written by export_action and edited by the service,
    as a new armature at frame 1, with no axis conversion (the file is in
    the original's armature space) and the scene's rate left alone."""
    ensure_bvh_addon()
    before = set(bpy.data.objects)
    with open_without_universal_newlines():
        bpy.ops.import_anim.bvh(filepath=path, target='ARMATURE', global_scale=1.0,
                                frame_start=1, use_fps_scale=False, update_scene_fps=False,
                                update_scene_duration=False, use_cyclic=False,
                                rotate_mode='NATIVE', axis_forward='Y', axis_up='Z')
    new = [o for o in bpy.data.objects if o not in before and o.type == 'ARMATURE']
    if len(new) != 1:
        raise RuntimeError(f"the BVH importer made {len(new)} armatures from {path}")
    return new[0]


def remove_armature(obj: bpy.types.Object) -> None:
    """An imported armature, its data and its action, gone."""
    action = obj.animation_data.action if obj.animation_data else None
    data = obj.data
    bpy.data.objects.remove(obj)
    if data is not None and data.users == 0:
        bpy.data.armatures.remove(data)
    if action is not None and action.users == 0:
        bpy.data.actions.remove(action)


def _keys(action: bpy.types.Action, path: str, count: int) -> List[Optional[List[float]]]:
    """Per index, the keyed values of action's fcurve `path`[index] (None
    when that channel has no fcurve)."""
    out: List[Optional[List[float]]] = []
    for index in range(count):
        curve = action.fcurves.find(path, index=index)
        if curve is None:
            out.append(None)
            continue
        co = [0.0] * (2 * len(curve.keyframe_points))
        curve.keyframe_points.foreach_get("co", co)
        out.append(co[1::2])
    return out


def _frames(action: bpy.types.Action) -> List[float]:
    for curve in action.fcurves:
        co = [0.0] * (2 * len(curve.keyframe_points))
        curve.keyframe_points.foreach_get("co", co)
        return co[0::2]
    return []


def _write(action: bpy.types.Action, path: str, group: str, frames: List[float],
           channels: List[List[float]]) -> None:
    for index, values in enumerate(channels):
        curve = action.fcurves.new(path, index=index, action_group=group)
        points = curve.keyframe_points
        points.add(len(frames))
        co = [0.0] * (2 * len(frames))
        co[0::2] = frames
        co[1::2] = values
        points.foreach_set("co", co)
        # Linear, as Blender's BVH importer keys: one key per frame.
        points.foreach_set("interpolation", [_linear()] * len(frames))
        curve.update()


def _linear() -> int:
    return bpy.types.Keyframe.bl_rna.properties["interpolation"].enum_items["LINEAR"].value


def _basis(loc: List[Optional[List[float]]], rot: List[Optional[List[float]]], mode: str,
           i: int) -> Matrix:
    """The pose bone's matrix_basis at key i (location, then rotation)."""
    location = Vector([0.0 if c is None else c[i] for c in loc])
    if mode == 'QUATERNION':
        default = (1.0, 0.0, 0.0, 0.0)
        rotation = Quaternion([default[k] if c is None else c[i] for k, c in enumerate(rot)])
        r = rotation.normalized().to_matrix()
    elif mode == 'AXIS_ANGLE':
        default = (0.0, 0.0, 1.0, 0.0)
        angle, *axis = [default[k] if c is None else c[i] for k, c in enumerate(rot)]
        r = Matrix.Rotation(angle, 3, Vector(axis))
    else:
        r = Euler([0.0 if c is None else c[i] for c in rot], mode).to_matrix()
    return Matrix.Translation(location) @ r.to_4x4()


def _rotation_path(pose_bone: bpy.types.PoseBone) -> Tuple[str, int]:
    mode = pose_bone.rotation_mode
    if mode == 'QUATERNION':
        return pose_bone.path_from_id("rotation_quaternion"), 4
    if mode == 'AXIS_ANGLE':
        return pose_bone.path_from_id("rotation_axis_angle"), 4
    return pose_bone.path_from_id("rotation_euler"), 3


def transfer_action(source: bpy.types.Object, target: bpy.types.Object, name: str,
                    frame_start: int) -> bpy.types.Action:
    """source's action (an imported BVH) as a new action `name` for
    target's bones, keyed from frame_start in each pose bone's rotation
    mode.

    BVH channels carry each joint's rotation relative to its rest pose in
    armature space, whatever the bones' rolls; the two armatures share
    joint positions (the file was exported from target) but not rolls
    (the importer rolls its bones its own way). With rest matrices R
    (bone.matrix_local) the same armature-space motion is, per bone,
    basis_target = C @ basis_source @ C^-1 with C = R_target^-1 @ R_source.
    """
    src_action = source.animation_data.action
    frames = _frames(src_action)
    offset = frame_start - (frames[0] if frames else frame_start)
    frames = [f + offset for f in frames]
    action = bpy.data.actions.new(name)
    action.id_root = 'OBJECT'
    # Below this a location is the exporter's rounding (it writes 6 decimals).
    still = 1e-5 * max([b.head_local.length for b in target.data.bones] + [1.0])
    for pose_bone in target.pose.bones:
        src_bone = source.pose.bones.get(pose_bone.name)
        if src_bone is None:
            continue
        src_rot_path, src_rot_count = _rotation_path(src_bone)
        loc = _keys(src_action, src_bone.path_from_id("location"), 3)
        rot = _keys(src_action, src_rot_path, src_rot_count)
        if all(c is None for c in loc + rot):
            continue
        c = target.data.bones[pose_bone.name].matrix_local.inverted() @ \
            source.data.bones[pose_bone.name].matrix_local
        c_inv = c.inverted()
        mode = pose_bone.rotation_mode
        locations: List[List[float]] = [[], [], []]
        rotations: List[List[float]] = [[], [], [], []] if mode in ('QUATERNION', 'AXIS_ANGLE') \
            else [[], [], []]
        previous_euler: Optional[Euler] = None
        previous_quaternion: Optional[Quaternion] = None
        for i in range(len(frames)):
            basis = c @ _basis(loc, rot, src_bone.rotation_mode, i) @ c_inv
            location, quaternion, _ = basis.decompose()
            if previous_quaternion is not None:
                quaternion.make_compatible(previous_quaternion)  # no flips between keys
            previous_quaternion = quaternion
            for k in range(3):
                locations[k].append(location[k])
            if mode == 'QUATERNION':
                values = tuple(quaternion)
            elif mode == 'AXIS_ANGLE':
                axis, angle = quaternion.to_axis_angle()
                values = (angle, *axis)
            else:
                euler = quaternion.to_euler(mode, previous_euler) if previous_euler else \
                    quaternion.to_euler(mode)
                previous_euler = euler
                values = tuple(euler)
            for k, value in enumerate(values):
                rotations[k].append(value)
        # Location keys only where the bone moves off its rest offset: the
        # exporter writes positions for every unconnected bone, and keys
        # that hold zero would stay on the pose (Blender keeps a channel's
        # last value) when the user goes back to the original action.
        if any(c is not None for c in loc) and not pose_bone.bone.use_connect and \
                max(abs(v) for axis in locations for v in axis) > still:
            _write(action, pose_bone.path_from_id("location"), pose_bone.name, frames, locations)
        _write(action, _rotation_path(pose_bone)[0], pose_bone.name, frames, rotations)
    return action
