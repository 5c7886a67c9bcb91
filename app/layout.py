"""The dashboard's page: a Panel template with a header (name, version, Help and Guide links).

:func:`page` puts one :class:`~app.main.Dashboard`'s sidebar and main column into a
``BootstrapTemplate`` (its resources are served by the Panel server itself: the page
asks nothing of other hosts). The plots stretch to the window; the page has one
scrollbar for the main column (the sidebar scrolls on its own only when it is taller
than the window).
"""

from __future__ import annotations

import panel as pn

from . import guide, safe
from .help import help_html

__all__ = ["page", "busy_page", "header_items", "help_pane", "version", "CSS", "TABLE_CSS", "WRAP_CSS"]

#: page style: sidebar labels wrap instead of being cut; tables of the sidebar and
#: the Help view readable
CSS = """
.rm-sidebar label, .rm-sidebar .bk-input-group label { white-space: normal; overflow-wrap: anywhere; }
.rm-table { border-collapse: collapse; font-size: 90%; }
.rm-table th, .rm-table td { border-bottom: 1px solid #ddd; padding: 2px 6px; text-align: left;
  vertical-align: top; }
.rm-help-view { max-width: 1100px; }
.rm-header-version { color: #fff; opacity: 0.85; }
.rm-header-version p { margin: 0; }
"""


#: widget labels and slider titles wrap instead of being cut (inside each widget's shadow
#: root, where the page's CSS does not reach)
WRAP_CSS = ("label, .bk-input-group label, .bk-slider-title { white-space: normal; "
            "overflow-wrap: anywhere; }")


#: the tables of HTML panes (inside their shadow root, where the page's CSS does not reach)
TABLE_CSS = (".rm-table { border-collapse: collapse; } .rm-table th, .rm-table td { "
             "padding: 1px 8px 1px 0; text-align: left; vertical-align: top; "
             "border-bottom: 1px solid #e5e5e5; }")


def version() -> str:
    """railmodel's version from the installed distribution ('' in a bare checkout)."""
    try:
        from importlib.metadata import version as _v

        return _v("railmodel")
    except Exception:  # not installed as a distribution
        return ""


def help_pane():
    """The Help tab's content (static HTML)."""
    return pn.pane.HTML(help_html(guide.guide_url()), css_classes=["rm-help-view"],
                        stylesheets=[TABLE_CSS],
                        sizing_mode="stretch_width", margin=(5, 15))


def header_items(dash) -> list:
    """Version, a Help button (shows the Help tab; disabled without a dashboard ``dash``)
    and the Guide link when one is served."""
    v = version()
    items = [pn.pane.HTML(safe.para(f"version {v}" if v else "development version"),
                          css_classes=["rm-header-version"], margin=(12, 10))]
    help_btn = pn.widgets.Button(name="Help", button_type="light", css_classes=["rm-help-link"],
                                 width=80, margin=(8, 5), disabled=dash is None)
    if dash is not None:
        help_btn.on_click(dash.show_help)
    items.append(help_btn)
    url = guide.guide_url()
    if url:
        items.append(pn.pane.HTML(f'<a class="rm-guide-link" href="{safe.esc(url)}" '
                                  'target="_blank" style="color:#fff">Guide</a>',
                                  css_classes=["rm-guide"], margin=(14, 10)))
    return items


def _template(dash, sidebar, main):
    # busy_indicator=None: the template's spinner follows Panel's busy state, which is one
    # for the whole server process: every browser event of any session set the spinner of
    # every other session's page (on and off: two updates and two messages per page and
    # event), so each user's page spun with the others' work. The dashboard's own spinner
    # (Dashboard.busy) follows its session's computations.
    tpl = pn.template.BootstrapTemplate(
        title="railmodel", sidebar_width=350, header_background="#2f4f6f",
        raw_css=[CSS], collapsed_sidebar=False, busy_indicator=None)
    tpl.header.extend(header_items(dash))
    tpl.sidebar.append(sidebar)
    tpl.main.append(main)
    return tpl


def page(dash):
    """The served page of one session: the template around ``dash``."""
    return _template(dash, dash.sidebar, dash.main)


def busy_page(message):
    """The page of a session over the server's session cap: ``message`` (a pane) in the
    same template, with the same roots in the same order as :func:`page` (every page is
    sent in one HTML shell, :mod:`app.shell`)."""
    return _template(None, pn.Column(sizing_mode="stretch_width"),
                     pn.Column(message, sizing_mode="stretch_width"))
