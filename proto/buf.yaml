# buf (scripts/check-proto runs it; the CLI is pinned in scripts/buf):
# `buf lint` with the STANDARD and COMMENTS rules on the circumplex.v1 API
# and the bundle schema, and `buf breaking` against the API as frozen
# (circumplex-v1.binpb, see COMPATIBILITY.md).
#
# No rule is excepted. google/rpc/ is left out: those files keep the
# googleapis names and numbers by design (they are a wire-compatible copy).
version: v2
modules:
  - path: .
    excludes:
      - google
lint:
  use:
    - STANDARD
    - COMMENTS
  disallow_comment_ignores: true
breaking:
  use:
    - FILE
