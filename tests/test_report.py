"""The HTML report of a run folder: its content against the run's own files, and the page in
a real headless browser (Chromium): it loads offline, every image decodes at its PNG's own
size, no link is broken; a screenshot is kept as a test artefact."""

import json
import os
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse

import numpy as np
import pytest

from helpers import ROOT, run_cli
from lammps_susp import analysis, theory
from lammps_susp.dump import Dump
from lammps_susp.report import REPORT, thermo

SCENE = """[scene]
name = "report-spheroid"
[domain]
lx = 0.008
ly = 0.008
height = 0.01
resolution = 20
[fluid]
density = 1000.0
viscosity = 0.1
initial_velocity = "couette"
[walls]
speed = 0.01
[run]
end_time = 0.01
output_interval = 0.0025
[[bodies]]
shape = "spheroid"
a = 0.0015
b = 0.001
center = [0.004, 0.004, 0.005]
theta = 1.5707963267948966
phi = 0.3
"""

#: where test artefacts (the report's screenshot) are kept
ARTIFACTS = Path(os.environ.get("LAMMPS_SUSP_ARTIFACTS", ROOT / "tests" / "artifacts"))


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    base = tmp_path_factory.mktemp("report")
    scene = base / "spheroid.toml"
    scene.write_text(SCENE)
    out = base / "out"
    proc = run_cli("run", scene, "-o", out, "--no-progress")
    assert proc.returncode == 0, proc.stderr
    proc = run_cli("report", out)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == str(out / REPORT)
    return out


class Page(HTMLParser):
    """Tags and attributes of a page, and its text."""

    def __init__(self, text: str):
        super().__init__()
        self.tags: list[tuple[str, dict]] = []
        self.text: list[str] = []
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))

    def handle_data(self, data):
        self.text.append(data)

    def all(self, tag):
        return [a for t, a in self.tags if t == tag]

    @property
    def words(self) -> str:
        return " ".join(" ".join(self.text).split())


def test_the_page_is_self_contained(report):
    text = (report / REPORT).read_text()
    page = Page(text)
    assert not page.all("script") and not page.all("link")
    assert not re.search(r"(src|href)=\"(https?:)?//", text)  # nothing from the network
    images = page.all("img")
    assert len(images) >= 6 and all(i["src"].startswith("data:image/png;base64,") for i in images)
    ids = {a["id"] for _, a in page.tags if "id" in a}
    for a in page.all("a"):
        href = a["href"]
        if href.startswith("#"):
            assert href[1:] in ids
        else:
            assert "/" not in href and (report / href).is_file(), href  # relative, present
    hrefs = {a["href"] for a in page.all("a")}
    assert {"profile.csv", "bodies.csv", "rheology.csv", "summary.json"} <= hrefs
    assert "particles.pvd" not in hrefs  # no VTK series written: the page says how
    assert "--vtk" in page.words


def test_the_page_holds_the_run(report):
    s = analysis.summary(report)
    words = Page((report / REPORT).read_text()).words
    assert f"{s['n_particles']['total']} (fluid {s['n_particles']['fluid']}" in words
    assert f"{s['n_steps']} of {s['dt']:.4g} s" in words
    assert f"{s['atom_steps_per_s'] / 1e6:.3f} M atom-steps/s" in words
    assert "1 MPI rank(s) x 1 thread(s), CPU styles" in words
    # the check, repeated from the scene file: the same table as lammps-susp check
    check = run_cli("check", report / "scene.toml")
    assert check.returncode == 0
    for line in check.stdout.splitlines()[:4]:
        name, text = line.split("  ", 1)
        assert f"{name.strip()} {text.strip()}" in words
    assert "repeated from" in words
    # the profile against the single-phase steady profile, not an "exact" start-up
    assert "Reference: single-phase steady Couette (without the bodies)" in words
    # Jeffery: eq. 28 for r_e = 1.5 at gamma_dot = 2 1/s
    assert f"{theory.jeffery_period(1.5, 2.0):.4g}" in words
    assert "passed at every output" in words


def test_monitor_values_are_those_of_the_particles(report):
    """The largest density deviation and Mach number the page shows, from the log, are the
    largest over the particle frames (the dump is written at the same steps)."""
    from lammps_susp.report import monitor_rows

    s = analysis.summary(report)
    rows = {r["name"]: r for r in monitor_rows(s, thermo(report))}
    dump = Dump(report / "particles.lammpstrj")
    deviation, mach = 0.0, 0.0
    for k in range(len(dump)):
        f = dump.frame(k)
        fluid = f["type"] == 1
        deviation = max(deviation, np.abs(f["density"][fluid] / s["rest_density"] - 1).max())
        speed = np.sqrt(f["vx"] ** 2 + f["vy"] ** 2 + f["vz"] ** 2)[fluid]
        mach = max(mach, speed.max() / s["sound_speed"])
    assert float(rows["density deviation"]["largest"]) == pytest.approx(deviation, rel=1e-3)
    assert float(rows["speed"]["largest"]) == pytest.approx(mach, rel=1e-3)
    assert rows["fluid in a solid"]["largest"] == "not in the log"
    assert len(thermo(report)) == s["n_outputs"]  # each output step once


def test_report_refuses_a_folder_without_a_run(tmp_path):
    proc = run_cli("report", tmp_path)
    assert proc.returncode == 2 and "not the output folder of a run" in proc.stderr


# ---------------------------------------------------------------------------- browser

#: appended to a copy of the page: what the browser made of it, in the DOM it dumps
PROBE = """<script>
window.addEventListener("load", () => {
  const images = [...document.images].map(i => [i.alt, i.complete, i.naturalWidth,
                                                i.naturalHeight]);
  const links = [...document.links].map(a => a.href);
  const anchors = [...document.links].filter(a => a.getAttribute("href").startsWith("#"))
      .map(a => [a.getAttribute("href"), !!document.getElementById(a.hash.slice(1))]);
  document.documentElement.setAttribute("data-probe",
      JSON.stringify({images, links, anchors, title: document.title}));
});
</script>"""


def chromium() -> str:
    for name in (
        os.environ.get("CHROMIUM"),
        "chromium",
        "chromium-browser",
        "google-chrome",
        "chrome",
    ):
        if name and shutil.which(name):
            return shutil.which(name)
    pytest.skip("no headless browser (chromium): apt-get install chromium")


def browse(page: Path, *args: str, timeout: int = 90) -> subprocess.CompletedProcess:
    cmd = [
        chromium(),
        "--headless",
        "--disable-gpu",
        "--no-sandbox",
        "--hide-scrollbars",
        "--no-first-run",
        "--disable-extensions",
        f"--user-data-dir={page.parent / '.chromium'}",
        *args,
        page.resolve().as_uri(),
    ]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def probe(page: Path) -> dict:
    """What Chromium loaded of ``page``: its images, links and anchors."""
    probed = page.with_name(page.stem + "-probe.html")
    probed.write_text(page.read_text().replace("</body>", PROBE + "</body>"))
    try:
        proc = browse(probed, "--virtual-time-budget=10000", "--dump-dom")
    finally:
        probed.unlink()
    assert proc.returncode == 0, proc.stderr[-2000:]
    match = re.search(r'data-probe="([^"]*)"', proc.stdout)
    assert match, "the page did not finish loading in the browser"
    import html

    return json.loads(html.unescape(match.group(1)))


def broken(result: dict, folder: Path) -> list[str]:
    """Images that did not decode, links to files that are not there, anchors without
    their target."""
    bad = [
        f"image {alt}" for alt, complete, width, _ in result["images"] if not complete or width == 0
    ]
    for href in result["links"]:
        url = urlparse(href)
        if url.scheme == "file" and not url.fragment and not Path(unquote(url.path)).is_file():
            bad.append(f"link {href}")
        elif url.scheme not in ("file",):
            bad.append(f"link {href} (not offline)")
    bad += [f"anchor {name}" for name, found in result["anchors"] if not found]
    return bad


def test_the_page_renders_in_a_browser(report):
    from PIL import Image

    result = probe(report / REPORT)
    assert result["title"] == "report-spheroid: lammps-susp run report"
    assert broken(result, report) == []
    # every figure decoded at the size of its PNG
    for alt, _, width, height in result["images"]:
        with Image.open(report / f"{alt}.png") as png:
            assert (width, height) == png.size, alt
    assert len(result["images"]) == len(list(report.glob("*.png")))
    assert len(result["links"]) >= 10
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    shot = ARTIFACTS / "report.png"
    shot.unlink(missing_ok=True)
    proc = browse(
        report / REPORT,
        f"--screenshot={shot}",
        "--window-size=1280,2400",
        "--virtual-time-budget=10000",
    )
    assert proc.returncode == 0 and shot.is_file(), proc.stderr[-2000:]
    with Image.open(shot) as image:
        assert image.size == (1280, 2400)
        grey = np.asarray(image.convert("L"), dtype=float)
    assert grey.std() > 20  # a page with content, not a blank one


def test_the_browser_check_finds_a_broken_image_and_link(report, tmp_path):
    """The check above can fail: a damaged figure and a link to a missing file are found."""
    page = (report / REPORT).read_text()
    damaged = re.sub(
        r'src="data:image/png;base64,[^"]{200}', 'src="data:image/png;base64,AAAA', page, count=1
    )
    assert damaged != page
    damaged = damaged.replace('<a href="profile.csv">', '<a href="missing.csv">', 1)
    bad_page = report / "report-damaged.html"
    bad_page.write_text(damaged)
    try:
        problems = broken(probe(bad_page), report)
    finally:
        bad_page.unlink()
    assert problems[0] == "image profile" and len(problems) == 2
    assert problems[1].startswith("link file://") and problems[1].endswith("/missing.csv")
