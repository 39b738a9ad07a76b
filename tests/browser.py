"""A real headless browser for the tests: load a page in Debian's ``chromium`` and report what a user would
see go wrong (console errors, uncaught exceptions, images that do not decode).

How it works: chromium is started headless with a throw-away profile (``--user-data-dir``) and
``--remote-debugging-port=0``; it writes the port it picked to ``DevToolsActivePort`` in the profile.
The check connects to the page target over the DevTools protocol (a websocket, the ``websockets``
package), enables the ``Runtime``, ``Log`` and ``Page`` domains, navigates to the file and collects,
until the load event and a short quiet time after it:

* ``Runtime.consoleAPICalled`` of type error or assert (``console.error`` by a script),
* ``Runtime.exceptionThrown`` (uncaught exceptions),
* ``Log.entryAdded`` of level error (what the browser itself logs: a resource that fails to load,
  a blocked request, a content-security violation);

then evaluates ``document.images`` for each image's ``complete``, ``naturalWidth`` and
``naturalHeight`` (0 x 0 when it did not decode).  No network: the flags turn off every background
request (sync, component updates, QUIC), so a page that needs the network shows up as errors.

:func:`find_chromium` looks for ``$CAGEKIT_CHROMIUM``, then ``chromium``, ``chromium-browser``,
``google-chrome`` on the PATH; the tests skip, saying so, when there is none (install it with
``apt-get install -y chromium``; ``.ci/run`` does where apt is available).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]

INSTALL_HINT = "no chromium found (install it: apt-get install -y chromium, or set CAGEKIT_CHROMIUM)"

_IMAGES_JS = ("JSON.stringify(Array.from(document.images).map(i => ({alt: i.alt, complete: i.complete, "
              "width: i.naturalWidth, height: i.naturalHeight, src: i.currentSrc.slice(0, 30)})))")


def find_chromium() -> str | None:
    """The chromium executable, or None."""
    env = os.environ.get("CAGEKIT_CHROMIUM")
    if env:
        return env if Path(env).exists() or shutil.which(env) else None
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        found = shutil.which(name)
        if found:
            return found
    return None


def _wait_port(profile: Path, proc, timeout: float) -> int:
    f = profile / "DevToolsActivePort"
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if f.is_file():
            text = f.read_text().split()
            if text:
                return int(text[0])
        if proc.poll() is not None:
            raise RuntimeError(f"chromium exited with code {proc.returncode} before it opened its DevTools port")
        time.sleep(0.05)
    raise TimeoutError("chromium did not open its DevTools port")


class _Session:
    def __init__(self, ws):
        self.ws = ws
        self.next_id = 0
        self.events: list[dict] = []

    def send(self, method: str, params: dict | None = None, timeout: float = 30.0) -> dict:
        self.next_id += 1
        mid = self.next_id
        self.ws.send(json.dumps({"id": mid, "method": method, "params": params or {}}))
        t0 = time.monotonic()
        while True:
            msg = json.loads(self.ws.recv(timeout=max(0.1, timeout - (time.monotonic() - t0))))
            if msg.get("id") == mid:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def wait_event(self, method: str, timeout: float) -> bool:
        if any(e.get("method") == method for e in self.events):
            return True
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            try:
                msg = json.loads(self.ws.recv(timeout=max(0.05, timeout - (time.monotonic() - t0))))
            except TimeoutError:
                return False
            self.events.append(msg)
            if msg.get("method") == method:
                return True
        return False

    def drain(self, quiet: float) -> None:
        while True:
            try:
                self.events.append(json.loads(self.ws.recv(timeout=quiet)))
            except TimeoutError:
                return


def _errors(events: list[dict]) -> list[str]:
    out = []
    for e in events:
        m, p = e.get("method"), e.get("params", {})
        if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            out.append("console." + p["type"] + ": " + " ".join(str(a.get("value", a.get("description", "")))
                                                               for a in p.get("args", [])))
        elif m == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            out.append("exception: " + str(d.get("exception", {}).get("description") or d.get("text")))
        elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            ent = p["entry"]
            out.append(f"log ({ent.get('source')}): {ent.get('text')} {ent.get('url', '')}".strip())
    return out


def check_page(path, chromium: str | None = None, timeout: float = 60.0) -> dict:
    """Load ``path`` (a local file) in headless chromium; returns ``{"loaded": bool, "title": str,
    "errors": [str], "images": [{"alt", "complete", "width", "height", "src"}]}``."""
    from websockets.sync.client import connect

    chromium = chromium or find_chromium()
    if chromium is None:
        raise FileNotFoundError(INSTALL_HINT)
    url = Path(path).resolve().as_uri()
    # Chromium's helper processes can still be writing to the profile when the main process has exited;
    # a failed clean-up of that temporary folder says nothing about the page (seen once in CI).
    with tempfile.TemporaryDirectory(prefix="cagekit-chromium-", ignore_cleanup_errors=True) as tmp:
        profile = Path(tmp)
        proc = subprocess.Popen([chromium, *FLAGS, f"--user-data-dir={profile}", "--remote-debugging-port=0",
                                 "about:blank"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            port = _wait_port(profile, proc, timeout)
            targets = []
            t0 = time.monotonic()
            while not targets and time.monotonic() - t0 < timeout:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as r:
                    targets = [t for t in json.load(r) if t.get("type") == "page"]
                if not targets:
                    time.sleep(0.1)
            if not targets:
                raise RuntimeError("chromium has no page target")
            with connect(targets[0]["webSocketDebuggerUrl"], max_size=None, open_timeout=timeout) as ws:
                s = _Session(ws)
                for domain in ("Runtime", "Log", "Page"):
                    s.send(f"{domain}.enable")
                s.events.clear()  # about:blank's
                s.send("Page.navigate", {"url": url})
                loaded = s.wait_event("Page.loadEventFired", timeout)
                s.drain(0.5)
                images = json.loads(s.send("Runtime.evaluate", {"expression": _IMAGES_JS,
                                                                "returnByValue": True})["result"]["value"])
                title = s.send("Runtime.evaluate", {"expression": "document.title",
                                                    "returnByValue": True})["result"]["value"]
                s.drain(0.2)
                return {"loaded": loaded, "title": title, "errors": _errors(s.events), "images": images}
        finally:
            proc.terminate()
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(10)


def screenshot(path, png, chromium: str | None = None, size=(1280, 2400), timeout: float = 120.0) -> Path:
    """Write a PNG screenshot of the page ``path`` (window ``size`` pixels) with chromium ``--screenshot``."""
    chromium = chromium or find_chromium()
    if chromium is None:
        raise FileNotFoundError(INSTALL_HINT)
    png = Path(png).resolve()
    with tempfile.TemporaryDirectory(prefix="cagekit-chromium-", ignore_cleanup_errors=True) as tmp:
        subprocess.run([chromium, *FLAGS, f"--user-data-dir={tmp}", "--hide-scrollbars",
                        f"--window-size={size[0]},{size[1]}", f"--screenshot={png}", Path(path).resolve().as_uri()],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=timeout)
    return png
