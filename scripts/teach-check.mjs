// Opens the built app (dist/ served on 127.0.0.1) in headless Chromium with lesson links and
// measures the teaching features from the app's own console lines: a replayed search's frame
// times (r=1), a 100-query arena's wall time and frame times (arena=100), and a tour link with
// controls hidden, wide and on a phone; screenshots of each.
//
//   python3 -m http.server 8099 --bind 127.0.0.1 --directory dist &
//   NODE_PATH=~/.cache/latentplan-tools/node/node_modules node scripts/teach-check.mjs \
//       http://127.0.0.1:8099/ out/
//
// Needs npm's playwright-core and a Chromium (CHROMIUM, default /usr/bin/chromium).
import { mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { PHONE, launch, lpLine } from "./browser-lib.mjs";

const url = process.argv[2] ?? "http://127.0.0.1:8099/";
const out = process.argv[3] ?? "out";
mkdirSync(out, { recursive: true });

// The landing scene (the app's default) as a share link, and the lesson keys on top.
const LANDING = "v=1&o=c1.5,0.2,0.3;r0.5,-1.5,0.9,-1&s=-60,60&g=60,60&p=astar&c=joint";

const browser = await launch();
const report = {};

async function open(name, hash, context = { viewport: { width: 1400, height: 900 } }) {
  const ctx = await browser.newContext({ colorScheme: "light", ...context });
  const page = await ctx.newPage();
  const lines = [];
  const errors = [];
  page.on("console", (m) => {
    const t = m.text();
    const l = lpLine(t);
    if (l) lines.push(l);
    if (m.type() === "error") errors.push(t);
  });
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(`${url}#${hash}`, { waitUntil: "load" });
  return { name, page, ctx, lines, errors };
}

/** The body of the first line tagged `tag` (LP_…) within `ms`, or null. */
async function waitFor(lines, tag, ms) {
  const end = Date.now() + ms;
  while (Date.now() < end) {
    const l = lines.find((x) => x.tag === tag);
    if (l) return l.body;
    await new Promise((r) => setTimeout(r, 100));
  }
  return null;
}

// A replayed search: the frames from the one that records it to the end of its play.
{
  const s = await open("replay", `${LANDING}&r=1`);
  const line = await waitFor(s.lines, "LP_REPLAY_FRAMES", 60_000);
  await s.page.screenshot({ path: join(out, "replay-end.png") });
  report.replay = { line, median: line?.median ?? null, max: line?.max ?? null, errors: s.errors };
  await s.ctx.close();
}
// Half-way through a replay, for the eye.
{
  const s = await open("replay-mid", `${LANDING}&r=1`);
  await waitFor(s.lines, "LP_READY", 60_000);
  await s.page.waitForTimeout(4000);
  await s.page.screenshot({ path: join(out, "replay-mid.png") });
  await s.ctx.close();
}
// The arena on the landing scene, 100 queries.
{
  const s = await open("arena", `${LANDING}&arena=100&seed=0`);
  const ready = await waitFor(s.lines, "LP_READY", 60_000);
  const line = await waitFor(s.lines, "LP_ARENA", 120_000);
  const frames = await waitFor(s.lines, "LP_ARENA_FRAMES", 5_000);
  await s.page.waitForTimeout(300);
  await s.page.screenshot({ path: join(out, "arena.png") });
  // The side panel scrolled down to the table and the box plots.
  await s.page.mouse.move(1200, 500);
  await s.page.mouse.wheel(0, 600);
  await s.page.waitForTimeout(500);
  await s.page.screenshot({ path: join(out, "arena-table.png") });
  report.arena = {
    ready: ready !== null,
    line,
    wallMs: line?.wall ?? null,
    planningMs: line?.planning ?? null,
    frames,
    frameMedian: frames?.median ?? null,
    frameMax: frames?.max ?? null,
    errors: s.errors,
  };
  await s.ctx.close();
}
// The mesh and colour by obstacle (show=mesh,obstacles): the app's frames while the pointer
// moves over the joint view (each move lights another mesh cell in all three views).
{
  const s = await open("mesh", `${LANDING}&show=mesh,obstacles`);
  await waitFor(s.lines, "LP_READY", 60_000);
  await waitFor(s.lines, "LP_ADAPTED", 60_000);
  const joint = [...s.lines].reverse().find((l) => l.tag === "LP_LAYOUT")?.body.joint ?? [0, 0, 0, 0];
  for (let i = 0; i < 130; i++) {
    const f = (i % 65) / 64;
    await s.page.mouse.move(joint[0] + 10 + f * (joint[2] - joint[0] - 20), (joint[1] + joint[3]) / 2 + 30 * Math.sin(i / 5));
    await s.page.waitForTimeout(30);
  }
  const lines = s.lines.filter((l) => l.tag === "LP_MESH_FRAMES").map((l) => l.body);
  await s.page.screenshot({ path: join(out, "mesh.png") });
  report.mesh = { lines, errors: s.errors };
  await s.ctx.close();
}
// A lesson link: tools and metrics hidden, the tour at its predict step; wide and phone.
for (const [name, context] of [
  ["lesson-wide", { viewport: { width: 1400, height: 900 } }],
  ["lesson-phone", PHONE],
]) {
  const s = await open(name, `${LANDING}&hide=tools,metrics&tour=predict&seed=3`, context);
  await waitFor(s.lines, "LP_READY", 60_000);
  await s.page.waitForTimeout(500);
  await s.page.screenshot({ path: join(out, `${name}.png`) });
  report[name] = { errors: s.errors };
  await s.ctx.close();
}
// A bad lesson link: the message and the default, never a blank page.
{
  const s = await open("lesson-bad", `${LANDING}&tour=99&hide=toolbar&arena=0`);
  await waitFor(s.lines, "LP_READY", 60_000);
  await s.page.waitForTimeout(500);
  await s.page.screenshot({ path: join(out, "lesson-bad.png") });
  report.lessonBad = { errors: s.errors };
  await s.ctx.close();
}

await browser.close();
writeFileSync(join(out, "teach-report.json"), JSON.stringify(report, null, 2));
console.log(JSON.stringify(report, null, 2));
