"""Run the whole paper study: the stages in order, timed, on one executor."""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Executor
from dataclasses import dataclass, field

import pandas as pd

from bridgecheck.analysis.corrected_model import CorrectedModel
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.runtime.executors import use_executor
from bridgecheck.study.paper.assumptions import assumptions_table
from bridgecheck.study.paper.claims import ClaimInputs, claims_table
from bridgecheck.study.paper.inputs import StudyConfig, parametric_grid, study_inputs
from bridgecheck.study.paper.sensitivity import sensitivity_table
from bridgecheck.study.paper.stages import (
    analytic_vs_fe,
    analytic_vs_fe_histories,
    corrected_model_deviation,
    deviation_table,
    element_size_comparison,
    four_model_histories,
    four_model_speeds,
    four_models,
    mass_ratio_study,
    resonance_table,
    stiffness_study,
)

__all__ = ["PaperStudy", "run_paper_study"]

_DEFAULT_CONFIG = StudyConfig()


@dataclass(frozen=True)
class PaperStudy:
    """All tables of the rerun (pandas DataFrames) and the claims and assumptions."""

    config: StudyConfig
    bridge: Bridge
    train: Train
    corrected: CorrectedModel
    table3: pd.DataFrame
    element_study: pd.DataFrame
    analytic_vs_fe: pd.DataFrame
    histories: dict[str, pd.DataFrame]
    four_models: pd.DataFrame
    deviation: pd.DataFrame
    mass_ratios: pd.DataFrame
    stiffness: pd.DataFrame
    corrected_deviation: pd.DataFrame
    sensitivity: pd.DataFrame
    claims: pd.DataFrame
    assumptions: pd.DataFrame
    timings: dict[str, float] = field(default_factory=dict)


class _Stages:
    """Times the study's stages and reports them through ``progress(stage, done, total)``."""

    TOTAL = 9

    def __init__(self, progress: Callable[[str, int, int], None] | None) -> None:
        self.progress = progress
        self.timings: dict[str, float] = {}

    @contextlib.contextmanager
    def stage(self, name: str) -> Iterator[None]:
        t0 = time.perf_counter()
        yield
        self.timings[name] = time.perf_counter() - t0
        if self.progress is not None:
            self.progress(name, len(self.timings), self.TOTAL)


def run_paper_study(
    config: StudyConfig = _DEFAULT_CONFIG,
    executor: Executor | str | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> PaperStudy:
    """Run the whole study. ``progress(stage, done, total)`` is called as stages complete.

    ``executor``: a :class:`concurrent.futures.Executor` (used, not shut down), ``"serial"``, or
    None → the local process pool (:func:`bridgecheck.runtime.executors.owned_pool`).
    """
    stages = _Stages(progress)
    with use_executor(executor) as ex:
        inp = study_inputs(config)
        with stages.stage("Table 3"):
            table3 = resonance_table(inp)
        with stages.stage("Fig. 5"):
            es = element_size_comparison(inp)
        with stages.stage("Figs. 6-7"):
            avf = analytic_vs_fe(inp, ex)
            histories = analytic_vs_fe_histories(inp)
        with stages.stage("Figs. 8-9, 12-13"):
            four = four_models(inp.bridge, [inp.train], four_model_speeds(config), inp, ex)
            dev = deviation_table(four)
        with stages.stage("Figs. 10-11"):
            histories.update(four_model_histories(inp))
        spp = parametric_grid(config, inp.v1)
        with stages.stage("Table 4, Figs. 14-17"):
            mr_dev = mass_ratio_study(inp, spp, ex)
        with stages.stage("Fig. 18"):
            corr = corrected_model_deviation(inp, mr_dev)
        with stages.stage("Table 5, Fig. 19"):
            stiff = stiffness_study(inp, spp, ex)
        with stages.stage("sensitivity"):
            sens = sensitivity_table(inp, ex)
    claims = claims_table(ClaimInputs(inp, table3, es, avf, dev, mr_dev, corr, stiff))
    return PaperStudy(
        config=config,
        bridge=inp.bridge,
        train=inp.train,
        corrected=inp.corrected,
        table3=table3,
        element_study=es,
        analytic_vs_fe=avf,
        histories=histories,
        four_models=four,
        deviation=dev,
        mass_ratios=mr_dev,
        stiffness=stiff,
        corrected_deviation=corr,
        sensitivity=sens,
        claims=claims,
        assumptions=assumptions_table(config, inp.bridge, inp.train),
        timings=stages.timings,
    )
