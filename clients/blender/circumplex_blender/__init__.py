# SPDX-License-Identifier: GPL-2.0-or-later
# Blender requires add-ons to be GPL-compatible (they run inside Blender and
# use its GPL API); the circumplex project has no licence file of its own,
# so this add-on's files carry GPL-2.0-or-later, as Blender's own add-ons
# do. See clients/blender/README.md.
"""Circumplex for Blender: analyse the active action's emotion and
re-perform it towards another one through circumplex-server, with the
Python client (clients/python/circumplex_client).

Panel: Properties > Armature (Object Data) > Circumplex, and the 3D
Viewport's sidebar (N) > Circumplex.
"""

bl_info = {
    "name": "Circumplex",
    "author": "the circumplex project",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > Armature > Circumplex; 3D Viewport > Sidebar > Circumplex",
    "description": "Analyse and stylise an armature's action towards an emotion "
                   "(valence, arousal) with circumplex-server",
    "category": "Animation",
}

import os

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       IntProperty, PointerProperty, StringProperty)

from . import operators, service

DEFAULT_SERVER = "localhost:50051"


class CircumplexPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    client_path: StringProperty(
        name="Client path",
        description=("Folders holding circumplex_client and its generated stubs, separated by "
                     f"'{os.pathsep}': BUILD/clients/python/gen{os.pathsep}CHECKOUT/clients/"
                     f"python (also read from {service.PYTHONPATH_ENV})"),
        default="")
    timeout_s: FloatProperty(
        name="Deadline (s)", description="Each call's deadline, seconds (0: none)",
        default=120.0, min=0.0, soft_max=600.0)

    def draw(self, context):
        self.layout.prop(self, "client_path")
        self.layout.prop(self, "timeout_s")


class CircumplexTimelineRun(bpy.types.PropertyGroup):
    frame: IntProperty(name="Frame")
    word: StringProperty(name="Word")


class CircumplexSettings(bpy.types.PropertyGroup):
    """Per armature: the target, and the last analysis."""

    target_mode: EnumProperty(
        name="Target", items=(
            ('WORD', "Word", "An emotion word of the model (sad, angry, happy, ...)"),
            ('POINT', "Valence/Arousal", "A point of the circumplex, inside the unit disk")),
        default='WORD')
    word: StringProperty(name="Word", description="Emotion word, e.g. sad, angry, happy, tired",
                         default="sad")
    valence: FloatProperty(name="Valence", description="Unpleasant (-1) to pleasant (+1)",
                           default=-0.5, min=-1.0, max=1.0)
    arousal: FloatProperty(name="Arousal", description="Calm (-1) to excited (+1)",
                           default=-0.5, min=-1.0, max=1.0)
    strength: FloatProperty(
        name="Strength", description="0 changes nothing, 1 aims at the target, up to 2 overshoots",
        default=1.0, min=0.0, max=2.0)
    mark_timeline: BoolProperty(
        name="Timeline markers",
        description="Analyze marks the timeline where the nearest word changes "
                    f"(markers named '{operators.MARKER_PREFIX}word', replaced on each run)",
        default=True)
    # Filled by Analyze.
    result_action: StringProperty(name="Analysed action")
    result_valence: FloatProperty(name="Valence")
    result_arousal: FloatProperty(name="Arousal")
    result_word: StringProperty(name="Nearest word")
    result_confidence: FloatProperty(name="Confidence", default=-1.0)
    timeline: CollectionProperty(type=CircumplexTimelineRun)
    # The last failure, until the next success.
    last_error: StringProperty(name="Last error")


def draw_settings(layout: bpy.types.UILayout, context: bpy.types.Context) -> None:
    obj = context.object
    settings = obj.circumplex
    layout.prop(context.scene, "circumplex_server", text="Server")
    layout.row().prop(settings, "target_mode", expand=True)
    if settings.target_mode == 'WORD':
        layout.prop(settings, "word")
    else:
        row = layout.row(align=True)
        row.prop(settings, "valence")
        row.prop(settings, "arousal")
    layout.prop(settings, "strength", slider=True)
    layout.prop(settings, "mark_timeline")
    row = layout.row(align=True)
    row.operator(operators.CIRCUMPLEX_OT_analyze.bl_idname, icon='VIEWZOOM')
    row.operator(operators.CIRCUMPLEX_OT_stylize.bl_idname, icon='ACTION')
    if settings.last_error:
        box = layout.box()
        for i, line in enumerate(_wrap(settings.last_error, 60)):
            box.label(text=line, icon='ERROR' if i == 0 else 'BLANK1')
    if settings.result_word:
        box = layout.box()
        box.label(text=f"'{settings.result_action}': {settings.result_word}", icon='INFO')
        box.label(text=f"valence {settings.result_valence:+.2f}, arousal "
                       f"{settings.result_arousal:+.2f}"
                       + (f", confidence {settings.result_confidence:.2f}"
                          if settings.result_confidence >= 0 else ""))
        runs = settings.timeline
        for run in runs[:8]:
            box.label(text=f"from frame {run.frame}: {run.word}")
        if len(runs) > 8:
            box.label(text=f"... {len(runs) - 8} more (see the timeline markers)")


def _wrap(text: str, width: int) -> list:
    lines, line = [], ""
    for word in text.split():
        if line and len(line) + 1 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}" if line else word
    return lines + ([line] if line else [])


class _Panel:
    bl_label = "Circumplex"

    @classmethod
    def poll(cls, context):
        return context.object is not None and context.object.type == 'ARMATURE'

    def draw(self, context):
        draw_settings(self.layout, context)


class CIRCUMPLEX_PT_armature(_Panel, bpy.types.Panel):
    bl_idname = "CIRCUMPLEX_PT_armature"
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = "data"


class CIRCUMPLEX_PT_sidebar(_Panel, bpy.types.Panel):
    bl_idname = "CIRCUMPLEX_PT_sidebar"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Circumplex"


classes = (CircumplexPreferences, CircumplexTimelineRun, CircumplexSettings,
           *operators.classes, CIRCUMPLEX_PT_armature, CIRCUMPLEX_PT_sidebar)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Object.circumplex = PointerProperty(type=CircumplexSettings)
    bpy.types.Scene.circumplex_server = StringProperty(
        name="Server", description="circumplex-server address, host:port",
        default=os.environ.get("CIRCUMPLEX_SERVER") or DEFAULT_SERVER)


def unregister():
    del bpy.types.Scene.circumplex_server
    del bpy.types.Object.circumplex
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
