// Shared by scripts/e2e.mjs (the CI test) and scripts/browser-check.mjs (the figures): launching
// headless Chromium, the app's console lines (LP_*) and the workspace's pixel mapping.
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

/** The number after `key=` in an LP_ line (NaN when absent). */
export function field(line, key) {
  const m = line.match(new RegExp(`${key}=([-0-9.]+)`));
  return m ? Number(m[1]) : NaN;
}

/** The views' rectangles (CSS pixels) from the newest LP_LAYOUT line of `texts`, or null. */
export function layout(texts) {
  const l = [...texts].reverse().find((t) => t.includes("LP_LAYOUT"));
  if (!l) return null;
  const rect = (k) => l.match(new RegExp(`${k}=([-0-9.,]+)`))[1].split(",").map(Number);
  return { workspace: rect("workspace"), joint: rect("joint"), latent: rect("latent") };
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
