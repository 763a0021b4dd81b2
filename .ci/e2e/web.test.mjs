// End-to-end test of the browser build: serve dist/ on 127.0.0.1, load it in
// Debian's headless Chromium (WebGL2 on SwiftShader), wait for the plan,
// click "+" (one UAV more), and check from pixels that the map changed and
// is not blank; open a field, split sorties, draw tiles, export a picture.
// Every step waits for what the app publishes (its UI state: ready, the
// widgets drawn and where), never for a guessed time or position.
// Screenshots go to $E2E_OUT (default: /tmp/hexfleet-e2e).
// Usage: HEXFLEET_DIST=dist HEXFLEET_EXPECTED=desktop-summary.json node --test web.test.mjs
// (desktop-summary.json: the desktop app's plan summary, written by the UI tests.)
import { PNG } from "pngjs";
import fs from "node:fs";
import path from "node:path";
import assert from "node:assert/strict";
import { test } from "node:test";
import { startTileServer, tileColour } from "./tile-server.mjs";
import { spawnSync } from "node:child_process";
import {
  dist, out, serve, launch, colourCounts, uiState, planWhere, summary, target, clickUntil, openFileMenu,
  openThroughMenu, typeInto, parkPointer, settledShot, recorder, frameStats, shown, openPage,
} from "./page.mjs";

const expected = JSON.parse(fs.readFileSync(process.env.HEXFLEET_EXPECTED, "utf8"));
const expectedArea = JSON.parse(fs.readFileSync(process.env.HEXFLEET_EXPECTED_AREA, "utf8"));
const expectedFleet = JSON.parse(fs.readFileSync(process.env.HEXFLEET_EXPECTED_FLEET, "utf8"));
const example = path.resolve(process.env.HEXFLEET_EXAMPLE ?? "../../assets/examples/field.geojson");
// The desktop app's QGroundControl export of the default plan: the folder and
// its File → Export as .zip (written by the UI tests).
const expectedExport = process.env.HEXFLEET_EXPECTED_EXPORT;

// Checks with Python's zipfile (not the product's zip code) that the archive
// `zip` holds exactly the files of `folder`, byte for byte: their count.
function sameFilesAsFolder(zip, folder) {
  const script = [
    "import os, sys, zipfile",
    "archive = zipfile.ZipFile(sys.argv[1])",
    "assert archive.testzip() is None, 'a corrupt entry'",
    "names, files = sorted(archive.namelist()), sorted(os.listdir(sys.argv[2]))",
    "assert names == files, f'{names} against {files}'",
    "for n in names:",
    "    assert archive.read(n) == open(os.path.join(sys.argv[2], n), 'rb').read(), f'{n} differs'",
    "print(len(names))",
  ].join("\n");
  const run = spawnSync("python3", ["-c", script, zip, folder], { encoding: "utf8" });
  assert.equal(run.status, 0, `${zip} against ${folder}: ${run.stderr}`);
  return Number(run.stdout.trim());
}

test("the browser opens the example field through its file input and plans it as the desktop does", async () => {
  const server = await serve();
  const port = server.address().port;
  const browser = await launch();
  try {
    const { page, errors } = await openPage(browser);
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
    const { page, errors } = await openPage(browser);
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
    const { page, errors } = await openPage(browser);
    // The in-frame planner (the fallback where a page cannot have a
    // worker) makes the same plans.
    await page.goto(`http://127.0.0.1:${port}/?tiles=off&worker=off`);
    await summary(page, 4);
    assert.equal((await uiState(page)).planner, "in-frame");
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
    const { page, errors } = await openPage(browser);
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

test("the page keeps its frames short and answers a click in the next frame while a worker plans 100,000 cells", async () => {
  const server = await serve();
  const port = server.address().port;
  const browser = await launch();
  try {
    const { page, errors } = await openPage(browser);
    // The page measures its own frames: the time its thread spends in each
    // frame's callbacks, and the gaps between frames (page.mjs).
    await page.addInitScript(recorder);
    await page.goto(`http://127.0.0.1:${port}/?tiles=off`);
    await summary(page, 4);
    assert.equal((await uiState(page)).planner, "worker", "the page does not plan in a Web Worker");
    // Length and width 10,194 m: 99,960 cells at r = 20 m (the bench's 100k square).
    await typeInto(page, "scenario.length", "10194");
    await page.evaluate(() => { window.__gaps = []; window.__work = []; window.__recording = true; });
    await typeInto(page, "scenario.width", "10194");
    // Every frame until the plan of 99,960 cells is shown counts.
    const first = await planWhere(page, "cells", 99_960);
    assert.equal(first.uavs, 4);
    const { work, gaps } = await page.evaluate(() => {
      window.__recording = false;
      return { work: window.__work, gaps: window.__gaps };
    });
    const w = frameStats(work);
    const g = frameStats(gaps);
    const f = (x) => x.toFixed(1);
    console.log(`100k in a worker: the page's thread per frame: ${w.frames} frames, median ${f(w.median)} ms, ` +
      `p99 ${f(w.p99)} ms, longest ${f(w.longest)} ms; gaps between frames: median ${f(g.median)} ms, ` +
      `p99 ${f(g.p99)} ms, longest ${f(g.longest)} ms`);
    assert.ok(w.frames >= 5, `only ${w.frames} frames while planning`);
    assert.ok(w.median < 20, `the median frame took ${f(w.median)} ms of the page's thread`);
    assert.ok(w.longest < 100, `a frame took ${f(w.longest)} ms of the page's thread`);

    // A click while a run goes: "+" starts a run of 100k cells, and a
    // second "+" at once lands in it (the worker plans 100k cells in a few
    // seconds: should the run be over before the second click, another
    // "+" starts the next one). The frame that received the click's release
    // changed the fleet size (or the next one did).
    let uavs = 4;
    const more = async () => {
      uavs += 1;
      await clickUntil(page, "scenario.uavs_more", () => page.waitForFunction((n) =>
        JSON.parse(document.getElementById("ui_state").textContent).uavs === n, uavs, { timeout: 30_000 }));
    };
    await more();
    // The page mid-plan, at once (a software rasteriser takes a while to draw it).
    await page.screenshot({ path: path.join(out, "web-100k-running.png") });
    let before = await uiState(page);
    console.log(`the screenshot web-100k-running.png was taken ${before.running ? "while the run went" : "after the run"}`);
    for (let attempt = 1; attempt < 4 && !before.running; attempt++) {
      console.log(`the ${uavs}-UAV run ended before the next click: one UAV more again`);
      await more();
      before = await uiState(page);
    }
    assert.ok(before.running && before.cells === 99_960, "no run of 100k cells going before the click");
    await more();
    const after = await uiState(page);
    const answered = after.uavs_changed - after.released;
    console.log(`the click during the run answered ${answered} frames after its release`);
    assert.ok(after.released > before.frame, "the click's release was never seen");
    assert.ok(answered >= 0 && answered <= 1, `the click was answered ${answered} frames after its release`);
    assert.ok(after.running, "the click did not start a new run");
    const last = await planWhere(page, "uavs", uavs);
    assert.equal(last.cells, 99_960);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    server.close();
  }
});

test("the browser's export is one zip of exactly the desktop's export files", async () => {
  const server = await serve();
  const port = server.address().port;
  const browser = await launch();
  try {
    const { page, errors } = await openPage(browser);
    await page.goto(`http://127.0.0.1:${port}/?tiles=off`);
    await summary(page, 4);
    // File → Export → QGroundControl: one download (rfd's link in the page).
    await openFileMenu(page, "file.export");
    await clickUntil(page, "file.export", () => target(page, "export.qgc", { timeout: 20_000 }), () => shown(page, "export.qgc"));
    await clickUntil(page, "export.qgc", () => page.waitForSelector("#rfd-output", { timeout: 60_000 }));
    const download = page.waitForEvent("download", { timeout: 30_000 });
    await page.click("#rfd-output");
    const got = await download;
    assert.equal(got.suggestedFilename(), "hexfleet-qgc.zip");
    const file = path.join(out, "web-export-qgc.zip");
    await got.saveAs(file);
    const folder = `${expectedExport}`;
    assert.equal(sameFilesAsFolder(file, folder), 4, "the zip holds a file per UAV");
    // The desktop's Export as .zip: the same files too.
    assert.equal(sameFilesAsFolder(`${expectedExport}.zip`, folder), 4);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    server.close();
  }
});

// A File System Access API in the page, in memory: what a browser that has
// one does with the user's picked file (headless Chromium shows no picker).
const fileSystemAccess = () => {
  window.__picked = 0;
  window.__written = [];
  window.showSaveFilePicker = async (options) => {
    window.__picked++;
    return {
      name: options.suggestedName,
      createWritable: async () => {
        const parts = [];
        return { write: async (data) => { parts.push(String(data)); }, close: async () => { window.__written.push(parts.join("")); } };
      },
    };
  };
};

test("Save writes through the File System Access API to the picked file and clears the mark", async () => {
  const server = await serve();
  const port = server.address().port;
  const browser = await launch();
  try {
    const { page, errors } = await openPage(browser);
    await page.addInitScript(fileSystemAccess);
    await page.goto(`http://127.0.0.1:${port}/?tiles=off`);
    await summary(page, 4);
    for (const [uavs, picked] of [[5, 1], [6, 1]]) {
      await clickUntil(page, "scenario.uavs_more", () => page.waitForFunction((n) =>
        JSON.parse(document.getElementById("ui_state").textContent).uavs === n, uavs, { timeout: 20_000 }));
      await summary(page, uavs);
      assert.match(await page.title(), /^• /);
      // File → Save plan: the first asks for the file, the second writes to it again.
      const count = await page.evaluate(() => window.__written.length);
      await openFileMenu(page, "file.save");
      await clickUntil(page, "file.save", () => page.waitForFunction((n) => window.__written.length > n, count, { timeout: 30_000 }));
      await page.waitForFunction(() => !document.title.startsWith("•"), null, { timeout: 30_000 });
      assert.equal(await page.title(), "plan.json — hexfleet");
      const written = await page.evaluate(() => window.__written.at(-1));
      assert.equal(JSON.parse(written).scenario.uavs, uavs, "the file holds another plan");
      assert.equal(await page.evaluate(() => window.__picked), picked, "Save asked for a file again");
    }
    // Leaving the page now would not ask.
    const asks = await page.evaluate(() => {
      const e = new Event("beforeunload", { cancelable: true });
      window.onbeforeunload(e);
      return e.defaultPrevented;
    });
    assert.equal(asks, false);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    server.close();
  }
});

test("a tile fetched once is drawn from the browser's cache with the tile server stopped", async () => {
  const server = await serve();
  const port = server.address().port;
  const tiles = await startTileServer();
  const template = `http://127.0.0.1:${tiles.port}/{z}/{x}/{y}.png`;
  const browser = await launch();
  try {
    // The page's storage (the Cache API) outlives its reload (one context).
    const { page, errors } = await openPage(browser);
    const allDrawn = () => page.waitForFunction(() => {
      const t = JSON.parse(document.getElementById("ui_state").textContent).tiles;
      return t && t.exact >= 4 && t.coarser === 0 && t.missing === 0;
    }, null, { timeout: 60_000 });
    await page.goto(`http://127.0.0.1:${port}/?tiles=${encodeURIComponent(template)}`);
    await summary(page, 4);
    await allDrawn();
    const served = tiles.served.length;
    assert.ok(served >= 4, `tiles served: ${tiles.served}`);
    // The tiles go to the cache as they arrive; wait until it holds them.
    await page.waitForFunction(async (n) => {
      const cache = await caches.open("hexfleet-tiles-v1");
      return (await cache.keys()).filter((r) => r.url.endsWith(".png")).length >= n;
    }, served, { timeout: 30_000 });
    await new Promise((resolve) => {
      tiles.server.close(resolve);
      tiles.server.closeAllConnections();
    });
    await page.reload();
    await summary(page, 4);
    await allDrawn();
    await parkPointer(page);
    const shot = await settledShot(page, path.join(out, "web-tiles-offline.png"));
    const png = PNG.sync.read(shot);
    const colours = [...new Set(tiles.served)].map((k) => tileColour(...k.split("/").map(Number)));
    let tilePixels = 0;
    for (let y = 60; y < 640; y += 2) {
      for (let x = 310; x < 950; x += 2) {
        const i = (y * png.width + x) * 4;
        if (colours.some((c) => png.data[i] === c[0] && png.data[i + 1] === c[1] && png.data[i + 2] === c[2])) tilePixels++;
      }
    }
    assert.ok(tilePixels > 1000, `the cached tiles are not drawn: ${tilePixels} samples of tile colour`);
    assert.equal(tiles.served.length, served, "a tile came from the stopped server");
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    server.close();
    tiles.server.close();
  }
});

test("the page shows how much of the bundle came while it loads", async () => {
  // The wasm in pieces of 1 MB, one every 200 ms: the bar moves, then the app starts.
  const server = await serve({ slowWasm: 1_000_000 });
  const browser = await launch();
  try {
    const { page, errors } = await openPage(browser);
    const loaded = page.goto(`http://127.0.0.1:${server.address().port}/?tiles=off`);
    const bar = await page.waitForFunction(() => {
      const bar = document.getElementById("loading_bar");
      const value = Number(bar?.value);
      return value > 0 && value < bar.max && { value, max: bar.max, text: document.getElementById("loading_size").textContent };
    }, null, { timeout: 60_000, polling: 50 });
    const seen = await bar.jsonValue();
    await page.screenshot({ path: path.join(out, "web-loading.png") });
    assert.match(seen.text, /^\d+\.\d MB$/);
    assert.equal(seen.max, fs.statSync(path.join(dist, "pkg/hexfleet-app_bg.wasm")).size);
    await loaded;
    await summary(page, 4);
    assert.equal(await page.$("#loading_bar"), null, "the bar stays after the app started");
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    server.close();
  }
});

