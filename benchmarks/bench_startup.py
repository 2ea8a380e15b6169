"""Start-up of the command line: ``bridgecheck trains list``, this tree against a previous commit.

Usage::

    python benchmarks/bench_startup.py                 # against the merge-base with main
    python benchmarks/bench_startup.py --base HEAD~3   # against any commit
    python benchmarks/bench_startup.py --runs 30

The previous commit is checked out into a temporary ``git worktree`` (removed afterwards) and run
with its ``src`` first on ``PYTHONPATH``, in the same interpreter and environment; the two are
run alternately, so that the load of a shared machine falls on both alike. Printed: the median
and the fastest wall time of the whole process (interpreter start, imports, the listing, exit),
the target (0.3 s) and the ratio old / new; then, for context, an empty interpreter and one that
only imports numpy (the floor of any command that builds a train), and the imports each tree makes
to build the parser (``python -X importtime``), heaviest first.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_S = 0.3
ROOT = Path(__file__).resolve().parents[1]
COMMAND = ["trains", "list"]


def _git(*args: str) -> str:
    return subprocess.run(
        ["git", "-C", str(ROOT), *args], check=True, capture_output=True, text=True
    ).stdout.strip()


def _env(src: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(src)}


def _wall_s(argv: list[str], env: dict[str, str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(argv, env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _cli(src: Path) -> tuple[list[str], dict[str, str]]:
    return [sys.executable, "-m", "bridgecheck.cli", *COMMAND], _env(src)


def _parser_imports(src: Path, top: int) -> list[str]:
    """The heaviest modules (cumulative µs) imported to build the parser."""
    # the parser's module: bridgecheck/cli/app.py now, bridgecheck/cli.py before the layout change
    module = (
        "bridgecheck.cli.app"
        if (src / "bridgecheck" / "cli" / "app.py").exists()
        else "bridgecheck.cli"
    )
    code = f"import {module} as a; a.build_parser()"
    err = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", code],
        env=_env(src),
        capture_output=True,
        text=True,
        check=True,
    ).stderr
    rows = []
    for line in err.splitlines():
        parts = line.split("|")
        if len(parts) == 3 and parts[1].strip().isdigit() and not parts[2].startswith("  "):
            rows.append((int(parts[1]), parts[2].strip()))  # top-level imports only
    rows.sort(reverse=True)
    total = sum(us for us, _ in rows)
    return [f"{total / 1e3:7.1f} ms in all"] + [f"{us / 1e3:7.1f} ms {n}" for us, n in rows[:top]]


def _summary(name: str, times: list[float]) -> str:
    return f"{name:<34} median {statistics.median(times):.3f} s   fastest {min(times):.3f} s"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--base", default=None, help="previous commit (default: merge-base with main)")
    ap.add_argument("--runs", type=int, default=15, help="runs of each (default 15)")
    args = ap.parse_args()
    base = args.base or _git("merge-base", "HEAD", "main")
    base_short = _git("rev-parse", "--short", base)
    new_src = ROOT / "src"
    with tempfile.TemporaryDirectory(prefix="bench-startup-") as tmp:
        old_tree = Path(tmp) / "old"
        _git("worktree", "add", "--detach", str(old_tree), base)
        try:
            old_src = old_tree / "src"
            for src in (new_src, old_src):  # warm the file cache and the bytecode of both
                _wall_s(*_cli(src))
            new, old, bare, numpy = [], [], [], []
            for _ in range(args.runs):
                new.append(_wall_s(*_cli(new_src)))
                old.append(_wall_s(*_cli(old_src)))
                bare.append(_wall_s([sys.executable, "-c", "pass"], _env(new_src)))
                numpy.append(_wall_s([sys.executable, "-c", "import numpy"], _env(new_src)))
            new_imports, old_imports = _parser_imports(new_src, 6), _parser_imports(old_src, 6)
        finally:
            _git("worktree", "remove", "--force", str(old_tree))
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    m_new, m_old = statistics.median(new), statistics.median(old)
    print(f"bridgecheck {' '.join(COMMAND)}: {args.runs} runs each, 1-min load {load:.2f}")
    print(_summary("this tree", new))
    print(_summary(f"previous commit {base_short}", old))
    print(f"target {TARGET_S:.1f} s: {'met' if m_new <= TARGET_S else 'NOT met'} (median)")
    print(f"ratio previous / this tree: {m_old / m_new:.2f}× faster (median)")
    print(_summary("python -c pass", bare))
    print(_summary("python -c 'import numpy'", numpy))
    print("imports to build the parser, this tree:")
    print("\n".join("  " + r for r in new_imports))
    print(f"imports to build the parser, {base_short}:")
    print("\n".join("  " + r for r in old_imports))
    return 0


if __name__ == "__main__":
    sys.exit(main())
