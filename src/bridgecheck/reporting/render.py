"""Render a CheckReport to HTML (jinja2) and PDF (weasyprint), and write it atomically.

- jinja2: ``Environment(FileSystemLoader(templates folder), undefined=StrictUndefined,
  autoescape=True)``: a missing context key is an error, and every value is escaped, so user
  text (project, bridge and train names, titles, notes) never becomes markup. The only values
  marked safe are the figures, which :func:`bridgecheck.reporting.figures.sanitise_svg` checked.
- weasyprint gets :class:`SafeURLFetcher`: it serves ``data:`` URLs and files inside the
  templates folder, and refuses everything else (no network, no other local files).
- :func:`write_report` writes a temporary file in the target's folder and ``os.replace``-s it:
  an existing report is replaced only when rendering succeeded, and nothing is left behind on
  failure.

Template selection: ``project.report["template"]`` (or the ``template`` argument) names a file
(``base.html``, ``mycorp.html``) or a folder holding ``base.html`` under ``templates/``.
"""

from __future__ import annotations

import base64
import logging
import mimetypes
import os
import re
import time
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path, PurePosixPath
from typing import Any, Literal
from urllib.parse import unquote, urlsplit
from urllib.request import url2pathname

import jinja2
from markupsafe import Markup

from bridgecheck.analysis.report import CheckReport
from bridgecheck.errors import BridgecheckError, InputError
from bridgecheck.reporting import speed
from bridgecheck.reporting.context import build_context, fmt_num, fmt_pct
from bridgecheck.runtime.resources import templates_dir

__all__ = [
    "DEFAULT_TEMPLATE",
    "PDFUnavailableError",
    "SafeURLFetcher",
    "list_templates",
    "render_html",
    "render_pdf",
    "resolve_template",
    "svg_image_tag",
    "write_report",
]

log = logging.getLogger(__name__)
DEFAULT_TEMPLATE = "base.html"


class PDFUnavailableError(BridgecheckError):
    """weasyprint (or the system libraries it needs) cannot be loaded; HTML output still works."""


# ---------------------------------------------------------------------------------- templates
def list_templates(root: Path | None = None) -> list[str]:
    """Names a project may give as ``report.template``: top-level ``*.html`` files (not partials)
    and folders that contain ``base.html``."""
    root = Path(root or templates_dir())
    names = sorted(p.name for p in root.glob("*.html"))
    names += sorted(
        p.name + "/" for p in root.iterdir() if p.is_dir() and (p / "base.html").is_file()
    )
    return names


def resolve_template(name: str | None, root: Path | None = None) -> tuple[Path, str]:
    """(folder of the template, template name relative to ``root``) for ``name``.

    Raises InputError (field ``report.template``) for absolute paths, ``..``, names outside the
    templates folder, or names that do not exist.
    """
    root = Path(root or templates_dir()).resolve()
    if name is None or name == "":
        name = DEFAULT_TEMPLATE
    allowed = "a template file or folder under templates/: " + ", ".join(list_templates(root))
    if not isinstance(name, str):
        raise InputError("report.template", name, allowed)
    pure = PurePosixPath(name.replace("\\", "/"))
    if pure.is_absolute() or ".." in pure.parts or ":" in name:
        raise InputError("report.template", name, allowed, "give a name relative to templates/")
    target = (root / pure).resolve()
    if target.is_dir():
        target = target / "base.html"
    if (
        not target.is_relative_to(root)
        or not target.is_file()
        or target.suffix.lower() not in (".html", ".htm", ".j2")
    ):
        raise InputError("report.template", name, allowed)
    return target.parent, target.relative_to(root).as_posix()


@lru_cache(maxsize=8)
def _environment(root: str) -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(root),
        undefined=jinja2.StrictUndefined,
        autoescape=True,  # every template (html, css, partials) is escaped
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["num"] = fmt_num
    env.filters["pct"] = fmt_pct
    env.filters["svg"] = _svg_filter  # only for figures from figures.sanitise_svg
    return env


_ARIA_LABEL = re.compile(r'<svg [^>]*?aria-label="([^"]*)"')


def svg_image_tag(svg: str) -> str:
    """A figure's SVG as ``<img src="data:image/svg+xml;base64,...">`` (its accessible name as
    ``alt``, already escaped). weasyprint then parses it as an image (XML) and draws the same
    vector figure, without building thousands of HTML boxes and styles for its nodes."""
    m = _ARIA_LABEL.search(svg)
    alt = m.group(1) if m else "figure"
    data = base64.b64encode(svg.encode("utf-8")).decode("ascii")
    return f'<img class="figure-svg" alt="{alt}" src="data:image/svg+xml;base64,{data}">'


@jinja2.pass_context
def _svg_filter(context: Any, svg: str) -> Markup:
    """Inline SVG markup, or an ``<img>`` when rendering for weasyprint with
    ``embed_figures="image"`` (the template variable ``figures_as_images``)."""
    if context.get("figures_as_images"):
        return Markup(svg_image_tag(str(svg)))
    return Markup(svg)


def _context_for(report: CheckReport | Mapping[str, Any], figures: bool) -> dict[str, Any]:
    if isinstance(report, CheckReport):
        return build_context(report, figures=figures)
    return dict(report)


def _template_name(report: CheckReport | Mapping[str, Any], template: str | None) -> str | None:
    if template is not None:
        return template
    if isinstance(report, CheckReport):
        rep = getattr(report.project, "report", None) or {}
        return rep.get("template")
    return None


def render_html(
    report: CheckReport | Mapping[str, Any],
    template: str | None = None,
    *,
    figures: bool = True,
    root: Path | None = None,
    for_pdf: bool = False,
) -> str:
    """The report as one self-contained HTML document (CSS inline, figures as inline SVG).

    ``report`` is a CheckReport or a context from :func:`build_context`. ``for_pdf``: the HTML
    weasyprint gets; with ``embed_figures="image"`` (:mod:`bridgecheck.reporting.speed`) the
    figures are ``data:`` SVG images instead of inline SVG (same drawing, less work).
    """
    root = Path(root or templates_dir()).resolve()
    name = _template_name(report, template)
    folder, rel = resolve_template(name, root)
    ctx = _context_for(report, figures)
    env = _environment(str(root))
    # the stylesheet next to the chosen template (a template folder may bring its own)
    css_rel = (
        (folder / "report.css").relative_to(root).as_posix()
        if (folder / "report.css").is_file()
        else "report.css"
    )
    try:
        images = for_pdf and speed.active().embed_figures == "image"
        return env.get_template(rel).render(ctx=ctx, stylesheet=css_rel, figures_as_images=images)
    except jinja2.UndefinedError as exc:
        raise BridgecheckError(f"report template {rel}: {exc}") from exc
    except jinja2.TemplateError as exc:
        raise BridgecheckError(f"report template {rel}: {type(exc).__name__}: {exc}") from exc


# ---------------------------------------------------------------------------------- weasyprint
_MISSING_LIBS = (
    "weasyprint needs the Pango (>= 1.44), HarfBuzz, fontconfig and GLib system "
    "libraries (Debian/Ubuntu: apt-get install libpango-1.0-0 libpangoft2-1.0-0 "
    "libharfbuzz0b libfontconfig1; macOS: brew install pango). HTML output "
    "(fmt='html' / --html) works without them."
)


@lru_cache(maxsize=1)
def _weasyprint() -> Any:
    try:
        import weasyprint
    except ImportError as exc:
        raise PDFUnavailableError(
            f"cannot write PDF: weasyprint is not installed ({exc}). "
            "Install it with: pip install weasyprint. " + _MISSING_LIBS
        ) from None
    except OSError as exc:  # cffi could not dlopen pango/gobject/harfbuzz
        raise PDFUnavailableError(
            f"cannot write PDF: a system library is missing ({exc}). " + _MISSING_LIBS
        ) from None
    return weasyprint


def _fetcher_base() -> type:
    return _weasyprint().urls.URLFetcher


class SafeURLFetcher:
    """Factory of weasyprint URL fetchers that only serve ``data:`` URLs and files inside
    ``root`` (the templates folder). Every URL asked for is recorded in ``requested``; refused
    ones in ``refused``.
    """

    def __new__(cls, root: Path | None = None) -> Any:  # returns a weasyprint URLFetcher subclass
        base = _fetcher_base()
        folder = Path(root or templates_dir()).resolve()

        class _Fetcher(base):  # type: ignore[misc, valid-type]  # base is only known at run time
            def __init__(self) -> None:
                super().__init__(
                    timeout=1,
                    allowed_protocols=("data", "file"),
                    allow_redirects=False,
                    fail_on_errors=False,
                )
                self.root = folder
                self.requested: list[str] = []
                self.refused: list[str] = []

            def fetch(self, url: str, headers: Any = None) -> Any:
                self.requested.append(url)
                scheme = url.split(":", 1)[0].lower() if ":" in url else ""
                if scheme == "data":
                    return super().fetch(url, headers)
                if scheme == "file":
                    parts = urlsplit(url)
                    if parts.netloc not in ("", "localhost"):
                        return self._refuse(url, "remote file URL")
                    path = Path(url2pathname(unquote(parts.path))).resolve()
                    if path.is_relative_to(self.root) and path.is_file():
                        mime = mimetypes.guess_type(path.name)[0] or "application/octet-stream"
                        return _weasyprint().urls.URLFetcherResponse(
                            url, body=path.read_bytes(), headers={"Content-Type": mime}
                        )
                    return self._refuse(url, "outside the templates folder")
                return self._refuse(url, "network and other schemes are not fetched")

            def _refuse(self, url: str, why: str) -> Any:
                self.refused.append(url)
                log.warning("report: refused to fetch %s (%s)", url[:200], why)
                raise ValueError(f"bridgecheck report: refused {url[:200]!r}: {why}")

        return _Fetcher()


def render_pdf(
    report: CheckReport | Mapping[str, Any],
    template: str | None = None,
    *,
    html: str | None = None,
    fetcher: Any = None,
    root: Path | None = None,
) -> bytes:
    """The report as PDF bytes (weasyprint, with :class:`SafeURLFetcher`)."""
    wp = _weasyprint()
    root = Path(root or templates_dir()).resolve()
    if html is None:
        html = render_html(report, template, root=root, for_pdf=True)
    fetcher = fetcher or SafeURLFetcher(root)
    folder, _ = resolve_template(_template_name(report, template), root)
    doc = wp.HTML(string=html, base_url=folder.as_uri() + "/", url_fetcher=fetcher)
    options: dict[str, Any] = {"uncompressed_pdf": False}
    if speed.active().reuse and "@font-face" not in html:  # a template's own fonts stay its own
        options["font_config"] = _font_config()
    return doc.write_pdf(**options)


@lru_cache(maxsize=1)
def _font_config() -> Any:
    """One weasyprint FontConfiguration per process: fontconfig's and Pango's font maps and
    their caches are built once, not for every report. The bundled templates have no
    ``@font-face`` rules, so nothing of one document stays in it for the next; a template with
    its own ``@font-face`` gets a fresh one."""
    return _weasyprint().text.fonts.FontConfiguration()


# ---------------------------------------------------------------------------------- writing
def write_report(
    report: CheckReport | Mapping[str, Any],
    path: str | os.PathLike[str],
    fmt: Literal["pdf", "html"] = "pdf",
    template: str | None = None,
    *,
    timings: dict[str, float] | None = None,
) -> Path:
    """Render ``report`` and write it to ``path`` atomically; return the path.

    The output goes to a temporary file in the same folder, which is ``os.replace``-d onto
    ``path`` only after rendering succeeded: an existing report is left untouched on any error
    and no temporary file remains. ``timings`` (optional) receives seconds per stage.
    """
    if fmt not in ("pdf", "html"):
        raise InputError("format", fmt, "'pdf' or 'html'")
    target = Path(path)
    if target.is_dir():
        raise InputError("output", str(target), "a file path, not a folder")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise InputError("output", str(target), "a path in an existing folder")
    if fmt == "pdf":
        _weasyprint()  # fail early, before any work, when PDF cannot be written
    t0 = time.perf_counter()
    html = render_html(report, template, for_pdf=fmt == "pdf")
    t1 = time.perf_counter()
    data = render_pdf(report, template, html=html) if fmt == "pdf" else html.encode("utf-8")
    t2 = time.perf_counter()
    from bridgecheck.runtime.files import atomic_write_bytes

    atomic_write_bytes(target, data)
    if timings is not None:
        timings.update(
            {
                "html_s": t1 - t0,
                "pdf_s": t2 - t1 if fmt == "pdf" else 0.0,
                "write_s": time.perf_counter() - t2,
            }
        )
    return target
