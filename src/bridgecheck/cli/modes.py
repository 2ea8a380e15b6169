"""``bridgecheck modes PROJECT [--count N] [--format table|csv]``: the bridge's bending modes.

One row per mode: its number, frequency [Hz] and the span whose displacement dominates (the
span holding the largest |φ|; 1 = the entry span). Exact for any span arrangement
(:mod:`bridgecheck.model.modes`: closed forms per span, every mode found by counting).
"""

from __future__ import annotations

import argparse
import csv
import sys

from bridgecheck.cli.text import print_table
from bridgecheck.model import validate as v


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "modes",
        help="bending modes of the project's bridge (frequency, dominant span)",
        description="Frequencies of the bridge's bending modes and the span whose "
        "displacement dominates each (exact for continuous girders and viaducts).",
    )
    p.add_argument("project", help="project file (.toml)")
    p.add_argument(
        "--count",
        type=int,
        default=None,
        metavar="N",
        help="number of modes (default: the modes the solvers keep, n_modes per span)",
    )
    p.add_argument("--format", choices=("table", "csv"), default="table")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from bridgecheck.model.bridge import MAX_GIRDER_MODES
    from bridgecheck.model.project import load_project

    bridge = load_project(args.project).bridge
    n = (
        bridge.n_modes_total
        if args.count is None
        else v.integer("--count", args.count, 1, MAX_GIRDER_MODES)
    )
    modes = bridge.modes(n)
    span = modes.dominant_span()
    rows = [
        (str(k + 1), f"{f:.6g}", str(int(span[k]) + 1)) for k, f in enumerate(modes.frequencies_hz)
    ]
    header = ("mode", "frequency_hz", "dominant_span")
    if args.format == "csv":
        w = csv.writer(sys.stdout, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)
        return 0
    spans = "+".join(f"{x:g}" for x in bridge.spans)
    kind = "" if bridge.is_single_span else f", {bridge.continuity}"
    print(f"{bridge.name}: spans {spans} m{kind}")
    print_table(header, rows)
    return 0
