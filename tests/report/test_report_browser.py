"""report.html rendered in headless Chromium: the figures load and the table is there (slow).

Skipped when no Chromium binary is found (``make test-all`` installs the Debian package ``chromium``).
Two renderings of the written report:

- a copy with a probe script appended (the report itself has none) is loaded with ``--dump-dom``; the
  script records every image's ``complete``/``naturalWidth``/``naturalHeight`` and the rendered rows
  of the comparison table into the DOM, which is then parsed here;
- the report as written is screenshotted; the PNG must show text and the figures (the thesis colour
  of the bars occurs only in the figures of the reference case).
"""

from __future__ import annotations

import html as html_lib
import json
import re
import shutil
import subprocess

import numpy as np
import pytest

from venosus.fetal.case import FetalCase
from venosus.fetal.case import FetalCase
from venosus.fetal.outputs import thesis_reference

REFERENCE_CASE2 = thesis_reference(FetalCase())
from venosus.report.plots import FIGURES, MODEL_COLOUR, THESIS_COLOUR
from venosus.report.write import write_outputs
from venosus.fetal.run import run_case

pytestmark = pytest.mark.slow

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome")

PROBE = """<script>
window.addEventListener("load", function () {
  var imgs = Array.prototype.map.call(document.images, function (im) {
    return {complete: im.complete, w: im.naturalWidth, h: im.naturalHeight,
            shown_w: im.getBoundingClientRect().width, data: im.src.indexOf("data:image/png;base64,") === 0};
  });
  var rows = Array.prototype.map.call(document.querySelectorAll("#comparison-table tr"), function (tr) {
    return Array.prototype.map.call(tr.cells, function (c) { return c.innerText.trim(); });
  });
  var pre = document.createElement("pre");
  pre.id = "venosus-probe";
  pre.textContent = JSON.stringify({images: imgs, rows: rows});
  document.body.appendChild(pre);
});
</script>
"""


def _browser():
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    pytest.skip(f"no Chromium found (tried {', '.join(BROWSERS)}); install the Debian package 'chromium' "
                "(make test-all does)")


def _chromium(exe, tmp_path, *args, timeout=120):
    cmd = [exe, "--headless", "--disable-gpu", "--no-sandbox", "--hide-scrollbars", "--mute-audio",
           "--no-first-run", "--disable-extensions", f"--user-data-dir={tmp_path / 'profile'}", *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    return proc


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    exe = _browser()
    out = tmp_path_factory.mktemp("browser-report")
    fres = run_case(FetalCase())
    write_outputs(fres, out)
    return exe, out, fres


def test_figures_load_and_table_renders(report, tmp_path):
    exe, out, fres = report
    html = (out / "report.html").read_text(encoding="utf-8")
    probe = tmp_path / "probe.html"
    probe.write_text(html.replace("</body>", PROBE + "</body>"), encoding="utf-8")
    proc = _chromium(exe, tmp_path, "--virtual-time-budget=10000", "--window-size=1200,900", "--dump-dom",
                     probe.as_uri())
    m = re.search(r'<pre id="venosus-probe">(.*?)</pre>', proc.stdout, re.S)
    assert m, f"no probe output from {exe} (rc {proc.returncode}): {proc.stderr[-2000:]}"
    data = json.loads(html_lib.unescape(m.group(1)))
    imgs = data["images"]
    assert len(imgs) == len(FIGURES)
    for im in imgs:
        assert im["data"] and im["complete"], im
        assert im["w"] >= 900 and im["h"] >= 500, im  # decoded: the PNG's own pixel size
        assert im["shown_w"] > 300, im  # laid out at a readable width
    rows = data["rows"]
    header, body = rows[0], {r[0]: r for r in rows[1:]}
    assert header[0] == "index" and header[3] == "1D model" and header[4].startswith("thesis FSI"), header
    for key, ref in REFERENCE_CASE2.items():
        assert key in body, key
        assert float(body[key][4]) == pytest.approx(ref), (key, body[key])
        assert float(body[key][3]) == pytest.approx(fres.outputs[key], abs=0.006 if ref < 10 else 0.06)


def test_screenshot_shows_text_and_figures(report, tmp_path):
    from matplotlib.image import imread

    exe, out, _ = report
    shot = tmp_path / "report.png"
    proc = _chromium(exe, tmp_path, "--virtual-time-budget=10000", "--window-size=1200,6000",
                     f"--screenshot={shot}", (out / "report.html").as_uri())
    assert shot.exists() and shot.stat().st_size > 0, f"no screenshot (rc {proc.returncode}): {proc.stderr[-2000:]}"
    img = imread(shot)[..., :3]
    assert img.shape[:2] == (6000, 1200)
    dark = np.all(img < 0.35, axis=-1)  # text
    assert dark.mean() > 0.002
    assert dark[:300].any()  # the title at the top

    def count(hex_colour):
        rgb = np.array([int(hex_colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])
        return np.count_nonzero(np.all(np.abs(img - rgb) < 0.04, axis=-1))

    # the figures are drawn: the model colour in lines and bars, and the thesis bars in theirs
    assert count(MODEL_COLOUR) > 5000
    assert count(THESIS_COLOUR) > 5000
    # not one flat colour: rows of the page differ
    assert np.std(img.mean(axis=(1, 2))) > 0.01
