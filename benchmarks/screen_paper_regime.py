"""Screen the open modelling choices against the paper's numbers (issue 10).

    OPENBLAS_NUM_THREADS=1 python benchmarks/screen_paper_regime.py [--tf 10] [--cheap]
        [--only NAME ...] [--out docs/data/screening.json] [--update-docs]

Runs every hypothesis of :data:`drillsim.analysis.screening.HYPOTHESES` at the paper's four points
(25/50, 35/60, 40/70, 10/70 m/h and rpm) at the paper's fidelity over ``--tf`` seconds,
and, with ``--cheap``, first the same screening on a 100-element model over 2 s with the
ranking of both. Writes the rows as JSON (``--out``) and, with ``--update-docs``, the
tables between the ``<!-- screening:... -->`` markers of docs/reproduction.md.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from drillsim.analysis.screening import HYPOTHESES, PAPER_POINTS, markdown_table, ranking, screen
from drillsim.io.atomic import write_text_atomic

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "reproduction.md"


def replace_block(text: str, name: str, body: str) -> str:
    begin, end = f"<!-- screening:{name}:begin -->", f"<!-- screening:{name}:end -->"
    if begin not in text or end not in text:
        raise SystemExit(f"docs/reproduction.md: markers {begin} ... {end} missing")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return f"{head}{begin}\n{body}\n{end}{tail}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tf", type=float, default=10.0, help="window of the full screening, s")
    parser.add_argument(
        "--cheap",
        action="store_true",
        help="also run the cheap screening (100 elements, 2 s) and compare rankings",
    )
    parser.add_argument("--only", nargs="*", help="hypotheses to run (default: all)")
    parser.add_argument("--out", default=str(ROOT / "docs" / "data" / "screening.json"))
    parser.add_argument("--update-docs", action="store_true")
    args = parser.parse_args()
    hypotheses = [h for h in HYPOTHESES if not args.only or h.name in args.only]
    points = list(PAPER_POINTS)
    log = lambda line: print(line, flush=True)  # noqa: E731
    output = {
        "t_final": args.tf,
        "points": [list(p) for p in points],
        "hypotheses": {h.name: h.description for h in hypotheses},
    }
    if args.cheap:
        print("cheap screening: 100 elements, 2 s")
        output["cheap"] = screen(hypotheses, points, 2.0, model_base={"n_elements": 100}, log=log)
    print(f"full screening: paper fidelity, {args.tf:g} s")
    output["full"] = screen(hypotheses, points, args.tf, log=log)
    for key in ("cheap", "full"):
        if key in output:
            output[f"ranking_{key}"] = ranking(output[key])
            print(f"ranking by mean rop ({key}):", ", ".join(output[f"ranking_{key}"]))
    path = Path(args.out)
    write_text_atomic(json.dumps(output, indent=1), path)
    print(f"wrote {path}")
    if args.update_docs:
        text = DOC.read_text()
        text = replace_block(text, "full", markdown_table(output["full"]))
        if "cheap" in output:
            text = replace_block(text, "cheap", markdown_table(output["cheap"]))
        write_text_atomic(text, DOC)
        print(f"updated {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
