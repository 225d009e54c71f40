#!/usr/bin/env python3
"""Re-performs a BVH clip towards an emotion on a circumplex-server.

    PYTHONPATH=build/clients/python/gen:clients/python \\
      python3 clients/python/examples/stylize_file.py IN.bvh --to sad -o OUT.bvh \\
      --server localhost:50051

--to takes an emotion word (`circumplex info` lists them) or a point as
"VALENCE,AROUSAL". Exit 1 for a file or request the server refuses, 2 when
the server cannot be reached or stays busy.
"""

from __future__ import annotations

import argparse
import sys
from typing import Tuple, Union

import circumplex_client as cc


def target(text: str) -> Union[str, Tuple[float, float]]:
    parts = text.split(",")
    if len(parts) == 2:
        try:
            return float(parts[0]), float(parts[1])
        except ValueError:
            pass
    return text


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("input", help="BVH file")
    parser.add_argument("--to", required=True, type=target, help="word or VALENCE,AROUSAL")
    parser.add_argument("-o", "--output", required=True, help="where to write the edited BVH")
    parser.add_argument("--server", default=cc.DEFAULT_SERVER, help="host:port")
    parser.add_argument("--strength", type=float, help="0 changes nothing, 1 aims at the target")
    parser.add_argument("--tls-ca", help="PEM CA file: connect with TLS")
    parser.add_argument("--token-file", help="file holding the bearer token")
    parser.add_argument("--retries", type=int, default=5,
                        help="attempts in all while the server is busy (default 5)")
    parser.add_argument("--deadline", type=float, help="seconds, retries included")
    args = parser.parse_args()

    token = None
    if args.token_file:
        with open(args.token_file) as f:
            token = f.read().strip()

    def say_retry(error: cc.CircumplexError, attempt: int, delay: float) -> None:
        print(f"busy ({error.reason or error.code.name}), attempt {attempt}; "
              f"retrying in {delay:.1f} s", file=sys.stderr)

    try:
        with cc.Client(args.server, root_cert=args.tls_ca, token=token, deadline_s=args.deadline,
                       retry=args.retries, on_retry=say_retry) as client:
            result = client.stylize(args.input, to=args.to, strength=args.strength)
    except cc.BvhError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except (cc.RetryableError, cc.DeadlineError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except cc.CircumplexError as e:
        print(f"error: the server refused Stylize: {e}", file=sys.stderr)
        return 1
    with open(args.output, "w") as f:
        f.write(result.bvh_text)
    s = result.summary
    print(f"{s.input_word} ({s.input.valence:+.2f}, {s.input.arousal:+.2f}) -> "
          f"{s.achieved_word} ({s.achieved.valence:+.2f}, {s.achieved.arousal:+.2f}), "
          f"target {s.target_word}; {s.input_duration_s:.2f} s -> {s.output_duration_s:.2f} s; "
          f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
