"""``bary-comp tune``: the server renders exactly what a render computes, serves nothing but its
page, rejects bad requests with a message, stops on Ctrl-C; and in a real headless Chromium
(Debian's ``chromium`` + ``chromium-driver``, driven by Selenium) moving a slider changes the
composite and Save writes the chain the page shows. Playback, A/B and keys: test_tune_player.py;
preview widths and proxies: test_tune_preview.py.

The browser is installed with apt when missing and running as root (as in CI); elsewhere the
browser test is skipped with the reason. Set ``BARY_COMP_TUNER_SCREENSHOT=PATH`` to also write a
screenshot of the tuner on the sample sequences (``BARY_COMP_SAMPLES``, default
``sample_sequences/``).
"""

import base64
import http.client
import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from bary_comp import filters
from bary_comp.lookdev.tune import TuneSession, make_server
from bary_comp.lookdev.tune.server import url_of
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan
from bary_comp.pipeline.runner import FrameRenderer
from bary_comp.pipeline.sinks import encode_pixels
from tests.environment import unavailable
from tests.filters import references as ref

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
BROWSER_PACKAGES = ["chromium", "chromium-driver"]
REPO = Path(__file__).resolve().parents[2]
#: Ceiling of every wait here: a safety net against a hung server or page, never a measure of
#: speed (a loaded CI machine may be slow).
SAFETY_NET_S = 300


def decode_png(data: bytes) -> np.ndarray:
    import cv2

    img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    assert img is not None, "not an image"
    return img[:, :, ::-1]


def direct_composite(root, chain_text: str, frame: int, tmp_path) -> np.ndarray:
    """The composite of ``frame`` as an 8-bit sRGB PNG render stores it (FrameRenderer.stages,
    then the render's encode_pixels), apart from the tuner."""
    plan = make_plan(
        str(root / "T0"),
        str(root / "T1"),
        str(root / "W"),
        str(tmp_path / "none" / "c.####.png"),
        RenderOptions(chain=filters.parse(chain_text)),
    )
    renderer = FrameRenderer(plan)
    return encode_pixels(plan.output, renderer.stages(frame))[:, :, :3]


class Tuner:
    """The tuner's server on ``root``'s T0, T1 and W folders (``inputs``: three other paths,
    video files)."""

    def __init__(self, root, tmp_path, chain="blur=sigma_px=1.0", preview_width=640, inputs=None):
        self.root = root
        self.save_path = tmp_path / "look.toml"
        opts = RenderOptions(chain=filters.parse(chain))
        t0, t1, w = inputs or (root / "T0", root / "T1", root / "W")
        self.session = TuneSession(
            str(t0),
            str(t1),
            str(w),
            opts,
            save_path=self.save_path,
            preview_width=preview_width,
        )
        self.server = make_server(self.session, "127.0.0.1", 0)
        self.url = url_of(self.server)
        self.port = self.server.server_address[1]
        self.thread = threading.Thread(target=self.server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
        self.thread.start()

    def request(self, method, path, body=None, headers=None):
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=SAFETY_NET_S)
        try:
            conn.request(method, path, body=body, headers=headers or {})
            response = conn.getresponse()
            return response.status, dict(response.getheaders()), response.read()
        finally:
            conn.close()

    def get(self, path, **kw):
        return self.request("GET", path, **kw)

    def close(self):
        self.server.shutdown()
        self.server.server_close()
        self.thread.join(5)


@pytest.fixture
def tuner(seqs, tmp_path):
    root, _ = seqs
    t = Tuner(root, tmp_path)
    yield t
    t.close()


def render_path(frame, chain, view="composite", full=1):
    from urllib.parse import urlencode

    return "/render?" + urlencode({"frame": frame, "chain": chain, "view": view, "full": full})


# ---- server, no browser ---------------------------------------------------------------------


def test_render_matches_a_direct_computation(tuner, tmp_path):
    status, headers, body = tuner.get(render_path(1002, "hue=shift_deg=90,blur=sigma_px=2"))
    assert status == 200 and headers["Content-Type"] == "image/png"
    assert headers["X-Bary-Chain"] == "hue=shift_deg=90.0,blur"  # canonical: default options left out
    expected = direct_composite(tuner.root, "hue=shift_deg=90,blur=sigma_px=2", 1002, tmp_path)
    np.testing.assert_array_equal(decode_png(body), expected)
    # The anchor: both equal numpy's hue rotation, Gaussian (truncated at 4 sigma) and blend
    # of the stored 8-bit values, to one code of rounding.
    stored = {k: ref.png_values(tuner.root / k / "x.1002.png") for k in ("T0", "T1", "W")}
    w = ref.gaussian_blur(ref.hue_oklch(stored["W"], 90.0), 2.0, 8)
    want = np.clip(ref.srgb_encode(ref.blend(stored["T0"], stored["T1"], w)), 0, 1) * 255
    assert np.abs(expected - want).max() <= 0.5 + 1e-3
    status, _, w = tuner.get(render_path(1002, "invert", view="w"))
    assert status == 200 and decode_png(w).shape == (12, 16, 3)
    status, headers, jpeg = tuner.get(render_path(1002, "", view="w_filtered") + "&format=jpeg")
    assert status == 200 and headers["Content-Type"] == "image/jpeg" and jpeg[:2] == b"\xff\xd8"


def test_render_with_the_denoise_filters_matches_the_pipeline(tuner, tmp_path):
    """The denoisers in the tuner: painting guide and neighbour frames as in a render."""
    chain = "denoise_temporal,denoise=strength=2.0:method=bilateral:guide=t1"  # canonical order
    status, headers, body = tuner.get(render_path(1002, chain))
    assert status == 200 and headers["X-Bary-Chain"] == chain
    np.testing.assert_array_equal(decode_png(body), direct_composite(tuner.root, chain, 1002, tmp_path))
    parsed = json.loads(tuner.get("/api/parse?chain=" + chain.replace("=", "%3D").replace(":", "%3A"))[2])
    assert [f["name"] for f in parsed["filters"]] == ["denoise_temporal", "denoise"]
    assert parsed["filters"][1]["values"]["guide"] == "t1"


@pytest.mark.parametrize(
    "path",
    [
        "/../../etc/passwd",
        "/%2e%2e/",
        "/%2e%2e/%2e%2e/etc/passwd",
        "/static/../cli.py",
        "/static/",
        "/static",
        "/static/tune.js/../../cli.py",
        "/static/%2e%2e/server.py",
        "/bary_comp/cli.py",
        "/static/index.html/",
        "//etc/passwd",
        "/static/tune.js%00.png",
    ],
)
def test_path_traversal_and_unknown_paths_are_404(tuner, path):
    status, _, body = tuner.get(path)
    assert status == 404 and body == b"not found\n"


def test_page_assets_and_api(tuner):
    for path, kind in (
        ("/", "text/html"),
        ("/index.html", "text/html"),
        ("/static/tune.js", "text/javascript"),
        ("/static/tune.css", "text/css"),
    ):
        status, headers, body = tuner.get(path)
        assert status == 200 and headers["Content-Type"].startswith(kind) and body
    state = json.loads(tuner.get("/api/state")[2])
    assert state["frames"] == [1001, 1002, 1003, 1004] and state["chain"] == "blur=sigma_px=1.0"
    assert state["filters"][0]["values"]["sigma_px"] == 1.0
    assert state["command"] == shlex.join(
        ["bary-comp", *(str(tuner.root / x) for x in ("T0", "T1", "W")), "-w", "blur=sigma_px=1.0", "-o", "out.mp4"]
    )
    listing = json.loads(tuner.get("/api/filters")[2])
    assert {f["name"] for f in listing["filters"]} >= {"hue", "blur", "temporal"}
    parsed = json.loads(tuner.get("/api/parse?chain=vivid")[2])
    assert parsed["chain"] == str(filters.preset("vivid")) and [f["name"] for f in parsed["filters"]] == [
        "hue",
        "saturation",
    ]


@pytest.mark.parametrize(
    "query, message",
    [
        ("frame=1002&chain=bogus", "unknown filter 'bogus'"),
        ("frame=1002&chain=blur=sigma_px=-1", "sigma_px"),
        ("frame=9&chain=", "frame 9 is not in the sequence (1001-1004)"),
        ("frame=x", "frame must be an integer"),
        ("frame=1002&view=nope", "view must be one of"),
        ("frame=1002&format=gif", "format must be png or jpeg"),
        ("frame=1002&chain=paper=texture=missing-scan.png", "texture missing-scan.png: cannot be read"),
    ],
)
def test_bad_render_requests_are_400_with_the_message(tuner, query, message):
    status, headers, body = tuner.get("/render?" + query)
    assert status == 400 and headers["Content-Type"] == "application/json"
    assert message in json.loads(body)["error"]


def test_save(tuner):
    body = json.dumps({"chain": "hue=shift_deg=12,temporal=radius_frames=1"}).encode()
    status, _, out = tuner.request("POST", "/api/save", body, {"Content-Type": "application/json"})
    assert status == 200, out
    assert filters.load_chain(tuner.save_path) == filters.parse("hue=shift_deg=12,temporal=radius_frames=1")
    saved = json.loads(out)
    assert "-w hue=shift_deg=12.0,temporal=radius_frames=1 -o out.mp4" in saved["command"]
    assert f"--chain {tuner.save_path} -o out.mp4" in saved["chain_file_command"]
    status, _, out = tuner.request(
        "POST", "/api/save", json.dumps({"chain": "nope"}).encode(), {"Content-Type": "application/json"}
    )
    assert status == 400 and "unknown filter" in json.loads(out)["error"]
    # A cross-site form cannot send JSON: other bodies are refused.
    status, _, _ = tuner.request(
        "POST", "/api/save", b"chain=hue", {"Content-Type": "application/x-www-form-urlencoded"}
    )
    assert status == 400
    assert tuner.request("POST", "/render", b"{}", {"Content-Type": "application/json"})[0] == 404


def test_foreign_host_header_is_refused(tuner):
    status, _, _ = tuner.get("/api/state", headers={"Host": f"evil.example:{tuner.port}"})
    assert status == 403
    assert tuner.get("/api/state", headers={"Host": f"localhost:{tuner.port}"})[0] == 200


def test_temporal_chain_renders_from_the_whole_sequence(tuner, tmp_path):
    chain = "temporal=radius_frames=2:kind=box"
    status, _, body = tuner.get(render_path(1001, chain))
    assert status == 200
    np.testing.assert_array_equal(decode_png(body), direct_composite(tuner.root, chain, 1001, tmp_path))


@pytest.mark.parametrize("inherited", [signal.SIG_DFL, signal.SIG_IGN], ids=["sigint-default", "sigint-ignored"])
def test_cli_prints_url_and_stops_on_ctrl_c(seqs, tmp_path, inherited):
    # A process started from a background job inherits SIGINT ignored; Ctrl-C must stop it all the same.
    root, _ = seqs
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "bary_comp",
            "tune",
            str(root / "T0"),
            str(root / "T1"),
            str(root / "W"),
            "--no-browser",
            "-w",
            "hue=45",
            "--save",
            str(tmp_path / "l.toml"),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
        preexec_fn=lambda: signal.signal(signal.SIGINT, inherited),
    )
    try:
        url = proc.stdout.readline().strip()
        assert url.startswith("http://127.0.0.1:") and url.endswith("/"), url
        port = int(url.rsplit(":", 1)[1].rstrip("/"))
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=SAFETY_NET_S)
        conn.request("GET", "/api/state")
        assert json.loads(conn.getresponse().read())["chain"] == "hue=shift_deg=45.0"
        conn.close()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=SAFETY_NET_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err
    assert "tuner stopped" in err and "Traceback" not in err


def test_cli_tunes_several_lights(tmp_path):
    from tests.pipeline.lights_refs import write_inputs

    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    cmd = [sys.executable, "-m", "bary_comp", "tune", base, "--light", f"key={key.painting},{key.weight}"]
    cmd += ["--light", f"rim={rim.painting},{rim.weight}", "--light-filter", "rim=invert", "--no-browser"]
    cmd += ["--save-recipe", "shot.toml", "--missing", "hold"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        url = proc.stdout.readline().strip()
        assert url.startswith("http://127.0.0.1:"), (url, proc.stderr.read() if proc.poll() is not None else "")
        conn = http.client.HTTPConnection("127.0.0.1", int(url.rsplit(":", 1)[1].rstrip("/")), timeout=SAFETY_NET_S)
        conn.request("GET", "/api/state")
        state = json.loads(conn.getresponse().read())
        conn.close()
        assert [(w["light"], w["chain"]) for w in state["weights"]] == [("key", ""), ("rim", "invert")]
        # The command of the whole look: each light with its chain (test_tune_save.py renders it).
        # The settings printed by the CLI's own printer of render arguments.
        assert (
            f"--light rim={rim.painting},{rim.weight} --light-filter rim=invert -o out.mp4 --missing hold"
            in (state["command"])
        )
        assert state["recipe_path"] == "shot.toml"
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=SAFETY_NET_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert "tuner stopped" in err and "Traceback" not in err


def test_cli_bad_inputs_exit_2(tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "bary_comp",
            "tune",
            str(tmp_path / "a"),
            str(tmp_path / "b"),
            str(tmp_path / "c"),
            "--no-browser",
        ],
        capture_output=True,
        text=True,
        timeout=SAFETY_NET_S,
    )
    assert r.returncode == 2 and "no such file" in r.stderr and "Traceback" not in r.stderr and r.stdout == ""


# ---- in a real browser ------------------------------------------------------------------------


def _have_browser() -> bool:
    return os.path.exists(CHROMIUM) and os.path.exists(CHROMEDRIVER)


@pytest.fixture(scope="session")
def chromium():
    """Paths of Debian's Chromium and its driver, installed with apt when missing (as root)."""
    try:
        import selenium  # noqa: F401
    except ImportError:
        unavailable("the selenium package is not installed (pip install -e '.[test]')")
    if not _have_browser():
        if not hasattr(os, "geteuid") or os.geteuid() != 0 or not shutil.which("apt-get"):
            unavailable(
                f"{CHROMIUM} or {CHROMEDRIVER} is missing; apt-get install {' '.join(BROWSER_PACKAGES)} as root"
            )
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        install = ["apt-get", "install", "-y", "-q", "--no-install-recommends", *BROWSER_PACKAGES]
        if subprocess.run(install, env=env, capture_output=True, timeout=900).returncode != 0:
            subprocess.run(["apt-get", "update", "-q"], env=env, capture_output=True, timeout=600)
            subprocess.run(install, env=env, capture_output=True, timeout=900)
        if not _have_browser():
            unavailable(f"apt-get install {' '.join(BROWSER_PACKAGES)} did not provide {CHROMIUM} and {CHROMEDRIVER}")
    return CHROMIUM, CHROMEDRIVER


@pytest.fixture
def browser(chromium, tmp_path):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = chromium[0]
    for flag in (
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-quic",
        "--disable-dev-shm-usage",
        f"--user-data-dir={tmp_path / 'chromium-profile'}",
        "--window-size=1400,900",
    ):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(executable_path=chromium[1]), options=options)
    driver.set_script_timeout(SAFETY_NET_S)
    try:
        yield driver
    finally:
        driver.quit()


def wait_for(driver, script, timeout=SAFETY_NET_S):
    """Poll a JS expression until it is truthy; fail with the page's error box otherwise
    (the timeout only keeps a broken page from hanging the suite)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = driver.execute_script(f"return ({script});")
        if value:
            return value
        time.sleep(0.05)
    error = driver.execute_script("return document.getElementById('error').textContent;")
    raise AssertionError(f"timed out waiting for {script} (page error: {error!r})")


def settled(driver, previous_renders):
    """True once the page rendered again and nothing is pending."""
    return wait_for(
        driver, f"document.body.dataset.busy === '0' && Number(document.body.dataset.rendered) > {previous_renders}"
    )


def renders(driver) -> int:
    return int(driver.execute_script("return Number(document.body.dataset.rendered);"))


def shown_bytes(driver, view="composite") -> bytes:
    """The bytes of the image the page is showing (its blob), read inside the page."""
    data = driver.execute_async_script(
        """const done = arguments[arguments.length - 1];
        fetch(document.getElementById(arguments[0]).src).then(r => r.arrayBuffer()).then(b => {
          const u = new Uint8Array(b); let s = '';
          for (let i = 0; i < u.length; i++) s += String.fromCharCode(u[i]);
          done(btoa(s));
        }).catch(e => done('ERR ' + e));""",
        f"img-{view}",
    )
    assert not data.startswith("ERR"), data
    return base64.b64decode(data)


def test_tuner_in_a_browser(browser, tuner, tmp_path):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    browser.get(tuner.url)
    settled(browser, 0)
    before = shown_bytes(browser)
    assert browser.find_element(By.ID, "chain-text").text == "blur=sigma_px=1.0"

    # Move the blur slider with the keyboard, as a person would.
    slider = browser.find_element(By.CSS_SELECTOR, '.filter[data-index="0"] input[type=range][data-param="sigma_px"]')
    count = renders(browser)
    slider.send_keys(Keys.ARROW_RIGHT * 5)
    settled(browser, count)
    wait_for(browser, "document.getElementById('img-composite').dataset.chain === 'blur=sigma_px=1.5'")
    after = shown_bytes(browser)
    assert after != before
    shown_chain = browser.find_element(By.ID, "chain-text").text
    assert shown_chain == "blur=sigma_px=1.5"
    wait_for(browser, "document.getElementById('command').textContent.includes('-w blur=sigma_px=1.5 -o out.mp4')")

    # The page shows what a render computes (16 px wide: the preview is not downscaled).
    np.testing.assert_array_equal(decode_png(after), direct_composite(tuner.root, shown_chain, 1001, tmp_path))
    status, _, full = tuner.get(render_path(1001, shown_chain))
    assert status == 200 and decode_png(full).tobytes() == decode_png(after).tobytes()

    # Save writes the chain the page shows.
    browser.find_element(By.ID, "save").click()
    wait_for(browser, "document.getElementById('save-status').textContent.startsWith('saved')")
    assert filters.load_chain(tuner.save_path) == filters.parse(shown_chain)

    # A bad value comes back as the server's message on the page.
    box = browser.find_element(By.CSS_SELECTOR, '.filter[data-index="0"] input[type=text][name="sigma_px"]')
    box.clear()
    box.send_keys("-3", Keys.TAB)
    # clear() alone sends an empty value, whose own message may show first: wait for this one.
    wait_for(browser, "document.getElementById('error').textContent.includes('out of range')")
    assert (
        "sigma_px" in browser.find_element(By.ID, "error").text
        and "out of range" in browser.find_element(By.ID, "error").text
    )
    box.clear()
    count = renders(browser)
    box.send_keys("1.5", Keys.TAB)
    settled(browser, count)
    assert browser.find_element(By.ID, "error").get_attribute("hidden") is not None

    # Add a filter, scrub to another frame.
    count = renders(browser)
    browser.execute_script("document.getElementById('add-filter').value = 'invert';")
    browser.find_element(By.ID, "add").click()
    settled(browser, count)
    wait_for(browser, "document.getElementById('chain-text').textContent === 'blur=sigma_px=1.5,invert'")
    count = renders(browser)
    browser.find_element(By.ID, "frame").send_keys(Keys.ARROW_RIGHT)
    settled(browser, count)
    wait_for(browser, "document.getElementById('img-composite').dataset.url.includes('frame=1002')")
    np.testing.assert_array_equal(
        decode_png(shown_bytes(browser)), direct_composite(tuner.root, "blur=sigma_px=1.5,invert", 1002, tmp_path)
    )


def test_a_texture_file_in_the_tuner(browser, tuner, tmp_path):
    """A path parameter is a text box; the page renders what a render with that file computes."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    from tests.imagefiles import write_file

    scan = tmp_path / "scan.png"  # the frames' 4:3 aspect ratio, for fit=scale
    write_file(scan, np.random.default_rng(3).integers(0, 256, size=(24, 32, 3)).astype(np.uint8))
    browser.get(tuner.url)
    settled(browser, 0)
    count = renders(browser)
    browser.execute_script("document.getElementById('add-filter').value = 'paper';")
    browser.find_element(By.ID, "add").click()
    settled(browser, count)
    count = renders(browser)
    browser.execute_script("""const s = document.querySelector('.filter[data-index="1"] select[name="fit"]');
        s.value = 'scale'; s.dispatchEvent(new Event('change'));""")
    settled(browser, count)
    box = browser.find_element(By.CSS_SELECTOR, '.filter[data-index="1"] input[type=text][name="texture"]')
    count = renders(browser)
    box.send_keys(str(scan), Keys.TAB)
    settled(browser, count)
    want = f"blur=sigma_px=1.0,paper=texture={scan}:fit=scale"
    wait_for(browser, f"document.getElementById('chain-text').textContent === {json.dumps(want)}")
    np.testing.assert_array_equal(decode_png(shown_bytes(browser)), direct_composite(tuner.root, want, 1001, tmp_path))


@pytest.mark.skipif(
    not os.environ.get("BARY_COMP_TUNER_SCREENSHOT"),
    reason="set BARY_COMP_TUNER_SCREENSHOT=PATH to write the tuner screenshot",
)
def test_screenshot_for_the_docs(browser, tmp_path, monkeypatch):
    """Writes the docs' screenshot of the tuner on the sample sequences."""
    target = Path(os.environ["BARY_COMP_TUNER_SCREENSHOT"]).absolute()
    samples = Path(os.environ.get("BARY_COMP_SAMPLES", REPO / "sample_sequences")).absolute()
    if not (samples / "W").is_dir():
        pytest.skip(f"no sample sequences in {samples}")
    monkeypatch.chdir(samples.parent)  # the page then shows relative input names
    t = Tuner(Path(samples.name), tmp_path, chain="hue=shift_deg=40,saturation=factor=1.6,blur=sigma_px=3")
    try:
        from selenium.webdriver.common.by import By
        from selenium.webdriver.support.ui import Select

        browser.set_window_size(1400, 800)
        browser.get(t.url)
        settled(browser, 0)
        # The A/B wipe: the look (A) against W as rendered (B), split in the middle.
        count = renders(browser)
        Select(browser.find_element(By.ID, "compare")).select_by_value("wipe")
        settled(browser, count)
        browser.execute_script("state.split = 0.5; applySplit();")
        png = browser.get_screenshot_as_png()
    finally:
        t.close()
    import cv2

    image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)[:, :, ::-1]
    if image.shape[1] > 1100:
        image = cv2.resize(image, (1100, round(image.shape[0] * 1100 / image.shape[1])), interpolation=cv2.INTER_AREA)
    ok, data = cv2.imencode(".png", np.ascontiguousarray(image[:, :, ::-1]), [cv2.IMWRITE_PNG_COMPRESSION, 9])
    assert ok and len(data) < 300_000
    Path(target).write_bytes(data.tobytes())
