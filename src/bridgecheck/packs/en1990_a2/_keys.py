"""The pack's document: id of standards/en1990-a2/2002+A1-2005.toml, as cited, and its data keys."""

DOC = "en1990-a2"
DOCUMENT = "EN 1990"
EDITION = "2002+A1:2005"


def keys(group: str, *names: str) -> tuple[str, ...]:
    """Full data keys ``en1990-a2/<group>.<name>`` for ``@rule(data=...)``."""
    return tuple(f"{DOC}/{group}.{n}" for n in names)
