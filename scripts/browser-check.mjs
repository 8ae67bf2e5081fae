// Opens the built app (dist/ served on 127.0.0.1) in headless Chromium, takes screenshots and
// measures start-up and obstacle-drag timings from the app's own console lines (LP_*): the
// drag's updates apart by the grid they mapped (4,096 latents for the coarse 64 × 64 grid,
// 16,384 for the full 128 × 128 one), and the time from the drag's end to the full map shown.
//
//   python3 -m http.server 8099 --bind 127.0.0.1 --directory dist &
//   NODE_PATH=~/.cache/latentplan-tools/node/node_modules node scripts/browser-check.mjs \
//       http://127.0.0.1:8099/ out/
//
// Needs npm's playwright-core and a Chromium (CHROMIUM, default /usr/bin/chromium).
import { mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { launch, layout as layoutOf, lpLine, stats, wsToScreen } from "./browser-lib.mjs";

const url = process.argv[2] ?? "http://127.0.0.1:8099/";
const out = process.argv[3] ?? "out";
mkdirSync(out, { recursive: true });

const browser = await launch();

const report = {};

/** Opens `url` at a viewport size; collects LP_ console lines as `{ t, text, tag, body }`. */
async function open(name, width, height, { hash = "", scheme = "dark", query = "" } = {}) {
  const context = await browser.newContext({ viewport: { width, height }, colorScheme: scheme });
  const page = await context.newPage();
  const lines = [];
  const errors = [];
  page.on("console", (m) => {
    const t = m.text();
    const l = lpLine(t);
    if (l) lines.push({ t: Date.now(), text: t, ...l });
    if (m.type() === "error") errors.push(t);
  });
  page.on("pageerror", (e) => errors.push(String(e)));
  const t0 = Date.now();
  await page.goto(url + query + hash, { waitUntil: "load" });
  await page.waitForFunction(() => !document.getElementById("loading_text"), null, { timeout: 60_000 })
    .catch(() => errors.push("loading text never removed"));
  await waitFor(lines, "LP_READY", 60_000);
  await page.waitForTimeout(300);
  await page.screenshot({ path: join(out, `${name}.png`) });
  return { page, context, lines, errors, loadMs: Date.now() - t0 };
}

/** Whether a line tagged `tag` came (from the `from`-th line on) within `ms`. */
async function waitFor(lines, tag, ms, from = 0) {
  const end = Date.now() + ms;
  while (Date.now() < end) {
    if (lines.slice(from).some((l) => l.tag === tag)) return true;
    await new Promise((r) => setTimeout(r, 50));
  }
  return false;
}

const layout = (lines) => layoutOf(lines.map((l) => l.text));

// 1. Wide, dark: start-up figures and an obstacle drag.
{
  const { page, context, lines, errors, loadMs } = await open("wide-dark", 1440, 860);
  const first = lines.find((l) => l.tag === "LP_FIRST_FRAME");
  const ready = lines.find((l) => l.tag === "LP_READY");
  report.startup = {
    loadMs,
    firstFrameAtMs: first ? first.body.at : null,
    firstFrameMs: first ? first.body.frame : null,
    readyAtMs: ready ? ready.body.at : null,
    // The landing scene's exact chart (built off the UI thread where a worker runs) and the
    // app's own frame times while it was built.
    chart: lines.find((l) => l.tag === "LP_CHART")?.body ?? null,
    chartFrames: lines.find((l) => l.tag === "LP_CHART_FRAMES")?.body ?? null,
    worker: lines.find((l) => l.tag === "LP_WORKER")?.body ?? null,
  };
  const lay = layout(lines);
  report.layout = lay;
  if (lay) {
    // Drag the default circle (centre 1.5, 0.2) down and back, one step per frame.
    const [x0, y0] = wsToScreen(lay.workspace, 1.5, 0.2);
    const before = lines.length;
    const frameWall = [];
    await page.mouse.move(x0, y0);
    await page.mouse.down();
    for (let i = 1; i <= 60; i++) {
      const dy = Math.sin((i / 60) * Math.PI * 2) * 120;
      const t = Date.now();
      await page.mouse.move(x0 - i * 0.5, y0 + dy);
      await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
      frameWall.push(Date.now() - t);
    }
    await page.screenshot({ path: join(out, "during-drag.png") });
    await page.mouse.up();
    // The drag's summary comes once the full map of its last scene is shown.
    const ended = await waitFor(lines, "LP_DRAG", 10_000, before);
    await page.waitForTimeout(500);
    const timing = lines
      .slice(before)
      .filter((l) => l.tag === "LP_TIMING" && l.body.dragging === true)
      .map((l) => l.body);
    const figures = (ts) => ({
      updates: ts.length,
      pipelineMs: stats(ts.map((b) => b.mask_update)),
      frameMs: stats(ts.map((b) => b.frame)),
      cspaceMs: stats(ts.map((b) => b.cspace)),
      conditionMs: stats(ts.map((b) => b.condition)),
      piecesMs: stats(ts.map((b) => b.pieces)),
      inferenceMs: stats(ts.map((b) => b.inference)),
      nodesMs: stats(ts.map((b) => b.nodes)),
      planMs: stats(ts.map((b) => b.plan)),
    });
    const summary = ended ? lines.slice(before).find((l) => l.tag === "LP_DRAG").body : null;
    report.drag = {
      // Every update, then apart by the grid it mapped: the coarse grid goes first where the
      // full one would not fit the frame budget.
      all: figures(timing),
      coarse: figures(timing.filter((b) => b.latents === 64 * 64)),
      full: figures(timing.filter((b) => b.latents === 128 * 128)),
      latentsMapped: timing.reduce((n, b) => {
        n[b.latents] = (n[b.latents] ?? 0) + 1;
        return n;
      }, {}),
      // From the start of the frame that saw the mouse let go to the end of the frame that
      // shows the full 128 × 128 map of the last scene (the exact chart's, once built).
      fullShownAfterDragMs: summary ? summary.full_shown_after : null,
      summary,
      // The exact charts shown meanwhile (the default map; built off the UI thread during the
      // drag and once it ends; those of scenes since edited are dropped): part of the wait for
      // the full map.
      charts: lines.slice(before).filter((l) => l.tag === "LP_CHART").map((l) => l.body),
      chartFrames: lines.slice(before).filter((l) => l.tag === "LP_CHART_FRAMES").map((l) => l.body),
      moveToSecondRafMs: stats(frameWall),
      sample: timing.slice(0, 3),
    };
    await page.screenshot({ path: join(out, "after-drag.png") });
    // Hover the joint view's centre: ghost arm in the workspace.
    const j = lay.joint;
    await page.mouse.move((j[0] + j[2]) / 2, (j[1] + j[3]) / 2);
    await page.waitForTimeout(200);
    await page.screenshot({ path: join(out, "hover-joint.png") });
    report.hash = await page.evaluate(() => location.hash);
  }
  report.errorsWide = errors;
  await context.close();
}

// 2. The inference yardstick in wasm (`?bench=ratio`): G's map of the 16,384 planning latents
// against the same shapes' products by the gemm crate, and through burn's graph.
{
  const { context, lines, errors } = await open("ratio", 1280, 800, { query: "?bench=ratio" });
  await waitFor(lines, "LP_RATIO", 120_000);
  // Medians (p10–p90) over rounds: the map against its own products (chunked, heads fused,
  // like with like) and against the whole batch's products (a call a layer, heads apart).
  const l = lines.find((x) => x.tag === "LP_RATIO");
  report.wasmRatio = l ? l.body : null;
  report.errorsRatio = errors;
  await context.close();
}

// 3. Narrow phone, light: the narrow layout.
{
  const { context, errors } = await open("narrow-light", 390, 844, { scheme: "light" });
  report.errorsNarrow = errors;
  await context.close();
}

// 4. A share link loads back; a malformed one shows a message and the default scene.
{
  const hash = report.hash || "#v=1&o=c1.2,1,0.3&s=-40,60&g=50,100&p=straight&c=joint";
  const { page, context, errors } = await open("shared", 1280, 800, { hash });
  report.sharedHashAfterLoad = await page.evaluate(() => location.hash);
  report.sharedRoundTrip = report.sharedHashAfterLoad === hash;
  report.errorsShared = errors;
  await context.close();
}
{
  const { context, lines, errors } = await open("malformed", 1280, 800, { hash: "#v=1&o=cNaN,0,1&zz" });
  report.malformed = { errors, ready: lines.some((l) => l.tag === "LP_READY") };
  await context.close();
}

await browser.close();
writeFileSync(join(out, "report.json"), JSON.stringify(report, null, 2));
console.log(JSON.stringify(report, null, 2));
