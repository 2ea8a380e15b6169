"""The output folder of a batch run: file names and the version of the result layout.

``OUTDIR/<id>/result.json``, ``OUTDIR/<id>/report.pdf`` (or ``.html``),
``OUTDIR/<id>/manifest.json`` (written last), ``OUTDIR/summary.csv`` and ``OUTDIR/summary.pdf``.
Temporary files start with :data:`TMP_PREFIX`, so a run can remove the ones a killed run left
behind.
"""

from __future__ import annotations

__all__ = [
    "MANIFEST_FILE",
    "RESULT_FILE",
    "RESULT_SCHEMA",
    "SUMMARY_CSV",
    "SUMMARY_PDF",
    "TMP_PREFIX",
    "report_file",
]

#: Version of the result.json layout (part of the input hash: a new layout redoes every bridge).
RESULT_SCHEMA = 1
RESULT_FILE = "result.json"
MANIFEST_FILE = "manifest.json"
SUMMARY_CSV = "summary.csv"
SUMMARY_PDF = "summary.pdf"
TMP_PREFIX = ".bc-tmp-"


def report_file(report_format: str) -> str:
    """Name of a bridge's report in its folder (``report.pdf`` or ``report.html``)."""
    return f"report.{report_format}"
