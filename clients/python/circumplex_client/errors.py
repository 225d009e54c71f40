"""Typed errors from the server's status and its google.rpc error details.

The server ends a failed call with a status code, a message, and a
`grpc-status-details-bin` trailer holding a serialised
google.rpc.Status whose details are an ErrorInfo (domain "circumplex.v1",
an UPPER_SNAKE_CASE reason) and, by reason, a RetryInfo, a BadRequest or a
PreconditionFailure. The request id comes back in the `x-request-id`
trailer. Classification uses the reason when there is one and falls back
to the code alone (gRPC's own refusals, a server that could not be
reached, carry no details).
"""

from __future__ import annotations

from typing import Dict, Iterable, List, NamedTuple, Optional, Tuple, Type

import grpc

from circumplex_client._stubs import error_details_pb2, status_pb2

DOMAIN = "circumplex.v1"
STATUS_DETAILS_KEY = "grpc-status-details-bin"
REQUEST_ID_KEYS = ("x-request-id", "circumplex-request-id")

# Refusals for load, not for the request: these carry a RetryInfo.
RETRYABLE_REASONS = frozenset({"QUEUE_FULL", "MEMORY_BUDGET_FULL", "CLIENT_SHARE_FULL",
                               "MODEL_LOADING"})

Metadata = Iterable[Tuple[str, object]]


class FieldViolation(NamedTuple):
    field: str  # e.g. "header.clip.skeleton.joints[3].offset"
    description: str


class PreconditionViolation(NamedTuple):
    type: str  # e.g. "BODY_PART"
    subject: str  # e.g. "left_hand"
    description: str


class CircumplexError(Exception):
    """A call the server (or the transport) ended with a non-OK status."""

    def __init__(self, code: grpc.StatusCode, message: str, *, reason: Optional[str] = None,
                 metadata: Optional[Dict[str, str]] = None,
                 field_violations: Iterable[FieldViolation] = (),
                 precondition_violations: Iterable[PreconditionViolation] = (),
                 retry_delay: Optional[float] = None,
                 request_id: Optional[str] = None) -> None:
        super().__init__(message)
        self.code = code
        self.message = message
        self.reason = reason  # ErrorInfo.reason; None without details
        self.metadata: Dict[str, str] = dict(metadata or {})  # ErrorInfo.metadata
        self.field_violations: List[FieldViolation] = list(field_violations)
        self.precondition_violations: List[PreconditionViolation] = list(precondition_violations)
        self.retry_delay = retry_delay  # seconds, from RetryInfo
        self.request_id = request_id  # the server's log line for this call

    def __str__(self) -> str:
        what = self.code.name + (f" {self.reason}" if self.reason else "")
        text = f"{what}: {self.message}"
        for v in self.field_violations:
            text += f"; {v.field}: {v.description}"
        for p in self.precondition_violations:
            text += f"; {p.type} {p.subject}: {p.description}"
        if self.request_id:
            text += f" (request id {self.request_id})"
        return text


class RetryableError(CircumplexError):
    """The server is busy or not ready: the same call may succeed later
    (after retry_delay when the server gave one)."""


class InvalidRequestError(CircumplexError):
    """INVALID_ARGUMENT or OUT_OF_RANGE: the request itself must change."""


class PreconditionError(CircumplexError):
    """FAILED_PRECONDITION: a valid clip the server cannot process as is
    (e.g. a missing body part: add a humanoid override)."""


class AuthError(CircumplexError):
    """UNAUTHENTICATED or PERMISSION_DENIED: a missing or wrong token."""


class DeadlineError(CircumplexError):
    """DEADLINE_EXCEEDED: the call's deadline, or the server's stream idle
    limit, passed; the work was stopped."""


class CallCancelledError(CircumplexError):
    """CANCELLED: the call was cancelled (by the client or a shutdown)."""


class ServerError(CircumplexError):
    """INTERNAL, UNKNOWN and anything else: a fault on the server side."""


_BY_CODE: Dict[grpc.StatusCode, Type[CircumplexError]] = {
    grpc.StatusCode.INVALID_ARGUMENT: InvalidRequestError,
    grpc.StatusCode.OUT_OF_RANGE: InvalidRequestError,
    grpc.StatusCode.FAILED_PRECONDITION: PreconditionError,
    grpc.StatusCode.UNAUTHENTICATED: AuthError,
    grpc.StatusCode.PERMISSION_DENIED: AuthError,
    grpc.StatusCode.DEADLINE_EXCEEDED: DeadlineError,
    grpc.StatusCode.CANCELLED: CallCancelledError,
    # Always transient by gRPC's definition (also: server not reachable).
    grpc.StatusCode.UNAVAILABLE: RetryableError,
}


def _classify(code: grpc.StatusCode, reason: Optional[str],
              retry_delay: Optional[float]) -> Type[CircumplexError]:
    if reason in RETRYABLE_REASONS or retry_delay is not None:
        return RetryableError
    if code == grpc.StatusCode.RESOURCE_EXHAUSTED:
        # The server sends a load reason with every RESOURCE_EXHAUSTED it
        # means as transient. Without one it is gRPC's own refusal of a
        # message over the receive limit (or another reason): the request
        # must change, a retry would fail the same way.
        return InvalidRequestError
    return _BY_CODE.get(code, ServerError)


def _duration_s(d: object) -> float:
    return d.seconds + d.nanos / 1e9  # type: ignore[attr-defined]


def error_from_status(code: grpc.StatusCode, message: str,
                      trailing_metadata: Optional[Metadata]) -> CircumplexError:
    """The typed error for a status and the call's trailing metadata."""
    request_id: Optional[str] = None
    details: Optional[bytes] = None
    for key, value in trailing_metadata or ():
        if key == STATUS_DETAILS_KEY and isinstance(value, bytes):
            details = value
        elif key in REQUEST_ID_KEYS and request_id is None:
            request_id = value.decode() if isinstance(value, bytes) else str(value)

    reason: Optional[str] = None
    metadata: Dict[str, str] = {}
    fields: List[FieldViolation] = []
    preconditions: List[PreconditionViolation] = []
    retry_delay: Optional[float] = None
    if details:
        status = status_pb2.Status()
        try:
            status.ParseFromString(details)
        except Exception:  # a garbled trailer must not hide the status itself
            status.Clear()
        if status.message:
            message = status.message
        for any_detail in status.details:
            info = error_details_pb2.ErrorInfo()
            retry = error_details_pb2.RetryInfo()
            bad = error_details_pb2.BadRequest()
            pre = error_details_pb2.PreconditionFailure()
            if any_detail.Unpack(info):
                # Reasons are only unique within their domain.
                if info.domain in ("", DOMAIN):
                    reason = info.reason
                    metadata.update(info.metadata)
            elif any_detail.Unpack(retry):
                retry_delay = _duration_s(retry.retry_delay)
            elif any_detail.Unpack(bad):
                fields += [FieldViolation(v.field, v.description) for v in bad.field_violations]
            elif any_detail.Unpack(pre):
                preconditions += [PreconditionViolation(v.type, v.subject, v.description)
                                  for v in pre.violations]
    cls = _classify(code, reason, retry_delay)
    return cls(code, message, reason=reason, metadata=metadata, field_violations=fields,
               precondition_violations=preconditions, retry_delay=retry_delay,
               request_id=request_id)


def from_rpc_error(error: grpc.RpcError) -> CircumplexError:
    """The typed error for what a grpc stub raised (a grpc.Call too)."""
    code = error.code() if hasattr(error, "code") else grpc.StatusCode.UNKNOWN
    message = error.details() if hasattr(error, "details") else str(error)
    trailers = error.trailing_metadata() if hasattr(error, "trailing_metadata") else None
    return error_from_status(code, message or "", trailers)
