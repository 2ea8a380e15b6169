"""``bridgecheck trains list|show`` and ``bridgecheck resonance``."""

from __future__ import annotations

import argparse
import csv
import sys

from bridgecheck.analysis.resonance import cancellation_speeds_kmh, resonance_speeds_kmh
from bridgecheck.model import validate as v
from bridgecheck.model.train_library import get_train, list_trains


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "trains", help="the train library", description="List or show library trains."
    )
    tsub = p.add_subparsers(dest="trains_command", metavar="ACTION", parser_class=type(p))
    pl = tsub.add_parser(
        "list", help="list library trains", description="List every library train."
    )
    pl.set_defaults(func=_list)
    ps = tsub.add_parser(
        "show",
        help="axles of one train",
        description="Axle index, position behind the first axle [m] and load [kN].",
    )
    ps.add_argument("name", help="library name (see 'trains list') or a .toml/.csv train file")
    ps.add_argument(
        "--cars", type=int, default=None, help="number of cars (trains built from one repeated car)"
    )
    ps.add_argument(
        "--n-forces", type=int, default=None, help="HSLM-B: N from EN 1991-2 Figure 6.14"
    )
    ps.add_argument(
        "--spacing", type=float, default=None, help="HSLM-B: d [m] from EN 1991-2 Figure 6.14"
    )
    ps.add_argument("--format", choices=("table", "csv"), default="table")
    ps.set_defaults(func=_show)
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])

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
    r.set_defaults(func=_resonance)


def _list(args: argparse.Namespace) -> int:
    rows = []
    for name in list_trains():
        if name == "HSLM-B":
            rows.append((name, "hslm-b", "-", "-", "N, d from EN 1991-2 Fig. 6.14", "H"))
            continue
        t = get_train(name)
        rows.append(
            (
                t.name,
                t.kind,
                str(t.n_axles),
                f"{t.length_m:.3f}",
                f"{'10-DOF cars' if t.has_vehicle_data else 'axle loads only'}",
                t.confidence,
            )
        )
    _table(("name", "kind", "axles", "length_m", "data", "conf."), rows)
    return 0


def _show(args: argparse.Namespace) -> int:
    kw = {}
    if args.n_forces is not None or args.spacing is not None:
        kw = {"n_forces": args.n_forces, "spacing_m": args.spacing}
    if args.cars is not None:
        v.integer("--cars", args.cars, 1, 40)
    t = get_train(args.name, cars=args.cars, **kw)
    rows = [
        (str(j + 1), f"{x:.4f}", f"{w / 1e3:.3f}")
        for j, (x, w) in enumerate(zip(t.axle_positions_m, t.axle_loads_n))
    ]
    if args.format == "csv":
        w = csv.writer(sys.stdout, lineterminator="\n")
        w.writerow(("axle", "position_m", "load_kn"))
        w.writerows(rows)
        return 0
    print(
        f"{t.name}: {t.n_axles} axles, {t.length_m:.3f} m first to last axle, "
        f"total {t.total_load_n / 1e3:.1f} kN; source: {t.source} [{t.confidence}]"
    )
    _table(("axle", "position_m", "load_kn"), rows)
    return 0


def _resonance(args: argparse.Namespace) -> int:
    orders = v.integer("--orders", args.orders, 1, 100)
    speeds = resonance_speeds_kmh(
        v.positive("--frequency", args.frequency, unit="Hz", maximum=500.0),
        v.positive("--spacing", args.spacing, unit="m", maximum=1000.0),
        orders,
    )
    if args.span is not None:  # validated before anything is printed
        v.positive("--span", args.span, unit="m", maximum=1000.0)
    rows = [(str(i + 1), f"{s:.2f}", f"{s / 3.6:.3f}") for i, s in enumerate(speeds)]
    print(
        f"Resonance speeds V_i = f·L_V/i (paper eq. (15)), f = {args.frequency:g} Hz, "
        f"L_V = {args.spacing:g} m"
    )
    _table(("i", "speed_kmh", "speed_m_s"), rows)
    if args.span is not None:
        span = v.positive("--span", args.span, unit="m", maximum=1000.0)
        c = cancellation_speeds_kmh(args.frequency, span, orders)
        print(f"\nCancellation speeds 2·f·L/(2i−1), L = {span:g} m (design-codes.md §5.2)")
        _table(("i", "speed_kmh"), [(str(i + 2), f"{s:.2f}") for i, s in enumerate(c)])
    return 0


def _table(header: tuple[str, ...], rows: list[tuple[str, ...]]) -> None:
    widths = [
        max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(header)
    ]
    print("  ".join(h.ljust(w) for h, w in zip(header, widths)))
    print("  ".join("-" * w for w in widths))
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)))
