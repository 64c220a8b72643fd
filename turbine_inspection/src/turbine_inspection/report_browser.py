"""Checks a report.html in a real headless browser (Debian chromium): the page renders, every
<img> loads (the page's own load script counts them into data-images / data-images-broken, read
back from chromium's --dump-dom), and every relative href/src points at an existing file or
folder; optionally a screenshot. `python3 -m turbine_inspection.report_browser PAGE [PNG]`."""
import html.parser
import os
import re
import shutil
import subprocess
import sys
import tempfile
from urllib.parse import unquote, urlparse


class _Links(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs, self.ids = [], set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        for k in ("href", "src"):
            if a.get(k):
                self.refs.append(a[k])


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    raise FileNotFoundError("no chromium on PATH (Debian package chromium, scripts/install_deps.sh)")


def _run(args, timeout_s):
    with tempfile.TemporaryDirectory(prefix="report_browser_") as prof:
        cmd = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
               "--no-first-run", "--allow-file-access-from-files", "--user-data-dir=" + prof,
               "--virtual-time-budget=5000"] + args
        return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              timeout=timeout_s)


def check(page: str, screenshot: str = "", width: int = 1280, height: int = 2400,
          timeout_s: float = 120.0) -> dict:
    page = os.path.abspath(page)
    folder = os.path.dirname(page)
    with open(page, encoding="utf-8") as f:
        text = f.read()
    p = _Links()
    p.feed(text)
    dead, external = [], []
    for ref in p.refs:
        u = urlparse(ref)
        if u.scheme or ref.startswith("//"):
            external.append(ref)  # a self-contained page has none
            continue
        if ref.startswith("#"):
            if ref[1:] not in p.ids:
                dead.append(ref)
            continue
        target = os.path.normpath(os.path.join(folder, unquote(u.path)))
        if not os.path.exists(target):
            dead.append(ref)
    res = _run(["--dump-dom", "file://" + page], timeout_s)
    m_n = re.search(r'data-images="(\d+)"', res.stdout)
    m_b = re.search(r'data-images-broken="(\d+)"', res.stdout)
    out = {"rendered": bool(m_n), "images": int(m_n.group(1)) if m_n else -1,
           "broken": int(m_b.group(1)) if m_b else -1, "dead_links": dead + external,
           "refs": len(p.refs)}
    if not m_n:
        out["chromium_stderr"] = res.stderr[-1500:]
    if screenshot:
        r2 = _run(["--window-size=%d,%d" % (width, height), "--screenshot=" +
                   os.path.abspath(screenshot), "file://" + page], timeout_s)
        out["screenshot"] = os.path.isfile(screenshot) and r2.returncode == 0
    return out


if __name__ == "__main__":
    print(check(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else ""))
