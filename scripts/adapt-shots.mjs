// The map adapting live in the browser: opens the built app on a scene (a share link made from
// a scene file with start and goal), screenshots it when the shipped map is shown (LP_READY)
// and when adaptation has finished (LP_ADAPTED), wide and as a phone with touch, and prints
// the app's own adaptation timings (time to adapt, frame times while it runs).
//
//   node scripts/adapt-shots.mjs http://127.0.0.1:PORT/ SCENE.json OUT_DIR
//
// Needs npm's playwright-core (NODE_PATH) and Chromium, like scripts/e2e.mjs.
import { mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { field, launch, PHONE } from "./browser-lib.mjs";

const [url = "http://127.0.0.1:8099/", scenePath = "examples/clutter-wild.scene.json", out = "out/adapt"] =
  process.argv.slice(2);
mkdirSync(out, { recursive: true });

/** The share-link fragment of a scene file (see crates/latentplan-app/src/link/share.rs). */
function fragment(scene) {
  const o = (scene.obstacles ?? []).map((s) =>
    s.circle
      ? `c${s.circle.center[0]},${s.circle.center[1]},${s.circle.radius}`
      : `r${s.rect.min[0]},${s.rect.min[1]},${s.rect.max[0]},${s.rect.max[1]}`,
  );
  const parts = ["v=1"];
  if (o.length) parts.push(`o=${o.join(";")}`);
  if ((scene.cells ?? []).length) parts.push(`k=${scene.cells.map(([r, c]) => `${r}.${c}`).join(";")}`);
  parts.push(`s=${scene.start.join(",")}`, `g=${scene.goal.join(",")}`, "p=astar", "c=joint");
  return "#" + parts.join("&");
}

const link = url + fragment(JSON.parse(readFileSync(scenePath, "utf8")));
const browser = await launch();
const report = { link };
for (const [name, options] of [
  ["wide", { viewport: { width: 1440, height: 860 } }],
  ["phone", PHONE],
]) {
  const context = await browser.newContext(options);
  const page = await context.newPage();
  const lines = [];
  page.on("console", (m) => lines.push(m.text()));
  const waitFor = async (tag, ms) => {
    const end = Date.now() + ms;
    while (Date.now() < end) {
      const l = lines.find((t) => t.includes(tag));
      if (l) return l;
      await page.waitForTimeout(20);
    }
    return null;
  };
  await page.goto(link, { waitUntil: "load" });
  const ready = await waitFor("LP_READY", 90_000);
  await page.screenshot({ path: join(out, `${name}-shipped.png`) });
  const adapted = await waitFor("LP_ADAPTED", 120_000);
  const setup = lines.find((t) => t.includes("LP_ADAPT_START"));
  const firstSteps = lines.find((t) => t.includes("LP_ADAPT_FIRST"));
  const frames = await waitFor("LP_ADAPT_FRAMES", 5_000);
  await page.waitForTimeout(1500);
  await page.screenshot({ path: join(out, `${name}-adapted.png`) });
  report[name] = {
    ready_at_ms: ready && field(ready, "at"),
    adapted_at_ms: adapted && field(adapted, "at"),
    refine_ms: adapted && field(adapted, "refine"),
    choose_ms: adapted && field(adapted, "choose"),
    adapt_start_at_ms: setup && field(setup, "at"),
    setup_ms: setup && field(setup, "setup"),
    // The first adapted map is drawn on the frame of the first steps.
    first_steps: firstSteps && { at_ms: field(firstSteps, "at"), steps: field(firstSteps, "steps"), ms: field(firstSteps, "ms") },
    adapt_frames: frames && {
      n: field(frames, "frames"),
      median_ms: field(frames, "median"),
      p90_ms: field(frames, "p90"),
      max_ms: field(frames, "max"),
      slowest: field(frames, "slowest"),
      first_ms: field(frames, "first"),
    },
    errors: lines.filter((t) => /panicked|error/i.test(t) && !/LP_/.test(t)),
  };
  await context.close();
}
await browser.close();
writeFileSync(join(out, "adapt.json"), JSON.stringify(report, null, 2) + "\n");
console.log(JSON.stringify(report, null, 2));
