"""report.html: the report as one self-contained web page (no network).

The same sections as report.md (``report_text.sections``), the plots inlined as PNG data, and the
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

from ..constants import G
from ..model.fields import given
from ..model.report import Component, Report

_BOLD = re.compile(r"\*\*(.+?)\*\*")
_CODE = re.compile(r"`([^`]+)`")
_IMAGE = re.compile(r"^!\[([^\]]*)\]\(([^)]+)\)$")

STYLE = """
body { font: 15px/1.45 system-ui, sans-serif; margin: 2em auto; max-width: 70em; padding: 0 1em;
       color: #222; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: .6em 0; } td, th { border: 1px solid #ccc; padding: .2em .5em; }
th { background: #f3f3f3; } img { max-width: 100%; }
.map, .chart { position: relative; display: inline-block; }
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
               img, table, figure, .map, .chart { break-inside: avoid; page-break-inside: avoid; }
               h2, h3 { break-after: avoid; page-break-after: avoid; } }
"""

SCRIPT = """
window.addEventListener('error', function (e) {
  document.body.dataset.errors = (document.body.dataset.errors || '') + e.message + ';';
});
function drawMap(box) {
  var m = JSON.parse(box.querySelector('script').textContent);
  var canvas = box.querySelector('canvas'), tip = box.querySelector('.tip');
  var ctx = canvas.getContext('2d');
  var L = 56, B = 42, T = 8, R = 10;  // margins for the axes, in canvas pixels
  var W = canvas.width - L - R, H = canvas.height - T - B;
  var rows = m.h_over_b.length, cols = m.inv_p_s.length;
  var view = {r0: 0, r1: rows, c0: 0, c1: cols};
  function colour(i, j) {
    // Okabe-Ito orange (overturns) and blue (survives), paler for a surrogate's P > 0.5 or not
    var over = m.exact ? m.exact[i][j] : null, prob = m.prob ? m.prob[i][j] : null;
    return over === null ? (prob > 0.5 ? '#F5C77E' : '#7FB8D8') : (over ? '#E69F00' : '#0072B2');
  }
  function draw() {
    var nr = view.r1 - view.r0, nc = view.c1 - view.c0, cw = W / nc, ch = H / nr;
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    for (var i = view.r0; i < view.r1; i++) {
      for (var j = view.c0; j < view.c1; j++) {
        ctx.fillStyle = colour(i, j);
        ctx.fillRect(L + (j - view.c0) * cw, T + H - (i - view.r0 + 1) * ch, Math.ceil(cw), Math.ceil(ch));
      }
    }
    ctx.strokeStyle = '#333'; ctx.strokeRect(L, T, W, H);
    ctx.fillStyle = '#222'; ctx.font = '11px sans-serif'; ctx.textAlign = 'center';
    for (var k = 0; k <= 4; k++) {  // five ticks a side, at cell centres
      var c = view.c0 + Math.round(k * (nc - 1) / 4), x = L + (c - view.c0 + 0.5) * cw;
      ctx.fillRect(x, T + H, 1, 4); ctx.fillText(m.inv_p_s[c].toFixed(2), x, T + H + 15);
      var r = view.r0 + Math.round(k * (nr - 1) / 4), y = T + H - (r - view.r0 + 0.5) * ch;
      ctx.fillRect(L - 4, y, 4, 1); ctx.textAlign = 'right';
      ctx.fillText(m.h_over_b[r].toFixed(1), L - 6, y + 4); ctx.textAlign = 'center';
    }
    ctx.fillText('1/p (s): block size', L + W / 2, canvas.height - 6);
    ctx.save(); ctx.translate(12, T + H / 2); ctx.rotate(-Math.PI / 2);
    ctx.fillText('h/b: slenderness (-)', 0, 0); ctx.restore();
    box.dataset.view = nr + 'x' + nc;
  }
  function cell(e) {  // the cell under the pointer, in the view (the canvas may be drawn scaled)
    var r = canvas.getBoundingClientRect();
    var x = (e.clientX - r.left) * canvas.width / r.width, y = (e.clientY - r.top) * canvas.height / r.height;
    var nr = view.r1 - view.r0, nc = view.c1 - view.c0;
    var j = view.c0 + Math.floor((x - L) / (W / nc)), i = view.r0 + Math.floor((T + H - y) / (H / nr));
    return (i < view.r0 || j < view.c0 || i >= view.r1 || j >= view.c1) ? null : [i, j];
  }
  canvas.addEventListener('mousemove', function (e) {
    var at = cell(e), r = canvas.getBoundingClientRect();
    if (!at) { tip.style.display = 'none'; return; }
    var i = at[0], j = at[1];
    var hb = m.h_over_b[i], ip = m.inv_p_s[j], p = 1 / ip, R = 3 * m.g / (4 * p * p);
    var tc = Math.atan(1 / hb), w = 2 * R * Math.sin(tc), h = 2 * R * Math.cos(tc);
    var lines = ['h/b = ' + hb.toFixed(2) + ', 1/p = ' + ip.toFixed(3) + ' s',
                 'block ' + w.toFixed(2) + ' m wide x ' + h.toFixed(2) + ' m tall'];
    if (m.exact) lines.push('exact: ' + (m.exact[i][j] ? 'OVERTURNS' : 'survives') +
                            (m.exact[i][j] ? '' : ', theta_max/theta_c = ' + m.theta[i][j].toFixed(3)));
    if (m.prob) lines.push('surrogate P(overturn) = ' + m.prob[i][j].toFixed(3));
    tip.innerHTML = lines.join('<br>');
    tip.style.left = (e.clientX - r.left + 14) + 'px'; tip.style.top = (e.clientY - r.top + 14) + 'px';
    tip.style.display = 'block';
  });
  canvas.addEventListener('mouseleave', function () { tip.style.display = 'none'; });
  canvas.addEventListener('click', function (e) {  // zoom in 2x around the cell clicked
    var at = cell(e);
    if (!at) return;
    var nr = Math.max(4, Math.ceil((view.r1 - view.r0) / 2));
    var nc = Math.max(4, Math.ceil((view.c1 - view.c0) / 2));
    var r0 = Math.min(Math.max(0, at[0] - Math.floor(nr / 2)), Math.max(0, rows - nr));
    var c0 = Math.min(Math.max(0, at[1] - Math.floor(nc / 2)), Math.max(0, cols - nc));
    view = {r0: r0, r1: Math.min(rows, r0 + nr), c0: c0, c1: Math.min(cols, c0 + nc)};
    draw();
  });
  canvas.addEventListener('dblclick', function () {  // the whole map again
    view = {r0: 0, r1: rows, c0: 0, c1: cols}; draw();
  });
  draw();
}
document.querySelectorAll('.map').forEach(drawMap);
function drawChart(box) {
  // a line chart from the data embedded beside it: axes, legend, hover for the nearest point,
  // click to zoom in 2x around x, double-click for the whole range
  var m = JSON.parse(box.querySelector('script').textContent);
  var canvas = box.querySelector('canvas'), tip = box.querySelector('.tip');
  var ctx = canvas.getContext('2d');
  var L = 60, B = 42, T = 10, R = 12, W = canvas.width - L - R, H = canvas.height - T - B;
  var fx = m.log_x ? Math.log : function (v) { return v; };
  var xs = [], ys = [m.y_min, m.y_max];
  m.series.forEach(function (s) {
    s.x.forEach(function (v, k) { if (s.y[k] !== null) { xs.push(fx(v)); ys.push(s.y[k]); } });
    (s.hi || []).forEach(function (v) { if (v !== null) ys.push(v); });
  });
  ys = ys.filter(function (v) { return v !== null && v !== undefined; });
  var full = {x0: Math.min.apply(null, xs), x1: Math.max.apply(null, xs)};
  if (full.x1 <= full.x0) full.x1 = full.x0 + 1;
  var y0 = Math.min.apply(null, ys), y1 = Math.max.apply(null, ys);
  if (y1 <= y0) y1 = y0 + 1;
  var view = {x0: full.x0, x1: full.x1};
  function px(v) { return L + (fx(v) - view.x0) / (view.x1 - view.x0) * W; }
  function py(v) { return T + H - (v - y0) / (y1 - y0) * H; }
  function label(v) { return Math.abs(v) >= 100 || v === 0 ? v.toFixed(0) : v.toPrecision(2); }
  function draw() {
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    ctx.save(); ctx.beginPath(); ctx.rect(L, T, W, H); ctx.clip();
    m.series.forEach(function (s) {
      if (s.lo) {  // a band: hi forward, lo back
        ctx.beginPath();
        s.x.forEach(function (v, k) { ctx.lineTo(px(v), py(s.hi[k])); });
        for (var k = s.x.length - 1; k >= 0; k--) ctx.lineTo(px(s.x[k]), py(s.lo[k]));
        ctx.globalAlpha = 0.2; ctx.fillStyle = s.colour; ctx.fill(); ctx.globalAlpha = 1;
      }
      ctx.strokeStyle = ctx.fillStyle = s.colour; ctx.lineWidth = 1.5;
      ctx.setLineDash(s.kind === 'dashed' ? [5, 3] : []);
      if (s.kind === 'points') {
        s.x.forEach(function (v, k) {
          if (s.y[k] !== null) { ctx.beginPath(); ctx.arc(px(v), py(s.y[k]), 3, 0, 2 * Math.PI); ctx.fill(); }
        });
      } else {
        ctx.beginPath(); var up = false;
        s.x.forEach(function (v, k) {
          if (s.y[k] === null) { up = false; return; }
          if (up) ctx.lineTo(px(v), py(s.y[k])); else ctx.moveTo(px(v), py(s.y[k]));
          up = true;
        });
        ctx.stroke();
      }
    });
    ctx.restore(); ctx.setLineDash([]);
    ctx.strokeStyle = '#333'; ctx.lineWidth = 1; ctx.strokeRect(L, T, W, H);
    ctx.fillStyle = '#222'; ctx.font = '11px sans-serif';
    for (var k = 0; k <= 4; k++) {
      var xv = view.x0 + k * (view.x1 - view.x0) / 4, x = L + k * W / 4;
      ctx.textAlign = 'center'; ctx.fillRect(x, T + H, 1, 4);
      ctx.fillText(label(m.log_x ? Math.exp(xv) : xv), x, T + H + 15);
      var yv = y0 + k * (y1 - y0) / 4, y = T + H - k * H / 4;
      ctx.textAlign = 'right'; ctx.fillRect(L - 4, y, 4, 1); ctx.fillText(label(yv), L - 6, y + 4);
    }
    ctx.textAlign = 'center'; ctx.fillText(m.x_label, L + W / 2, canvas.height - 6);
    ctx.save(); ctx.translate(12, T + H / 2); ctx.rotate(-Math.PI / 2); ctx.fillText(m.y_label, 0, 0);
    ctx.restore();
    ctx.textAlign = 'left';  // the legend, top left inside the axes
    m.series.filter(function (s) { return s.label; }).forEach(function (s, k) {
      ctx.fillStyle = s.colour; ctx.fillRect(L + 8, T + 8 + 14 * k, 12, 3);
      ctx.fillStyle = '#222'; ctx.fillText(s.label, L + 24, T + 12 + 14 * k);
    });
    box.dataset.view = (m.log_x ? Math.exp(view.x0) : view.x0).toPrecision(3) + '-' +
                       (m.log_x ? Math.exp(view.x1) : view.x1).toPrecision(3);
  }
  function at(e) {  // the pointer in canvas pixels (the canvas may be drawn scaled)
    var r = canvas.getBoundingClientRect();
    return [(e.clientX - r.left) * canvas.width / r.width, (e.clientY - r.top) * canvas.height / r.height];
  }
  canvas.addEventListener('mousemove', function (e) {
    var p = at(e), best = null, r = canvas.getBoundingClientRect();
    m.series.forEach(function (s) {
      s.x.forEach(function (v, k) {
        if (s.y[k] === null || fx(v) < view.x0 || fx(v) > view.x1) return;
        var d = Math.hypot(px(v) - p[0], py(s.y[k]) - p[1]);
        if (!best || d < best.d) best = {d: d, s: s, k: k};
      });
    });
    if (!best) { tip.style.display = 'none'; return; }
    var s = best.s, k = best.k;
    var lines = [s.label || m.y_label, m.x_name + ' = ' + s.x[k].toPrecision(3) + ', ' + m.y_name + ' = ' +
                 s.y[k].toPrecision(3)];
    if (s.lo && s.lo[k] !== null) lines.push('band ' + s.lo[k].toPrecision(3) + '-' + s.hi[k].toPrecision(3));
    tip.innerHTML = lines.join('<br>');
    tip.style.left = (e.clientX - r.left + 14) + 'px'; tip.style.top = (e.clientY - r.top + 14) + 'px';
    tip.style.display = 'block';
  });
  canvas.addEventListener('mouseleave', function () { tip.style.display = 'none'; });
  canvas.addEventListener('click', function (e) {
    var p = at(e), span = (view.x1 - view.x0) / 2;
    var c = view.x0 + (p[0] - L) / W * (view.x1 - view.x0);
    var x0 = Math.min(Math.max(full.x0, c - span / 2), full.x1 - span);
    view = {x0: x0, x1: x0 + span}; draw();
  });
  canvas.addEventListener('dblclick', function () { view = {x0: full.x0, x1: full.x1}; draw(); });
  draw();
}
document.querySelectorAll('.chart').forEach(drawChart);
if (location.hash === '#selftest') {  // a headless browser's check: hover the first map's centre
  var c = document.querySelector('.map canvas');
  if (c) {
    var r = c.getBoundingClientRect();
    c.dispatchEvent(new MouseEvent('mousemove',
                                   {clientX: r.left + r.width / 2, clientY: r.top + r.height / 2}));
    document.body.dataset.tip = c.parentNode.querySelector('.tip').textContent;
    c.dispatchEvent(new MouseEvent('click', {clientX: r.left + r.width / 2, clientY: r.top + r.height / 2}));
    document.body.dataset.zoom = c.parentNode.dataset.view;  // the view after one click
  }
  var k = document.querySelector('.chart canvas');  // and the first chart's
  if (k) {
    var q = k.getBoundingClientRect();
    k.dispatchEvent(new MouseEvent('mousemove',
                                   {clientX: q.left + q.width / 2, clientY: q.top + q.height / 2}));
    document.body.dataset.charttip = k.parentNode.querySelector('.tip').textContent;
    k.dispatchEvent(new MouseEvent('click', {clientX: q.left + q.width / 2, clientY: q.top + q.height / 2}));
    document.body.dataset.chartzoom = k.parentNode.dataset.view;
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


def markdown_body(lines: list[str], folder: Path, caption_of=None) -> str:
    """Markdown lines (as ``report_text.sections`` writes them) to HTML: headings, bullets, tables,
    images (inlined, captioned by ``caption_of(file name)``: by default the report's captions)."""
    if caption_of is None:
        from .text import caption as caption_of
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
                '<div class="scroll"><table><tr>'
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
                alt = html.escape(image.group(1))
                out.append(
                    f'<figure><img alt="{alt}" src="data:image/png;base64,{data}">'
                    f"<figcaption>{html.escape(caption_of(image.group(2)))}</figcaption></figure>"
                )
        elif heading := re.match(r"(#{1,3}) (.+)", line):
            level = len(heading.group(1)) + 1  # the page's own title is the h1
            out.append(f"<h{level}>{_inline(heading.group(2))}</h{level}>")
        elif line:
            out.append(f"<p>{_inline(line)}</p>")
        i += 1
    return "\n".join(out)


def _map_figure(component: Component) -> str:
    m = component.map
    if m is None:
        return ""
    data = {
        "h_over_b": m.h_over_b,
        "inv_p_s": m.inv_p_s,
        "exact": m.exact_overturned,
        "theta": m.exact_theta_max_ratio or None,
        "prob": m.surrogate_probability,
        "g": G,
    }
    payload = json.dumps(data, allow_nan=False).replace("</", "<\\/")
    kind = (
        "exact verdict on the record"
        if data["exact"] is not None
        else "the record surrogate's P > 0.5 (its unsure cells settled exactly)"
        if given(m.surrogate_record_outside)
        else "surrogate on the equivalent pulse, P > 0.5"
    )
    return (
        f"<h3>Interactive map: {html.escape(component.name)}</h3>"
        f'<p class="legend">Rows: h/b from {m.h_over_b[0]:g} (bottom) to {m.h_over_b[-1]:g}; '
        f"columns: 1/p from {m.inv_p_s[0]:g} s (left) to {m.inv_p_s[-1]:g} s. Colour: {kind} "
        f"(orange overturns, blue survives; colour-blind safe). Hover a cell for its block; click to "
        f"zoom in around it, double-click for the whole map.</p>"
        f'<div class="map"><canvas width="560" height="420"></canvas><div class="tip"></div>'
        f'<script type="application/json">{payload}</script></div>'
    )


#: Okabe-Ito colours for a chart's series, in order (colour-blind safe, as the maps).
SERIES_COLOURS = ("#000000", "#E69F00", "#0072B2", "#009E73", "#CC79A7", "#D55E00", "#56B4E9")


def chart(title: str, legend: str, data: dict) -> str:
    """An interactive line chart (axes, legend, hover, click-zoom), drawn by ``drawChart``.

    ``data``: x_label, y_label (axis titles), x_name, y_name (short names for the tooltip),
    log_x, y_min, y_max (None: from the data) and series, each with label, colour, kind
    ('line', 'dashed' or 'points'), x, y (None where undefined) and optionally a band lo, hi."""
    payload = json.dumps(data, allow_nan=False).replace("</", "<\\/")
    return (
        f"<h3>{html.escape(title)}</h3>"
        f'<p class="legend">{html.escape(legend)} Hover for a point\'s values; click to zoom in '
        f"around it, double-click for the whole range.</p>"
        f'<div class="chart"><canvas width="560" height="360"></canvas><div class="tip"></div>'
        f'<script type="application/json">{payload}</script></div>'
    )


def _spectra_charts(component: Component) -> list[str]:
    """The rocking spectra as charts: theta_max/theta_c and the least overturning PGA against T_p."""
    spec = component.spectra
    if spec is None:
        return []
    charts = []
    for key, y_label, y_name, cap in (
        ("theta_max_ratio", "theta_max/theta_c (capped at 1.2)", "theta_max/theta_c", 1.2),
        ("min_overturning_pga_g", "least overturning PGA (g)", "PGA", None),
    ):
        series = []
        for who, colour, kind in (
            ("record", SERIES_COLOURS[0], "line"),
            ("pulse", SERIES_COLOURS[1], "dashed"),
        ):
            values = getattr(spec, f"{who}_{key}")
            if not given(values):
                continue
            y = [None if v is None else (min(v, cap) if cap else v) for v in values]
            series.append(
                {"label": f"under the {who}", "colour": colour, "kind": kind, "x": spec.periods_s, "y": y}
            )
        charts.append(
            chart(
                f"Rocking spectrum, {component.name}: {y_label}",
                f"theta_c = {spec.theta_c} rad; x: the block's period T_p = 2 pi / p (s).",
                {
                    "x_label": "T_p = 2 pi / p (s)",
                    "y_label": y_label,
                    "x_name": "T_p (s)",
                    "y_name": y_name,
                    "log_x": False,
                    "y_min": 0,
                    "y_max": cap,
                    "series": series,
                },
            )
        )
    return charts


def document(title: str, parts: list[str]) -> str:
    """A self-contained page: the style, the body parts, and the script that draws its figures."""
    head = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(title)}</title>",
        f"<style>{STYLE}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
    ]
    return "\n".join([*head, *parts, f"<script>{SCRIPT}</script>", "</body></html>"]) + "\n"


def page(report: Report, folder: Path, plots: dict) -> str:
    """The whole page for the report, the plots in ``folder`` inlined."""
    from .text import GLOSSARY_TITLE, sections

    parts = []
    by_name = {c.name: c for c in report.components}
    for title, lines in sections(report):
        slug = re.sub(r"[^a-z0-9]+", "-", title.lower()).strip("-")
        images = [f"![{n}]({n})" for n in plots.get(title, [])]
        if title == GLOSSARY_TITLE:  # last, and folded: the verdict comes first
            parts.append(
                f'<section id="{html.escape(slug)}"><details><summary><h2>{_inline(title)}</h2>'
                f"</summary>{markdown_body(lines, folder)}</details></section>"
            )
            continue
        parts.append(
            f'<section id="{html.escape(slug)}"><h2>{_inline(title)}</h2>'
            f"{markdown_body(lines + images, folder)}"
        )
        component = by_name.get(title)
        if component and component.map:
            parts.append(_map_figure(component))
        if component and component.spectra:
            parts += _spectra_charts(component)
        parts.append("</section>")
    return document("rockassess report", parts)


__all__ = ["chart", "document", "markdown_body", "page"]
