"""``bridgecheck rules list [--format table|md|json]``: the installed rule packs and their rules."""

from __future__ import annotations

import argparse
import json

from bridgecheck.cli.text import show_help


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    r = sub.add_parser(
        "rules",
        help="the installed rule packs and their rules",
        description="List every rule with id, clause, pack and distribution.",
    )
    rsub = r.add_subparsers(dest="rules_command", metavar="ACTION", parser_class=type(r))
    rl = rsub.add_parser("list", help="list every rule", description="List every installed rule.")
    rl.add_argument("--format", choices=("table", "md", "json"), default="table")
    rl.set_defaults(func=run_list)
    r.set_defaults(func=show_help(r))


def rules_rows() -> list[dict[str, str]]:
    """One row per installed rule: id, clause, title, pack, distribution, confidence."""
    from bridgecheck.rules.registry import discover

    reg = discover()
    return [
        {
            "id": r.id,
            "clause": str(r.clause),
            "title": r.title,
            "pack": lp.pack.name,
            "distribution": f"{lp.distribution} {lp.version}".strip(),
            "confidence": r.confidence,
        }
        for lp, r in reg.rules()
    ]


_COLUMNS = ("id", "clause", "pack", "distribution", "confidence", "title")


def run_list(args: argparse.Namespace) -> int:
    rows = rules_rows()
    if args.format == "json":
        print(json.dumps(rows, indent=1, ensure_ascii=False))
    elif args.format == "md":
        _print_markdown(rows)
    else:
        _print_table(rows)
    return 0


def _print_markdown(rows: list[dict[str, str]]) -> None:
    print("| " + " | ".join(_COLUMNS) + " |")
    print("|" + "---|" * len(_COLUMNS))
    for r in rows:
        print("| " + " | ".join(r[c].replace("|", "\\|") for c in _COLUMNS) + " |")


def _print_table(rows: list[dict[str, str]]) -> None:
    """Columns padded to their widest cell; the title, last, is not padded."""
    cols = _COLUMNS[:-1]
    widths = [max(len(c), *(len(r[c]) for r in rows)) for c in cols]
    print("  ".join(c.ljust(w) for c, w in zip(cols, widths, strict=True)) + "  title")
    for r in rows:
        cells = (r[c].ljust(w) for c, w in zip(cols, widths, strict=True))
        print("  ".join(cells) + "  " + r["title"])
