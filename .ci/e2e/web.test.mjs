// End-to-end test of the browser build: serve dist/ on 127.0.0.1, load it in
// Debian's headless Chromium (WebGL2 on SwiftShader), wait for the plan,
// click "+" (one UAV more), and check from pixels that the map changed and
// is not blank; open a field, split sorties, draw tiles, export a picture.
// Every step waits for what the app publishes (its UI state: ready, the
// widgets drawn and where), never for a guessed time or position.
// Screenshots go to $E2E_OUT (default: /tmp/hexfleet-e2e).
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

// The app's UI state, as it published it at the end of its latest frame
// (src/page.rs): frame numbers, fleet size, run going, ready, tiles, and
// where the widgets a script clicks were drawn ("targets", CSS pixels).
async function uiState(page) {
  const text = await page.textContent("#ui_state");
  return text ? JSON.parse(text) : null;
}

// Waits until the app is ready (a plan shown, no run going, nothing pending)
// and its plan summary holds `value` at `path` ("uavs", "fleet.endurance_s",
// ...), then returns the summary. A cold machine took 5.7 s for the first
// plan, and far more under load: the default leaves room for that.
async function planWhere(page, path, value, timeout = 240_000) {
  await page.waitForFunction(([path, value]) => {
    const s = document.getElementById("ui_state")?.textContent;
    const p = document.getElementById("plan_summary")?.textContent;
    return Boolean(s && p && JSON.parse(s).ready && path.split(".").reduce((o, k) => o?.[k], JSON.parse(p)) === value);
  }, [path, value], { timeout });
  return JSON.parse(await page.textContent("#plan_summary"));
}

const summary = (page, uavs) => planWhere(page, "uavs", uavs);

// Waits until the app has drawn the widget `name` where it takes a click
// (or, with `focused`, with or without the keyboard focus), and returns its
// centre. A widget is listed only in a frame that drew it for real, so a
// menu entry is listed once its menu is open.
async function target(page, name, { focused, timeout = 60_000 } = {}) {
  const handle = await page.waitForFunction(([name, focused]) => {
    const t = document.getElementById("ui_state")?.textContent;
    const r = t && JSON.parse(t).targets?.[name];
    if (!r || !r.enabled || (focused !== null && r.focused !== focused)) return null;
    return { x: r.x + r.w / 2, y: r.y + r.h / 2 };
  }, [name, focused ?? null], { timeout });
  return handle.jsonValue();
}

// Clicks the widget `name` once the app shows it, waits until the app saw
// the click (a frame with the pointer's release: a busy machine can take
// long to draw one), then for `done` (a promise-returning function: the
// click's effect). A click can race a layout change between reading the
// place and clicking it, so a click without its effect is made again, three
// times at most. `already` (when given) says whether the effect came late
// after all: a menu's button toggles it, and a second click would close it.
// Each miss is logged with the app's state and a screenshot.
async function clickUntil(page, name, done, already) {
  let failure;
  for (let attempt = 1; attempt <= 3; attempt++) {
    if (attempt > 1 && already && (await already())) return;
    const before = await uiState(page);
    const at = await target(page, name);
    await page.mouse.click(at.x, at.y);
    await page.waitForFunction((released) => {
      const t = document.getElementById("ui_state")?.textContent;
      return t && JSON.parse(t).released > released;
    }, before?.released ?? 0, { timeout: 120_000 });
    try {
      return await done();
    } catch (e) {
      failure = e;
      const now = await uiState(page);
      console.log(`click on ${name} at (${at.x}, ${at.y}), try ${attempt}: no effect ` +
        `(${String(e.message).split("\n")[0]}); frames ${before?.frame} to ${now?.frame}, the release seen in ` +
        `frame ${now?.released}, ready ${now?.ready}, running ${now?.running}, shown: ${Object.keys(now?.targets ?? {}).join(" ")}`);
      await page.screenshot({ path: path.join(out, `web-missed-${name}-${attempt}.png`) });
    }
  }
  throw failure;
}

// Opens the File menu until `entry` is listed in it.
const openFileMenu = (page, entry) =>
  clickUntil(page, "menu.file", () => target(page, entry, { timeout: 30_000 }), () => shown(page, entry));

// The widget is shown in the app's latest frame.
async function shown(page, name) {
  return Boolean((await uiState(page))?.targets?.[name]);
}

// Opens File → `entry` (a menu entry that asks for a file through rfd) and
// answers with `file`. rfd opens the browser's file chooser at once when
// the click still counts as a user activation; otherwise (a frame that
// came late) it shows its own overlay with a file input. Both are answered.
async function openThroughMenu(page, entry, file) {
  let failure;
  for (let attempt = 1; attempt <= 3; attempt++) {
    if (!(await shown(page, entry))) {
      await openFileMenu(page, entry);
    }
    const at = await target(page, entry);
    const chooser = page.waitForEvent("filechooser", { timeout: 30_000 }).then((c) => ({ chooser: c }), () => null);
    const overlay = page.waitForSelector("#rfd-overlay:not(.hidden) #rfd-input", { state: "attached", timeout: 30_000 })
      .then((input) => ({ input }), () => null);
    await page.mouse.click(at.x, at.y);
    const got = await Promise.race([chooser, overlay]);
    if (got?.chooser) return got.chooser.setFiles(file);
    if (got?.input) {
      console.log(`${entry}: rfd showed its overlay (no user activation left), answered there`);
      return got.input.setInputFiles(file);
    }
    failure = new Error(`${entry}: neither a file chooser nor rfd's overlay came (try ${attempt})`);
    console.log(failure.message);
  }
  throw failure;
}

// Types `text` into the value `name` (a click opens it for typing; Enter
// commits it) and waits until the app took it (the value lost the focus).
async function typeInto(page, name, text) {
  await clickUntil(page, name, () => target(page, name, { focused: true, timeout: 20_000 }));
  await page.keyboard.press("Control+A");
  await page.keyboard.type(text);
  await page.keyboard.press("Enter");
  await target(page, name, { focused: false });
}

// Moves the pointer off every widget and the map (hover texts and the
// map's hover read-out would change the picture).
const parkPointer = (page) => page.mouse.move(1, 799);

// A screenshot once the page shows the same picture twice running: the app
// draws only when something changes, so two equal pictures mean the frames
// after the last change have been drawn.
async function settledShot(page, file) {
  let previous;
  for (let k = 0; k < 30; k++) {
    const shot = await page.screenshot();
    if (previous && shot.equals(previous)) {
      fs.writeFileSync(file, shot);
      return shot;
    }
    previous = shot;
  }
  fs.writeFileSync(file, previous);
  throw new Error(`the page kept changing (${file})`);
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
    // File → Open area…: the app asks rfd for a file.
    await openFileMenu(page, "file.open_area");
    await page.screenshot({ path: path.join(out, "web-file-menu.png") });
    await openThroughMenu(page, "file.open_area", example);
    const area = await planWhere(page, "cells", expectedArea.cells);
    assert.deepEqual(area, expectedArea, "the browser's plan of the example field differs from the desktop app's");
    await parkPointer(page);
    const shot = await settledShot(page, path.join(out, "web-field.png"));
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
    const firstPlanMs = Date.now() - started;
    // Nothing edited yet: leaving the page would not ask.
    assert.equal(await page.title(), "untitled — hexfleet");
    const quiet = await page.evaluate(() => {
      const e = new Event("beforeunload", { cancelable: true });
      window.onbeforeunload(e);
      return e.defaultPrevented;
    });
    assert.equal(quiet, false, "the page asks before leaving with nothing edited");
    await parkPointer(page);
    const shot1 = await settledShot(page, path.join(out, "web-4-uavs.png"));
    // Same plan as the desktop app's (its summary, written by tests/ui.rs):
    // fleet, cells, sink and every metric.
    assert.deepEqual(first, expected, "the browser's plan summary differs from the desktop app's");
    const map = { x0: 320, y0: 60, x1: 950, y1: 760 };
    const a = colourCounts(PNG.sync.read(shot1), map);
    assert.ok(a.counts.slice(0, 4).every((n) => n > 2000), `map not drawn: ${a.counts}`);
    // One UAV more: the "+" beside the UAV slider.
    await clickUntil(page, "scenario.uavs_more", () => page.waitForFunction(() =>
      JSON.parse(document.getElementById("ui_state").textContent).uavs === 5, null, { timeout: 20_000 }));
    const second = await summary(page, 5);
    await parkPointer(page);
    const shot2 = await settledShot(page, path.join(out, "web-5-uavs.png"));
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
    // Fleet → Endurance (1500 s: one sortie each), then 100 s typed into its value.
    await clickUntil(page, "fleet.endurance", () => target(page, "fleet.endurance_value", { timeout: 20_000 }));
    await planWhere(page, "fleet.endurance_s", 1500);
    await typeInto(page, "fleet.endurance_value", "100");
    const fleet = await planWhere(page, "metrics.sorties", expectedFleet.metrics.sorties);
    assert.deepEqual(fleet, expectedFleet, "the browser's sorties differ from the desktop app's");
    await parkPointer(page);
    const shot = await settledShot(page, path.join(out, "web-sorties.png"));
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
    await openThroughMenu(page, "file.open_area", example);
    await planWhere(page, "cells", expectedArea.cells);
    // Tiles arrive asynchronously: wait until the app drew every tile of
    // the view at its own level (none missing, none from a coarser one).
    await page.waitForFunction(() => {
      const t = JSON.parse(document.getElementById("ui_state").textContent).tiles;
      return t && t.exact >= 4 && t.coarser === 0 && t.missing === 0;
    }, null, { timeout: 60_000 });
    await parkPointer(page);
    const shot = await settledShot(page, path.join(out, "web-field-tiles.png"));
    const colours = () => [...new Set(tiles.served)].map((k) => tileColour(...k.split("/").map(Number)));
    const png = PNG.sync.read(shot);
    const served = colours();
    let tilePixels = 0;
    for (let y = 60; y < 640; y++) {
      for (let x = 310; x < 950; x++) {
        const i = (y * png.width + x) * 4;
        if (served.some((c) => png.data[i] === c[0] && png.data[i + 1] === c[1] && png.data[i + 2] === c[2])) tilePixels++;
      }
    }
    assert.ok(tiles.served.length >= 4, `tiles served: ${tiles.served}`);
    // The paper's area first (street-level tiles), then the field's (a few levels coarser).
    assert.ok(tiles.served.some((k) => /^1[5-7]\//.test(k)), `the field's tiles: ${tiles.served}`);
    assert.ok(tilePixels > 3000, `tiles not drawn: ${tilePixels} pixels of tile colour`);

    // File → Export image… → Export PNG…: the picture arrives as a download
    // (rfd's link in the page), 1920 × 1080, with the tiles under the plan.
    await openFileMenu(page, "file.export_image");
    await clickUntil(page, "file.export_image", () => target(page, "image_export.export", { timeout: 20_000 }));
    await page.screenshot({ path: path.join(out, "web-export-image.png") });
    await clickUntil(page, "image_export.export", () => page.waitForSelector("#rfd-output", { timeout: 60_000 }));
    const download = page.waitForEvent("download", { timeout: 30_000 });
    await page.click("#rfd-output");
    const file = path.join(out, "web-exported-map.png");
    await (await download).saveAs(file);
    const picture = PNG.sync.read(fs.readFileSync(file));
    assert.deepEqual([picture.width, picture.height], [1920, 1080]);
    const all = colours();
    let exported = 0;
    for (let i = 0; i < picture.data.length; i += 4 * 7) {
      if (all.some((c) => picture.data[i] === c[0] && picture.data[i + 1] === c[1] && picture.data[i + 2] === c[2])) exported++;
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
    // Length and width 10,194 m: 99,960 cells at r = 20 m (the bench's 100k square).
    await typeInto(page, "scenario.length", "10194");
    await typeInto(page, "scenario.width", "10194");
    await page.waitForFunction(() => {
      const t = document.getElementById("ui_state")?.textContent;
      const s = t && JSON.parse(t);
      return s && s.running && s.cells > 99_000;
    }, null, { timeout: 60_000 });
    // Frames keep coming while the run goes (the worker gets a slice of
    // each): five more frames are drawn before it ends. How many come in a
    // second measures the machine (a busy one draws fewer): logged, not
    // checked.
    const a = await uiState(page);
    const since = Date.now();
    await page.waitForFunction((first) => {
      const s = JSON.parse(document.getElementById("ui_state").textContent);
      return s.frame >= first + 5;
    }, a.frame, { timeout: 120_000 });
    const b = await uiState(page);
    const perSecond = ((b.frame - a.frame) * 1000 / Math.max(1, Date.now() - since)).toFixed(1);
    assert.ok(b.running && b.cells > 99_000, "the 100k run ended before five more frames came: no frames while planning?");
    await page.screenshot({ path: path.join(out, "web-100k-running.png") });
    // "+" while the run goes: the panel shows five UAVs a few frames later.
    const before = await uiState(page);
    assert.ok(before.running, "the run ended before the click");
    await clickUntil(page, "scenario.uavs_more", () => page.waitForFunction(() =>
      JSON.parse(document.getElementById("ui_state").textContent).uavs === 5, null, { timeout: 30_000 }));
    const after = await uiState(page);
    // The frame that received the click's release changed the fleet size
    // (or the next one did): planning never holds input back.
    const answered = after.uavs_changed - after.released;
    console.log(`100k: ${perSecond} frames a second while planning; the click answered ${answered} frames after its release, ` +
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
