"""Design-check reports: CheckReport → plain context → jinja2 HTML → weasyprint PDF.

Public API::

    from bridgecheck.reporting import write_report, render_html, render_pdf, build_context
    write_report(report, "report.pdf")            # or fmt="html"
"""

from bridgecheck.reporting.context import build_context, fmt_num, fmt_pct, fmt_speed
from bridgecheck.reporting.render import (
    DEFAULT_TEMPLATE,
    PDFUnavailableError,
    SafeURLFetcher,
    list_templates,
    render_html,
    render_pdf,
    resolve_template,
    write_report,
)

__all__ = [
    "DEFAULT_TEMPLATE",
    "PDFUnavailableError",
    "SafeURLFetcher",
    "build_context",
    "fmt_num",
    "fmt_pct",
    "fmt_speed",
    "list_templates",
    "render_html",
    "render_pdf",
    "resolve_template",
    "write_report",
]
