"""A temporary copy of ``standards/`` with numbers changed: tests that a value reaches the code.

``with changed_standards(tmp_path, {"en1991-2/speeds.min_speed": 45.0}): ...`` copies the
folder, rewrites the ``value`` of each key in its built-in file (the unit stays as written),
points bridgecheck at the copy through ``BRIDGECHECK_STANDARDS_PATH`` and clears the caches; on
exit the environment and the caches are restored.
"""

from __future__ import annotations

import os
import re
import shutil
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

from bridgecheck.rules.data import BUILTIN_DOCUMENTS, clear_caches
from bridgecheck.runtime.resources import standards_dir

ENV = "BRIDGECHECK_STANDARDS_PATH"
_SECTION = re.compile(r"^\[([^\]]+)\]\s*$")


def _set_value(root: Path, key: str, value: float) -> None:
    doc_id, _, rest = key.partition("/")
    group, _, name = rest.partition(".")
    path = root / BUILTIN_DOCUMENTS[doc_id]
    value_re = re.compile(rf"^({re.escape(name)}\s*=\s*\{{\s*value\s*=\s*)([^,}}]+)")
    lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    section, hits = "", 0
    for i, line in enumerate(lines):
        m = _SECTION.match(line)
        if m:
            section = m.group(1)
            continue
        if section == group and value_re.match(line):
            lines[i] = value_re.sub(lambda mm: f"{mm.group(1)}{value!r}", line, count=1)
            hits += 1
    assert hits == 1, f"{key}: found {hits} value lines in {path}"
    path.write_text("".join(lines), encoding="utf-8")


@contextmanager
def changed_standards(tmp_path: Path, changes: Mapping[str, float]) -> Iterator[Path]:
    """A copy of standards/ with ``changes`` (``{"<doc>/<group>.<name>": value}``) in use."""
    root = tmp_path / "standards"
    shutil.copytree(standards_dir(), root)
    for key, value in changes.items():
        _set_value(root, key, value)
    old = os.environ.get(ENV)
    os.environ[ENV] = str(root)
    clear_caches()
    try:
        yield root
    finally:
        if old is None:
            os.environ.pop(ENV, None)
        else:
            os.environ[ENV] = old
        clear_caches()
