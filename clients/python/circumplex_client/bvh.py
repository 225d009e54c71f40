"""A small, strict BVH reader, and the clip as the service's messages.

The service takes a clip either as a whole BVH file in the header's
`bvh_text`, which must fit one gRPC message (4 MiB by default), or as a
structured Skeleton followed by FrameBatch messages, which has no such limit
(see the file comment of proto/circumplex/v1/stylizer.proto). This module
reads a file into the second form so uploads can be split into batches.

The frame values are sent exactly as the MOTION lines hold them (file
units, degrees, each joint's CHANNELS order): the server does the
conversion, so this reader only has to tokenise correctly. It is strict
because a clip that parses here is sent as is; every refusal is a BvhError
reading "<file>:<line>: <what was expected>, got <what was found>", like
the server's own reader (engine/motion/bvh_reader.cc). Limits (joints,
frames, seconds) are left to the server, which names them in typed errors.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from typing import Dict, Iterator, List, Optional, Tuple, Union

from circumplex_client._stubs import stylizer_pb2 as pb

Vec3 = Tuple[float, float, float]
PathLike = Union[str, "os.PathLike[str]"]

# BVH channel names (case-sensitive, as the server's reader takes them) and
# their proto enum values.
CHANNELS = {
    "Xposition": pb.CHANNEL_X_POSITION,
    "Yposition": pb.CHANNEL_Y_POSITION,
    "Zposition": pb.CHANNEL_Z_POSITION,
    "Xrotation": pb.CHANNEL_X_ROTATION,
    "Yrotation": pb.CHANNEL_Y_ROTATION,
    "Zrotation": pb.CHANNEL_Z_ROTATION,
}

# A plain decimal number. Python's float() also takes "1_000", "nan" and
# "infinity", which a BVH file must not hold.
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\Z")

# Frame time bounds the server enforces (ClipHeader.frame_time_s); checked
# here too because a bad one is a property of the file, best reported with
# its line.
MIN_FRAME_TIME_S = 1e-5
MAX_FRAME_TIME_S = 10.0

# About 1 MiB of values per FrameBatch, the size stylizer.proto recommends
# (the server's default receive limit is 4 MiB per message).
DEFAULT_BATCH_BYTES = 1 << 20


class BvhError(ValueError):
    """A file this reader refuses: `source` and `line` (from 1) say where."""

    def __init__(self, source: str, line: int, reason: str) -> None:
        super().__init__(f"{source}:{line}: {reason}")
        self.source = source
        self.line = line
        self.reason = reason


@dataclass
class BvhJoint:
    name: str
    parent: int  # index in BvhClip.joints; -1 for the root (joint 0)
    offset: Vec3
    channels: List[str] = field(default_factory=list)  # CHANNELS names, file order
    end_site: Optional[Vec3] = None


@dataclass
class BvhClip:
    joints: List[BvhJoint]
    frame_time_s: float
    num_frames: int
    # num_frames * num_channels values, frame-major, in file order.
    values: List[float]

    @property
    def num_channels(self) -> int:
        return sum(len(j.channels) for j in self.joints)

    @property
    def joint_names(self) -> List[str]:
        return [j.name for j in self.joints]


def _quote(token: str) -> str:
    return "end of file" if token == "" else repr(token[:40])


class _Reader:
    """Whitespace-separated tokens with their line numbers."""

    def __init__(self, text: str, source: str) -> None:
        # split("\n"), not splitlines(): the latter also breaks at form
        # feeds and Unicode separators, which would shift line numbers.
        self.lines = text.split("\n")
        self.source = source
        self.next_line = 0  # index of the next line to tokenise
        self.line = 1  # number of the line the last token came from
        self.pending: List[str] = []  # the current line's tokens, reversed

    def error(self, reason: str, line: Optional[int] = None) -> BvhError:
        return BvhError(self.source, self.line if line is None else line, reason)

    def expected(self, what: str, token: str) -> BvhError:
        return self.error(f"expected {what}, got {_quote(token)}")

    def next(self) -> str:
        """The next token, or "" at the end of the text."""
        while not self.pending:
            if self.next_line >= len(self.lines):
                return ""
            self.line = self.next_line + 1
            self.pending = self.lines[self.next_line].split()[::-1]
            self.next_line += 1
        return self.pending.pop()

    def rest_of_line(self) -> str:
        rest = " ".join(reversed(self.pending))
        self.pending = []
        return rest

    def number(self, what: str) -> float:
        token = self.next()
        if not _NUMBER.match(token):
            raise self.expected(f"a number for {what}", token)
        value = float(token)
        if not math.isfinite(value):
            raise self.expected(f"a finite number for {what}", token)
        return value

    def vec3(self, what: str) -> Vec3:
        return (self.number(f"{what} x"), self.number(f"{what} y"), self.number(f"{what} z"))


@dataclass
class _Open:
    index: int
    line: int
    has_offset: bool = False
    channels_line: int = 0  # 0: no CHANNELS yet


def _parse_hierarchy(r: _Reader) -> List[BvhJoint]:
    token = r.next()
    if token == "":
        raise r.error("empty file, expected HIERARCHY")
    if token != "HIERARCHY":
        raise r.expected("HIERARCHY", token)
    token = r.next()
    if token != "ROOT":
        raise r.expected("ROOT", token)
    root_line = r.line
    joints: List[BvhJoint] = []
    name_lines: Dict[str, int] = {}
    stack: List[_Open] = []

    def open_joint(keyword: str, parent: int) -> None:
        line = r.line
        # A name is the rest of its line (names may hold spaces), with an
        # opening brace on the same line allowed.
        name = r.rest_of_line()
        brace = name.endswith("{")
        if brace:
            name = name[:-1].rstrip()
        if not name:
            raise r.error(f"expected a joint name after {keyword}, got end of line")
        if "{" in name or "}" in name:
            raise r.expected("a joint name without braces", name)
        if name in name_lines:
            raise r.error(f"joint name {name!r} repeated (first at line {name_lines[name]})")
        if not brace:
            token = r.next()
            if token != "{":
                raise r.expected(f"'{{' after {keyword} {name}", token)
        name_lines[name] = line
        joints.append(BvhJoint(name=name, parent=parent, offset=(0.0, 0.0, 0.0)))
        stack.append(_Open(index=len(joints) - 1, line=line))

    open_joint("ROOT", -1)
    while stack:
        token = r.next()
        top = stack[-1]
        joint = joints[top.index]
        if token == "OFFSET":
            if top.has_offset:
                raise r.error(f"second OFFSET in joint {joint.name!r}")
            top.has_offset = True
            joint.offset = r.vec3("OFFSET")
        elif token == "CHANNELS":
            if top.channels_line:
                raise r.error(f"second CHANNELS in joint {joint.name!r} "
                              f"(first at line {top.channels_line})")
            top.channels_line = r.line
            count = r.next()
            if not (count.isascii() and count.isdigit() and int(count) <= 6):
                raise r.expected("a channel count from 0 to 6", count)
            for _ in range(int(count)):
                name = r.next()
                if name not in CHANNELS:
                    raise r.expected("a channel name (" + ", ".join(CHANNELS) + ")", name)
                if name in joint.channels:
                    raise r.error(f"channel {name} repeated in joint {joint.name!r}")
                joint.channels.append(name)
        elif token in ("JOINT", "End", "}"):
            if not top.has_offset:
                raise r.expected(f"OFFSET in joint {joint.name!r}", token)
            if token == "JOINT":
                open_joint("JOINT", top.index)
            elif token == "End":
                _parse_end_site(r, joint)
            else:
                stack.pop()
        elif token in ("", "MOTION"):
            raise r.expected(f"'}}' closing joint {joint.name!r} (opened at line {top.line})",
                             token)
        elif token == "ROOT":
            raise r.error(f"more than one ROOT (first at line {root_line})")
        else:
            raise r.expected(f"OFFSET, CHANNELS, JOINT, End Site or '}}' in joint {joint.name!r}",
                             token)
    return joints


def _parse_end_site(r: _Reader, joint: BvhJoint) -> None:
    token = r.next()
    if token != "Site":
        raise r.expected("'Site' after 'End'", token)
    if joint.end_site is not None:
        raise r.error(f"second End Site in joint {joint.name!r}")
    for expected in ("{", "OFFSET"):
        token = r.next()
        if token != expected:
            raise r.expected(f"{expected!r} in End Site", token)
    joint.end_site = r.vec3("End Site OFFSET")
    token = r.next()
    if token != "}":
        raise r.expected("'}' closing End Site", token)


def _parse_motion(r: _Reader, joints: List[BvhJoint]) -> BvhClip:
    token = r.next()
    if token == "ROOT":
        raise r.error("more than one ROOT")
    if token == "}":
        raise r.error("unbalanced '}': the hierarchy was already closed")
    if token != "MOTION":
        raise r.expected("MOTION", token)
    token = r.next()
    if token != "Frames:":
        raise r.expected("'Frames:'", token)
    token = r.next()
    frames_line = r.line
    if not (token.isascii() and token.isdigit()):
        raise r.expected("a non-negative frame count after 'Frames:'", token)
    num_frames = int(token)
    for expected in ("Frame", "Time:"):
        token = r.next()
        if token != expected:
            raise r.expected("'Frame Time:'", token)
    frame_time_s = r.number("the frame time")
    if not MIN_FRAME_TIME_S <= frame_time_s <= MAX_FRAME_TIME_S:
        raise r.error(f"frame time {frame_time_s} s is out of range "
                      f"[{MIN_FRAME_TIME_S}, {MAX_FRAME_TIME_S}] s")
    if r.pending:
        raise r.expected("end of line after the frame time", r.rest_of_line())

    # One frame per non-blank line from here on.
    channels = sum(len(j.channels) for j in joints)
    values: List[float] = []
    frame = 0
    last_line = frames_line
    for index in range(r.next_line, len(r.lines)):
        text = r.lines[index]
        tokens = text.split()
        if not tokens:
            continue
        line = index + 1
        last_line = line
        if channels == 0:
            raise r.error("the skeleton has no channels, so frame lines must be empty", line)
        if frame == num_frames:
            raise r.error(f"more frame lines than the {num_frames} declared by 'Frames:' "
                          f"at line {frames_line}", line)
        if len(tokens) != channels:
            raise r.error(f"frame {frame}: expected {channels} values, got {len(tokens)}", line)
        try:
            # float() is fast; the checks after it refuse what it accepts
            # beyond plain decimals ("1_0", "nan", "inf").
            row = [float(t) for t in tokens]
            ok = "_" not in text and all(map(math.isfinite, row))
        except ValueError:
            ok = False
        if not ok:
            bad = next(t for t in tokens if not _NUMBER.match(t) or not math.isfinite(float(t)))
            raise r.error(f"expected a finite number in frame {frame}, got {_quote(bad)}", line)
        values.extend(row)
        frame += 1
    if channels > 0 and frame < num_frames:
        raise r.error(f"expected {num_frames} frames ('Frames:' at line {frames_line}), "
                      f"got {frame}: the file is truncated", last_line)
    return BvhClip(joints=joints, frame_time_s=frame_time_s, num_frames=num_frames, values=values)


def parse_bvh(text: str, source: str = "<text>") -> BvhClip:
    """Parses BVH text; `source` names it in errors."""
    if text.startswith("\ufeff"):  # a UTF-8 byte order mark
        text = text[1:]
    r = _Reader(text, source)
    joints = _parse_hierarchy(r)
    return _parse_motion(r, joints)


def read_bvh(path: PathLike) -> BvhClip:
    """Reads and parses a BVH file (UTF-8; errors name the file and line)."""
    source = os.fspath(path)
    with open(path, "rb") as f:
        data = f.read()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise BvhError(source, data.count(b"\n", 0, e.start) + 1, "not UTF-8 text") from None
    return parse_bvh(text, source)


# ---------------------------------------------------------------------------
# The clip as stylizer.proto messages.


def skeleton_message(clip: BvhClip) -> pb.Skeleton:
    skeleton = pb.Skeleton()
    for j in clip.joints:
        joint = skeleton.joints.add(name=j.name, parent=j.parent,
                                    offset=pb.Vec3(x=j.offset[0], y=j.offset[1], z=j.offset[2]),
                                    channels=[CHANNELS[c] for c in j.channels])
        if j.end_site is not None:
            joint.end_site.CopyFrom(pb.Vec3(x=j.end_site[0], y=j.end_site[1], z=j.end_site[2]))
    return skeleton


def default_frames_per_batch(clip: BvhClip) -> int:
    """Frames per batch for about DEFAULT_BATCH_BYTES of values (8 bytes each)."""
    return max(1, DEFAULT_BATCH_BYTES // (8 * max(1, clip.num_channels)))


def frame_batches(clip: BvhClip, frames_per_batch: Optional[int] = None) -> Iterator[pb.FrameBatch]:
    """The clip's frames as consecutive FrameBatch messages, made lazily so
    a long clip is never held twice in memory."""
    n = default_frames_per_batch(clip) if frames_per_batch is None else frames_per_batch
    if n < 1:
        raise ValueError(f"frames_per_batch must be at least 1, got {n}")
    c = clip.num_channels
    for first in range(0, clip.num_frames, n):
        last = min(first + n, clip.num_frames)
        yield pb.FrameBatch(first_frame=first, values=clip.values[first * c:last * c])
