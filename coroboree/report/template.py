"""The report's HTML: one self-contained page (inline CSS, figures as relative PNG links)."""

from __future__ import annotations

from html import escape

CSS = """
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; color: #222;
       max-width: 1280px; margin: 0 auto; padding: 1em 2em 4em; line-height: 1.45; }
h1 { font-size: 1.7em; margin-bottom: 0.2em; }
h2 { font-size: 1.35em; border-bottom: 2px solid #888; padding-bottom: 0.15em; margin-top: 2.2em; }
h3 { font-size: 1.1em; margin-top: 1.6em; }
.meta { color: #555; font-size: 0.9em; }
nav { background: #f4f4f4; padding: 0.6em 1.2em; border-radius: 4px; }
nav li { margin: 0.15em 0; }
figure { margin: 1.2em 0 1.8em; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.92em; color: #333; max-width: 1100px; margin-top: 0.3em; }
.skipped { background: #fff6e0; border-left: 4px solid #e0a800; padding: 0.5em 1em;
           font-size: 0.95em; margin: 1em 0; }
table.stats { border-collapse: collapse; font-size: 0.92em; margin: 0.6em 0; }
table.stats th, table.stats td { border: 1px solid #bbb; padding: 0.3em 0.7em; text-align: left;
                                 vertical-align: top; }
table.stats th { background: #eee; }
table.stats td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.stats tr:nth-child(even) td { background: #fafafa; }
.foot { font-size: 0.88em; color: #333; max-width: 1000px; }
dl.summary { display: grid; grid-template-columns: max-content auto; gap: 0.1em 1em;
             font-size: 0.93em; }
dl.summary dt { font-weight: bold; }
dl.summary dd { margin: 0; }
code { background: #f2f2f2; padding: 0 0.2em; }
.headline { background: #eef5ec; border-left: 4px solid #2ca02c; padding: 0.5em 1em;
            margin: 1em 0; max-width: 1180px; }
.headline ul { margin: 0.3em 0; padding-left: 1.3em; }
.headline li { margin: 0.3em 0; }
.beside { display: flex; flex-wrap: wrap; gap: 1.2em; align-items: flex-start; }
.beside figure { flex: 1 1 600px; min-width: 0; margin-top: 0.6em; }
.beside table { flex: 1 1 420px; max-width: 560px; }
.why { font-weight: normal; color: #555; }
table.stats th[colspan] { background: #e4e4e4; }
.yes { color: #1a7a1a; font-weight: bold; }
.no { color: #b22222; font-weight: bold; }
p.mixed { max-width: 1100px; }
"""


def esc(text: object) -> str:
    """HTML-escaped text."""
    return escape(str(text), quote=True)


def figure_html(src: str, title: str, caption: str) -> str:
    """A figure linking to its full-size PNG; ``caption`` is HTML."""
    return (
        f'<figure><a href="{esc(src)}"><img src="{esc(src)}" alt="{esc(title)}"></a>'
        f"<figcaption><b>{esc(title)}.</b> {caption}</figcaption></figure>"
    )


def stats_table_html(heads: list[str] | tuple[str, ...], rows: list[list[str]]) -> str:
    """A table of class ``stats``: ``heads`` and ``rows`` are HTML cells; every cell after the
    first of a row is a number (right-aligned)."""
    body = "".join(
        "<tr>"
        + "".join(f"<td{'' if i == 0 else ' class=num'}>{c}</td>" for i, c in enumerate(r))
        + "</tr>"
        for r in rows
    )
    head = "".join(f"<th>{h}</th>" for h in heads)
    return f'<table class="stats"><tr>{head}</tr>{body}</table>'


def skipped_html(title: str, reason: str) -> str:
    """The note that stands in for a figure that could not be drawn."""
    return f'<div class="skipped"><b>{esc(title)}</b>: not drawn — {esc(reason)}.</div>'


def page(title: str, meta: str, toc: list[tuple[str, str]], body: str, lead: str = "") -> str:
    """The whole page; ``toc`` is (anchor, label) pairs, ``meta``, ``body`` and ``lead`` (the
    headline, between the meta line and the contents) are HTML."""
    items = "".join(f'<li><a href="#{esc(a)}">{esc(label)}</a></li>' for a, label in toc)
    return (
        "<!DOCTYPE html>\n"
        '<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{esc(title)}</title><style>{CSS}</style></head><body>"
        f"<h1>{esc(title)}</h1><p class='meta'>{meta}</p>{lead}"
        f"<nav><b>Contents</b><ul>{items}</ul></nav>{body}</body></html>\n"
    )
