// The map adapting live in the browser: opens the built app on a scene (a share link made from
// a scene file with start and goal, `?map=generator`), screenshots it when the shipped map is shown (LP_READY)
// and when adaptation has finished (LP_ADAPTED), wide and as a phone with touch, and prints
// the app's own adaptation timings (time to adapt, frame times while it runs).
//
//   node scripts/adapt-shots.mjs http://127.0.0.1:PORT/ SCENE.json OUT_DIR
//
// Needs npm's playwright-core (NODE_PATH) and Chromium, like scripts/e2e.mjs.
import { mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { launch, lpLine, PHONE } from "./browser-lib.mjs";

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

// `?map=generator`: the generator's map, adapting (the page opens on the exact chart).
const link = url + "?map=generator" + fragment(JSON.parse(readFileSync(scenePath, "utf8")));
const browser = await launch();
const report = { link };
for (const [name, options] of [
  ["wide", { viewport: { width: 1440, height: 860 } }],
  ["phone", PHONE],
]) {
  const context = await browser.newContext(options);
  const page = await context.newPage();
  const lines = [];
  page.on("console", (m) => lines.push({ text: m.text(), ...lpLine(m.text()) }));
  // The body of the first line tagged `tag` (LP_…).
  const line = (tag) => lines.find((l) => l.tag === tag)?.body ?? null;
  const waitFor = async (tag, ms) => {
    const end = Date.now() + ms;
    while (Date.now() < end) {
      const l = line(tag);
      if (l) return l;
      await page.waitForTimeout(20);
    }
    return null;
  };
  await page.goto(link, { waitUntil: "load" });
  const ready = await waitFor("LP_READY", 90_000);
  await page.screenshot({ path: join(out, `${name}-shipped.png`) });
  const adapted = await waitFor("LP_ADAPTED", 120_000);
  const setup = line("LP_ADAPT_START");
  const firstSteps = line("LP_ADAPT_FIRST");
  const frames = await waitFor("LP_ADAPT_FRAMES", 5_000);
  await page.waitForTimeout(1500);
  await page.screenshot({ path: join(out, `${name}-adapted.png`) });
  report[name] = {
    ready_at_ms: ready && ready.at,
    adapted_at_ms: adapted && adapted.at,
    refine_ms: adapted && adapted.refine,
    choose_ms: adapted && adapted.choose,
    adapt_start_at_ms: setup && setup.at,
    // Whether the adaptation ran off the UI thread (the background worker).
    off_thread: setup && setup.off_thread,
    // The first adapted map the worker sent, shown on the frame it arrived.
    first_steps: firstSteps && { at_ms: firstSteps.at, steps: firstSteps.steps, ms: firstSteps.ms },
    adapt_frames: frames && {
      n: frames.frames,
      median_ms: frames.median,
      p90_ms: frames.p90,
      max_ms: frames.max,
      slowest: frames.slowest,
      first_ms: frames.first,
    },
    // What the UI thread's stages cost while it adapts, on the frames that ran them.
    adapt_stages: line("LP_ADAPT_STAGES"),
    errors: lines.filter((l) => !l.tag && /panicked|error/i.test(l.text)).map((l) => l.text),
  };
  await context.close();
}
await browser.close();
writeFileSync(join(out, "adapt.json"), JSON.stringify(report, null, 2) + "\n");
console.log(JSON.stringify(report, null, 2));
