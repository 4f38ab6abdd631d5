// The viewer's page in headless Chromium against `ergbd run --view` replaying a simulated recording, and against
// `ergbd view` of a finished run: what it shows (screenshots read back pixel by pixel) and what its controls do.
import { after, before, describe, test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync, spawn } from "node:child_process";
import { mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { chromium } from "playwright-core";
import { PNG } from "pngjs";

const TOOL = process.env.ERGBD_TOOL ?? "ergbd";
const work = mkdtempSync(join(tmpdir(), "ergbd-viewer-"));
const shots = join(work, "screenshots"); // kept when a test fails, to look at
mkdirSync(shots);

// Turbo as Google published it (its polynomial fit): the colours a depth should have in the 3D view.
const TURBO = [
  [0.13572138, 4.6153926, -42.66032258, 132.13108234, -152.94239396, 59.28637943],
  [0.09140261, 2.19418839, 4.84296658, -14.18503333, 4.27729857, 2.82956604],
  [0.1066733, 12.64194608, -60.58204836, 110.36276771, -89.90310912, 27.34824973],
];
function turbo(x) {
  const t = Math.min(1, Math.max(0, x));
  return TURBO.map((c) => 255 * Math.min(1, Math.max(0, c.reduceRight((acc, k) => acc * t + k, 0))));
}

function tool(...args) {
  return execFileSync(TOOL, args.map(String), { encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });
}

// Starts an `ergbd` command that serves the viewer on a free port; resolves with it and the page's address.
function serve(...args) {
  const child = spawn(TOOL, [...args.map(String), "--port", "0"], { stdio: ["ignore", "ignore", "pipe"] });
  let stderr = "";
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`the server did not start: ${stderr}`)), 30000);
    child.stderr.on("data", (d) => {
      stderr += d;
      const url = /http:\/\/127\.0\.0\.1:\d+/.exec(stderr);
      if (url) {
        clearTimeout(timer);
        resolve({ child, url: url[0], stderr: () => stderr });
      }
    });
    child.on("exit", (code) => reject(new Error(`ergbd exited (${code}): ${stderr}`)));
  });
}

async function stop(server) {
  if (server.child.exitCode !== null) return server.child.exitCode;
  const exited = new Promise((resolve) => server.child.on("exit", resolve));
  server.child.kill("SIGINT");
  return exited;
}

const decode = (buffer) => PNG.sync.read(buffer);

async function screenshot(page, selector, name) {
  const buffer = await page.locator(selector).screenshot();
  writeFileSync(join(shots, `${name}.png`), buffer);
  return decode(buffer);
}

let browser;
before(async () => {
  tool("simulate", "--scene", "duck", "--duration", 0.1, "--out", join(work, "sim"));
  browser = await chromium.launch({
    executablePath: process.env.ERGBD_CHROMIUM ?? "/usr/bin/chromium",
    // As root in a sandbox, without a GPU (WebGL by SwiftShader), and without Chromium's calls home.
    args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-background-networking",
      "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic"],
  });
});
after(async () => {
  await browser?.close();
  if (!process.exitCode) rmSync(work, { recursive: true, force: true });
});

async function open(url) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  const page = await context.newPage();
  // Generous: a shared CI machine drew the page 3-60 times slower than an idle one, and a control's answer waits
  // behind the frames already on their way (docs/viewer.md).
  page.setDefaultTimeout(60000);
  page.on("pageerror", (e) => console.error("page error:", e.message));
  await page.goto(url);
  await page.waitForFunction(() => window.ergbd?.frames >= 2 && window.ergbd.intrinsics);
  return page;
}

const parameter = (page, name) => page.evaluate((n) => window.ergbd.parameters.get(n), name);
const frames = (page) => page.evaluate(() => window.ergbd.frames);

describe("live: ergbd run --view", () => {
  let server, page;
  before(async () => {
    server = await serve("run", "--replay", join(work, "sim/recording.raw"), "--loop", 1000, "--speed", 0.1,
      "--keep-every-scan", "--quiet", "--view", "--out", join(work, "live"));
    page = await open(server.url);
  });
  after(async () => {
    await page?.context().close();
    if (server) assert.equal(await stop(server), 0);
  });

  test("pause stops the frames and resume brings them back", async () => {
    await page.click("#pause");
    await page.waitForFunction(() => window.ergbd.parameters.get("paused") === true);
    await page.waitForTimeout(500); // the frames already on their way
    const paused = await frames(page);
    await page.waitForTimeout(1500);
    assert.equal(await frames(page), paused, "frames arrived while paused");
    assert.equal(await page.textContent("#pause"), "Resume");
    await page.click("#pause");
    await page.waitForFunction((n) => window.ergbd.frames > n, paused);
  });

  test("the point cloud shows the scene, each point in its depth's colour", async () => {
    await page.click("#pause"); // a still frame: the screenshot and the depth image the same
    await page.waitForFunction(() => window.ergbd.parameters.get("paused") === true);
    await page.waitForTimeout(500);
    const { depth, range, k } = await page.evaluate(() => ({
      depth: Array.from(window.ergbd.depth), range: window.ergbd.range, k: window.ergbd.intrinsics }));
    await page.waitForTimeout(300); // its last render
    const shot = await screenshot(page, "#cloud", "cloud");
    // The default view is the camera's own: a canvas pixel looks along the ray of image pixel (u, v).
    const tanHalf = k.height / 2 / k.fy;
    const aspect = shot.width / shot.height;
    let scene = 0, compared = 0, matching = 0;
    for (let y = 0; y < shot.height; ++y) {
      for (let x = 0; x < shot.width; ++x) {
        const i = 4 * (y * shot.width + x);
        const rgb = [shot.data[i], shot.data[i + 1], shot.data[i + 2]];
        if (Math.abs(rgb[0] - 0x10) + Math.abs(rgb[1] - 0x14) + Math.abs(rgb[2] - 0x18) < 6) continue; // background
        ++scene;
        const u = Math.round(k.cx + (2 * (x + 0.5) / shot.width - 1) * tanHalf * aspect * k.fx);
        const v = Math.round(k.cy - (1 - 2 * (y + 0.5) / shot.height) * tanHalf * k.fy);
        if (u < 0 || v < 0 || u >= k.width || v >= k.height) continue;
        const d = depth[v * k.width + u];
        if (d === 0) continue;
        ++compared;
        const expected = turbo((d - range[0]) / (range[1] - range[0]));
        if (expected.every((c, j) => Math.abs(c - rgb[j]) <= 40)) ++matching;
      }
    }
    const withDepth = depth.filter((d) => d > 0).length / depth.length;
    assert.ok(scene / (shot.width * shot.height) > 0.5 * withDepth,
      `${scene} pixels of the scene in the 3D view, for ${(100 * withDepth).toFixed(0)}% of the image with depth`);
    assert.ok(compared > 1000, `only ${compared} pixels fell where the depth image has depth`);
    assert.ok(matching / compared > 0.8, `${matching} of ${compared} pixels have their depth's colour`);
  });

  test("a snapshot saves a PNG of each view and the cloud as PLY", async () => {
    // Still paused: the cloud is the depth image the page holds.
    const downloads = [];
    page.on("download", (d) => downloads.push(d));
    await page.click("#snapshot");
    const deadline = Date.now() + 60000;
    while (downloads.length < 5 && Date.now() < deadline) await page.waitForTimeout(100);
    const files = Object.fromEntries(await Promise.all(downloads.map(async (d) =>
      [d.suggestedFilename().replace(/^.*_/, ""), readFileSync(await d.path())])));
    assert.deepEqual(Object.keys(files).sort(), ["cloud.ply", "cloud.png", "colour.png", "depth.png", "temporal.png"]);
    const { depth, k } = await page.evaluate(() => ({ depth: Array.from(window.ergbd.depth), k: window.ergbd.intrinsics }));
    const depthPng = decode(files["depth.png"]);
    assert.deepEqual([depthPng.width, depthPng.height], [k.width, k.height]);
    const ply = files["cloud.ply"];
    const end = ply.indexOf("end_header\n") + "end_header\n".length;
    const count = Number(/element vertex (\d+)/.exec(ply.subarray(0, end).toString())[1]);
    const withDepth = depth.map((d, i) => [d, i]).filter(([d]) => d > 0);
    assert.equal(count, withDepth.length);
    assert.equal(ply.length, end + 15 * count);
    for (const n of [0, Math.floor(count / 2), count - 1]) { // x, y, z through the intrinsics
      const [d, i] = withDepth[n];
      const u = i % k.width, v = Math.floor(i / k.width);
      assert.ok(Math.abs(ply.readFloatLE(end + 15 * n) - ((u - k.cx) / k.fx) * d) < 1e-2);
      assert.ok(Math.abs(ply.readFloatLE(end + 15 * n + 4) - ((v - k.cy) / k.fy) * d) < 1e-2);
      assert.equal(ply.readFloatLE(end + 15 * n + 8), d);
    }
    await page.click("#pause");
    await page.waitForFunction(() => window.ergbd.parameters.get("paused") === false);
  });

  test("the curves move", async () => {
    const first = await screenshot(page, "#curves", "curves_1");
    await page.waitForTimeout(1500);
    const second = await screenshot(page, "#curves", "curves_2");
    let changed = 0;
    for (let i = 0; i < first.data.length; i += 4) changed += first.data[i] !== second.data[i] ? 1 : 0;
    assert.ok(changed > 200, `${changed} pixels of the curves changed in 1.5 s`);
    const rate = await page.evaluate(() => window.ergbd.curves.series[0].points.map((p) => p.v));
    assert.ok(rate.length >= 3 && rate.every((v) => v > 0), `the event rate: ${rate}`);
  });

  test("Record writes a RAW file, then a bag, into the run's folder", async () => {
    for (const format of ["raw", "bag"]) {
      await page.selectOption("#record-format", format);
      await page.click("#record");
      await page.waitForFunction(() => window.ergbd.parameters.get("recording")).catch((e) => {
        throw new Error(`${e.message}\nergbd said:\n${server.stderr()}`);
      });
      const path = await parameter(page, "recording");
      assert.match(path, new RegExp(`recording_\\d{8}_\\d{6}(_\\d+)?\\.${format}$`));
      await page.waitForTimeout(1000);
      await page.click("#record");
      await page.waitForFunction(() => window.ergbd.parameters.get("recording") === "");
      const bytes = readFileSync(path);
      if (format === "raw") {
        const info = JSON.parse(tool("info", path, "--json"));
        const edges = info.triggers.reduce((n, t) => n + t.rising + t.falling, 0);
        assert.ok(info.cd.total > 10000 && edges > 10, `${path}: ${info.cd.total} events, ${edges} trigger edges`);
      } else {
        assert.equal(bytes.subarray(0, 13).toString(), "#ROSBAG V2.0\n");
        assert.ok(bytes.length > 100000, `${path}: ${bytes.length} bytes`);
      }
    }
  });
});

describe("a finished run: ergbd view", () => {
  let server, page, scans;
  before(async () => {
    tool("reconstruct", join(work, "sim/recording.raw"), "--every-frame", "--out", join(work, "rec"));
    scans = readdirSync(join(work, "rec/frames")).filter((f) => f.endsWith("_depth.tiff")).sort();
    server = await serve("view", join(work, "rec"), "--rig", join(work, "sim/rig.yaml"));
    page = await open(server.url);
  });
  after(async () => {
    await page?.context().close();
    if (server) assert.equal(await stop(server), 0);
  });

  test("the timeline steps through every frame of the folder", async () => {
    assert.ok(scans.length >= 4, `${scans.length} frames`);
    assert.equal(await page.isVisible("#timeline"), true);
    assert.equal(await page.getAttribute("#frame-index", "max"), String(scans.length - 1));
    const depths = [];
    for (const index of [0, scans.length - 1]) {
      await page.$eval("#frame-index", (slider, i) => { // as a drag does: the page sets frame_index
        slider.value = String(i);
        slider.dispatchEvent(new Event("input"));
      }, index);
      await page.waitForFunction((i) => window.ergbd.parameters.get("frame_index") === i, index);
      await page.waitForTimeout(800); // the new frame, then one more resent
      depths.push(await page.evaluate(() => Array.from(window.ergbd.depth)));
      const scan = Number(/scan_(\d+)_/.exec(scans[index])[1]);
      assert.match(await page.textContent("#frame-of"), new RegExp(`${index + 1} / ${scans.length}: scan ${scan}$`));
    }
    const differing = depths[0].filter((d, i) => d !== depths[1][i]).length;
    assert.ok(differing > 1000, `the first and last frames differ in ${differing} pixels`);
    await screenshot(page, "body", "view");
  });

  test("Play advances the frames", async () => {
    await page.click("#play");
    await page.waitForFunction(() => window.ergbd.parameters.get("playing") === true);
    const start = await parameter(page, "frame_index");
    await page.waitForFunction((s) => window.ergbd.parameters.get("frame_index") !== s, start);
    await page.click("#play");
    await page.waitForFunction(() => window.ergbd.parameters.get("playing") === false);
  });
});
