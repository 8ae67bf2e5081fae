// Shared by scripts/e2e.mjs (the CI test), browser-check.mjs, teach-check.mjs and
// adapt-shots.mjs (the figures): launching headless Chromium, the one parser of the app's
// console lines (`LP_TAG {json}`) and the workspace's pixel mapping.
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const { chromium } = require("playwright-core");

/** Headless Chromium (CHROMIUM, default Debian's /usr/bin/chromium), software rendering. */
export function launch() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
    headless: true,
    args: [
      "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync",
    ],
  });
}

/**
 * A phone's browser context: 390 × 844 CSS pixels with touch. Its device scale factor is 1:
 * headless Chromium emulates a higher one for `devicePixelRatio` but not for the
 * ResizeObserver's `devicePixelContentBoxSize`, from which eframe sizes its canvas, so at 2 the
 * app would lay itself out on a 195-point screen (and its points would be 2 CSS pixels, which
 * puts every scripted touch in the wrong place). A real phone reports both consistently.
 */
export const PHONE = { viewport: { width: 390, height: 844 }, hasTouch: true, isMobile: true, deviceScaleFactor: 1 };

/**
 * The app's console line `text` as `{ tag, body }`, or null when it is not one. Every such line
 * is `LP_TAG {json object}` (written by crates/latentplan-app/src/console.rs; the browser's
 * console puts the logger's `[module] file:line: ` before it). A tagged line whose body is not
 * a JSON object throws: the format is a contract, and a broken line must not read as absent.
 */
export function lpLine(text) {
  const m = /(?:^|\s)(LP_[A-Z_]+) (\{.*\})\s*$/.exec(text);
  if (!m) {
    if (/(?:^|\s)LP_[A-Z_]+ /.test(text)) throw new Error(`an LP_ line without a JSON object: ${text}`);
    return null;
  }
  let body;
  try {
    body = JSON.parse(m[2]);
  } catch (e) {
    throw new Error(`an ${m[1]} line whose body is not JSON (${e.message}): ${text}`);
  }
  if (body === null || typeof body !== "object" || Array.isArray(body))
    throw new Error(`an ${m[1]} line whose body is not a JSON object: ${text}`);
  return { tag: m[1], body };
}

/** The bodies of the console lines `texts` tagged `tag` (exactly), oldest first. */
export function lpBodies(texts, tag) {
  return texts.map(lpLine).filter((l) => l && l.tag === tag).map((l) => l.body);
}

/** The views' rectangles (CSS pixels) from the newest LP_LAYOUT line of `texts`, or null. */
export function layout(texts) {
  const l = lpBodies(texts, "LP_LAYOUT").at(-1);
  return l ? { workspace: l.workspace, joint: l.joint, latent: l.latent } : null;
}

/** Workspace world (x ∈ [-1, 2], y ∈ [-2, 2]) → CSS pixels of the workspace rectangle `r`. */
export function wsToScreen(r, x, y) {
  return [r[0] + ((x + 1) / 3) * (r[2] - r[0]), r[1] + ((2 - y) / 4) * (r[3] - r[1])];
}

/** Count, median, p90 and max of `v`, or null when empty. */
export function stats(v) {
  const s = [...v].sort((a, b) => a - b);
  return s.length
    ? { n: s.length, median: s[Math.floor(s.length / 2)], p90: s[Math.floor(s.length * 0.9)], max: s[s.length - 1] }
    : null;
}
