"""A stand-in benchmark for the driver's tests: prints targets, writes its JSON, ends as told."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", type=Path)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--end", choices=["ok", "fail", "hang"], default="ok")
    args = ap.parse_args()
    print("first target: 1 ms PASS", flush=True)
    print("second   target:   9 ms   MISS", flush=True)
    print("two at once PASS PASS", flush=True)
    if args.json is not None:
        args.json.write_text(json.dumps({"benchmark": "fake", "quick": args.quick}))
    if args.end == "hang":
        time.sleep(60)
    return 3 if args.end == "fail" else 0


if __name__ == "__main__":
    sys.exit(main())
