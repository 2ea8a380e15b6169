"""Fixtures of the report tests (the report itself is built in ``_support.synthetic_report``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from bridgecheck.analysis.report import CheckReport
from bridgecheck.model.project import load_project

from _support.synthetic_report import EXAMPLES, synthetic_report


@pytest.fixture(scope="session")
def crh3_project() -> Any:
    return load_project(EXAMPLES / "crh3_32m.toml")


@pytest.fixture(scope="session")
def crh3_report(crh3_project: Any) -> CheckReport:
    return synthetic_report(crh3_project)


@pytest.fixture(scope="session")
def crh3_html(crh3_report: CheckReport) -> str:
    from bridgecheck.reporting import render_html

    return render_html(crh3_report)


@pytest.fixture(scope="session")
def crh3_pdf(crh3_report: CheckReport, tmp_path_factory: pytest.TempPathFactory) -> Path:
    from bridgecheck.reporting import write_report

    out = tmp_path_factory.mktemp("pdf") / "crh3.pdf"
    write_report(crh3_report, out)
    return out
