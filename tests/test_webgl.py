"""Cross-engine agreement: examples/webgl/ renders the gles300 target in headless Chromium
(WebGL2 on SwiftShader); its canvas pixels match `gabor render`'s 8-bit PNG to within 1/255 on
≥ 99.9 % of pixels."""

from __future__ import annotations

import base64
import functools
import html
import http.server
import json
import re
import shutil
import subprocess
import threading

import numpy as np
import pytest

from conftest import REPO, gabor_here
from viewer.engines import glsl as snippet
from viewer.io.images import read
from viewer.io.paramsfile import parse_center
from viewer.core.image.display import display_value
from viewer.core.model.presets import PRESETS
from viewer.core import GaborParams, Scene

CHROMIUM = shutil.which("chromium")
pytestmark = pytest.mark.skipif(CHROMIUM is None,
                                reason="chromium not installed (apt-get install chromium)")
# NOTES.md: headless as root, WebGL2 through ANGLE's SwiftShader, no traffic off the machine
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--virtual-time-budget=30000", "--dump-dom"]
BROWSER_TIMEOUT = 90
FAR_ISO = GaborParams(**{**PRESETS["report-iso-2"].to_dict(), "seed": 99991})
FAR_ZOOM = 2.5  # the far case's --zoom, baked as GABOR_ZOOM
# a spectrum-table design (its rows a const array of the snippet), as a params file gives it
TABLE_TOML = ('mode = "spectrum-table"\na = 0.04\nimpulses = 32\nseed = 5\n'
              'atoms = [[0.1, 0.0, 1.0], [0.0, 0.08, 2.0], [-0.06, 0.05, 0.5], '
              '[0.2, 0.1, 0.25]]\n')
TABLE = GaborParams(mode="spectrum-table", a=0.04, impulses=32, seed=5, atoms=(
    (0.1, 0.0, 1.0), (0.0, 0.08, 2.0), (-0.06, 0.05, 0.5), (0.2, 0.1, 0.25)))
TABLE_ZOOM = 2.0


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """A copy of examples/webgl/ served on 127.0.0.1, with the snippet made as a user makes it."""
    folder = tmp_path_factory.mktemp("webgl")
    for name in ("index.html", "gabor.js"):
        shutil.copy(REPO / "examples" / "webgl" / name, folder / name)
    made = gabor_here("snippet", "--target", "gles300", "--out", folder / "gabor.frag")
    assert made.returncode == 0, made.stderr
    (folder / "far-iso.frag").write_text(snippet.generate("gles300", FAR_ISO, zoom=FAR_ZOOM))
    (folder / "table.toml").write_text(TABLE_TOML)
    made = gabor_here("snippet", "--target", "gles300", "--params", folder / "table.toml",
                      "--zoom", str(TABLE_ZOOM), "--out", folder / "table.frag")
    assert made.returncode == 0, made.stderr
    handler = functools.partial(QuietHandler, directory=str(folder))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/index.html", folder
    finally:
        server.shutdown()
        server.server_close()


def browse(url: str, profile) -> tuple[dict, str]:
    """The page's result (its title, JSON) and the DOM that headless Chromium dumps."""
    result = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", url],
                            capture_output=True, text=True, timeout=BROWSER_TIMEOUT)
    title = re.search(r"<title>(.*?)</title>", result.stdout, re.S)
    assert title, f"no page dumped (exit {result.returncode}): {result.stderr[-2000:]}"
    return json.loads(html.unescape(title.group(1))), result.stdout


def published(dom: str, name: str, dtype, width: int, height: int) -> np.ndarray:
    """A read-back red channel the page published, H×W, row 0 = top (WebGL gives bottom first)."""
    text = re.search(rf'<pre id="{name}"[^>]*>([^<]*)</pre>', dom).group(1)
    values = np.frombuffer(base64.b64decode(text), dtype=dtype)
    return values.reshape(height, width)[::-1]


def png_levels(path) -> np.ndarray:
    pixels, _ = read(path)
    return np.round(pixels[..., 0] * 255.0).astype(np.int64)


# width, height, shader, view centre, `gabor render` flags, and the by-value tolerance in σ
# met by 99.9 % of pixels: docs/spec.md §2's 1e-3 for anisotropic noise; isotropic noise needs 1e-2,
# because SwiftShader's sin/cos are much coarser than llvmpipe's (1.9e-4 absolute measured; Vulkan
# allows 2^-11) and each impulse's own orientation goes through them.
CASES = {
    "default": (256, 192, "gabor.frag", "0,0", [], 1e-3),
    "far-isotropic": (160, 120, "far-iso.frag", "1e9,-1e9",
                      ["--preset", "report-iso-2", "--seed", FAR_ISO.seed, "--zoom",
                       str(FAR_ZOOM)], 1e-2),
    "spectrum-table-zoom2": (96, 64, "table.frag", "-4e8,2e8",
                             ["--params", "{site}/table.toml", "--zoom", str(TABLE_ZOOM)],
                             1e-3),
}
BY_VALUE = {"far-isotropic": (FAR_ISO, FAR_ZOOM), "spectrum-table-zoom2": (TABLE, TABLE_ZOOM)}


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES)
def test_browser_canvas_matches_gabor_render(gl, site, tmp_path, case):
    url, folder = site
    width, height, shader, center, flags, tolerance = CASES[case]
    flags = [str(flag).format(site=folder) for flag in flags]
    page, dom = browse(f"{url}?size={width}x{height}&center={center}&shader={shader}"
                       "&readback=1", tmp_path / "profile")
    assert page["ok"], page.get("error")
    assert (page["width"], page["height"]) == (width, height)

    reference = tmp_path / "reference.png"
    rendered = gabor_here("render", "--size", f"{width}x{height}", "--center", center, *flags,
                          "--out", reference)
    assert rendered.returncode == 0, rendered.stderr
    want = png_levels(reference)
    got = published(dom, "pixels", np.uint8, width, height).astype(np.int64)

    assert want.std() > 20  # a real noise image, not a flat one
    difference = np.abs(got - want)
    within = np.mean(difference <= 1)
    print(f"\n{case}: {page['renderer']}: max |Δ| {difference.max()}/255, "
          f"{within:.5%} within 1/255, {np.mean(difference == 0):.3%} identical")
    assert within >= 0.999

    # by value: the float read-back against the GL renderer, |ΔN| in units of σ
    params, zoom = BY_VALUE.get(case, (GaborParams(), 1.0))
    scene = Scene(params=params, width=width, height=height, center=parse_center(center),
                  zoom=zoom)
    values = published(dom, "values", np.float32, width, height).astype(np.float64)
    errors = 6.0 * np.abs(values - display_value(gl.render(scene), scene))
    print(f"{case}: by value |ΔN|/σ median {np.median(errors):.2e}, 99.9 % "
          f"{np.quantile(errors, 0.999):.2e}, max {errors.max():.2e}")
    assert np.mean(errors <= tolerance) >= 0.999


def test_page_without_a_snippet_says_how_to_make_one(site, tmp_path):
    url, _ = site
    page, _ = browse(f"{url}?shader=missing.frag", tmp_path / "profile")
    assert not page["ok"] and "gabor snippet --target gles300" in page["error"]


def test_page_opened_from_a_file_says_to_serve_it(tmp_path):
    """examples/webgl/ from file://: no blank canvas, but a visible line saying what to run."""
    page, dom = browse((REPO / "examples" / "webgl" / "index.html").as_uri(), tmp_path / "p")
    assert not page["ok"] and "python3 -m http.server" in page["error"]
    status = re.search(r'<p id="status">(.*?)</p>', dom, re.S).group(1)
    assert "error:" in status and "http.server" in status


# ---- three.js: examples/threejs/ (main.js, which docs/snippet.md excerpts) ----
THREE_MODULE = REPO / "examples" / "threejs" / "node_modules" / "three" / "build" / "three.module.js"


@pytest.fixture(scope="module")
def repository_site():
    """The repository's root served on 127.0.0.1, as examples/threejs/ says to serve it."""
    handler = functools.partial(QuietHandler, directory=str(REPO))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


@pytest.mark.skipif(not THREE_MODULE.exists(), reason="three.js not installed (npm ci in "
                    "examples/threejs; .ci/run does)")
def test_threejs_page_matches_gabor_render(repository_site, tmp_path):
    width, height, center = 96, 64, "300,-120"
    url = f"{repository_site}/examples/threejs/index.html?size={width}x{height}" \
          f"&center={center}&readback=1"
    page, dom = browse(url, tmp_path / "profile")
    assert page["ok"], page
    shown = published(dom, "pixels", np.uint8, width, height).astype(np.int64)
    made = gabor_here("render", "--size", f"{width}x{height}", "--center", center,
                      "--out", tmp_path / "cli.png")
    assert made.returncode == 0, made.stderr
    levels = png_levels(tmp_path / "cli.png")
    assert np.abs(shown - levels).max() <= 1 and np.mean(shown == levels) > 0.99
    assert shown.std() > 20


def test_docs_threejs_block_is_an_excerpt_of_the_example():
    """docs/snippet.md's three.js code: lines of examples/threejs/main.js, in order."""
    docs = (REPO / "docs" / "snippet.md").read_text()
    block = re.search(r"## three\.js.*?```js\n(.*?)```", docs, re.S).group(1)
    example = [line.strip() for line in
               (REPO / "examples" / "threejs" / "main.js").read_text().splitlines()]
    position = 0
    for line in (line.strip() for line in block.splitlines() if line.strip()):
        assert line in example[position:], f"docs line not in main.js (in order): {line}"
        position = example.index(line, position) + 1
