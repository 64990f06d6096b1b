"""report.html: the report as one self-contained web page (no network).

The same sections as report.md (``reports.sections``), the plots inlined as PNG data, and the
risk maps as interactive figures drawn from data embedded in the page: hovering a cell shows
h/b, 1/p, the block's size in metres, the exact verdict, theta_max/theta_c and the surrogate's
probability. The page marks itself ``data-ready="yes"`` once drawn and records script errors
in ``data-errors``, so a headless browser can check it.
"""

from __future__ import annotations

import base64
import html
import json
import re
from pathlib import Path

from .constants import G

_BOLD = re.compile(r"\*\*(.+?)\*\*")
_CODE = re.compile(r"`([^`]+)`")
_IMAGE = re.compile(r"^!\[([^\]]*)\]\(([^)]+)\)$")

STYLE = """
body { font: 15px/1.45 system-ui, sans-serif; margin: 2em auto; max-width: 70em; padding: 0 1em;
       color: #222; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: .6em 0; } td, th { border: 1px solid #ccc; padding: .2em .5em; }
th { background: #f3f3f3; } img { max-width: 100%; } .map { position: relative; display: inline-block; }
.tip { position: absolute; pointer-events: none; background: #fff; border: 1px solid #888; padding: .3em .5em;
       font-size: 13px; white-space: nowrap; display: none; box-shadow: 0 1px 4px rgba(0,0,0,.2); }
canvas { border: 1px solid #999; cursor: crosshair; max-width: 100%; height: auto; }
.legend { font-size: 13px; color: #555; } .scroll { overflow-x: auto; }
summary { cursor: pointer; } summary h2 { display: inline; }
figure { margin: .8em 0; } figcaption { font-size: 13px; color: #555; max-width: 60em; }
body { overflow-wrap: anywhere; } td, th { overflow-wrap: normal; }
@media (max-width: 40em) { body { font-size: 16px; margin: 1em auto; } td, th { padding: .15em .3em; }
                           .tip { white-space: normal; max-width: 60vw; } }
@media print { body { max-width: none; margin: 0; font-size: 11pt; } canvas, .tip { display: none; }
               img, table, figure, .map { break-inside: avoid; page-break-inside: avoid; }
               h2, h3 { break-after: avoid; page-break-after: avoid; } }
"""

SCRIPT = """
window.addEventListener('error', function (e) {
  document.body.dataset.errors = (document.body.dataset.errors || '') + e.message + ';';
});
function drawMap(box) {
  var m = JSON.parse(box.querySelector('script').textContent);
  var canvas = box.querySelector('canvas'), tip = box.querySelector('.tip');
  var rows = m.h_over_b.length, cols = m.inv_p_s.length, cw = canvas.width / cols, ch = canvas.height / rows;
  var ctx = canvas.getContext('2d');
  for (var i = 0; i < rows; i++) {
    for (var j = 0; j < cols; j++) {
      var over = m.exact ? m.exact[i][j] : null, prob = m.prob ? m.prob[i][j] : null;
      // Okabe-Ito orange (overturns) and blue (survives), paler for a fast answer's P > 0.5 or not
      var colour = over === null ? (prob > 0.5 ? '#F5C77E' : '#7FB8D8') : (over ? '#E69F00' : '#0072B2');
      ctx.fillStyle = colour;
      ctx.fillRect(j * cw, canvas.height - (i + 1) * ch, Math.ceil(cw), Math.ceil(ch));
    }
  }
  canvas.addEventListener('mousemove', function (e) {
    var r = canvas.getBoundingClientRect();
    var j = Math.floor((e.clientX - r.left) / cw), i = rows - 1 - Math.floor((e.clientY - r.top) / ch);
    if (i < 0 || j < 0 || i >= rows || j >= cols) { tip.style.display = 'none'; return; }
    var hb = m.h_over_b[i], ip = m.inv_p_s[j], p = 1 / ip, R = 3 * m.g / (4 * p * p);
    var tc = Math.atan(1 / hb), w = 2 * R * Math.sin(tc), h = 2 * R * Math.cos(tc);
    var lines = ['h/b = ' + hb.toFixed(2) + ', 1/p = ' + ip.toFixed(3) + ' s',
                 'block ' + w.toFixed(2) + ' m wide x ' + h.toFixed(2) + ' m tall'];
    if (m.exact) lines.push('exact: ' + (m.exact[i][j] ? 'OVERTURNS' : 'survives') +
                            ', theta_max/theta_c = ' + m.theta[i][j].toFixed(3));
    if (m.prob) lines.push('surrogate P(overturn) = ' + m.prob[i][j].toFixed(3));
    tip.innerHTML = lines.join('<br>');
    tip.style.left = (e.clientX - r.left + 14) + 'px'; tip.style.top = (e.clientY - r.top + 14) + 'px';
    tip.style.display = 'block';
  });
  canvas.addEventListener('mouseleave', function () { tip.style.display = 'none'; });
}
document.querySelectorAll('.map').forEach(drawMap);
if (location.hash === '#selftest') {  // a headless browser's check: hover the first map's centre
  var c = document.querySelector('.map canvas');
  if (c) {
    var r = c.getBoundingClientRect();
    c.dispatchEvent(new MouseEvent('mousemove',
                                   {clientX: r.left + r.width / 2, clientY: r.top + r.height / 2}));
    document.body.dataset.tip = c.parentNode.querySelector('.tip').textContent;
  }
  // the layout's width against the window's: wider means the page scrolls sideways (a phone)
  document.body.dataset.width = document.documentElement.scrollWidth + 'x' + window.innerWidth;
}
document.body.dataset.ready = 'yes';
"""


#: The characters ``terminal.md`` backslash-escapes in user text: shown as themselves, never
#: acted on (no bold, code, cell split or tag).
_ESCAPABLE = "\\`*[]<>#|"
_ESCAPED = re.compile(r"\\([\\`*\[\]<>#|])")
_PROTECTED = re.compile("[\ue000-\ue008]")


def _inline(text: str) -> str:
    text = _ESCAPED.sub(lambda m: chr(0xE000 + _ESCAPABLE.index(m.group(1))), text)
    text = html.escape(text, quote=False)
    text = _CODE.sub(r"<code>\1</code>", _BOLD.sub(r"<b>\1</b>", text))
    return _PROTECTED.sub(lambda m: html.escape(_ESCAPABLE[ord(m.group()) - 0xE000]), text)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]


def _body(lines: list[str], folder: Path) -> str:
    """Markdown lines (as ``reports.sections`` writes them) to HTML: bullets, tables, images."""
    out, i = [], 0
    while i < len(lines):
        line = lines[i].rstrip()
        image = _IMAGE.match(line.strip())
        if line.startswith("|"):
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                if not set(lines[i].replace("|", "").strip()) <= {"-"}:
                    rows.append(_cells(lines[i]))
                i += 1
            head, *rest = rows
            out.append(
                "<div class=\"scroll\"><table><tr>"
                + "".join(f"<th>{_inline(c)}</th>" for c in head)
                + "</tr>"
                + "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in rest)
                + "</table></div>"
            )
            continue
        if line.startswith("- "):
            items = []
            while i < len(lines) and lines[i].startswith("- "):
                items.append(f"<li>{_inline(lines[i][2:])}</li>")
                i += 1
            out.append("<ul>" + "".join(items) + "</ul>")
            continue
        if image:
            path = folder / image.group(2)
            if path.exists():
                data = base64.b64encode(path.read_bytes()).decode()
                from .reports import caption  # here: reports imports this module

                alt = html.escape(image.group(1))
                out.append(f'<figure><img alt="{alt}" src="data:image/png;base64,{data}">'
                           f"<figcaption>{html.escape(caption(image.group(2)))}</figcaption></figure>")
        elif line:
            out.append(f"<p>{_inline(line)}</p>")
        i += 1
    return "\n".join(out)


def _map_figure(component: dict) -> str:
    m = component["map"]
    data = {
        "h_over_b": m["h_over_b"],
        "inv_p_s": m["inv_p_s"],
        "exact": m.get("exact_overturned"),
        "theta": m.get("exact_theta_max_ratio"),
        "prob": m.get("surrogate_probability"),
        "g": G,
    }
    payload = json.dumps(data, allow_nan=False).replace("</", "<\\/")
    kind = ("exact verdict on the record" if data["exact"] is not None
            else "the record surrogate's P > 0.5 (its unsure cells settled exactly)"
            if "surrogate_record_outside" in m else "surrogate on the equivalent pulse, P > 0.5")
    return (
        f"<h3>Interactive map: {html.escape(component['name'])}</h3>"
        f'<p class="legend">Rows: h/b from {m["h_over_b"][0]:g} (bottom) to {m["h_over_b"][-1]:g}; '
        f"columns: 1/p from {m['inv_p_s'][0]:g} s (left) to {m['inv_p_s'][-1]:g} s. Colour: {kind} "
        f"(orange overturns, blue survives; colour-blind safe). Hover a cell for its block.</p>"
        f'<div class="map"><canvas width="480" height="360"></canvas><div class="tip"></div>'
        f'<script type="application/json">{payload}</script></div>'
    )


def page(report: dict, folder: Path, plots: dict) -> str:
    """The whole page for the report data, the plots in ``folder`` inlined."""
    from .reports import GLOSSARY_TITLE, sections

    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        "<title>rockassess report</title>",
        f"<style>{STYLE}</style></head><body>",
        "<h1>rockassess report</h1>",
    ]
    by_name = {c["name"]: c for c in report["components"]}
    for title, lines in sections(report):
        slug = re.sub(r"[^a-z0-9]+", "-", title.lower()).strip("-")
        images = [f"![{n}]({n})" for n in plots.get(title, [])]
        if title == GLOSSARY_TITLE:  # last, and folded: the verdict comes first
            parts.append(f'<section id="{html.escape(slug)}"><details><summary><h2>{_inline(title)}</h2>'
                         f"</summary>{_body(lines, folder)}</details></section>")
            continue
        parts.append(
            f'<section id="{html.escape(slug)}"><h2>{_inline(title)}</h2>{_body(lines + images, folder)}'
        )
        component = by_name.get(title)
        if component and component.get("map"):
            parts.append(_map_figure(component))
        parts.append("</section>")
    parts += [f"<script>{SCRIPT}</script>", "</body></html>"]
    return "\n".join(parts) + "\n"


__all__ = ["page"]
