# SPDX-License-Identifier: GPL-2.0-or-later
# (Blender add-ons must be GPL-compatible; see clients/blender/README.md.)
"""The circumplex service from Blender: finding the Python client, the two
calls, and every failure turned into one line for a Blender report.

No bpy here: the operators pass in what the preferences and the panel say.
"""

from __future__ import annotations

import importlib
import math
import os
import sys
from typing import Any, List, NamedTuple, Optional, Sequence, Tuple, Union

# Where circumplex_client and its generated stubs live when not set in the
# add-on preferences: os.pathsep-separated, e.g.
# BUILD/clients/python/gen:CHECKOUT/clients/python.
PYTHONPATH_ENV = "CIRCUMPLEX_PYTHONPATH"
# The proto's rule for AnalyzeEmotionResponse.nearest_word: no word within
# this radius of the origin (engine/model/emotion_space.h, kNeutralRadius).
NEUTRAL_RADIUS = 0.2

Target = Union[str, Tuple[float, float]]


class ServiceError(Exception):
    """A failure to show as one Blender report line (never a traceback)."""


def _client_paths(preference_path: str) -> List[str]:
    paths: List[str] = []
    for value in (preference_path, os.environ.get(PYTHONPATH_ENV, "")):
        paths += [os.path.abspath(os.path.expanduser(p)) for p in value.split(os.pathsep)
                  if p.strip()]
    return paths


def load_client(preference_path: str = "") -> Any:
    """The circumplex_client module, with the preference's and
    CIRCUMPLEX_PYTHONPATH's folders put first on sys.path. Debian's Blender
    runs the system Python 3.11, so Debian's python3-grpcio and
    python3-protobuf (/usr/lib/python3/dist-packages) are importable as is."""
    for path in reversed(_client_paths(preference_path)):
        if path not in sys.path:
            sys.path.insert(0, path)
    try:  # first, for its own message: the usual missing piece
        importlib.import_module("grpc")
    except ImportError as e:
        raise ServiceError(
            f"Blender's Python ({sys.prefix}) cannot import grpc ({e}): install "
            f"python3-grpcio and python3-protobuf for Python "
            f"{sys.version_info.major}.{sys.version_info.minor}, and start Blender outside a "
            "pyenv or venv shell") from None
    try:
        import circumplex_client
    except ImportError as e:
        raise ServiceError(
            f"cannot import the circumplex Python client ({e}); set the add-on preference "
            f"'Client path' or {PYTHONPATH_ENV} to BUILD/clients/python/gen{os.pathsep}"
            "CHECKOUT/clients/python") from None
    return circumplex_client


def describe_error(what: str, address: str, error: BaseException, cx: Any) -> str:
    """One line for a failed call: what was tried, where, and why."""
    if isinstance(error, cx.CircumplexError):
        code = getattr(error.code, "name", str(error.code))
        if code == "UNAVAILABLE" and not error.reason:
            return (f"{what}: cannot reach circumplex-server at {address} "
                    f"(is it running?): {error.message}")
        if code == "DEADLINE_EXCEEDED":
            return f"{what}: circumplex-server at {address} took too long ({error})"
        return f"{what}: circumplex-server at {address} refused the clip: {_short(error)}"
    if isinstance(error, cx.BvhError):
        return f"{what}: the exported BVH is not readable: {error}"
    return f"{what}: {type(error).__name__}: {error}"


def _short(error: Any) -> str:
    """str(CircumplexError) without the violations that repeat the message."""
    text = error.code.name + (f" {error.reason}" if error.reason else "") + f": {error.message}"
    for v in error.field_violations:
        if v.description not in error.message:
            text += f"; {v.field}: {v.description}"
    for p in error.precondition_violations:
        if p.description not in error.message:
            text += f"; {p.type} {p.subject}: {p.description}"
    if error.request_id:
        text += f" (request id {error.request_id})"
    return text


class Analysis(NamedTuple):
    valence: float
    arousal: float
    nearest_word: str
    confidence: Optional[float]
    # (time_s, valence, arousal, nearest word) per window, in time order.
    timeline: List[Tuple[float, float, float, str]]


def nearest_word(valence: float, arousal: float, words: Sequence[Tuple[str, float]]) -> str:
    """The word nearest by angle (words: (name, angle_deg)), or "neutral"
    inside NEUTRAL_RADIUS, as the server names a clip's point."""
    if math.hypot(valence, arousal) < NEUTRAL_RADIUS or not words:
        return "neutral"
    angle = math.degrees(math.atan2(arousal, valence)) % 360.0

    def gap(word: Tuple[str, float]) -> float:
        d = abs(angle - word[1]) % 360.0
        return min(d, 360.0 - d)

    return min(words, key=gap)[0]


def _client(cx: Any, address: str, timeout_s: float) -> Any:
    # The bearer token as the command-line client takes it (plain text, no
    # TLS here: a loopback or trusted-network server).
    return cx.Client(address, deadline_s=timeout_s if timeout_s > 0 else None,
                     token=os.environ.get("CIRCUMPLEX_TOKEN") or None)


def analyze(bvh_path: str, address: str, timeout_s: float, client_path: str = "") -> Analysis:
    """AnalyzeEmotion of one file (and GetModelInfo for the words, to name
    each window of the timeline)."""
    cx = load_client(client_path)
    try:
        with _client(cx, address, timeout_s) as client:
            report, = client.analyze(bvh_path)
            info = client.model_info()
    except Exception as e:  # typed client errors, and anything unexpected
        raise ServiceError(describe_error("Analyze", address, e, cx)) from None
    words = [(w.name, w.angle_deg) for w in info.emotion_words]
    timeline = [(w.time_s, w.point.valence, w.point.arousal,
                 nearest_word(w.point.valence, w.point.arousal, words)) for w in report.timeline]
    confidence = report.confidence if report.HasField("confidence") else None
    return Analysis(report.point.valence, report.point.arousal, report.nearest_word, confidence,
                    timeline)


class Stylized(NamedTuple):
    bvh_text: str
    summary: Any  # circumplex.v1.StylizeSummary


def stylize(bvh_path: str, address: str, target: Target, strength: float, timeout_s: float,
            client_path: str = "") -> Stylized:
    """Stylize of one file towards `target` (a word or (valence, arousal)),
    the edited clip back as BVH text in the uploaded layout."""
    cx = load_client(client_path)
    try:
        with _client(cx, address, timeout_s) as client:
            result = client.stylize(bvh_path, to=target, strength=strength)
    except Exception as e:
        raise ServiceError(describe_error("Stylize", address, e, cx)) from None
    return Stylized(result.bvh_text, result.summary)
