// End-to-end test of the built app in headless Chromium (run by scripts/e2e.sh, part of
// ./check.sh). Fails (exit 1) on: no first frame, a console error or page error, a panic, an
// obstacle drawn or a start dragged that does not change the URL fragment, a reload that does
// not restore the scene. Prints time-to-first-frame and the drag's update times.
//
//   node scripts/e2e.mjs http://127.0.0.1:PORT/ OUT_DIR
//
// Needs npm's playwright-core (NODE_PATH) and Chromium (CHROMIUM, default /usr/bin/chromium).
import { mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { field, launch, layout, stats, wsToScreen } from "./browser-lib.mjs";

const url = process.argv[2] ?? "http://127.0.0.1:8099/";
const out = process.argv[3] ?? "out/e2e";
mkdirSync(out, { recursive: true });

const failures = [];
const fail = (what) => {
  failures.push(what);
  console.error(`e2e: FAIL: ${what}`);
};

const browser = await launch();
const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
const page = await context.newPage();
const lines = [];
page.on("console", (m) => {
  const t = m.text();
  lines.push(t);
  if (m.type() === "error" || /panicked/.test(t)) fail(`console: ${t}`);
});
page.on("pageerror", (e) => fail(`page error: ${e}`));

const since = (n, tag) => lines.slice(n).filter((t) => t.includes(tag));
async function waitFor(tag, from, ms) {
  const end = Date.now() + ms;
  while (Date.now() < end) {
    if (since(from, tag).length) return true;
    await page.waitForTimeout(50);
  }
  return false;
}
const frames = () => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
const hash = () => page.evaluate(() => location.hash);

// 1. First frame, then the first full pipeline run.
const t0 = Date.now();
await page.goto(url, { waitUntil: "load" });
if (!(await waitFor("LP_FIRST_FRAME", 0, 90_000))) fail("no first frame within 90 s");
if (!(await waitFor("LP_READY", 0, 90_000))) fail("the app never became ready (LP_READY)");
const first = lines.find((t) => t.includes("LP_FIRST_FRAME"));
const figures = { loadToReadyMs: Date.now() - t0, firstFrameAtMs: first ? field(first, "at") : null };
await page.waitForTimeout(300);
await page.screenshot({ path: join(out, "loaded.png") });
const blank = await page.evaluate(() => {
  const c = document.querySelector("canvas");
  return !c || c.width < 100 || c.height < 100;
});
if (blank) fail("no app canvas on the page");

const views = layout(lines);
if (!views) fail("the app printed no layout (LP_LAYOUT)");
const ws = views ? views.workspace : [0, 0, 1, 1];
const px = (x, y) => wsToScreen(ws, x, y);

async function drag(from, to, steps, onStep) {
  await page.mouse.move(...from);
  await page.mouse.down();
  for (let i = 1; i <= steps; i++) {
    const f = i / steps;
    await page.mouse.move(from[0] + (to[0] - from[0]) * f, from[1] + (to[1] - from[1]) * f);
    await frames();
    if (onStep) await onStep(i);
  }
  await page.mouse.up();
  await frames();
}

// 2. Draw a circle (key C selects the tool) in free space away from both arms.
const h0 = await hash();
const nEdit = lines.length;
const obstacles = (h) => ((h.match(/[#&]o=([^&]*)/) ?? [])[1] ?? "").split(";").filter(Boolean).length;
await page.mouse.click(...px(-0.85, 1.85)); // focus the canvas (an empty corner)
await page.keyboard.press("c");
await drag(px(-0.6, -1.4), px(-0.35, -1.4), 8);
await page.waitForTimeout(500);
const h1 = await hash();
if (obstacles(h1) !== obstacles(h0) + 1) fail(`drawing a circle: fragment ${h0} → ${h1}`);

// 3. Back to select (key V), drag the start arm's tip: θ = (-60°, 60°) puts it at (1.5, -0.866).
await page.keyboard.press("v");
const n0 = lines.length;
await drag(px(1.5, -0.866), px(1.2, -1.2), 30);
await page.waitForTimeout(800);
const h2 = await hash();
const start = (h) => (h.match(/[#&]s=([^&]*)/) ?? [])[1];
if (start(h2) === start(h1)) fail(`dragging the start left s= unchanged (${h2})`);
const edits = since(nEdit, "LP_TIMING");
const timing = edits.map((t) => field(t, "mask_update")).filter(Number.isFinite);
const frameMs = edits.map((t) => field(t, "frame")).filter(Number.isFinite);
await page.screenshot({ path: join(out, "edited.png") });

// 4. Reload: the fragment, and so the scene, start and planner, must come back as they were.
const n1 = lines.length;
await page.reload({ waitUntil: "load" });
if (!(await waitFor("LP_READY", n1, 90_000))) fail("not ready after a reload");
await page.waitForTimeout(300);
const h3 = await hash();
if (h3 !== h2) fail(`reload changed the fragment: ${h2} → ${h3}`);
await page.screenshot({ path: join(out, "reloaded.png") });

// 5. A malformed fragment: a message and the default scene, no error.
await page.goto("about:blank");
const n2 = lines.length;
await page.goto(url + "#v=1&o=cNaN,0,1&zz", { waitUntil: "load" });
if (!(await waitFor("LP_READY", n2, 90_000))) fail("not ready on a malformed fragment");

await browser.close();
figures.edit = { maskUpdateMs: stats(timing), frameMs: stats(frameMs) };
figures.failures = failures;
writeFileSync(join(out, "e2e.json"), JSON.stringify(figures, null, 2));
console.log(`e2e: first frame at ${figures.firstFrameAtMs} ms, ready after ${figures.loadToReadyMs} ms (load to LP_READY)`);
console.log(`e2e: drawing a circle, app update per mask change: ${JSON.stringify(figures.edit)}`);
if (failures.length) {
  console.error(`e2e: ${failures.length} failure(s)`);
  process.exit(1);
}
console.log("e2e: ok");
