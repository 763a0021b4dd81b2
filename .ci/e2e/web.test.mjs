// End-to-end test of the browser build: serve dist/ on 127.0.0.1, load it in
// Debian's headless Chromium (WebGL2 on SwiftShader), wait for the plan,
// click "+" (one UAV more), and check from pixels that the map changed and
// is not blank. Screenshots go to $E2E_OUT (default: /tmp/hexfleet-e2e).
// Usage: HEXFLEET_DIST=dist HEXFLEET_EXPECTED=desktop-summary.json node --test web.test.mjs
// (desktop-summary.json: the desktop app's plan summary, written by the UI tests.)
import { chromium } from "playwright-core";
import { PNG } from "pngjs";
import http from "node:http";
import fs from "node:fs";
import path from "node:path";
import assert from "node:assert/strict";
import { test } from "node:test";
import { startTileServer, tileColour } from "./tile-server.mjs";

const dist = path.resolve(process.env.HEXFLEET_DIST ?? "dist");
const expected = JSON.parse(fs.readFileSync(process.env.HEXFLEET_EXPECTED, "utf8"));
const expectedArea = JSON.parse(fs.readFileSync(process.env.HEXFLEET_EXPECTED_AREA, "utf8"));
const expectedFleet = JSON.parse(fs.readFileSync(process.env.HEXFLEET_EXPECTED_FLEET, "utf8"));
const example = path.resolve(process.env.HEXFLEET_EXAMPLE ?? "../../assets/examples/field.geojson");
const out = process.env.E2E_OUT ?? "/tmp/hexfleet-e2e";
fs.mkdirSync(out, { recursive: true });

const types = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm", ".json": "application/json", ".png": "image/png" };
function serve() {
  return new Promise((resolve) => {
    const server = http.createServer((req, res) => {
      const url = new URL(req.url, "http://127.0.0.1");
      const file = path.join(dist, url.pathname === "/" ? "index.html" : decodeURIComponent(url.pathname));
      if (!file.startsWith(dist) || !fs.existsSync(file)) { res.writeHead(404); res.end(); return; }
      res.writeHead(200, { "Content-Type": types[path.extname(file)] ?? "application/octet-stream" });
      fs.createReadStream(file).pipe(res);
    });
    server.listen(0, "127.0.0.1", () => resolve(server));
  });
}

// The twelve UAV colours of the palette (hexfleet_core::palette).
const UAV = [[66, 133, 244], [234, 67, 53], [52, 168, 83], [251, 188, 5], [171, 71, 188]];
function colourCounts(png, rect) {
  const counts = UAV.map(() => 0);
  let grey = 0;
  for (let y = rect.y0; y < rect.y1; y++) {
    for (let x = rect.x0; x < rect.x1; x++) {
      const i = (y * png.width + x) * 4;
      const [r, g, b] = [png.data[i], png.data[i + 1], png.data[i + 2]];
      UAV.forEach((c, k) => { if (Math.abs(r - c[0]) + Math.abs(g - c[1]) + Math.abs(b - c[2]) < 12) counts[k]++; });
      if (Math.abs(r - 236) + Math.abs(g - 238) + Math.abs(b - 242) < 6) grey++;
    }
  }
  return { counts, grey };
}

async function summary(page, uavs) {
  await page.waitForFunction((n) => {
    const t = document.getElementById("plan_summary")?.textContent;
    return t && JSON.parse(t).uavs === n;
  }, uavs, { timeout: 120_000 });
  return JSON.parse(await page.textContent("#plan_summary"));
}

function launch() {
  return chromium.launch({
    executablePath: "/usr/bin/chromium",
    args: ["--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
}

test("the browser opens the example field through its file input and plans it as the desktop does", async () => {
  const server = await serve();
  const port = server.address().port;
  const browser = await launch();
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, colorScheme: "dark" });
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    await page.goto(`http://127.0.0.1:${port}/?tiles=off`);
    await summary(page, 4);
    // File → Open area…: the app asks rfd for a file, rfd adds its <input type=file>.
    await page.mouse.click(19, 12);
    await page.waitForTimeout(300);
    await page.screenshot({ path: path.join(out, "web-file-menu.png") });
    // rfd clicks its input at once (the click is a user activation), which
    // opens the browser's file chooser: answer it with the example file.
    const chooser = page.waitForEvent("filechooser", { timeout: 20_000 });
    await page.mouse.move(50, 62);
    await page.waitForTimeout(200);
    await page.mouse.click(50, 62);
    await (await chooser).setFiles(example);
    await page.waitForFunction((n) => {
      const t = document.getElementById("plan_summary")?.textContent;
      return t && JSON.parse(t).cells === n;
    }, expectedArea.cells, { timeout: 120_000 });
    const area = JSON.parse(await page.textContent("#plan_summary"));
    assert.deepEqual(area, expectedArea, "the browser's plan of the example field differs from the desktop app's");
    await page.waitForTimeout(800);
    const shot = await page.screenshot({ path: path.join(out, "web-field.png") });
    const c = colourCounts(PNG.sync.read(shot), { x0: 320, y0: 60, x1: 950, y1: 760 });
    assert.ok(c.counts.slice(0, 4).every((n) => n > 1000), `field not drawn: ${c.counts}`);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    server.close();
  }
});

test("the browser build plans, redraws on edits and matches the desktop", async () => {
  const server = await serve();
  const port = server.address().port;
  const browser = await launch();
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, colorScheme: "dark" });
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    const started = Date.now();
    await page.goto(`http://127.0.0.1:${port}/?tiles=off`);
    const first = await summary(page, 4);
    // Nothing edited yet: leaving the page would not ask.
    assert.equal(await page.title(), "untitled — hexfleet");
    const quiet = await page.evaluate(() => {
      const e = new Event("beforeunload", { cancelable: true });
      window.onbeforeunload(e);
      return e.defaultPrevented;
    });
    assert.equal(quiet, false, "the page asks before leaving with nothing edited");
    const firstPlanMs = Date.now() - started;
    await page.waitForTimeout(500); // a frame or two after the plan
    const shot1 = await page.screenshot({ path: path.join(out, "web-4-uavs.png") });
    // Same plan as the desktop app's (its summary, written by tests/ui.rs):
    // fleet, cells, sink and every metric.
    assert.deepEqual(first, expected, "the browser's plan summary differs from the desktop app's");
    const map = { x0: 320, y0: 60, x1: 950, y1: 760 };
    const a = colourCounts(PNG.sync.read(shot1), map);
    assert.ok(a.counts.slice(0, 4).every((n) => n > 2000), `map not drawn: ${a.counts}`);
    // One UAV more: the "+" beside the UAV slider.
    await page.mouse.click(273, 234);
    const second = await summary(page, 5);
    await page.waitForTimeout(500);
    const shot2 = await page.screenshot({ path: path.join(out, "web-5-uavs.png") });
    const b = colourCounts(PNG.sync.read(shot2), map);
    assert.equal(second.metrics.per_uav.length, 5);
    assert.ok(b.counts[4] > 1000, `fifth UAV not drawn: ${b.counts}`);
    assert.notDeepEqual(a.counts, b.counts, "map did not change");
    assert.deepEqual(errors, []);
    // The edit is unsaved: the title says so and leaving the page would ask
    // (the page's before-unload handler cancels the event; headless Chromium
    // shows no dialog, so the handler is called directly).
    assert.equal(await page.title(), "• untitled — hexfleet");
    const asks = await page.evaluate(() => {
      const e = new Event("beforeunload", { cancelable: true });
      const text = window.onbeforeunload(e);
      return { prevented: e.defaultPrevented, text: String(text) };
    });
    assert.deepEqual(asks, { prevented: true, text: "There are unsaved edits." });
    console.log(`first plan after ${firstPlanMs} ms; screenshots in ${out}`);
  } finally {
    await browser.close();
    server.close();
  }
});

test("the browser splits sorties within an endurance as the desktop does", async () => {
  const server = await serve();
  const port = server.address().port;
  const browser = await launch();
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, colorScheme: "dark" });
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    await page.goto(`http://127.0.0.1:${port}/?tiles=off`);
    await summary(page, 4);
    // Fleet → Endurance (1500 s: one sortie each), then 100 s typed into its value
    // (the row below Method, Tours and Sink).
    await page.mouse.click(33, 414);
    await page.waitForFunction(() => {
      const t = document.getElementById("plan_summary")?.textContent;
      return t && JSON.parse(t).fleet.endurance_s === 1500;
    }, null, { timeout: 120_000 });
    await page.waitForTimeout(300);
    await page.mouse.click(130, 414);
    await page.waitForTimeout(300);
    await page.keyboard.press("Control+A");
    await page.keyboard.type("100");
    await page.keyboard.press("Enter");
    await page.waitForFunction((n) => {
      const t = document.getElementById("plan_summary")?.textContent;
      return t && JSON.parse(t).metrics.sorties === n;
    }, expectedFleet.metrics.sorties, { timeout: 120_000 });
    const fleet = JSON.parse(await page.textContent("#plan_summary"));
    assert.deepEqual(fleet, expectedFleet, "the browser's sorties differ from the desktop app's");
    await page.waitForTimeout(500);
    const shot = await page.screenshot({ path: path.join(out, "web-sorties.png") });
    const c = colourCounts(PNG.sync.read(shot), { x0: 320, y0: 60, x1: 950, y1: 660 });
    assert.ok(c.counts.slice(0, 4).every((n) => n > 1000), `map not drawn: ${c.counts}`);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    server.close();
  }
});

test("the browser draws the example field over the loopback tile server's tiles", async () => {
  const server = await serve();
  const port = server.address().port;
  const tiles = await startTileServer();
  const template = `http://127.0.0.1:${tiles.port}/{z}/{x}/{y}.png`;
  const browser = await launch();
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, colorScheme: "dark" });
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    await page.goto(`http://127.0.0.1:${port}/?tiles=${encodeURIComponent(template)}`);
    await summary(page, 4);
    await page.mouse.click(19, 12);
    await page.waitForTimeout(300);
    const chooser = page.waitForEvent("filechooser", { timeout: 20_000 });
    await page.mouse.move(50, 62);
    await page.waitForTimeout(200);
    await page.mouse.click(50, 62);
    await (await chooser).setFiles(example);
    await page.waitForFunction((n) => {
      const t = document.getElementById("plan_summary")?.textContent;
      return t && JSON.parse(t).cells === n;
    }, expectedArea.cells, { timeout: 120_000 });
    // Tiles arrive asynchronously: wait until the server has answered and the page drew them.
    const deadline = Date.now() + 30_000;
    let shot, tilePixels = 0, previous = -1;
    const served = () => new Set(tiles.served);
    while (Date.now() < deadline) {
      await page.waitForTimeout(700);
      shot = await page.screenshot({ path: path.join(out, "web-field-tiles.png") });
      const png = PNG.sync.read(shot);
      const colours = [...served()].map((k) => tileColour(...k.split("/").map(Number)));
      tilePixels = 0;
      for (let y = 60; y < 640; y++) {
        for (let x = 310; x < 950; x++) {
          const i = (y * png.width + x) * 4;
          if (colours.some((c) => png.data[i] === c[0] && png.data[i + 1] === c[1] && png.data[i + 2] === c[2])) tilePixels++;
        }
      }
      // Drawn, and no tile still arriving (two looks alike).
      if (tilePixels > 3000 && tilePixels === previous) break;
      previous = tilePixels;
    }
    assert.ok(tiles.served.length >= 4, `tiles served: ${tiles.served}`);
    // The paper's area first (street-level tiles), then the field's (a few levels coarser).
    assert.ok(tiles.served.some((k) => /^1[5-7]\//.test(k)), `the field's tiles: ${tiles.served}`);
    assert.ok(tilePixels > 3000, `tiles not drawn: ${tilePixels} pixels of tile colour`);

    // File → Export image… → Export PNG…: the picture arrives as a download
    // (rfd's link in the page), 1920 × 1080, with the tiles under the plan.
    await page.mouse.click(19, 12);
    await page.waitForTimeout(300);
    await page.mouse.move(60, 131);
    await page.waitForTimeout(200);
    await page.mouse.click(60, 131);
    await page.waitForTimeout(500);
    await page.screenshot({ path: path.join(out, "web-export-image.png") });
    await page.mouse.move(70, 146);
    await page.waitForTimeout(200);
    await page.mouse.click(70, 146);
    await page.waitForSelector("#rfd-output", { timeout: 60_000 });
    const download = page.waitForEvent("download", { timeout: 30_000 });
    await page.click("#rfd-output");
    const file = path.join(out, "web-exported-map.png");
    await (await download).saveAs(file);
    const picture = PNG.sync.read(fs.readFileSync(file));
    assert.deepEqual([picture.width, picture.height], [1920, 1080]);
    const colours = [...served()].map((k) => tileColour(...k.split("/").map(Number)));
    let exported = 0;
    for (let i = 0; i < picture.data.length; i += 4 * 7) {
      if (colours.some((c) => picture.data[i] === c[0] && picture.data[i + 1] === c[1] && picture.data[i + 2] === c[2])) exported++;
    }
    assert.ok(exported > 3000, `the exported picture shows no tiles (${exported} samples)`);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    server.close();
    tiles.server.close();
  }
});

test("the page answers a click within a few frames while it plans 100,000 cells", async () => {
  const server = await serve();
  const port = server.address().port;
  const browser = await launch();
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, colorScheme: "dark" });
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    await page.goto(`http://127.0.0.1:${port}/?tiles=off`);
    await summary(page, 4);
    const state = async () => JSON.parse(await page.textContent("#ui_state"));
    // Length and width 10,194 m: 99,960 cells at r = 20 m (the bench's 100k square).
    for (const y of [130, 156]) {
      await page.mouse.click(130, y);
      await page.waitForTimeout(300);
      await page.keyboard.press("Control+A");
      await page.keyboard.type("10194");
      await page.keyboard.press("Enter");
      await page.waitForTimeout(300);
    }
    await page.waitForFunction(() => {
      const t = document.getElementById("ui_state")?.textContent;
      const s = t && JSON.parse(t);
      return s && s.running && s.cells > 99_000;
    }, null, { timeout: 60_000 });
    // Frames keep coming while the run goes (the worker gets a slice of each).
    const a = await state();
    await page.waitForTimeout(1000);
    const b = await state();
    assert.ok(b.running && b.cells > 99_000, "the 100k run ended within a second: nothing was measured");
    assert.ok(b.frame - a.frame >= 3, `${b.frame - a.frame} frames in a second while planning 100k cells`);
    await page.screenshot({ path: path.join(out, "web-100k-running.png") });
    // "+" while the run goes: the panel shows five UAVs a few frames later.
    const before = await state();
    assert.ok(before.running, "the run ended before the click");
    await page.mouse.click(273, 234);
    await page.waitForFunction(() => JSON.parse(document.getElementById("ui_state").textContent).uavs === 5,
      null, { timeout: 30_000 });
    const after = await state();
    // The frame that received the click's release changed the fleet size
    // (or the next one did): planning never holds input back.
    const answered = after.uavs_changed - after.released;
    console.log(`100k: ${b.frame - a.frame} frames a second while planning; the click answered ${answered} frames after its release, ` +
      `${after.frame - before.frame} frames from sending it to reading the answer`);
    assert.ok(after.released > before.frame, "the click's release was never seen");
    assert.ok(answered >= 0 && answered <= 1, `the click was answered ${answered} frames after its release`);
    assert.ok(after.running, "the click did not start a new run");
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    server.close();
  }
});
