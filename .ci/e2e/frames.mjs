// Benchmark (not a test): the page's frame times while it plans, measured in
// the page (the gaps between animation frames, so a main thread blocked by
// planning, decoding or drawing shows as a long frame), and the time from
// loading the page to its first plan.
// Usage: HEXFLEET_DIST=../../dist node frames.mjs [SIDE_M ...] [--query Q] [--limit S]
//   SIDE_M: the square's side in metres at r = 20 m (10194: 99,960 cells;
//   32236: 999,600 cells); default 10194 and 32236.
//   --query Q: added to the page's address (e.g. worker=off for the in-frame
//   fallback); --limit S: stop recording a run after S seconds (default 240).
import { serve, launch, openPage, summary, typeInto, uiState, recorder, frameStats as stats } from "./page.mjs";

const args = process.argv.slice(2);
const option = (name, fallback) => {
  const k = args.indexOf(name);
  if (k < 0) return fallback;
  const [value] = args.splice(k, 2).slice(1);
  return value;
};
const query = option("--query", "");
const limitS = Number(option("--limit", "240"));
const sides = args.length ? args.map(Number) : [10194, 32236];

const server = await serve();
const browser = await launch();
try {
  const { page } = await openPage(browser);
  await page.addInitScript(recorder);
  await page.goto(`http://127.0.0.1:${server.address().port}/?tiles=off${query ? `&${query}` : ""}`);
  await summary(page, 4);
  const firstPlanMs = await page.evaluate(() => window.__firstPlanMs);
  const planner = (await uiState(page))?.planner ?? "in-frame (this build does not say)";
  console.log(`planner: ${planner}; first plan ${firstPlanMs.toFixed(0)} ms after the page started loading`);
  for (const side of sides) {
    await typeInto(page, "scenario.length", String(side));
    await page.evaluate(() => { window.__gaps = []; window.__work = []; window.__recording = true; });
    const started = Date.now();
    await typeInto(page, "scenario.width", String(side));
    let finished = true;
    try {
      await page.waitForFunction((side) => {
        const s = JSON.parse(document.getElementById("ui_state").textContent);
        const p = JSON.parse(document.getElementById("plan_summary").textContent || "{}");
        return s.ready && !s.running && p.cells > 0 && s.cells > (side / 10194) ** 2 * 90_000;
      }, side, { timeout: limitS * 1000, polling: 250 });
    } catch (e) {
      console.log(String(e).split("\n")[0]);
      finished = false;
    }
    const { gaps, work } = await page.evaluate(() => {
      window.__recording = false;
      return { gaps: window.__gaps, work: window.__work };
    });
    const cells = (await uiState(page))?.cells;
    const f = (x) => x.toFixed(1);
    const line = (s) => `${s.frames} frames, median ${f(s.median)} ms, p99 ${f(s.p99)} ms, longest ${f(s.longest)} ms`;
    console.log(`${cells} cells: ${finished ? `planned in ${((Date.now() - started) / 1000).toFixed(1)} s` : `still planning after ${limitS} s`}`);
    console.log(`  the page's thread per frame: ${line(stats(work))}`);
    console.log(`  gaps between frames:         ${line(stats(gaps))}`);
  }
} finally {
  await browser.close();
  server.close();
}
