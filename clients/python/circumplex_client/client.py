"""The Stylizer calls: a Client holding the channel, and one-shot helpers."""

from __future__ import annotations

import os
import random
import time
from dataclasses import dataclass
from typing import (Any, Callable, Iterable, Iterator, List, Mapping, NamedTuple, Optional,
                    Tuple, TypeVar, Union)

import grpc

from circumplex_client._stubs import stylizer_pb2 as pb
from circumplex_client._stubs import stylizer_pb2_grpc as pb_grpc
from circumplex_client.bvh import BvhClip, PathLike, frame_batches, read_bvh, skeleton_message
from circumplex_client.errors import (REQUEST_ID_KEYS, CircumplexError, RetryableError,
                                      ServerError, from_rpc_error)

DEFAULT_SERVER = "localhost:50051"
# Edited clips come back as one BVH text message, which can exceed gRPC's
# 4 MiB default receive limit; the server caps it at its own
# --max-message-bytes anyway.
DEFAULT_MAX_RECEIVE_BYTES = 256 << 20

T = TypeVar("T")
Target = Union[str, Tuple[float, float]]
RetryHook = Callable[[CircumplexError, int, float], None]  # error, attempt (from 1), delay s
ProgressHook = Callable[[pb.Progress], None]


@dataclass(frozen=True)
class RetryPolicy:
    """Retries of RetryableError: up to max_attempts calls in all (1: none),
    waiting the server's retry_delay when it gives one, else exponential
    backoff with jitter (so clients refused together do not return
    together)."""

    max_attempts: int = 1
    initial_backoff_s: float = 0.2
    max_backoff_s: float = 5.0
    multiplier: float = 2.0

    def __post_init__(self) -> None:
        if self.max_attempts < 1:
            raise ValueError(f"max_attempts must be at least 1, got {self.max_attempts}")

    def delay_s(self, attempt: int, error: CircumplexError) -> float:
        """Seconds to wait after failed attempt `attempt` (from 1)."""
        if error.retry_delay is not None:
            return error.retry_delay * random.uniform(1.0, 1.1)
        backoff = min(self.max_backoff_s, self.initial_backoff_s * self.multiplier ** (attempt - 1))
        return random.uniform(backoff / 2, backoff)


class StylizeResult(NamedTuple):
    bvh_text: str  # the edited clip, in the input's skeleton and channel layout
    summary: pb.StylizeSummary
    request_id: Optional[str]


def _read_bytes(source: Union[bytes, PathLike]) -> bytes:
    if isinstance(source, bytes):
        return source
    with open(source, "rb") as f:
        return f.read()


def _request_id(call: Any) -> Optional[str]:
    for key, value in call.trailing_metadata() or ():
        if key in REQUEST_ID_KEYS:
            return value.decode() if isinstance(value, bytes) else str(value)
    return None


def _clip_header(clip: BvhClip, clip_id: str,
                 overrides: Optional[Mapping[str, str]]) -> pb.ClipHeader:
    return pb.ClipHeader(
        clip_id=clip_id, skeleton=skeleton_message(clip), frame_time_s=clip.frame_time_s,
        num_frames=clip.num_frames,
        humanoid_overrides=[pb.HumanoidOverride(body_part=part, joint=joint)
                            for part, joint in (overrides or {}).items()])


def _load(path: Union[PathLike, BvhClip]) -> Tuple[BvhClip, str]:
    if isinstance(path, BvhClip):
        return path, ""
    return read_bvh(path), os.path.basename(os.fspath(path))


class Client:
    """A channel to a circumplex-server and the calls on it.

    tls: use TLS with the system's roots; root_cert (PEM bytes or a file)
    implies TLS with that CA. token: sent as `authorization: Bearer <token>`
    on every call (works without TLS too, as the server allows, but sends
    the token in clear). deadline_s: each call's total time, retries
    included (None: the server's --default-deadline-ms). retry: a
    RetryPolicy, or an int meaning max_attempts. on_retry is called before
    each wait, with the error, the attempt that failed and the delay.
    """

    def __init__(self, address: str = DEFAULT_SERVER, *, tls: bool = False,
                 root_cert: Union[bytes, PathLike, None] = None, token: Optional[str] = None,
                 deadline_s: Optional[float] = None, retry: Union[RetryPolicy, int, None] = None,
                 on_retry: Optional[RetryHook] = None,
                 max_receive_bytes: int = DEFAULT_MAX_RECEIVE_BYTES) -> None:
        options = [("grpc.max_receive_message_length", max_receive_bytes)]
        if tls or root_cert is not None:
            roots = None if root_cert is None else _read_bytes(root_cert)
            credentials = grpc.ssl_channel_credentials(root_certificates=roots)
            self._channel = grpc.secure_channel(address, credentials, options=options)
        else:
            self._channel = grpc.insecure_channel(address, options=options)
        self._stub = pb_grpc.StylizerServiceStub(self._channel)
        # Plain metadata rather than grpc call credentials: those refuse
        # insecure channels, and the server accepts a token on both.
        self._metadata: List[Tuple[str, str]] = []
        if token is not None:
            self._metadata.append(("authorization", f"Bearer {token}"))
        self.address = address
        self.deadline_s = deadline_s
        self.retry = RetryPolicy(max_attempts=retry) if isinstance(retry, int) else (
            retry or RetryPolicy())
        self.on_retry = on_retry

    def close(self) -> None:
        self._channel.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- calls --------------------------------------------------------------

    def model_info(self, *, deadline_s: Optional[float] = None) -> pb.GetModelInfoResponse:
        """The bundle, emotion words and the limits the server enforces."""
        return self._call(lambda timeout: self._stub.GetModelInfo(
            pb.GetModelInfoRequest(), timeout=timeout, metadata=self._metadata), deadline_s)

    def analyze(self, paths: Union[PathLike, BvhClip, Iterable[Union[PathLike, BvhClip]]], *,
                window_stride: int = 0, frames_per_batch: Optional[int] = None,
                overrides: Optional[Mapping[str, str]] = None,
                deadline_s: Optional[float] = None) -> List[pb.AnalyzeEmotionResponse]:
        """One AnalyzeEmotionResponse per file (one call each, in order). Each file is
        read and checked before its call; a BvhError names file and line."""
        if isinstance(paths, (str, os.PathLike, BvhClip)):
            paths = [paths]
        # Checked here, not inside the request stream, where gRPC would
        # turn the ValueError into a CANCELLED call.
        if frames_per_batch is not None and frames_per_batch < 1:
            raise ValueError(f"frames_per_batch must be at least 1, got {frames_per_batch}")
        reports = []
        for path in paths:
            clip, clip_id = _load(path)
            header = pb.AnalyzeHeader(clip=_clip_header(clip, clip_id, overrides),
                                      window_stride=window_stride)

            def requests() -> Iterator[pb.AnalyzeEmotionRequest]:
                yield pb.AnalyzeEmotionRequest(header=header)
                for batch in frame_batches(clip, frames_per_batch):
                    yield pb.AnalyzeEmotionRequest(frames=batch)

            reports.append(self._call(lambda timeout: self._stub.AnalyzeEmotion(
                requests(), timeout=timeout, metadata=self._metadata), deadline_s))
        return reports

    def stylize(self, path: Union[PathLike, BvhClip], to: Target = "sad",
                curve: Optional[Any] = None, *, strength: Optional[float] = None,
                frames_per_batch: Optional[int] = None,
                overrides: Optional[Mapping[str, str]] = None,
                deadline_s: Optional[float] = None, on_progress: Optional[ProgressHook] = None,
                **options: Any) -> StylizeResult:
        """Re-performs the clip towards `to`: an emotion word (GetModelInfo's
        emotion_words, any case) or a (valence, arousal) point in the unit
        disk. `options` are further StylizeHeader fields by their proto
        names (keyframe_stride=3, edit_tempo=False, tempo_range={"max": 1.2},
        ...). on_progress receives the server's Progress messages.

        curve (a target that changes over the clip) is not supported by the
        server yet: passing one raises NotImplementedError.
        """
        if curve is not None:
            raise NotImplementedError(
                "stylize(curve=...): the server takes one target per clip so far "
                "(StylizeHeader has no target curve); pass `to` instead")
        reserved = {"clip", "target_point", "target_word", "return_bvh_text"} & options.keys()
        if reserved:
            raise ValueError(f"stylize() sets {sorted(reserved)} itself; use `path` and `to`")
        if frames_per_batch is not None and frames_per_batch < 1:
            raise ValueError(f"frames_per_batch must be at least 1, got {frames_per_batch}")
        clip, clip_id = _load(path)
        try:
            header = pb.StylizeHeader(**options)
        except (ValueError, TypeError) as e:  # unknown field or wrong type
            raise ValueError(f"stylize() options: {e}") from None
        header.clip.CopyFrom(_clip_header(clip, clip_id, overrides))
        if isinstance(to, str):
            header.target_word = to
        else:
            header.target_point.valence, header.target_point.arousal = to
        if strength is not None:
            header.strength = strength
        # One BVH text back: the server writes the file, in the input's
        # layout, so this client needs no BVH writer.
        header.return_bvh_text = True

        def requests() -> Iterator[pb.StylizeRequest]:
            yield pb.StylizeRequest(header=header)
            for batch in frame_batches(clip, frames_per_batch):
                yield pb.StylizeRequest(frames=batch)

        def attempt(timeout: Optional[float]) -> StylizeResult:
            responses = self._stub.Stylize(requests(), timeout=timeout, metadata=self._metadata)
            bvh_text: Optional[str] = None
            for response in responses:
                kind = response.WhichOneof("kind")
                if kind == "progress" and on_progress is not None:
                    on_progress(response.progress)
                elif kind == "output_header":
                    bvh_text = response.output_header.clip.bvh_text
                elif kind == "summary":
                    if bvh_text is None:
                        break
                    return StylizeResult(bvh_text, response.summary, _request_id(responses))
            raise ServerError(grpc.StatusCode.INTERNAL,
                              "the Stylize stream ended without the edited clip and summary",
                              request_id=_request_id(responses))

        return self._call(attempt, deadline_s)

    # -- retries ------------------------------------------------------------

    def _call(self, attempt: Callable[[Optional[float]], T], deadline_s: Optional[float]) -> T:
        """Runs attempt(timeout_s) until it succeeds, fails for good, or the
        policy or the deadline says stop; raises typed errors only."""
        deadline_s = self.deadline_s if deadline_s is None else deadline_s
        start = time.monotonic()
        number = 1
        while True:
            timeout = None if deadline_s is None else deadline_s - (time.monotonic() - start)
            try:
                return attempt(timeout)
            except grpc.RpcError as rpc_error:
                error = from_rpc_error(rpc_error)
                cause: BaseException = rpc_error
            if not isinstance(error, RetryableError) or number >= self.retry.max_attempts:
                raise error from cause
            delay = self.retry.delay_s(number, error)
            if deadline_s is not None and time.monotonic() - start + delay >= deadline_s:
                raise error from cause  # no time left for another attempt
            if self.on_retry is not None:
                self.on_retry(error, number, delay)
            time.sleep(delay)
            number += 1


def analyze(paths: Union[PathLike, Iterable[PathLike]], *,
            server: Union[str, Client] = DEFAULT_SERVER, **kwargs: Any) -> List[pb.AnalyzeEmotionResponse]:
    """Client.analyze on `server` (an address, or a Client to reuse)."""
    if isinstance(server, Client):
        return server.analyze(paths, **kwargs)
    with Client(server) as client:
        return client.analyze(paths, **kwargs)


def stylize(path: PathLike, to: Target = "sad", curve: Optional[Any] = None, *,
            server: Union[str, Client] = DEFAULT_SERVER, **kwargs: Any) -> StylizeResult:
    """Client.stylize on `server` (an address, or a Client to reuse)."""
    if isinstance(server, Client):
        return server.stylize(path, to, curve, **kwargs)
    with Client(server) as client:
        return client.stylize(path, to, curve, **kwargs)
