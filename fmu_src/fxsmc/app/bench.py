"""`python -m fxsmc.app.bench`: how long the page takes, in the browser, from a slider's move
to the redrawn plots, over N moves (median and p95). A measurement, not a test: it needs
the 'app' and 'test' extras and a chromium (fxsmc.app.browser).

Each move is one arrow key on the λ1 slider (one step of its log scale), alternately up and
down; the time runs from the key's arrival in the page (its keydown event) to plotly's
`plotly_afterplot` of the redraw that follows, on the page's own clock (performance.now()),
with the metrics updated. Playwright's few milliseconds of sending the key are not the
page's and are left out."""
import argparse
import json
import statistics
import sys

from fxsmc.app import browser


def measure(page, name="lambda1", changes=50):
    """Milliseconds from each of `changes` slider moves to its redrawn plot."""
    handle = browser.slider(page, name)
    handle.focus()
    page.evaluate("document.addEventListener('keydown', "
                  "() => { window.fxsmcKey = performance.now(); }, true)")
    times = []
    for i in range(changes):
        before = browser.plots_drawn(page)
        iae = page.inner_text("#metric-IAE")
        handle.press("ArrowRight" if i % 2 == 0 else "ArrowLeft")
        drawn = browser.wait_redrawn(page, before)
        page.wait_for_function(
            f"document.querySelector('#metric-IAE').innerText != '{iae}'")
        times.append(drawn - page.evaluate("window.fxsmcKey"))
    return times


def percentile(xs, q):
    """The q-quantile of xs by linear interpolation (numpy's default)."""
    s = sorted(xs)
    k = (len(s) - 1) * q
    lo = int(k)
    return s[lo] + (s[min(lo + 1, len(s) - 1)] - s[lo]) * (k - lo)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m fxsmc.app.bench", description=__doc__.split(
        "\n\n")[0])
    p.add_argument("--changes", type=int, default=50, help="slider moves (default 50)")
    p.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    args = p.parse_args(argv)
    if args.changes < 1:
        p.error("--changes must be >= 1")
    if browser.chromium() is None:
        print("fxsmc: no chromium found (apt-get install chromium, or set FXSMC_CHROMIUM)",
              file=sys.stderr)
        return 1
    with browser.Server() as server, browser.playwright() as pw:
        chrome = browser.launch(pw)
        page = chrome.new_page(viewport={"width": 1500, "height": 1000})
        browser.open_page(page, server.url)
        page.wait_for_timeout(1000)                       # the page's first draws settle
        times = measure(page, changes=args.changes)
        chrome.close()
    result = {"changes": len(times), "median_ms": statistics.median(times),
              "p95_ms": percentile(times, 0.95), "max_ms": max(times),
              "target_p95_ms": 150.0}
    print(f"slider move -> redrawn plots, {len(times)} moves: median "
          f"{result['median_ms']:.0f} ms, p95 {result['p95_ms']:.0f} ms, max "
          f"{result['max_ms']:.0f} ms (target p95 <= 150 ms)")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(dict(result, times_ms=times), fh, indent=2)
            fh.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
