"""Runs rules on a context.

- Each rule gets a fresh :class:`~bridgecheck.rules.context.Params` restricted to the data keys it
  declared; the values it actually reads decide the result's ``confidence`` (weakest of the
  rule's own tag and every value read) and ``unverified`` (True when any is tagged L).
- A rule that raises becomes ``Status.ERROR`` naming its pack and distribution; the other rules
  still run. A rule returning something other than a CheckResult, or a result with another
  rule's id, is an ERROR too.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Iterable
from dataclasses import dataclass, replace

from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.data import StandardsData, weakest
from bridgecheck.rules.registry import LoadedPack, Rule
from bridgecheck.rules.results import CheckResult, DataValue, Status


@dataclass(frozen=True)
class EngineOutput:
    results: tuple[CheckResult, ...]
    data_values: tuple[DataValue, ...]
    seconds: dict[str, float]


def run_rule(
    rule: Rule, ctx: CheckContext, data: StandardsData, pack: str = "", distribution: str = ""
) -> tuple[CheckResult, dict[str, DataValue]]:
    """Run one rule; never raises (a crash is returned as an ERROR result)."""
    p = Params(rule, data, pack)
    try:
        res = rule.func(ctx, p)
        if not isinstance(res, CheckResult):
            raise TypeError(f"returned {type(res).__name__}, not a CheckResult")
        if res.rule_id != rule.id:
            raise ValueError(f"returned a result with rule id {res.rule_id!r}")
    except Exception as exc:  # a broken rule must not sink the report
        where = f"pack {pack!r}" + (f" from {distribution}" if distribution else "")
        tb = traceback.extract_tb(exc.__traceback__)
        loc = f" at {tb[-1].filename.rsplit('/', 1)[-1]}:{tb[-1].lineno}" if tb else ""
        res = CheckResult(
            rule_id=rule.id,
            clause=rule.clause,
            title=rule.title,
            status=Status.ERROR,
            note=f"rule raised {type(exc).__name__}: {exc} ({where}{loc})",
        )
    tags = [rule.confidence] + [v.confidence for v in p.used.values()]
    conf = weakest(tags)
    unverified = conf == "L"
    note = res.note
    low = sorted(k for k, v in p.used.items() if v.confidence == "L")
    if low:
        note = (
            (note + " " if note else "")
            + "Unverified: uses L-tagged values "
            + ", ".join(low)
            + "."
        )
    elif rule.confidence == "L":
        note = (
            note + " " if note else ""
        ) + "Unverified: the rule's clause attribution is tagged L."
    res = replace(
        res,
        pack=pack or res.pack,
        quantity=res.quantity or rule.quantity,
        confidence=conf,
        unverified=unverified,
        note=note,
        inputs={**dict(res.inputs), **{f"data:{k}": v.si for k, v in p.used.items()}},
    )
    return res, {k: v.data_value() for k, v in p.used.items()}


def run_packs(packs: Iterable[LoadedPack], ctx: CheckContext, data: StandardsData) -> EngineOutput:
    """Run every rule of every pack, in order."""
    results: list[CheckResult] = []
    used: dict[str, DataValue] = {}
    seconds: dict[str, float] = {}
    for lp in packs:
        t0 = time.perf_counter()
        for r in lp.pack.rules:
            res, dv = run_rule(
                r, ctx, data, lp.pack.name, f"{lp.distribution} {lp.version}".strip()
            )
            results.append(res)
            used.update(dv)
        seconds[lp.pack.name] = time.perf_counter() - t0
    return EngineOutput(tuple(results), tuple(used[k] for k in sorted(used)), seconds)
