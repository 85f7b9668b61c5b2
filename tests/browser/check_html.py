#!/usr/bin/env python3
"""Loads an HTML file in headless Chromium and checks that it renders cleanly.

Meant for the self-contained reports of `xpmc report` (inline CSS and SVG, no
network, no JavaScript needed), and used by tests/browser/CMakeLists.txt:

    python3 tests/browser/check_html.py report.html \\
        --expect-selector 'table#properties tr:10' --expect-svgs 3 \\
        --screenshot build/artifacts/report.png

A failure is any of: a console message of level error or warning, an uncaught
exception, an error in the browser's log (a failed load, a blocked resource, a
Content-Security-Policy violation), a request for anything but the file itself
(data: and about: URLs excepted), an expected selector matching too few
elements, too few pictures, or a picture that does not render (an outermost
<svg> with an empty box or nothing drawn inside it, an <img> with an empty box
or no decoded image).

Exit codes: 0 every check passed; 1 a check failed (each failure printed);
2 a usage problem, or Chromium missing, failing or too slow.

Chromium is driven through the DevTools protocol over --remote-debugging-pipe:
it reads commands from its fd 3 and writes replies and events to its fd 4, one
JSON object per message, each terminated by a NUL byte. Only the Python
standard library is used.
"""
import argparse
import base64
import fcntl
import json
import os
import pathlib
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time

EXIT_PASS, EXIT_FAIL, EXIT_TROUBLE = 0, 1, 2

# Chromium caps a capture's texture size; a longer page is cut there (and the
# cut is reported) rather than producing an empty image.
MAX_SCREENSHOT_HEIGHT = 16384


class Trouble(Exception):
    """A problem with the tool or its inputs rather than with the page (exit 2)."""


def parse_expectation(text):
    """`CSS[:MIN]` -> (css, min). A selector may itself contain colons
    (`tr:nth-child(2)`, `a:hover`), so only a final `:digits` is a count."""
    head, sep, tail = text.rpartition(":")
    if sep and tail.isdigit() and head:
        return head, int(tail)
    return text, 1


class DevTools:
    """One Chromium process and the protocol connection to it."""

    def __init__(self, chromium, deadline, width, height):
        self.deadline = deadline
        self.next_id = 0
        self.buffer = b""
        self.events = []  # (sessionId, method, params), in arrival order
        self.profile = tempfile.TemporaryDirectory(prefix="check_html-", ignore_cleanup_errors=True)
        self.log = open(os.path.join(self.profile.name, "chromium-stderr.txt"), "w+b")
        # fds 3 and 4 of the child: commands in, replies and events out
        cmd_read, cmd_write = os.pipe()
        reply_read, reply_write = os.pipe()
        # the child's ends moved to 10 and above, so that the dup2 calls
        # below cannot overwrite one another
        child_in = self._move_high(cmd_read)
        child_out = self._move_high(reply_write)

        def wire_fds():  # runs in the child between fork and exec
            os.dup2(child_in, 3)
            os.dup2(child_out, 4)

        args = [
            chromium,
            "--headless",
            "--no-sandbox",  # CI runs as root, where the sandbox refuses to start
            "--disable-gpu",
            "--remote-debugging-pipe",
            f"--user-data-dir={self.profile.name}",
            f"--window-size={width},{height}",
            "--hide-scrollbars",
            "--no-first-run",
            "--no-default-browser-check",
            "--disable-extensions",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-default-apps",
            "--disable-sync",
            "--mute-audio",
            # no name resolves, so a page that asks for an external resource
            # gets an error at once and nothing leaves the machine
            "--host-resolver-rules=MAP * ~NOTFOUND",
            "about:blank",
        ]
        try:
            self.proc = subprocess.Popen(
                args, stdin=subprocess.DEVNULL, stdout=self.log, stderr=self.log,
                close_fds=False, preexec_fn=wire_fds,
                start_new_session=True)  # its own process group: killed whole on exit
        except OSError as e:
            self._close_fds(child_in, child_out, cmd_write, reply_read)
            self.log.close()
            self.profile.cleanup()
            raise Trouble(f"cannot start {chromium}: {e.strerror}") from e
        self._close_fds(child_in, child_out)
        self.to_browser = cmd_write
        self.from_browser = reply_read

    @staticmethod
    def _move_high(fd):
        high = fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10)
        os.close(fd)
        return high

    @staticmethod
    def _close_fds(*fds):
        for fd in fds:
            try:
                os.close(fd)
            except OSError:
                pass

    def stderr_tail(self, lines=15):
        self.log.flush()
        self.log.seek(0)
        text = self.log.read().decode("utf-8", "replace").splitlines()
        return "\n".join(text[-lines:])

    def _kill_group(self):
        # Only while the browser is unreaped: its pid, which names the group,
        # cannot have been given to another process yet.
        if self.proc.returncode is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass

    def close(self):
        """Kills the browser's whole process group (browser, zygotes,
        renderers): nothing is left behind, whatever happened before. The
        profile is thrown away, so there is nothing a clean exit would save."""
        try:
            self._kill_group()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                pass
        finally:
            self._close_fds(self.to_browser, self.from_browser)
            self.log.close()
            self.profile.cleanup()

    def _new_id(self):
        self.next_id += 1
        return self.next_id

    def _write(self, message):
        data = json.dumps(message).encode() + b"\0"
        while data:
            _, ready, _ = select.select([], [self.to_browser], [], self._remaining("sending a command"))
            if not ready:
                raise Trouble("timed out sending a command to Chromium")
            try:
                written = os.write(self.to_browser, data)
            except BrokenPipeError:
                raise self._gone("sending a command") from None
            data = data[written:]

    def _gone(self, doing):
        """The error for a browser that closed its end of the pipe."""
        self._kill_group()  # before reaping it, while its id is still its group's
        try:
            status = f"exit status {self.proc.wait(timeout=2)}"
        except subprocess.TimeoutExpired:
            status = "still running"
        tail = self.stderr_tail()
        return Trouble(f"Chromium closed the DevTools pipe while {doing} ({status})"
                       + (f"; its last output:\n{tail}" if tail else ", without any output"))

    def _remaining(self, doing):
        left = self.deadline - time.monotonic()
        if left <= 0:
            raise Trouble(f"timed out {doing} (raise --timeout?)")
        return left

    def _read_message(self, doing, until=None):
        """The next message, or None when `until` (a monotonic time) passes first."""
        while b"\0" not in self.buffer:
            wait = self._remaining(doing)
            if until is not None:
                wait = min(wait, until - time.monotonic())
                if wait <= 0:
                    return None
            ready, _, _ = select.select([self.from_browser], [], [], wait)
            if not ready:
                continue
            chunk = os.read(self.from_browser, 1 << 16)
            if not chunk:
                raise self._gone(doing)
            self.buffer += chunk
        raw, _, self.buffer = self.buffer.partition(b"\0")
        return json.loads(raw)

    def call(self, method, params=None, session=None):
        """Sends a command and returns its result; events that arrive
        meanwhile are queued in self.events."""
        message = {"id": self._new_id(), "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        self._write(message)
        while True:
            reply = self._read_message(f"waiting for {method}")
            if "id" not in reply:
                self.events.append((reply.get("sessionId"), reply["method"], reply.get("params", {})))
                continue
            if reply["id"] != message["id"]:
                continue
            if "error" in reply:
                raise Trouble(f"{method} failed: {reply['error'].get('message', reply['error'])}")
            return reply.get("result", {})

    def wait_event(self, method, session, doing, seen=0):
        """Returns the first event `method` of `session` queued at index
        `seen` or later, or arriving; and the index after it."""
        while True:
            for index in range(seen, len(self.events)):
                sid, name, params = self.events[index]
                if sid == session and name == method:
                    return params, index + 1
            seen = len(self.events)
            reply = self._read_message(doing)
            if "id" not in reply:
                self.events.append((reply.get("sessionId"), reply["method"], reply.get("params", {})))

    def drain(self, seconds):
        """Collects the events that arrive within `seconds`."""
        until = time.monotonic() + seconds
        while True:
            reply = self._read_message("collecting messages", until=until)
            if reply is None:
                return
            if "id" not in reply:
                self.events.append((reply.get("sessionId"), reply["method"], reply.get("params", {})))


# Runs in the page. Pictures are the outermost <svg> elements (an <svg> inside
# another is part of that picture) and every <img>. Returns plain JSON.
PAGE_CHECKS = r"""
(selectors) => {
  const box = (el) => { const r = el.getBoundingClientRect(); return [r.width, r.height]; };
  const name = (el, index, kind) => {
    let s = el.id ? `${kind}#${el.id}` : `${kind}[${index}]`;
    const label = el.getAttribute('aria-label') || (el.querySelector && el.querySelector(':scope > title')?.textContent);
    if (label) s += ` "${label.trim().slice(0, 60)}"`;
    return s;
  };
  const out = { selectors: [], svgs: [], imgs: [] };
  for (const css of selectors) {
    try { out.selectors.push({ css, count: document.querySelectorAll(css).length }); }
    catch (e) { out.selectors.push({ css, error: String(e.message || e) }); }
  }
  document.querySelectorAll('svg:not(svg svg)').forEach((el, i) => {
    const [w, h] = box(el);
    let cw = 0, ch = 0;
    try { const b = el.getBBox(); cw = b.width; ch = b.height; } catch (e) {}
    out.svgs.push({ name: name(el, i, 'svg'), width: w, height: h, contentWidth: cw, contentHeight: ch });
  });
  document.querySelectorAll('img').forEach((el, i) => {
    const [w, h] = box(el);
    const src = el.getAttribute('src');
    out.imgs.push({ name: name(el, i, 'img'), width: w, height: h, complete: el.complete,
                    naturalWidth: el.naturalWidth, src: src === null ? null : src.slice(0, 80) });
  });
  return out;
}
"""


def describe_console(params):
    parts = []
    for arg in params.get("args", []):
        if "value" in arg:
            parts.append(str(arg["value"]))
        else:
            parts.append(arg.get("description", arg.get("type", "?")))
    where = ""
    frames = params.get("stackTrace", {}).get("callFrames", [])
    if frames:
        where = f" (line {frames[0].get('lineNumber', 0) + 1})"
    return " ".join(parts) + where


def describe_exception(params):
    details = params.get("exceptionDetails", {})
    text = details.get("exception", {}).get("description") or details.get("text", "exception")
    return f"{text.splitlines()[0]} (line {details.get('lineNumber', 0) + 1})"


def same_document(url, page_url):
    return url.split("#", 1)[0] == page_url.split("#", 1)[0]


def collect_failures(events, session, page_url):
    """Failures reported by the browser while the page loaded."""
    failures = []
    console_errors = 0
    for sid, method, params in events:
        if sid != session:
            continue
        if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "warning", "assert"):
            console_errors += 1
            failures.append(f"console.{params['type']}: {describe_console(params)}")
        elif method == "Runtime.exceptionThrown":
            console_errors += 1
            failures.append(f"uncaught exception: {describe_exception(params)}")
        elif method == "Log.entryAdded":
            entry = params.get("entry", {})
            if entry.get("level") in ("error", "warning"):
                console_errors += 1
                url = f" [{entry['url']}]" if entry.get("url") else ""
                failures.append(f"browser log {entry['level']} ({entry.get('source', '?')}): {entry.get('text', '')}{url}")
        elif method == "Network.requestWillBeSent":
            url = params.get("request", {}).get("url", "")
            if not same_document(url, page_url) and not url.startswith(("data:", "about:")):
                failures.append(f"network request to {url} (a self-contained page loads nothing else)")
    return failures, console_errors


def check_page(result, expectations, expect_svgs):
    """Failures of the in-page checks, the selector counts for the summary,
    and how many svg and img pictures rendered."""
    failures = []
    found = []
    for (css, minimum), got in zip(expectations, result["selectors"]):
        if "error" in got:
            raise Trouble(f"invalid selector '{css}': {got['error']}")
        found.append(f"'{css}' {got['count']} found")
        if got["count"] < minimum:
            failures.append(f"selector '{css}' matched {got['count']} element(s), expected at least {minimum}")
    before = len(failures)
    for svg in result["svgs"]:
        if svg["width"] <= 0 or svg["height"] <= 0:
            failures.append(f"picture {svg['name']} not rendered: box {svg['width']:g}x{svg['height']:g}")
        elif svg["contentWidth"] <= 0 and svg["contentHeight"] <= 0:
            failures.append(f"picture {svg['name']} draws nothing (empty content box)")
    svgs_rendered = len(result["svgs"]) - (len(failures) - before)
    before = len(failures)
    for img in result["imgs"]:
        src = "no src" if img["src"] is None else f"src {img['src']!r}"
        if not img["complete"] or img["naturalWidth"] <= 0:
            failures.append(f"picture {img['name']} ({src}) not rendered: naturalWidth {img['naturalWidth']}")
        elif img["width"] <= 0 or img["height"] <= 0:
            failures.append(f"picture {img['name']} ({src}) not rendered: box {img['width']:g}x{img['height']:g}")
    imgs_rendered = len(result["imgs"]) - (len(failures) - before)
    if expect_svgs is not None and len(result["svgs"]) < expect_svgs:
        failures.append(f"{len(result['svgs'])} inline svg picture(s), expected at least {expect_svgs}")
    return failures, found, (svgs_rendered, imgs_rendered)


def screenshot(tools, session, path):
    metrics = tools.call("Page.getLayoutMetrics", session=session)
    size = metrics.get("cssContentSize") or metrics["contentSize"]
    width = max(1, int(size["width"] + 0.999))
    height = max(1, int(size["height"] + 0.999))
    note = ""
    if height > MAX_SCREENSHOT_HEIGHT:
        note = f" (cut at {MAX_SCREENSHOT_HEIGHT} of {height} px)"
        height = MAX_SCREENSHOT_HEIGHT
    shot = tools.call("Page.captureScreenshot", {
        "format": "png", "captureBeyondViewport": True, "fromSurface": True,
        "clip": {"x": 0, "y": 0, "width": width, "height": height, "scale": 1}}, session=session)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(base64.b64decode(shot["data"]))
    return f"{width}x{height}{note}"


def find_chromium(given):
    if given:
        if os.path.isfile(given) and os.access(given, os.X_OK):
            return given
        raise Trouble(f"--chromium {given}: not an executable file")
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found
    raise Trouble("chromium not found on PATH: install the Debian package `chromium` "
                  "(scripts/debian-packages.txt) or pass --chromium PATH")


def run(args):
    html = pathlib.Path(args.html)
    if not html.is_file():
        raise Trouble(f"{html}: no such file")
    page_url = html.resolve().as_uri()
    expectations = [parse_expectation(e) for e in args.expect_selector]
    chromium = find_chromium(args.chromium)
    deadline = time.monotonic() + args.timeout

    tools = DevTools(chromium, deadline, args.width, args.height)
    try:
        target = tools.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = tools.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Runtime", "Log", "Page", "Network"):
            tools.call(f"{domain}.enable", session=session)
        seen = len(tools.events)
        navigation = tools.call("Page.navigate", {"url": page_url}, session=session)
        if navigation.get("errorText"):
            raise Trouble(f"{page_url}: {navigation['errorText']}")
        # A load event may still be the blank page's: wait until the document
        # is the file, completely loaded.
        while True:
            _, seen = tools.wait_event("Page.loadEventFired", session, "waiting for the page to load", seen)
            state = tools.call("Runtime.evaluate", {
                "expression": "[location.href, document.readyState]", "returnByValue": True},
                session=session)["result"]["value"]
            if same_document(state[0], page_url) and state[1] == "complete":
                break
        # messages that trail the load event (late resource errors, timers of a few ms)
        tools.drain(args.settle)
        result = tools.call("Runtime.evaluate", {
            "expression": f"({PAGE_CHECKS})({json.dumps([css for css, _ in expectations])})",
            "returnByValue": True, "awaitPromise": False}, session=session)
        if "exceptionDetails" in result:
            raise Trouble(f"the page checks could not run: {describe_exception(result)}")
        shot = screenshot(tools, session, pathlib.Path(args.screenshot)) if args.screenshot else None
        # events that came while the checks ran count too
        tools.drain(0.05)
        failures, console_errors = collect_failures(tools.events, session, page_url)
        page_failures, found, rendered = check_page(result["result"]["value"], expectations, args.expect_svgs)
        failures += page_failures
    finally:
        tools.close()

    value = result["result"]["value"]
    for failure in failures:
        print(f"check_html: FAIL {failure}")
    summary = [f"{console_errors} console errors",
               f"{rendered[0]} of {len(value['svgs'])} svgs rendered",
               f"{rendered[1]} of {len(value['imgs'])} imgs rendered"] + found
    if shot:
        summary.append(f"screenshot {args.screenshot} {shot}")
    print(f"check_html: {', '.join(summary)}")
    print(f"check_html: {'FAILED, ' + str(len(failures)) + ' problem(s)' if failures else 'passed'}: {html}")
    return EXIT_FAIL if failures else EXIT_PASS


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Load an HTML file in headless Chromium and check it renders without errors.")
    parser.add_argument("html", help="the HTML file to load (as a file:// URL)")
    parser.add_argument("--expect-selector", action="append", default=[], metavar="CSS[:MIN]",
                        help="at least MIN (default 1) elements match CSS; repeatable, "
                             "e.g. 'table#properties tr:10'")
    parser.add_argument("--expect-svgs", type=int, metavar="N",
                        help="at least N inline svg pictures (outermost <svg> elements)")
    parser.add_argument("--screenshot", metavar="FILE.png", help="write a full-page PNG screenshot here")
    parser.add_argument("--chromium", metavar="PATH", help="the browser (default: chromium on PATH)")
    parser.add_argument("--timeout", type=float, default=60.0, metavar="SECONDS",
                        help="give up (exit 2) after this long overall (default 60)")
    parser.add_argument("--settle", type=float, default=0.2, metavar="SECONDS",
                        help="after the load event, wait this long for trailing messages (default 0.2)")
    parser.add_argument("--width", type=int, default=1280, help="viewport width in px (default 1280)")
    parser.add_argument("--height", type=int, default=900, help="viewport height in px (default 900)")
    args = parser.parse_args(argv)  # exits 2 on a usage error
    if args.timeout <= 0 or args.settle < 0 or args.width <= 0 or args.height <= 0:
        parser.error("--timeout, --width and --height must be positive, --settle not negative")
    def terminated(signum, _frame):
        # ctest's timeout or an interrupted run: unwinding closes Chromium
        raise Trouble(f"stopped by signal {signal.Signals(signum).name}")

    signal.signal(signal.SIGTERM, terminated)
    try:
        return run(args)
    except Trouble as e:
        print(f"check_html: error: {e}", file=sys.stderr)
        return EXIT_TROUBLE


if __name__ == "__main__":
    sys.exit(main())
