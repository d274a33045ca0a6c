"""The built site in a real browser (headless Chromium): the front page, one scenario page and one
API page each show their title and first heading and no broken image, and the search page finds
a scenario by name.

Skipped unless Chromium (Debian's ``chromium``) and the built site (``sphinx-build ... docs
docs/_build/html``) are both there; ``.ci/run`` installs the one and builds the other first. Each
page is loaded in an iframe of a small wrapper page whose script reads the page's DOM once it has
loaded (``--allow-file-access-from-files`` lets a ``file://`` page read another), and writes what it
found into its own DOM, which ``--dump-dom`` prints. Screenshots go to ``docs/_build/screenshots``.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SITE = ROOT / "docs" / "_build" / "html"
SHOTS = ROOT / "docs" / "_build" / "screenshots"
CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome") if shutil.which(n)), None)

pytestmark = [
    pytest.mark.skipif(CHROMIUM is None, reason="needs Chromium (apt-get install chromium)"),
    pytest.mark.skipif(not (SITE / "index.html").exists(), reason="needs the built site (sphinx-build ... docs docs/_build/html)"),
]

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--allow-file-access-from-files", "--hide-scrollbars"]

WRAPPER = """<!doctype html><html><body>
<iframe id="page" src="{url}" width="1280" height="900"></iframe>
<pre id="out">pending</pre>
<script>
const frame = document.getElementById("page");
function report() {{
  const d = frame.contentDocument;
  const results = [...d.querySelectorAll("#search-results li a")].map(a => a.getAttribute("href"));
  if ({wait_for_results} && results.length === 0 && (Date.now() - start) < 15000) {{ setTimeout(report, 200); return; }}
  const images = [...d.images];
  const broken = images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute("src"));
  const h1 = d.querySelector("article h1, h1");
  document.getElementById("out").textContent = JSON.stringify({{
    title: d.title, h1: h1 ? h1.textContent : null, images: images.length, broken: broken, results: results}});
}}
const start = Date.now();
frame.onload = () => setTimeout(report, 500);
</script></body></html>"""


def inspect_page(path: str, tmp_path: Path, wait_for_results: bool = False) -> dict:
    target, _, query = path.partition("?")
    assert (SITE / target).exists(), f"{target} is not in the built site"
    url = (SITE / target).as_uri() + (f"?{query}" if query else "")
    wrapper = tmp_path / f"wrap_{re.sub(r'[^a-z0-9]+', '_', path)}.html"
    wrapper.write_text(WRAPPER.format(url=url, wait_for_results="true" if wait_for_results else "false"))
    done = subprocess.run(
        [CHROMIUM, *FLAGS, "--virtual-time-budget=20000", "--dump-dom", wrapper.as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
    )
    found = re.search(r'<pre id="out">(.*?)</pre>', done.stdout, re.S)
    assert found and found.group(1) != "pending", f"no report from the browser:\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
    import html

    return json.loads(html.unescape(found.group(1)))


def screenshot(path: str) -> Path:
    SHOTS.mkdir(parents=True, exist_ok=True)
    target, _, query = path.partition("?")
    out = SHOTS / (re.sub(r"[^a-z0-9]+", "_", path.lower()).strip("_") + ".png")
    url = (SITE / target).as_uri() + (f"?{query}" if query else "")
    subprocess.run(
        [CHROMIUM, *FLAGS, "--window-size=1280,1000", "--virtual-time-budget=10000", f"--screenshot={out}", url],
        capture_output=True,
        timeout=120,
    )
    return out


@pytest.mark.parametrize(
    ("path", "title", "heading"),
    [
        ("index.html", "swarm_env", "swarm_env"),
        ("scenarios/paper_2d_swarm.html", "paper_2d_swarm", "paper_2d_swarm"),
        ("api/swarm_env.world.html", "swarm_env.world", "swarm_env.world"),
    ],
)
def test_page_shows_its_title_heading_and_images(path, title, heading, tmp_path):
    seen = inspect_page(path, tmp_path)
    assert title in seen["title"], seen
    assert seen["h1"] is not None and heading in seen["h1"], seen
    assert not seen["broken"], f"broken images on {path}: {seen['broken']}"
    if path != "api/swarm_env.world.html":
        assert seen["images"] >= 1, seen  # the front page's picture, the scenario's drawing
    shot = screenshot(path)
    assert shot.exists() and shot.stat().st_size > 10_000


def test_search_finds_a_scenario_by_name(tmp_path):
    seen = inspect_page("search.html?q=gyre_2d", tmp_path, wait_for_results=True)
    assert any("scenarios/gyre_2d.html" in href for href in seen["results"]), seen
    screenshot("search.html?q=gyre_2d")
