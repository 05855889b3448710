"""``python -m benchmarks.echo_candidate ANSWERS.jsonl``: a trivial candidate for timing the conformance runner.

It answers every case line of stdin with the line of ANSWERS.jsonl of the same id (precomputed: the golden
binary64 twins of the expected values, text fields as published, the expected error codes), so that its own
run costs only a process start, reading the payload and writing the answers; benchmarks/__main__.py times
it alone on the same payload and subtracts that from the end-to-end time of ``eo-reference conform --cmd``.
"""

import json
import sys


def main(path: str) -> int:
    with open(path, encoding="utf-8") as fh:
        answers = {json.loads(line)["id"]: line for line in fh if line.strip()}
    out = []
    for line in sys.stdin:
        if line.strip():
            cid = line[8:line.index('"', 8)] if line.startswith('{"id": "') else json.loads(line)["id"]
            out.append(answers[cid])
    sys.stdout.write("".join(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1]))
