// End-to-end test of the built app in headless Chromium (run by scripts/e2e.sh, part of
// ./check.sh). Fails (exit 1) on: no first frame, a console error or page error, a panic, a
// web manifest or manifest icon that does not resolve, an
// obstacle drawn or a start dragged that does not change the URL fragment, a reload that does
// not restore the scene, a malformed link or dropped file without its message (or that loses
// the link, or changes the scene), a valid dropped file that is not imported. Prints
// time-to-first-frame and the drag's update times.
//
//   node scripts/e2e.mjs http://127.0.0.1:PORT/ OUT_DIR
//
// Needs npm's playwright-core (NODE_PATH) and Chromium (CHROMIUM, default /usr/bin/chromium).
import { mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { launch, layout, lpBodies, lpLine, stats, wsToScreen, PHONE } from "./browser-lib.mjs";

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

/**
 * The console lines of `p` (an error or a panic fails the test); `since(n, what)`: the lines
 * from the n-th on that are tagged `what` (an LP_ tag, exactly) or contain it (other text);
 * `bodies(n, tag)`: those LP_ lines' JSON bodies; `waitFor(what, n, ms)`: whether one came.
 */
function watch(p, name) {
  const lines = [];
  p.on("console", (m) => {
    const t = m.text();
    try {
      lpLine(t);
      lines.push(t);
    } catch (e) {
      fail(`${name}console: ${e.message}`); // an LP_ line out of format
      lines.push("");
    }
    if (m.type() === "error" || /panicked/.test(t)) fail(`${name}console: ${t}`);
  });
  p.on("pageerror", (e) => fail(`${name}page error: ${e}`));
  const since = (n, what) =>
    what.startsWith("LP_")
      ? lines.slice(n).filter((t) => lpBodies([t], what).length)
      : lines.slice(n).filter((t) => t.includes(what));
  const bodies = (n, tag) => lpBodies(lines.slice(n), tag);
  async function waitFor(tag, from, ms) {
    const end = Date.now() + ms;
    while (Date.now() < end) {
      if (since(from, tag).length) return true;
      await p.waitForTimeout(50);
    }
    return false;
  }
  return { lines, since, bodies, waitFor };
}
const { lines, since, bodies, waitFor } = watch(page, "");
const frames = () => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
const hash = () => page.evaluate(() => location.hash);

// 1. First frame, then the first full pipeline run.
const t0 = Date.now();
await page.goto(url, { waitUntil: "load" });
if (!(await waitFor("LP_FIRST_FRAME", 0, 90_000))) fail("no first frame within 90 s");
if (!(await waitFor("LP_READY", 0, 90_000))) fail("the app never became ready (LP_READY)");
const first = bodies(0, "LP_FIRST_FRAME")[0];
const figures = { loadToReadyMs: Date.now() - t0, firstFrameAtMs: first ? first.at : null };
// The landing page is ready once its exact chart is shown, built off the UI thread by the
// background worker (a second instance of the page's wasm in a module Web Worker).
const landingChart = bodies(0, "LP_CHART")[0];
if (!landingChart) fail("the landing page became ready without its exact chart (LP_CHART)");
else if (landingChart.off_thread !== true)
  fail(`the landing chart was built on the UI thread, not by the worker: ${JSON.stringify(landingChart)} ${JSON.stringify(bodies(0, "LP_WORKER"))}`);
figures.landingChart = landingChart;
await page.waitForTimeout(300);
await page.screenshot({ path: join(out, "loaded.png") });
const blank = await page.evaluate(() => {
  const c = document.querySelector("canvas");
  return !c || c.width < 100 || c.height < 100;
});
if (blank) fail("no app canvas on the page");

// The web manifest and every icon it names resolve on the served dist/ (Trunk renames the files
// it hashes, so the manifest's icon is copied under its own name by index.html).
const manifestMisses = await page.evaluate(async () => {
  const link = document.querySelector('link[rel="manifest"]');
  if (!link) return ["the page links no manifest"];
  const r = await fetch(link.href);
  if (!r.ok) return [`${link.href}: HTTP ${r.status}`];
  const icons = (await r.json()).icons ?? [];
  const misses = icons.length ? [] : ["the manifest names no icon"];
  for (const icon of icons) {
    const u = new URL(icon.src, link.href);
    const ir = await fetch(u);
    if (!ir.ok) misses.push(`icon ${u}: HTTP ${ir.status}`);
  }
  return misses;
});
for (const m of manifestMisses) fail(`web manifest: ${m}`);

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
const edits = bodies(nEdit, "LP_TIMING");
const timing = edits.map((b) => b.mask_update).filter(Number.isFinite);
const frameMs = edits.map((b) => b.frame).filter(Number.isFinite);
if (!edits.length || timing.length !== edits.length || frameMs.length !== edits.length)
  fail(`the edits' LP_TIMING lines lack mask_update or frame: ${JSON.stringify(edits.slice(0, 2))}`);
await page.screenshot({ path: join(out, "edited.png") });

// 4. Reload: the fragment, and so the scene, start and planner, must come back as they were.
const n1 = lines.length;
await page.reload({ waitUntil: "load" });
if (!(await waitFor("LP_READY", n1, 90_000))) fail("not ready after a reload");
await page.waitForTimeout(300);
const h3 = await hash();
if (h3 !== h2) fail(`reload changed the fragment: ${h2} → ${h3}`);
await page.screenshot({ path: join(out, "reloaded.png") });

// 5. A malformed fragment: the message, the default scene (as the first load showed it), and
// the link left in the address bar so that the visitor keeps what they were sent.
const readyAt = (from) => bodies(from, "LP_READY")[0] ?? {};
const defaults = { obstacles: readyAt(0).obstacles, cells: readyAt(0).cells };
if (!Number.isFinite(defaults.obstacles) || !Number.isFinite(defaults.cells))
  fail(`LP_READY gave no scene size: ${JSON.stringify(readyAt(0))}`);
await page.goto("about:blank");
const n2 = lines.length;
const bad = "#v=1&o=cNaN,0,1&zz";
await page.goto(url + bad, { waitUntil: "load" });
if (!(await waitFor("LP_READY", n2, 90_000))) fail("not ready on a malformed fragment");
const r2 = readyAt(n2);
if (r2.obstacles !== defaults.obstacles || r2.cells !== defaults.cells)
  fail(`a malformed link did not give the default scene: ${JSON.stringify(r2)} (default ${JSON.stringify(defaults)})`);
const said = since(n2, "share link:");
if (!said.some((t) => t.includes("not a finite number") && t.includes("showing the default scene")))
  fail(`no message for the malformed link (got ${JSON.stringify(said)})`);
await page.waitForTimeout(500);
if ((await hash()) !== bad) fail(`the malformed link was overwritten: ${await hash()}`);
await page.screenshot({ path: join(out, "malformed-link.png") });

// 6. Files dropped on the page: a malformed one is refused with a message and changes nothing;
// a valid one replaces the scene.
async function dropFile(name, text) {
  await page.evaluate(([name, text]) => {
    const dt = new DataTransfer();
    dt.items.add(new File([text], name, { type: "application/json" }));
    const canvas = document.querySelector("canvas");
    for (const type of ["dragenter", "dragover", "drop"])
      canvas.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, [name, text]);
}
const n3 = lines.length;
await dropFile("broken.scene.json", '{"version": 1, "obstacles": [{"circle": {"radius": 0.2}}]}');
if (!(await waitFor("could not import broken.scene.json", n3, 10_000)))
  fail("dropping a malformed scene file gave no message");
else if (!since(n3, "could not import").some((t) => t.includes("obstacles[0]") && t.includes("unchanged")))
  fail(`the message for a malformed file does not say what is wrong: ${since(n3, "could not import")}`);
await page.waitForTimeout(300);
if ((await hash()) !== bad) fail(`a refused file changed the scene: ${await hash()}`);
const n4 = lines.length;
await dropFile(
  "three.scene.json",
  JSON.stringify({
    version: 1,
    obstacles: [0.9, 1.3, 1.7].map((x) => ({ circle: { center: [x, 1.2], radius: 0.12 } })),
  }),
);
if (!(await waitFor("imported three.scene.json", n4, 10_000))) fail("dropping a valid scene file did not import it");
await page.waitForTimeout(800);
if (obstacles(await hash()) !== 3) fail(`the dropped scene is not in the link: ${await hash()}`);
await page.screenshot({ path: join(out, "dropped.png") });

// 7. A lesson link: the page says what it understood (LP_LESSON) and keeps the lesson's keys
// in the address bar; a bad one says why in messages and falls back to the defaults (the tour
// from its first step), with the link's scene loaded.
const lesson = "#v=1&o=c1.5,0.2,0.3;r0.5,-1.5,0.9,-1&s=-60,60&g=60,60&p=astar&c=joint";
await page.goto("about:blank");
const n5 = lines.length;
await page.goto(url + lesson + "&hide=tools,metrics&tour=predict&seed=3", { waitUntil: "load" });
if (!(await waitFor("LP_READY", n5, 90_000))) fail("not ready on a lesson link");
const l5 = bodies(n5, "LP_LESSON")[0];
if (!l5 || l5.hide.join(",") !== "tools,metrics" || l5.tour !== "predict" || l5.seed !== 3 || l5.warnings !== 0)
  fail(`the lesson link was not understood: ${l5 ? JSON.stringify(l5) : "no LP_LESSON line"}`);
await page.waitForTimeout(500);
if (!(await hash()).includes("&hide=tools,metrics&tour=predict&seed=3"))
  fail(`the lesson keys left the address bar: ${await hash()}`);
await page.screenshot({ path: join(out, "lesson.png") });
await page.goto("about:blank");
const n6 = lines.length;
await page.goto(url + lesson + "&tour=99&hide=toolbar", { waitUntil: "load" });
if (!(await waitFor("LP_READY", n6, 90_000))) fail("not ready on a bad lesson link");
const l6 = bodies(n6, "LP_LESSON")[0];
if (!l6 || l6.tour !== "workspace" || l6.warnings !== 2)
  fail(`a bad lesson link did not fall back to the tour's start with two warnings: ${JSON.stringify(l6)}`);
if (!since(n6, "lesson link:").some((t) => t.includes("tour step 99 is out of range")))
  fail(`no message for the bad tour step (got ${JSON.stringify(since(n6, "lesson link:"))})`);
if (!since(n6, "lesson link:").some((t) => t.includes('no panel "toolbar"')))
  fail("no message for the panel that does not exist");
if (readyAt(n6).obstacles !== 2) fail(`the bad lesson link lost its scene: ${JSON.stringify(readyAt(n6))}`);
await page.screenshot({ path: join(out, "lesson-bad.png") });

// 8. A phone (390 × 844, touch): all three views lie on the screen (the workspace and the
// latent square side by side over the joint space), a finger's tap with the circle tool (key C)
// adds a circle, and a finger's drag moves the start.
const phone = await browser.newContext(PHONE);
const tpage = await phone.newPage();
const tlog = watch(tpage, "phone ");
await tpage.goto(url, { waitUntil: "load" });
if (!(await tlog.waitFor("LP_READY", 0, 90_000))) fail("the phone page never became ready");
const tviews = layout(tlog.lines);
if (!tviews) fail("the phone page printed no layout");
else {
  for (const name of ["workspace", "joint", "latent"]) {
    const [x0, y0, x1, y1] = tviews[name];
    if (!(x1 > x0 && y1 > y0)) fail(`the phone page does not show the ${name} view: ${tviews[name]}`);
    if (x0 < 0 || x1 > 390 || y0 < 0 || y1 > 844) {
      fail(`the ${name} view is not on the phone's screen (390 × 844): ${tviews[name]}`);
    }
  }
  const th0 = await tpage.evaluate(() => location.hash);
  await tpage.touchscreen.tap(...wsToScreen(tviews.workspace, -0.85, 1.85)); // focus, empty corner
  await tpage.keyboard.press("c");
  await tpage.touchscreen.tap(...wsToScreen(tviews.workspace, -0.5, -1.4));
  await tpage.waitForTimeout(800);
  const th1 = await tpage.evaluate(() => location.hash);
  if (obstacles(th1) !== obstacles(th0) + 1) fail(`a tap with the circle tool: fragment ${th0} → ${th1}`);
  await tpage.screenshot({ path: join(out, "phone-tapped.png") });
  // A finger drags the start arm's tip (select tool, key V), as Chromium's touch input sends
  // it: touchstart, touchmoves a frame apart, touchend.
  await tpage.keyboard.press("v");
  const cdp = await phone.newCDPSession(tpage);
  const finger = async (type, [x, y]) =>
    cdp.send("Input.dispatchTouchEvent", { type, touchPoints: type === "touchEnd" ? [] : [{ x, y, id: 1 }] });
  const [from, to] = [wsToScreen(tviews.workspace, 1.5, -0.866), wsToScreen(tviews.workspace, 1.2, -1.2)];
  await finger("touchStart", from);
  for (let i = 1; i <= 20; i++) {
    const f = i / 20;
    await finger("touchMove", [from[0] + (to[0] - from[0]) * f, from[1] + (to[1] - from[1]) * f]);
    await tpage.waitForTimeout(40);
  }
  await finger("touchEnd", to);
  await tpage.waitForTimeout(800);
  const th2 = await tpage.evaluate(() => location.hash);
  const startOf = (h) => (h.match(/[#&]s=([^&]*)/) ?? [])[1];
  if (startOf(th2) === startOf(th1)) fail(`a finger's drag of the start tip left s= unchanged (${th2})`);
  await tpage.screenshot({ path: join(out, "phone-dragged.png") });
}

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
