"""Load client for the dashboard server (issue 16): N concurrent sessions over the websocket.

    python tests/app/load_client.py --url http://127.0.0.1:PORT/ --sessions 20 \\
        --duration 180 --period 6 --out result.json

Each session is a page of its own (a browser context) in one headless Debian
chromium driven by Playwright's asyncio API in this process (outside any pytest
event loop): it opens the dashboard (the server builds the page and draws the first
view), then every ``--period`` seconds types its own pad stiffness into the typed
setting box (``pad.ky=...``, a value no other session uses) and waits for the cut-on
markers drawn in its own page to be the cut-ons of its own value (computed here
with the same code): the time is the step latency; markers of another value, or
none within ``--timeout``, are cross-talk or a stall and are reported. Results as
JSON (``--out``). Run it below the server's priority (the browsers stand for
machines of their own).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

#: drawn cut-on markers equal the computed eigenfrequencies (double precision)
SPAN_RTOL = 1e-9


def expected_spans(value: float) -> list[float]:
    from railmodel.app import compute
    from railmodel.app.state import AppState

    st = AppState()
    st.set_key("pad.ky", value)
    return sorted({float(x) for x in compute.cuton(st.key)["frequency_hz"]
                   if st.fmin <= x <= st.fmax})


def same(drawn: list[float], expected: list[float]) -> bool:
    d = sorted(set(drawn))
    return len(d) == len(expected) and all(abs(a - b) <= SPAN_RTOL * abs(b)
                                           for a, b in zip(d, expected))


def value_for(i: int, k: int) -> float:
    """Session ``i``'s pad stiffness at step ``k`` (N/m): distinct between sessions."""
    return 100e6 + 1e6 * (i + 20 * (k % 5))


SPANS_JS = """() => { const out = [];
  for (const d of (window.Bokeh ? Bokeh.documents : [])) for (const m of d.all_models)
    if (m.type === "Span") out.push(m.location);
  return out; }"""
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


async def session(browser, i: int, url: str, t_end: float, period: float, timeout: float,
                  table: dict, out: dict) -> None:
    import asyncio

    rec = out[i] = {"steps": [], "errors": [], "open_s": None, "first_view_s": None,
                    "values_set": 0}
    ctx = await browser.new_context(viewport={"width": 1400, "height": 1000})
    page = await ctx.new_page()
    t0 = time.perf_counter()

    async def wait_spans(expected, what: str) -> float | None:
        t = time.perf_counter()
        while time.perf_counter() - t < timeout:
            try:
                drawn = await page.evaluate(SPANS_JS)
            except Exception:  # noqa: BLE001 - the page is still loading
                drawn = []
            if (expected is None and drawn) or (expected is not None and same(drawn,
                                                                             expected)):
                return time.perf_counter() - t
            await asyncio.sleep(0.1)
        rec["errors"].append(f"{what}: not drawn in {timeout:g} s; markers "
                             f"{sorted(set(drawn))[:6]}")
        return None

    try:
        await page.goto(url, timeout=timeout * 1000)
        rec["open_s"] = time.perf_counter() - t0
        if await wait_spans(None, "first view") is None:
            return
        rec["first_view_s"] = time.perf_counter() - t0
        await asyncio.sleep((i % 10) * period / 10)  # the sessions' steps spread out
        typed = page.locator(".rm-typed input").first
        # the first view can reach the page with its document, before the browser has
        # laid out the sidebar: the user types once the field is there
        await typed.wait_for(state="visible", timeout=timeout * 1000)
        k = 0
        while k == 0 or time.time() < t_end:  # at least one step each
            t_next = time.time() + period
            v = value_for(i, k)
            await typed.fill(f"pad.ky={v!r}")
            await typed.press("Enter")
            dt = await wait_spans(table[v], f"step {k} (pad.ky={v:.6g} N/m)")
            rec["values_set"] = k + 1
            if dt is not None:
                rec["steps"].append(dt)
            k += 1
            await asyncio.sleep(max(0.0, t_next - time.time()))
    except Exception as exc:  # noqa: BLE001 - reported
        rec["errors"].append(f"{type(exc).__name__}: {exc}"[:300])
    finally:
        await ctx.close()


async def run(a, table: dict) -> dict:
    import asyncio
    import shutil

    from playwright.async_api import async_playwright

    out: dict = {}
    async with async_playwright() as p:
        exe = os.environ.get("RAILMODEL_CHROMIUM") or shutil.which("chromium") or \
            shutil.which("chromium-browser")
        browser = await p.chromium.launch(executable_path=exe, args=FLAGS)
        t_end = time.time() + a.duration
        await asyncio.gather(*(session(browser, i, a.url, t_end, a.period, a.timeout, table,
                                       out) for i in range(a.sessions)))
        await browser.close()
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", required=True)
    ap.add_argument("--sessions", type=int, default=20)
    ap.add_argument("--duration", type=float, default=180.0)
    ap.add_argument("--period", type=float, default=6.0)
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    import asyncio

    values = sorted({value_for(i, k) for i in range(a.sessions) for k in range(5)})
    table = {v: expected_spans(v) for v in values}
    t_start = time.time()
    out = asyncio.run(run(a, table))
    steps = [x for r in out.values() for x in r["steps"]]
    summary = {"sessions": a.sessions, "duration_s": time.time() - t_start,
               "steps": len(steps), "errors": [e for r in out.values() for e in r["errors"]],
               "sessions_drawn": sum(1 for r in out.values() if r["first_view_s"] is not None),
               "step_p50_s": statistics.median(steps) if steps else None,
               "step_max_s": max(steps) if steps else None,
               "open_max_s": max((r["open_s"] or 0) for r in out.values()) if out else None,
               "first_view_max_s": max((r["first_view_s"] or 0) for r in out.values())
               if out else None,
               "per_session": {str(k): {kk: vv for kk, vv in v.items() if kk != "steps"}
                               for k, v in out.items()}}
    with open(a.out, "w") as fh:
        json.dump(summary, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
