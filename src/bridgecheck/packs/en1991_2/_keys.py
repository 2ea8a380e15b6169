"""The pack's document: id of standards/en1991-2/2003+AC-2010.toml, as cited, and its data keys."""

DOC = "en1991-2"
DOCUMENT = "EN 1991-2"
EDITION = "2003+AC:2010"


def keys(group: str, *names: str) -> tuple[str, ...]:
    """Full data keys ``en1991-2/<group>.<name>`` for ``@rule(data=...)``."""
    return tuple(f"{DOC}/{group}.{n}" for n in names)
