"""The gRPC and Protobuf modules protoc generates at build time.

They live in the build tree (BUILD/clients/python/gen, the
circumplex_python_stubs target), never in the source tree, so they always
match proto/; that folder must be on PYTHONPATH next to this package.
"""

try:
    from circumplex.v1 import stylizer_pb2, stylizer_pb2_grpc
    from google.rpc import error_details_pb2, status_pb2
except ImportError as e:  # say how to get them rather than just "no module"
    raise ImportError(
        "circumplex_client needs the stubs generated from proto/: run "
        "`cmake --build BUILD --target circumplex_python_stubs` and put "
        "BUILD/clients/python/gen on PYTHONPATH (" + str(e) + ")") from e

__all__ = ["stylizer_pb2", "stylizer_pb2_grpc", "status_pb2", "error_details_pb2"]
