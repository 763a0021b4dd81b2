// A loopback XYZ tile server for tests and screenshots: GET /{z}/{x}/{y}.png
// answers a 256-pixel PNG tile whose colour encodes its place (red from x,
// green from y, blue from z: see tileColour) with a dark border and its
// "z/x/y" written in the middle, so placement can be checked from pixels
// and by eye. CORS is open, as public tile servers have it.
// Usage: node tile-server.mjs [PORT]   (or import { startTileServer }).
import http from "node:http";
import { PNG } from "pngjs";
import { pathToFileURL } from "node:url";

// The colour of tile z/x/y (the Rust tests use the same formula).
export function tileColour(z, x, y) {
  return [96 + (x % 8) * 20, 96 + (y % 8) * 20, Math.max(0, 230 - z * 6)];
}

// 3×5 digits and the slash, one row of 3 bits each.
const GLYPHS = {
  "0": [7, 5, 5, 5, 7], "1": [2, 6, 2, 2, 7], "2": [7, 1, 7, 4, 7], "3": [7, 1, 7, 1, 7], "4": [5, 5, 7, 1, 1],
  "5": [7, 4, 7, 1, 7], "6": [7, 4, 7, 5, 7], "7": [7, 1, 1, 1, 1], "8": [7, 5, 7, 5, 7], "9": [7, 5, 7, 1, 7],
  "/": [1, 1, 2, 4, 4],
};

export function tilePng(z, x, y) {
  const png = new PNG({ width: 256, height: 256 });
  const [r, g, b] = tileColour(z, x, y);
  const set = (px, py, c) => {
    const i = (py * 256 + px) * 4;
    png.data[i] = c[0]; png.data[i + 1] = c[1]; png.data[i + 2] = c[2]; png.data[i + 3] = 255;
  };
  for (let py = 0; py < 256; py++) {
    for (let px = 0; px < 256; px++) {
      const edge = px < 2 || py < 2 || px > 253 || py > 253;
      set(px, py, edge ? [40, 40, 40] : [r, g, b]);
    }
  }
  const text = `${z}/${x}/${y}`;
  const scale = 4;
  const width = text.length * 4 * scale;
  const left = Math.max(4, 128 - width / 2);
  for (let k = 0; k < text.length; k++) {
    const glyph = GLYPHS[text[k]];
    for (let row = 0; row < 5; row++) {
      for (let col = 0; col < 3; col++) {
        if (!(glyph[row] & (4 >> col))) continue;
        for (let dy = 0; dy < scale; dy++) {
          for (let dx = 0; dx < scale; dx++) {
            const px = left + (k * 4 + col) * scale + dx;
            const py = 118 + row * scale + dy;
            if (px < 252) set(px, py, [20, 20, 20]);
          }
        }
      }
    }
  }
  return PNG.sync.write(png);
}

export function startTileServer(port = 0) {
  const served = [];
  const server = http.createServer((req, res) => {
    const m = /^\/(\d+)\/(\d+)\/(\d+)\.png$/.exec(req.url);
    if (!m) { res.writeHead(404, { "Access-Control-Allow-Origin": "*" }); res.end(); return; }
    const [z, x, y] = m.slice(1).map(Number);
    served.push(`${z}/${x}/${y}`);
    res.writeHead(200, { "Content-Type": "image/png", "Access-Control-Allow-Origin": "*", "Cache-Control": "no-store" });
    res.end(tilePng(z, x, y));
  });
  return new Promise((resolve) => server.listen(port, "127.0.0.1", () => resolve({ server, served, port: server.address().port })));
}

if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  const { port } = await startTileServer(Number(process.argv[2] ?? 0));
  console.log(`tiles: http://127.0.0.1:${port}/{z}/{x}/{y}.png`);
}
