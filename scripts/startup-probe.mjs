// The landing page's start-up, step by step, in headless Chromium: loads URL RUNS times (default
// 2) and prints, per load, the resources' fetch times, the page thread's long tasks (start and
// length, ms after navigation), each animation frame's callback (start and length), timeouts
// over 20 ms, and the app's console lines (LP_FIRST_FRAME, LP_WORKER with each step of the
// worker's start, LP_CHART with the chart's own steps, LP_READY, …).
//
//   node scripts/startup-probe.mjs http://127.0.0.1:8099/ 5
//
// Needs what scripts/e2e.sh installs (playwright-core, CHROMIUM); see docs/app.md.
import { launch, lpLine } from "./browser-lib.mjs";
const url = process.argv[2];
const runs = Number(process.argv[3] ?? 2);
const browser = await launch();
for (let run = 0; run < runs; run++) {
  const page = await browser.newPage({ viewport: { width: 1440, height: 860 } });
  await page.addInitScript(() => {
    window.__long = [];
    window.__raf = [];
    const raf = window.requestAnimationFrame.bind(window);
    window.requestAnimationFrame = (cb) => raf((t) => { const a = performance.now(); cb(t); window.__raf.push([Math.round(a), Math.round(performance.now() - a)]); });
    const st = window.setTimeout.bind(window);
    window.__timeouts = [];
    window.setTimeout = (cb, ms, ...rest) => st(() => { const a = performance.now(); if (typeof cb === "function") cb(...rest); const d = performance.now() - a; if (d > 20) window.__timeouts.push([Math.round(a), Math.round(d), ms]); }, ms);
    new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__long.push([Math.round(e.startTime), Math.round(e.duration)]); }).observe({ type: "longtask", buffered: true });
  });
  const lines = [];
  page.on("console", async (m) => { const t = m.text(); const l = lpLine(t); if (l) lines.push([l.tag, l.body]); });
  await page.goto(url);
  for (let i = 0; i < 100; i++) { if (lines.some((l) => l[0] === "LP_READY")) break; await page.waitForTimeout(100); }
  await page.waitForTimeout(300);
  const perf = await page.evaluate(() => {
    const r = performance.getEntriesByType("resource").map((e) => [e.name.split("/").pop().slice(0, 24), Math.round(e.startTime), Math.round(e.responseEnd)]);
    return { r, long: window.__long, raf: window.__raf.filter((f) => f[0] < 6000), timeouts: window.__timeouts };
  });
  console.log(JSON.stringify(perf));
  for (const [tag, body] of lines) if (tag !== "LP_LAYOUT") console.log(tag, JSON.stringify(body).slice(0, 400));
  console.log("---");
  await page.close();
}
await browser.close();
