"""``bridgecheck trains list`` and ``bridgecheck trains show NAME``: the train library."""

from __future__ import annotations

import argparse
import csv
import sys

from bridgecheck.cli.text import print_table, show_help
from bridgecheck.model import validate as v


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "trains", help="the train library", description="List or show library trains."
    )
    tsub = p.add_subparsers(dest="trains_command", metavar="ACTION", parser_class=type(p))
    pl = tsub.add_parser(
        "list", help="list library trains", description="List every library train."
    )
    pl.set_defaults(func=run_list)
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
    ps.set_defaults(func=run_show)
    p.set_defaults(func=show_help(p))


def run_list(args: argparse.Namespace) -> int:
    from bridgecheck.model.train_library import get_train, list_trains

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
    print_table(("name", "kind", "axles", "length_m", "data", "conf."), rows)
    return 0


def run_show(args: argparse.Namespace) -> int:
    from bridgecheck.model.train_library import get_train
    from bridgecheck.units import n_to_kn

    kw = {}
    if args.n_forces is not None or args.spacing is not None:
        kw = {"n_forces": args.n_forces, "spacing_m": args.spacing}
    if args.cars is not None:
        v.integer("--cars", args.cars, 1, 40)
    t = get_train(args.name, cars=args.cars, **kw)
    rows = [
        (str(j + 1), f"{x:.4f}", f"{n_to_kn(w):.3f}")
        for j, (x, w) in enumerate(zip(t.axle_positions_m, t.axle_loads_n, strict=True))
    ]
    if args.format == "csv":
        w = csv.writer(sys.stdout, lineterminator="\n")
        w.writerow(("axle", "position_m", "load_kn"))
        w.writerows(rows)
        return 0
    print(
        f"{t.name}: {t.n_axles} axles, {t.length_m:.3f} m first to last axle, "
        f"total {n_to_kn(t.total_load_n):.1f} kN; source: {t.source} [{t.confidence}]"
    )
    print_table(("axle", "position_m", "load_kn"), rows)
    return 0
