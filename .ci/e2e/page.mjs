// What the browser's end-to-end test and its frame-time benchmark share:
// a static server for dist/, Chromium's launch, and the ways to read the
// app's published UI state and to drive its widgets by events (never by
// guessed times or positions). Screenshots of missed clicks go to $E2E_OUT.
import { chromium } from "playwright-core";
import http from "node:http";
import fs from "node:fs";
import path from "node:path";

export const dist = path.resolve(process.env.HEXFLEET_DIST ?? "dist");
export const out = process.env.E2E_OUT ?? "/tmp/hexfleet-e2e";
fs.mkdirSync(out, { recursive: true });

const types = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm", ".json": "application/json", ".png": "image/png" };
// Serves dist/ on a loopback port. With `slowWasm`, the bundle's wasm goes
// out in pieces of that many bytes, one every 200 ms (the loading bar's test).
export function serve({ slowWasm } = {}) {
  return new Promise((resolve) => {
    const server = http.createServer((req, res) => {
      const url = new URL(req.url, "http://127.0.0.1");
      const file = path.join(dist, url.pathname === "/" ? "index.html" : decodeURIComponent(url.pathname));
      if (!file.startsWith(dist) || !fs.existsSync(file)) { res.writeHead(404); res.end(); return; }
      const type = types[path.extname(file)] ?? "application/octet-stream";
      if (slowWasm && file.endsWith(".wasm")) {
        const body = fs.readFileSync(file);
        res.writeHead(200, { "Content-Type": type, "Content-Length": body.length });
        let at = 0;
        const next = () => {
          res.write(body.subarray(at, at + slowWasm));
          at += slowWasm;
          if (at < body.length) setTimeout(next, 200); else res.end();
        };
        next();
        return;
      }
      res.writeHead(200, { "Content-Type": type });
      fs.createReadStream(file).pipe(res);
    });
    server.listen(0, "127.0.0.1", () => resolve(server));
  });
}

// The twelve UAV colours of the palette (hexfleet_core::palette).
export const UAV = [[66, 133, 244], [234, 67, 53], [52, 168, 83], [251, 188, 5], [171, 71, 188]];
export function colourCounts(png, rect) {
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
export async function uiState(page) {
  const text = await page.textContent("#ui_state");
  return text ? JSON.parse(text) : null;
}

// Waits until the app is ready (a plan shown, no run going, nothing pending)
// and its plan summary holds `value` at `path` ("uavs", "fleet.endurance_s",
// ...), then returns the summary. A cold machine took 5.7 s for the first
// plan, and far more under load: the default leaves room for that.
export async function planWhere(page, path, value, timeout = 240_000) {
  await page.waitForFunction(([path, value]) => {
    const s = document.getElementById("ui_state")?.textContent;
    const p = document.getElementById("plan_summary")?.textContent;
    return Boolean(s && p && JSON.parse(s).ready && path.split(".").reduce((o, k) => o?.[k], JSON.parse(p)) === value);
  }, [path, value], { timeout });
  return JSON.parse(await page.textContent("#plan_summary"));
}

export const summary = (page, uavs) => planWhere(page, "uavs", uavs);

// Waits until the app has drawn the widget `name` where it takes a click
// (or, with `focused`, with or without the keyboard focus), and returns its
// centre. A widget is listed only in a frame that drew it for real, so a
// menu entry is listed once its menu is open.
export async function target(page, name, { focused, timeout = 60_000 } = {}) {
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
export async function clickUntil(page, name, done, already) {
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
export const openFileMenu = (page, entry) =>
  clickUntil(page, "menu.file", () => target(page, entry, { timeout: 30_000 }), () => shown(page, entry));

// The widget is shown in the app's latest frame.
export async function shown(page, name) {
  return Boolean((await uiState(page))?.targets?.[name]);
}

// Opens File → `entry` (a menu entry that asks for a file through rfd) and
// answers with `file`. rfd opens the browser's file chooser at once when
// the click still counts as a user activation; otherwise (a frame that
// came late) it shows its own overlay with a file input. Both are answered.
export async function openThroughMenu(page, entry, file) {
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
export async function typeInto(page, name, text) {
  await clickUntil(page, name, () => target(page, name, { focused: true, timeout: 20_000 }));
  await page.keyboard.press("Control+A");
  await page.keyboard.type(text);
  await page.keyboard.press("Enter");
  await target(page, name, { focused: false });
}

// Moves the pointer off every widget and the map (hover texts and the
// map's hover read-out would change the picture).
export const parkPointer = (page) => page.mouse.move(1, 799);

// A screenshot once the page shows the same picture twice running: the app
// draws only when something changes, so two equal pictures mean the frames
// after the last change have been drawn.
export async function settledShot(page, file) {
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

// A new page of the app's size in the dark scheme (in a browser context of
// its own), and the list its uncaught errors go to.
export async function openPage(browser) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, colorScheme: "dark" });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  return { page, errors };
}

export function launch() {
  return chromium.launch({
    executablePath: "/usr/bin/chromium",
    args: ["--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
}

// Records, while window.__recording is set, every animation frame's gap
// (the display's cadence: on a software GPU it is bounded by rasterising the
// canvas, whatever the page's thread does) and the time the page's thread
// spent in each frame's callbacks (the app's frame: its logic, egui's layout
// and tessellation, the WebGL commands), and the time of the first plan
// shown (from the navigation's start).
export const recorder = () => {
  window.__gaps = [];
  window.__work = [];
  window.__recording = false;
  const raf = window.requestAnimationFrame.bind(window);
  window.requestAnimationFrame = (callback) => raf((time) => {
    const started = performance.now();
    try {
      callback(time);
    } finally {
      if (window.__recording) window.__work.push(performance.now() - started);
    }
  });
  let last = performance.now();
  const tick = (now) => {
    if (window.__recording) window.__gaps.push(now - last);
    last = now;
    if (window.__firstPlanMs === undefined) {
      const s = document.getElementById("ui_state")?.textContent;
      const p = document.getElementById("plan_summary")?.textContent;
      if (s && p && JSON.parse(s).ready) window.__firstPlanMs = now;
    }
    raf(tick);
  };
  raf(tick);
};

export function frameStats(gaps) {
  const sorted = [...gaps].sort((a, b) => a - b);
  const at = (q) => sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))] ?? NaN;
  return { frames: gaps.length, median: at(0.5), p99: at(0.99), longest: sorted[sorted.length - 1] ?? NaN };
}
