"""``bridgecheck resonance --frequency HZ --spacing M [--orders N] [--span M]``.

Resonance speeds V_i = f·L_V/i (paper eq. (15); EN 1991-2 6.4.6.2) and, with ``--span``, the
single-load cancellation speeds 2·f·L/(2i − 1), i ≥ 2, where the free vibration left by one
load crossing the span vanishes (simply supported beam, mode 1; [Yang1997]).
"""

from __future__ import annotations

import argparse

from bridgecheck.cli.text import print_table
from bridgecheck.model import validate as v


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    r = sub.add_parser(
        "resonance",
        help="resonance speeds V = f·L_V/i (paper eq. (15))",
        description="Resonance speeds V_i = f·d/i (paper eq. (15)) and, with --span, "
        "the single-load cancellation speeds 2·f·L/(2i−1).",
    )
    r.add_argument(
        "--frequency", type=float, required=True, metavar="HZ", help="natural frequency f [Hz]"
    )
    r.add_argument(
        "--spacing",
        type=float,
        required=True,
        metavar="M",
        help="characteristic load spacing L_V [m] (car length; D for HSLM-A)",
    )
    r.add_argument(
        "--orders", type=int, default=5, metavar="N", help="number of orders i (default 5)"
    )
    r.add_argument(
        "--span", type=float, default=None, metavar="M", help="span [m] for cancellation speeds"
    )
    r.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from bridgecheck.analysis.resonance import cancellation_speeds_kmh, resonance_speeds_kmh
    from bridgecheck.units import kmh_to_ms

    orders = v.integer("--orders", args.orders, 1, 100)
    speeds = resonance_speeds_kmh(
        v.positive("--frequency", args.frequency, unit="Hz", maximum=500.0),
        v.positive("--spacing", args.spacing, unit="m", maximum=1000.0),
        orders,
    )
    span = None
    if args.span is not None:  # validated before anything is printed
        span = v.positive("--span", args.span, unit="m", maximum=1000.0)
    print(
        f"Resonance speeds V_i = f·L_V/i (paper eq. (15)), f = {args.frequency:g} Hz, "
        f"L_V = {args.spacing:g} m"
    )
    print_table(
        ("i", "speed_kmh", "speed_m_s"),
        [(str(i + 1), f"{s:.2f}", f"{kmh_to_ms(s):.3f}") for i, s in enumerate(speeds)],
    )
    if span is not None:
        c = cancellation_speeds_kmh(args.frequency, span, orders)
        print(f"\nCancellation speeds 2·f·L/(2i−1), L = {span:g} m (single load, [Yang1997])")
        print_table(("i", "speed_kmh"), [(str(i + 2), f"{s:.2f}") for i, s in enumerate(c)])
    return 0
