"""report.html and fragility.html in a real headless browser: they load without script or
console errors, show every section of their Markdown, and their interactive maps and charts
(axes, legend, hover, zoom) answer a hover and a click."""

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from rockassess.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "records" / "synthetic_ricker.mseed"
SCENE = ROOT / "records" / "scene_example.toml"
ARTIFACTS = ROOT / "test-artifacts"


def _browser():
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("no headless Chromium on this machine (.ci/run installs the Debian package 'chromium')")


def _run(browser, *args, timeout=120):
    return subprocess.run(
        [browser, "--headless", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr", "--v=0", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("html")
    out = folder / "report"
    scene = folder / "scene.toml"  # the example's blocks, with the maps too
    text = SCENE.read_text()
    scene.write_text(
        re.sub(
            r"^outputs = .*$",
            'outputs = ["blocks", "margin", "surrogate", "exact-map", "surrogate-map", "spectra"]',
            text,
            flags=re.M,
        )
    )
    with pytest.raises(SystemExit) as exit_info:
        main(["evaluate", str(EXAMPLE), "--out", str(out), "--grid-size", "12", "--scene", str(scene)])
    assert exit_info.value.code == 0
    return out


def test_report_html_is_self_contained(report_dir):
    page = (report_dir / "report.html").read_text()
    assert "<!DOCTYPE html>" in page
    assert not re.search(r"""(src|href)=["']https?://""", page)  # nothing fetched from a network
    md = (report_dir / "report.md").read_text()
    for title in re.findall(r"^## (.+)$", md, re.M):  # the same sections as report.md
        assert f"<h2>{title}</h2>" in page, title


def test_report_html_loads_in_a_browser_and_answers_a_hover(report_dir):
    browser = _browser()
    url = (report_dir / "report.html").resolve().as_uri()
    dom = _run(browser, "--dump-dom", url + "#selftest")
    assert dom.returncode == 0, dom.stderr[-2000:]
    body = re.search(r"<body[^>]*>", dom.stdout).group(0)
    assert 'data-ready="yes"' in body, body
    assert "data-errors" not in body, body
    console = [line for line in dom.stderr.splitlines() if "CONSOLE" in line]
    assert console == [], console
    md = (report_dir / "report.md").read_text()
    for title in re.findall(r"^## (.+)$", md, re.M):
        assert f"<h2>{title}</h2>" in dom.stdout, title
    tip = re.search(r'data-tip="([^"]*)"', body).group(1)
    assert "h/b = " in tip and "m wide x" in tip and ("theta_max/theta_c" in tip or "OVERTURNS" in tip), tip
    zoom = re.search(r'data-zoom="(\d+)x(\d+)"', body)  # one click zooms in 2x around the cell
    assert zoom and tuple(int(x) for x in zoom.groups()) == (6, 6), body
    ARTIFACTS.mkdir(exist_ok=True)
    shot = ARTIFACTS / "report-html.png"
    res = _run(browser, "--window-size=1200,3000", f"--screenshot={shot}", url)
    assert res.returncode == 0 and shot.read_bytes()[:4] == b"\x89PNG"


def test_the_page_reads_on_a_phone_and_prints_whole(report_dir):
    """A viewport, tables that scroll rather than widen the
    page, print rules that keep figures and tables whole, and no tooltip line that says nothing."""
    from rockassess.report import html as page_html

    text = page_html.STYLE + page_html.SCRIPT
    assert "@media print" in text and "break-inside: avoid" in text and "max-width: 100%" in text
    assert "margin: computed for scene blocks only" not in text
    report = (report_dir / "report.html").read_text()
    assert '<meta name="viewport" content="width=device-width, initial-scale=1">' in report
    assert report.count('<div class="scroll"><table>') == report.count("<table>")
    pdf = report_dir.parent / "report.pdf"  # printed by the browser, with the print rules applied
    done = _run(
        _browser(),
        "--no-pdf-header-footer",
        f"--print-to-pdf={pdf}",
        (report_dir / "report.html").resolve().as_uri(),
    )
    assert done.returncode == 0 and pdf.read_bytes()[:5] == b"%PDF-", done.stderr[-2000:]
    pages = len(re.findall(rb"/Type\s*/Page[^s]", pdf.read_bytes()))
    figures = report.count("<figure>")
    assert figures and pages >= 2 and pages <= figures + report.count("<table>") + 4, (pages, figures)


def test_at_400_px_the_page_does_not_scroll_sideways(report_dir):
    """On a phone-width window (asked for 400 px; headless Chromium
    gives at least 500) the layout is no wider than the window: text wraps, figures and maps
    shrink, wide tables scroll inside their box."""
    browser = _browser()
    url = (report_dir / "report.html").resolve().as_uri()
    dom = _run(browser, "--window-size=400,900", "--dump-dom", url + "#selftest")
    assert dom.returncode == 0, dom.stderr[-2000:]
    body = re.search(r"<body[^>]*>", dom.stdout).group(0)
    assert 'data-ready="yes"' in body and "data-errors" not in body, body
    layout, window = (int(x) for x in re.search(r'data-width="(\d+)x(\d+)"', body).groups())
    assert window <= 520 and layout <= window, (layout, window)  # headless Chromium's narrowest: 500


def _selftest(browser, page: Path, *args) -> str:
    """The page's body tag after its self-test (hover and click on its first map and chart)."""
    dom = _run(browser, *args, "--dump-dom", page.resolve().as_uri() + "#selftest")
    assert dom.returncode == 0, dom.stderr[-2000:]
    console = [line for line in dom.stderr.splitlines() if "CONSOLE" in line]
    assert console == [], console
    body = re.search(r"<body[^>]*>", dom.stdout).group(0)
    assert 'data-ready="yes"' in body and "data-errors" not in body, body
    return body


def test_the_rocking_spectra_are_interactive_charts(report_dir):
    """The spectra as charts with axes, legend, hover and zoom."""
    page = (report_dir / "report.html").read_text()
    assert page.count('<div class="chart">') == 2 * page.count("<h3>Interactive map:")  # two per component
    assert "theta_max/theta_c (capped at 1.2)</h3>" in page and "least overturning PGA (g)</h3>" in page
    body = _selftest(_browser(), report_dir / "report.html")
    tip = re.search(r'data-charttip="([^"]*)"', body).group(1)
    assert "T_p (s) = " in tip and "theta_max/theta_c = " in tip, tip
    lo, hi = (float(x) for x in re.search(r'data-chartzoom="([\d.]+)-([\d.]+)"', body).groups())
    report = json.loads((report_dir / "report.json").read_text())
    periods = report["components"][0]["spectra"]["periods_s"]
    assert hi - lo == pytest.approx((periods[-1] - periods[0]) / 2, rel=0.01)  # one click: half the range


@pytest.fixture(scope="module")
def fragility_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("fragility-html") / "fragility"
    records = [str(ROOT / "records" / name) for name in ("synthetic_ricker.mseed", "synthetic_sine.mseed")]
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "fragility",
                *records,
                "--scene",
                str(SCENE),
                "--levels",
                "0.1:0.7:0.2",
                "--out",
                str(out),
                "--executor",
                "serial",
            ]
        )
    assert exit_info.value.code == 0
    return out


def test_fragility_html_has_a_chart_per_block_that_answers_a_hover(fragility_dir):
    """Fragility curves with their band and observed shares, as charts
    with axes, legend, hover and zoom, in one self-contained page (nothing fetched)."""
    page = (fragility_dir / "fragility.html").read_text()
    data = json.loads((fragility_dir / "fragility.json").read_text())
    assert not re.search(r"""(src|href)=["']https?://""", page)
    assert page.count('<div class="chart">') == len(data["blocks"])
    for block in data["blocks"]:
        assert f"<h3>Fragility: {block['name']}</h3>" in page
    assert "<table>" in page and "<figcaption>" in page  # fragility.md's table and figures, captioned
    browser = _browser()
    body = _selftest(browser, fragility_dir / "fragility.html")
    tip = re.search(r'data-charttip="([^"]*)"', body).group(1)
    assert "IM = " in tip and "P = " in tip, tip
    lo, hi = (float(x) for x in re.search(r'data-chartzoom="([\d.]+)-([\d.]+)"', body).groups())
    full = data["levels"][-1] * 1.5 / (data["levels"][0] / 2)
    assert hi / lo == pytest.approx(full**0.5, rel=0.01)  # log axis: one click halves it in log
    layout, window = (
        int(x)
        for x in re.search(
            r'data-width="(\d+)x(\d+)"',
            _selftest(browser, fragility_dir / "fragility.html", "--window-size=400,900"),
        ).groups()
    )
    assert window <= 520 and layout <= window, (layout, window)
