"""circumplex_client: a small Python client of the circumplex gRPC service.

    from circumplex_client import Client
    with Client("localhost:50051") as client:
        report, = client.analyze("clip.bvh")
        result = client.stylize("clip.bvh", to="sad")

Needs the stubs generated at build time on PYTHONPATH (see _stubs.py).
"""

from circumplex_client.bvh import (BvhClip, BvhError, BvhJoint, frame_batches, parse_bvh,
                                   read_bvh, skeleton_message)
from circumplex_client.client import (DEFAULT_SERVER, Client, RetryPolicy, StylizeResult, analyze,
                                      stylize)
from circumplex_client.errors import (AuthError, CallCancelledError, CircumplexError,
                                      DeadlineError, FieldViolation, InvalidRequestError,
                                      PreconditionError, PreconditionViolation, RetryableError,
                                      ServerError, error_from_status, from_rpc_error)
from circumplex_client._stubs import stylizer_pb2 as pb

__all__ = [
    "AuthError", "BvhClip", "BvhError", "BvhJoint", "CallCancelledError", "CircumplexError",
    "Client", "DEFAULT_SERVER", "DeadlineError", "FieldViolation", "InvalidRequestError",
    "PreconditionError", "PreconditionViolation", "RetryPolicy", "RetryableError", "ServerError",
    "StylizeResult", "analyze", "error_from_status", "frame_batches", "from_rpc_error", "parse_bvh",
    "pb", "read_bvh", "skeleton_message", "stylize",
]
