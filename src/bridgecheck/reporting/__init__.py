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

__all__ = ["build_context", "render_html", "render_pdf", "write_report", "SafeURLFetcher",
           "resolve_template", "list_templates", "PDFUnavailableError", "DEFAULT_TEMPLATE",
           "fmt_num", "fmt_pct", "fmt_speed"]
