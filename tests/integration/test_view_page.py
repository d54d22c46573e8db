"""The live view's browser page (doc/view.md, "The browser page") in a real
browser: Debian's chromium and chromium-driver, driven by Selenium (Debian's
python3-selenium), headless, against morsim-server --view.

The page is loaded from the view's port, must draw the scene's robots, follow
a robot driven over its MotionVW stream, show a clicked robot's Pose record,
advance its time bar, and fetch nothing from anywhere but that port. The
HTTP serving itself (types, 404s, no path outside the page) is checked with
plain sockets, without the browser.

The browser tests skip when chromium, chromedriver or selenium are missing.
Selenium comes from Debian's python3-selenium: when the interpreter running
the tests is not Debian's own (a pyenv or venv Python of the same version),
its dist-packages folder is looked in last.

MORSIM_VIEW_SCREENSHOT=FILE.png saves the page, a driven robot and its
trail, as the test sees it (doc/view-page.png is made that way).
"""

import http.client
import json
import math
import os
import re
import shutil
import socket
import subprocess
import sys
import time

import pytest

from conftest import HOST, component, free_ports

DIST_PACKAGES = "/usr/lib/python3/dist-packages"


def _selenium():
    try:
        import selenium  # noqa: F401
    except ImportError:
        if sys.version_info[:2] != (3, 11) or not os.path.isdir(os.path.join(DIST_PACKAGES, "selenium")):
            return None
        sys.path.append(DIST_PACKAGES)  # Debian 12's python3-selenium, for Python 3.11
        try:
            import selenium  # noqa: F401
        except ImportError:
            return None
    from selenium import webdriver
    return webdriver


def _chromedriver():
    return shutil.which("chromedriver") or (
        "/usr/bin/chromedriver" if os.access("/usr/bin/chromedriver", os.X_OK) else None)


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    return None


@pytest.fixture(autouse=True)
def view_built(server_binary):
    r = subprocess.run([server_binary, "--view=0", "--help"], capture_output=True, text=True,
                       timeout=30)
    if r.returncode != 0 and "without libwebsockets" in r.stderr + r.stdout:
        pytest.skip("morsim-server was built without the live view (MORSIM_VIEW=OFF)")


def view_port(srv, timeout=5.0):
    m = srv.wait_log(r"live view page on http://[^:]+:(\d+)/", timeout)
    return int(m.group(1))


ROBOTS = {"alpha": [0.0, 0.0, 0.0], "beta": [3.0, 2.0, 1.57], "gamma": [-2.2, -1.2, -0.8]}


def page_scene():
    """Three ATRVs, each with a streamed Pose and MotionVW, and static objects."""
    ports = iter(free_ports(2 * len(ROBOTS)))
    robots = []
    for name, (x, y, yaw) in ROBOTS.items():
        robots.append({"name": name, "type": "ATRV", "pose": [x, y, 0.1, 0, 0, yaw],
                       "components": [component(f"{name}.pose", "Pose", next(ports)),
                                      component(f"{name}.motion", "MotionVW", next(ports))]})
    return {"morsim_scene": 1, "robots": robots,
            "objects": [{"name": "crate", "shape": "box", "size": [0.8, 0.8, 0.8],
                         "pose": [1.5, -1.5, 0.4, 0, 0, 0.3]},
                        {"name": "wall", "shape": "box", "size": [0.2, 5.0, 1.0],
                         "pose": [-3.5, 1.0, 0.5, 0, 0, 0]},
                        {"name": "pillar", "shape": "cylinder", "radius": 0.3, "length": 2.0,
                         "pose": [4.5, -1.0, 1.0, 0, 0, 0]}]}


@pytest.fixture
def paged(start_server):
    srv = start_server(page_scene(), args=["--view=0"])
    srv.view_port = view_port(srv)
    srv.url = "http://%s:%d/" % (HOST, srv.view_port)
    return srv


# ------------------------------------------------------ HTTP, no browser

def http_get(port, path, method="GET"):
    """(status, Content-Type, body); status 0: closed without an answer."""
    c = http.client.HTTPConnection(HOST, port, timeout=5)
    try:
        c.request(method, path)
        try:
            r = c.getresponse()
        except http.client.RemoteDisconnected:
            return 0, None, b""
        return r.status, r.getheader("Content-Type"), r.read()
    finally:
        c.close()

REFUSED = (0, 400, 403, 404, 414)  # closed (libwebsockets drops a NUL in a path), or refused


def test_page_files_are_served_with_their_types(paged):
    status, ctype, body = http_get(paged.view_port, "/")
    assert status == 200 and ctype == "text/html; charset=utf-8", (status, ctype)
    assert b"<canvas id=\"map\"" in body and b"view.js" in body
    assert http_get(paged.view_port, "/index.html")[2] == body
    status, ctype, js = http_get(paged.view_port, "/view.js")
    assert status == 200 and ctype == "text/javascript; charset=utf-8"
    assert b"foxglove.websocket.v1" in js
    status, ctype, css = http_get(paged.view_port, "/view.css")
    assert status == 200 and ctype == "text/css; charset=utf-8" and b"#map" in css
    # the files are the library's embedded copies of lib/net/view_page/
    src = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                       "lib", "net", "view_page")
    if os.path.isdir(src):
        with open(os.path.join(src, "view.js"), "rb") as f:
            assert f.read() == js
    # a query string names the same file; HEAD has the headers only
    assert http_get(paged.view_port, "/view.css?v=2")[2] == css
    status, ctype, head = http_get(paged.view_port, "/view.js", "HEAD")
    assert status == 200 and head == b""
    # nothing absolute: the page needs no network beyond this port
    for text in (body, js, css):
        assert not re.search(rb"https?://|//cdn|@import", text), "an absolute URL in the page"


def test_anything_else_is_404_and_no_path_leaves_the_page(paged):
    port = paged.view_port
    files = {http_get(port, "/" + f)[2] for f in ("index.html", "view.js", "view.css")}
    status, ctype, body = http_get(port, "/nothing")
    assert (status, ctype, body) == (404, "text/plain; charset=utf-8", b"not found\n")
    for path in ["/nothing", "/view_page/view.js", "/index.html/", "/view.js%00.html",
                 "/" + "a" * 3000]:
        status = http_get(port, path)[0]
        assert status in REFUSED, (path, status)
    # dot segments: libwebsockets normalises the path first (as browsers do),
    # so they name a page file or nothing
    for path in ["/../view.js", "/a/../view.css", "/%2e%2e/etc/passwd", "/..%2f..%2fetc%2fpasswd",
                 "//etc/passwd", "/../../../../etc/passwd", "/./index.html"]:
        status, _, body = http_get(port, path)
        assert status in REFUSED or (status == 200 and body in files), (path, status)
        assert b"root:" not in body
    # raw requests with traversal on the wire, and a keep-alive second request
    s = socket.create_connection((HOST, port), timeout=5)
    try:
        s.sendall(b"GET /../../etc/passwd HTTP/1.1\r\nHost: x\r\n\r\n"
                  b"GET /view.css HTTP/1.1\r\nHost: x\r\n\r\n")
        data = b""
        deadline = time.monotonic() + 5
        while data.count(b"HTTP/1.1 ") < 2 and time.monotonic() < deadline:
            chunk = s.recv(65536)
            if not chunk:
                break
            data += chunk
        assert b"root:" not in data
        answers = re.findall(rb"HTTP/1.1 (\d+)", data)
        assert answers and answers[0] != b"200", data[:200]
    finally:
        s.close()
    assert http_get(port, "/", "POST")[0] == 405
    # the server still serves, and still speaks WebSocket on the same port
    assert http_get(port, "/")[0] == 200
    assert paged.alive()


# ------------------------------------------------------------ the browser

@pytest.fixture
def browser():
    webdriver = _selenium()
    if webdriver is None:
        pytest.skip("selenium is not installed (Debian: python3-selenium)")
    driver_path, chromium = _chromedriver(), _chromium()
    if not driver_path or not chromium:
        pytest.skip("chromium and chromium-driver are not installed")
    from selenium.webdriver.chrome.service import Service
    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for a in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--window-size=1200,760", "--force-device-scale-factor=1",
              "--no-first-run", "--disable-extensions", "--disable-background-networking",
              "--disable-component-update", "--disable-sync",
              # Any host but this one fails: the page must need no network.
              "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1"]:
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    try:
        d = webdriver.Chrome(service=Service(driver_path), options=opts)
    except Exception as e:  # a chromium that cannot start here is an environment problem
        pytest.skip("headless chromium did not start: %s" % str(e).splitlines()[0][:300])
    d.set_page_load_timeout(30)
    d.set_script_timeout(10)
    yield d
    d.quit()


def wait(d, what, fn, timeout=20.0):
    """fn(d) until it is truthy (returned), bounded."""
    deadline = time.monotonic() + timeout
    last = None
    while time.monotonic() < deadline:
        try:
            last = fn(d)
        except Exception as e:  # the page is still loading
            last = e
        if last and not isinstance(last, Exception):
            return last
        time.sleep(0.1)
    raise AssertionError("timed out waiting for %s (last: %r)\nbrowser log: %s"
                         % (what, last, _console(d)))


def _console(d):
    try:
        return d.get_log("browser")
    except Exception:
        return "(none)"


def drawn(d):
    return {r["name"]: r for r in d.execute_script("return window.morsimView.robots()")}


def click_canvas(d, px, py):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    canvas = d.find_element(By.ID, "map")
    size = canvas.size
    # Selenium 4: offsets from the element's centre
    ActionChains(d).move_to_element_with_offset(
        canvas, int(round(px - size["width"] / 2)), int(round(py - size["height"] / 2))).click().perform()


def test_page_draws_follows_and_inspects_the_robots(paged, browser):
    from selenium.webdriver.common.by import By
    d = browser
    d.get(paged.url)

    # the static objects come with /scene (the view fits them in: wait for them first)
    objects = wait(d, "the static objects", lambda d: (lambda o: {"crate", "wall", "pillar"} <= set(o)
                                                        and o)(d.execute_script(
                                                            "return window.morsimView.objects()")))
    # the robots of the scene are drawn, where the scene puts them
    robots = wait(d, "the three robots drawn", lambda d: len(drawn(d)) == 3 and drawn(d))
    assert set(robots) == set(ROBOTS)
    for name, (x, y, yaw) in ROBOTS.items():
        r = robots[name]
        assert abs(r["x"] - x) < 0.05 and abs(r["y"] - y) < 0.05, r
        assert abs(math.remainder(r["yaw"] - yaw, 2 * math.pi)) < 0.05, r
    assert d.find_element(By.ID, "map").get_attribute("data-robots") == "3"
    assert len(objects) == 3, objects

    # the time bar: simulated time advances, free-running, a real-time factor
    bar = d.find_element(By.ID, "sim-time")
    t0 = int(wait(d, "the time bar", lambda d: bar.get_attribute("data-ticks")))
    wait(d, "simulated time advancing", lambda d: int(bar.get_attribute("data-ticks")) > t0 + 10)
    assert re.fullmatch(r"\d+\.\d{3} s", bar.text), bar.text
    assert d.find_element(By.ID, "gating").get_attribute("data-gating") == "false"
    assert re.fullmatch(r"\d+\.\d\d×", d.find_element(By.ID, "rtf").text)

    # drive alpha over its MotionVW stream (its port from the service port)
    svc = paged.client()
    port = svc.call_ok("1", "simulation", "get_stream_port", ["alpha.motion"])
    motion = paged.client(port)
    motion.send(json.dumps({"v": 1.0, "w": 0.6}) + "\n")
    before = robots["alpha"]
    moved = wait(d, "alpha's drawn position to change",
                 lambda d: (lambda r: r if math.hypot(r["px"] - before["px"], r["py"] - before["py"]) > 20
                            else None)(drawn(d)["alpha"]))
    assert math.hypot(moved["x"] - before["x"], moved["y"] - before["y"]) > 0.2
    # the others stay put; alpha leaves a trail
    after = drawn(d)
    for name in ("beta", "gamma"):
        assert math.hypot(after[name]["px"] - robots[name]["px"],
                          after[name]["py"] - robots[name]["py"]) < 2
    wait(d, "alpha's trail", lambda d: drawn(d)["alpha"]["trail"] >= 20)

    # click beta (standing still): its components' records show, Pose among them
    beta = drawn(d)["beta"]
    click_canvas(d, beta["px"], beta["py"])
    wait(d, "beta selected", lambda d: d.execute_script("return window.morsimView.selected()") == "beta")
    pose_box = wait(d, "beta.pose's record in the panel", lambda d: d.find_elements(
        By.CSS_SELECTOR, '#components .comp[data-component="beta.pose"] td[data-field="x"]'))
    box = d.find_element(By.CSS_SELECTOR, '#components .comp[data-component="beta.pose"]')
    assert "Pose" in box.find_element(By.CSS_SELECTOR, ".name small").text
    fields = [td.get_attribute("data-field")
              for td in box.find_elements(By.CSS_SELECTOR, "td[data-field]")]
    assert fields[:7] == ["timestamp", "x", "y", "z", "yaw", "pitch", "roll"], fields
    assert abs(float(pose_box[0].text) - ROBOTS["beta"][0]) < 0.01, pose_box[0].text
    assert d.find_elements(By.CSS_SELECTOR, '#components .comp[data-component="beta.motion"]')
    assert d.find_element(By.ID, "sel-title").get_attribute("textContent") == "beta"

    # select alpha from its list entry and plot its x: the plot follows
    d.find_element(By.CSS_SELECTOR, '#robots li[data-robot="alpha"]').click()
    cell = wait(d, "alpha.pose's x", lambda d: d.find_elements(
        By.CSS_SELECTOR, '#components .comp[data-component="alpha.pose"] td[data-field="x"]'))
    cell[0].click()
    wait(d, "the plot of alpha.pose x", lambda d: d.execute_script(
        "const p = window.morsimView.plotted(); return p && p.topic === 'alpha.pose' && p.points >= 5"))
    assert d.find_element(By.ID, "plot-box").is_displayed()
    assert "alpha.pose" in d.find_element(By.ID, "plot-title").text

    shot = os.environ.get("MORSIM_VIEW_SCREENSHOT")
    if shot:
        time.sleep(2.0)  # a longer trail
        d.save_screenshot(shot)

    # nothing was fetched from anywhere but the view's port
    origin = paged.url.rstrip("/")
    urls = d.execute_script(
        "return performance.getEntries().map(e => e.name).filter(n => /^[a-z]+:/.test(n))")
    assert urls and all(u == paged.url or u.startswith(origin + "/") for u in urls), urls
    assert d.execute_script("return location.origin") == origin
    # and the page raised no error
    severe = [e for e in _console(d) if isinstance(e, dict) and e.get("level") == "SEVERE"]
    assert not severe, severe
    motion.send(json.dumps({"v": 0.0, "w": 0.0}) + "\n")


def test_page_shows_lockstep_gating(start_server, browser):
    """A lockstep client gates the world: the time bar says so (and that it
    waits), and the simulated time stands still until a step."""
    from selenium.webdriver.common.by import By
    srv = start_server(page_scene(), args=["--view=0"], sync=True)
    port = view_port(srv)
    d = browser
    d.get("http://%s:%d/" % (HOST, port))
    wait(d, "the robots drawn", lambda d: len(drawn(d)) == 3)
    gating = d.find_element(By.ID, "gating")
    wait(d, "free-running", lambda d: gating.get_attribute("data-gating") == "false")
    ls = srv.lockstep()
    wait(d, "lockstep gating", lambda d: gating.get_attribute("data-gating") == "true")
    wait(d, "waiting for the client", lambda d: "waiting" in gating.text)
    bar = d.find_element(By.ID, "sim-time")
    ticks = int(bar.get_attribute("data-ticks"))
    time.sleep(0.6)
    assert int(bar.get_attribute("data-ticks")) == ticks  # gated: no tick ran
    ls.step(30)
    wait(d, "the 30 ticks on the time bar", lambda d: int(bar.get_attribute("data-ticks")) == ticks + 30)
    ls.close()
    wait(d, "free-running again", lambda d: gating.get_attribute("data-gating") == "false")
