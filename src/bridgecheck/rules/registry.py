"""Rules, rule packs and their discovery through the ``bridgecheck.rulepacks`` entry-point group.

A *rule* is a pure function ``f(ctx: CheckContext, p: Params) -> CheckResult`` wrapped by
:func:`rule`, which attaches a stable id, a clause reference, a title and the data keys it reads.
A *rule pack* (:class:`RulePack`) groups rules with the standards files they need and is
published as an entry point (the built-in packs too)::

    [project.entry-points."bridgecheck.rulepacks"]
    en1990-a2 = "bridgecheck.packs.en1990_a2:PACK"

:func:`discover` loads every entry point in a deterministic order (entry-point name, then
distribution name). Failures are :class:`~bridgecheck.errors.RulePackError` naming
``distribution[entry point]``: a pack that fails to import, an object that is not a RulePack, an
unsupported ``api_version``, duplicate rule ids (both distributions named).
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bridgecheck.errors import InputError, RulePackError
from bridgecheck.rules.quantities import is_quantity_name
from bridgecheck.rules.results import ClauseRef, PackInfo

if TYPE_CHECKING:
    from bridgecheck.rules.context import CheckContext, Params
    from bridgecheck.rules.results import CheckResult

ENTRY_POINT_GROUP = "bridgecheck.rulepacks"
#: Rule-pack API versions this bridgecheck can run.
SUPPORTED_API_VERSIONS: frozenset[int] = frozenset({1})
API_VERSION = 1

RULE_ID_RE = re.compile(r"^[a-z0-9][a-z0-9._-]*:[A-Za-z0-9][A-Za-z0-9._()\-]*$")
DATA_KEY_RE = re.compile(r"^[a-z0-9][a-z0-9._-]*/[A-Za-z0-9_]+\.[A-Za-z0-9_]+$")

RuleFunc = Callable[["CheckContext", "Params"], "CheckResult"]


@dataclass(frozen=True)
class Rule:
    """A rule: stable id, clause, title, the data keys it may read, and the function.

    Attributes:
        id: ``<pack>:<clause>[-<paragraph>]`` (checked against :data:`RULE_ID_RE`).
        clause: where it comes from.
        title: short paraphrase (never copied clause text).
        func: ``f(ctx, p) -> CheckResult``.
        data: full data keys ``<doc>/<group>.<name>`` the rule may read through ``p``.
        confidence: confidence of the rule's attribution/logic itself (e.g. "M" for a flow chart
            branch reconstructed from memory); combined with the data used.
        needs: free-text list of the context tables used (documentation).
        quantity: what the rule checks (:mod:`bridgecheck.rules.quantities`), e.g.
            ``"deck_acceleration"``; the core and the report find results by it, never by id.
            Empty for a rule that checks no single quantity.
    """

    id: str
    clause: ClauseRef
    title: str
    func: RuleFunc
    data: tuple[str, ...] = ()
    confidence: str = "H"
    needs: tuple[str, ...] = ()
    quantity: str = ""

    def __post_init__(self) -> None:
        if not RULE_ID_RE.match(self.id):
            raise RulePackError(
                f"rule id {self.id!r} does not match <pack>:<clause> ({RULE_ID_RE.pattern})"
            )
        for k in self.data:
            if not DATA_KEY_RE.match(k):
                raise RulePackError(f"rule {self.id}: data key {k!r} is not '<doc>/<group>.<name>'")
        if self.quantity and not is_quantity_name(self.quantity):
            raise RulePackError(
                f"rule {self.id}: quantity {self.quantity!r} is not lower-case words joined by '_'"
            )
        if self.confidence not in ("H", "M", "L"):
            raise RulePackError(
                f"rule {self.id}: confidence {self.confidence!r} not one of H, M, L"
            )

    def __call__(self, ctx: CheckContext, p: Params) -> CheckResult:
        return self.func(ctx, p)

    @property
    def doc(self) -> str:
        return (self.func.__doc__ or "").strip().splitlines()[0] if self.func.__doc__ else ""


def rule(
    *,
    id: str,
    clause: ClauseRef,
    title: str,
    data: Sequence[str] = (),
    confidence: str = "H",
    needs: Sequence[str] = (),
    quantity: str = "",
) -> Callable[[RuleFunc], Rule]:
    """Decorator turning a pure function into a :class:`Rule`."""

    def wrap(func: RuleFunc) -> Rule:
        return Rule(
            id=id,
            clause=clause,
            title=title,
            func=func,
            data=tuple(data),
            confidence=confidence,
            needs=tuple(needs),
            quantity=quantity,
        )

    return wrap


@dataclass(frozen=True)
class RulePack:
    """A set of rules and the standards files they read.

    Attributes:
        name: pack name, e.g. ``"en1990-a2"``; rule ids start with ``<name>:``.
        title: one line.
        rules: the rules, in report order.
        data_files: ``{doc_id: path relative to data_root}``.
        data_root: folder of the data files; None → bridgecheck's ``standards/`` folder.
        aliases: names a project may use (matched case- and punctuation-insensitively).
        api_version: the rule-pack API the pack is written for.
    """

    name: str
    title: str
    rules: tuple[Rule, ...]
    data_files: Mapping[str, str] = field(default_factory=dict)
    data_root: Path | None = None
    aliases: tuple[str, ...] = ()
    api_version: int = API_VERSION

    def data_paths(self) -> dict[str, Path]:
        from bridgecheck.runtime.resources import standards_dir

        root = Path(self.data_root) if self.data_root is not None else standards_dir()
        return {k: root / v for k, v in self.data_files.items()}


@dataclass(frozen=True)
class LoadedPack:
    """A pack with where it came from."""

    pack: RulePack
    entry_point: str
    distribution: str
    version: str

    def info(self) -> PackInfo:
        return PackInfo(
            name=self.pack.name,
            title=self.pack.title,
            distribution=self.distribution,
            version=self.version,
            api_version=self.pack.api_version,
            rules=len(self.pack.rules),
        )


def normalise_name(name: str) -> str:
    """Case- and punctuation-insensitive key: ``"EN 1991-2"`` → ``"en19912"``."""
    return re.sub(r"[^a-z0-9]", "", name.lower())


@dataclass(frozen=True)
class Registry:
    """Every loaded pack, in deterministic order."""

    packs: tuple[LoadedPack, ...]

    def __post_init__(self) -> None:
        seen_rules: dict[str, LoadedPack] = {}
        seen_names: dict[str, LoadedPack] = {}
        for lp in self.packs:
            where = f"{lp.distribution}[{lp.entry_point}]"
            prev = seen_names.get(normalise_name(lp.pack.name))
            if prev is not None:
                raise RulePackError(
                    f"{where}: pack name {lp.pack.name!r} is already provided by "
                    f"{prev.distribution}[{prev.entry_point}] (its rule ids "
                    "would collide)"
                )
            seen_names[normalise_name(lp.pack.name)] = lp
            for r in lp.pack.rules:
                prev = seen_rules.get(r.id)
                if prev is not None:
                    raise RulePackError(
                        f"{where}: duplicate rule id {r.id!r}, also defined by "
                        f"{prev.distribution}[{prev.entry_point}] (pack {prev.pack.name!r})"
                    )
                seen_rules[r.id] = lp

    def rules(self) -> list[tuple[LoadedPack, Rule]]:
        return [(lp, r) for lp in self.packs for r in lp.pack.rules]

    def names(self) -> list[str]:
        return [lp.pack.name for lp in self.packs]

    def resolve(
        self, names: Iterable[str], field_name: str = "analysis.standards"
    ) -> list[LoadedPack]:
        """Map project names (``"EN1991-2"``, ``"en 1990 a2"``, ...) to packs, in the given order.

        Unknown names raise InputError with a did-you-mean hint.
        """
        table: dict[str, LoadedPack] = {}
        for lp in self.packs:
            for n in (lp.pack.name, lp.entry_point, *lp.pack.aliases):
                table.setdefault(normalise_name(n), lp)
        out: list[LoadedPack] = []
        for i, n in enumerate(names):
            found = table.get(normalise_name(n))
            if found is None:
                opts = [a for lp in self.packs for a in lp.pack.aliases] + [
                    lp.pack.name for lp in self.packs
                ]
                close = difflib.get_close_matches(
                    normalise_name(n), [normalise_name(o) for o in opts], n=1, cutoff=0.6
                )
                hint = None
                if close:
                    match = next(o for o in opts if normalise_name(o) == close[0])
                    hint = f"did you mean {match!r}?"
                raise InputError(
                    f"{field_name}[{i}]",
                    n,
                    "one of the installed rule packs: " + ", ".join(self.names()),
                    hint,
                )
            if found not in out:
                out.append(found)
        return out


def _load_entry_point(ep: Any) -> LoadedPack:
    dist = getattr(ep, "dist", None)
    dist_name = dist.name if dist is not None else "unknown-distribution"
    version = dist.version if dist is not None else "?"
    where = f"{dist_name}[{ep.name}]"
    try:
        obj = ep.load()
    except Exception as exc:  # any import failure of third-party code
        raise RulePackError(
            f"{where}: rule pack {ep.value!r} failed to import: {type(exc).__name__}: {exc}"
        ) from exc
    if not isinstance(obj, RulePack):
        raise RulePackError(
            f"{where}: {ep.value!r} is a {type(obj).__name__}, not a bridgecheck.rules.RulePack"
        )
    if obj.api_version not in SUPPORTED_API_VERSIONS:
        raise RulePackError(
            f"{where}: rule pack {obj.name!r} is written for rule-pack API "
            f"version {obj.api_version!r}; this bridgecheck supports "
            f"{', '.join(str(v) for v in sorted(SUPPORTED_API_VERSIONS))}"
        )
    for r in obj.rules:
        if not isinstance(r, Rule):
            raise RulePackError(f"{where}: pack {obj.name!r} lists {r!r}, not a Rule (use @rule)")
        if not r.id.startswith(f"{obj.name}:"):
            raise RulePackError(
                f"{where}: rule id {r.id!r} does not start with the pack name '{obj.name}:'"
            )
    return LoadedPack(pack=obj, entry_point=ep.name, distribution=dist_name, version=version)


def discover(group: str = ENTRY_POINT_GROUP) -> Registry:
    """Load every rule pack of the entry-point ``group`` (deterministic order)."""
    eps = list(metadata.entry_points(group=group))
    uniq: dict[tuple[str, str, str], Any] = {}
    for ep in eps:  # the same distribution may be visible twice on sys.path
        dist = getattr(ep, "dist", None)
        key = (ep.name, dist.name if dist is not None else "", ep.value)
        uniq.setdefault(key, ep)
    ordered = sorted(
        uniq.values(), key=lambda e: (e.name, getattr(getattr(e, "dist", None), "name", "") or "")
    )
    return Registry(tuple(_load_entry_point(ep) for ep in ordered))


def registry_from_packs(
    packs: Sequence[RulePack], distribution: str = "local", version: str = ""
) -> Registry:
    """A registry of packs given directly (tests, notebooks)."""
    return Registry(tuple(LoadedPack(p, p.name, distribution, version) for p in packs))
