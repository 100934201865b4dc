// Browser tests: viewer, PTZLoader and the speed page in headless Chromium (SwiftShader WebGL).
// Needs: web/lib/ptz_decoder.{js,wasm} (sh wasm/build.sh) and models/out (sh models/build.sh).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { serve } from '../../tools/serve.mjs';
import { launch, newPage, settle } from '../../tools/browser.mjs';
import { ROOT, WASM_BIN, findPoints, hasNative, nativeInfo, ptzBin, readIndex } from '../../tools/ptz-node.mjs';

const ARTIFACTS = path.join(ROOT, 'test-artifacts');
const DEFAULT_MODEL = 'bunny-scan00';
let server, browser, base, index;

before(async () => {
  index = readIndex();   // throws when the models were not built: no silent skip
  assert.ok(fs.existsSync(WASM_BIN), 'web/lib/ptz_decoder.wasm missing: run sh wasm/build.sh');
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  server = await serve(ROOT, 0);
  base = server.url;
  browser = await launch();
});
after(async () => {
  await browser?.close();
  server?.close();
});

const model = (name) => {
  const m = index.models.find((x) => x.name === name);
  assert.ok(m, `${name} is not in models/out/index.json`);
  return m;
};

test('viewer decodes the default model in a worker and draws it', { timeout: 60000 }, async () => {
  const m = model(DEFAULT_MODEL);
  if (hasNative()) assert.equal(findPoints(nativeInfo(path.join(ROOT, 'models/out', m.file))), m.points);
  const page = await newPage(browser);
  try {
    await page.goto(`${base}web/index.html?test`);
    assert.equal(await settle(page), 'done', JSON.stringify(await page.evaluate(() => window.__ptz)));
    const r = await page.evaluate(() => ({ ...window.__ptz }));
    assert.equal(r.points, m.points);
    assert.equal(r.bytes, m.bytes);
    assert.ok(Math.abs(r.bpp - (m.bytes * 8) / m.points) < 1e-9);
    assert.ok(r.decodeMs > 0 && r.decodeMs < 10000, `decodeMs ${r.decodeMs}`);
    assert.match(r.glRenderer, /SwiftShader/);
    assert.ok(r.litPixels > 0.03 * r.totalPixels, `only ${r.litPixels} of ${r.totalPixels} pixels lit`);
    assert.ok(r.litPixels < 0.9 * r.totalPixels, `${r.litPixels} of ${r.totalPixels} pixels lit: a blob?`);
    assert.match(await page.locator('#s-points').textContent(), new RegExp(m.points.toLocaleString('en-US')));
    assert.equal(await page.locator('#error').isVisible(), false);
    await page.screenshot({ path: path.join(ARTIFACTS, `viewer-${DEFAULT_MODEL}.png`) });

    // The point-size slider and orbiting redraw the view.
    await page.locator('#size').fill('-2');   // splats 4x smaller: gaps between them
    const smaller = await page.evaluate(() => window.__ptzLitPixels().litPixels);
    assert.ok(smaller < r.litPixels * 0.9, `slider: ${r.litPixels} -> ${smaller} lit pixels`);
    await page.locator('#size').fill('0');
    const before = await page.evaluate(() => window.__ptzLitPixels().litPixels);
    await page.mouse.move(400, 300);
    await page.mouse.down();
    await page.mouse.move(600, 320, { steps: 5 });
    await page.mouse.up();
    const after = await page.evaluate(() => window.__ptzLitPixels().litPixels);
    assert.notEqual(after, before, 'orbiting changed nothing');
    assert.deepEqual(page.problems, []);
  } finally {
    await page.close();
  }
});

// Draws with the edge shading as the #edl box is (toggled first when `toggle`), and
// returns the pixels' FNV-1a hash with, against the previous image kept in the page,
// how many pixels got darker or lighter by over 30 (sum of RGB), and the viewer's own
// count of lit (non-background) pixels.
const EDL_PROBE = (toggle) => {
  if (toggle) document.getElementById('edl').click();
  const px = window.__ptzPixels();
  const prev = window.__edlPrev;
  window.__edlPrev = px;
  let hash = 0x811c9dc5, darker = 0, lighter = 0;
  for (let i = 0; i < px.length; i += 4) {
    hash = Math.imul(hash ^ (px[i] | px[i + 1] << 8 | px[i + 2] << 16), 16777619) >>> 0;
    if (!prev) continue;
    const sum = px[i] + px[i + 1] + px[i + 2], before = prev[i] + prev[i + 1] + prev[i + 2];
    if (sum < before - 30) darker++;
    if (sum > before + 30) lighter++;
  }
  const lit = window.__ptzLitPixels().litPixels;
  return { hash, darker, lighter, lit, checked: document.getElementById('edl').checked };
};

test('viewer: eye-dome lighting only darkens the splats, and the box and ?edl=0 turn it off', { timeout: 60000 }, async () => {
  const src = `../models/out/${model(DEFAULT_MODEL).file}`;   // a demo model: present without ../shared too
  const page = await newPage(browser);
  let off;
  try {
    await page.goto(`${base}web/index.html?test&src=${src}`);
    assert.equal(await settle(page), 'done', JSON.stringify(await page.evaluate(() => window.__ptz)));
    const on = await page.evaluate(EDL_PROBE, false);
    assert.equal(on.checked, true, 'edge shading is on by default');
    off = await page.evaluate(EDL_PROBE, true);
    assert.equal(off.checked, false);
    assert.notEqual(off.hash, on.hash, 'turning the shading off changed nothing');
    // Against the plain splats, the shaded image is darker in places and lighter nowhere:
    // the background and every splat's colour are kept, only multiplied by the shade.
    assert.equal(off.darker, 0, `${off.darker} pixels are darker without the shading`);
    assert.ok(off.lighter > 0.03 * off.lit, `only ${off.lighter} of ${off.lit} lit pixels were darkened by the shading`);
    assert.ok(Math.abs(on.lit - off.lit) < 0.05 * off.lit, `lit pixels ${off.lit} plain, ${on.lit} shaded: the shading moved the outline`);
    const again = await page.evaluate(EDL_PROBE, true);
    assert.equal(again.hash, on.hash, 'turned on again, the shading draws the same image');
    await page.screenshot({ path: path.join(ARTIFACTS, `viewer-edl-${DEFAULT_MODEL}.png`) });
    assert.deepEqual(page.problems, []);
  } finally {
    await page.close();
  }
  const plain = await newPage(browser);
  try {
    await plain.goto(`${base}web/index.html?test&edl=0&src=${src}`);
    assert.equal(await settle(plain), 'done');
    const r = await plain.evaluate(EDL_PROBE, false);
    assert.equal(r.checked, false, '?edl=0 leaves the box unticked');
    assert.equal(r.hash, off.hash, '?edl=0 draws the same image as the box turned off');
    assert.deepEqual(plain.problems, []);
  } finally {
    await plain.close();
  }
});

test('viewer loads every model with the right point count', { timeout: 180000 }, async () => {
  const page = await newPage(browser);
  try {
    await page.goto(`${base}web/index.html?test`);
    await settle(page);
    for (const m of index.models) {
      const r = await page.evaluate((url) => window.__ptzLoad(url).then((s) => ({ ...s })), `../models/out/${m.file}`);
      assert.equal(r.state, 'done', `${m.name}: ${r.error}`);
      assert.equal(r.points, m.points, m.name);
      // Not blank (degenerate models such as synth-line cover few pixels, so the bar is low here).
      assert.ok(r.litPixels > 200, `${m.name}: only ${r.litPixels} pixels lit`);
      await page.screenshot({ path: path.join(ARTIFACTS, `viewer-${m.name}.png`) });
    }
    assert.deepEqual(page.problems, []);
  } finally {
    await page.close();
  }
});

test('viewer: the model picker lists models/out/index.json, loads the model picked and puts it in the URL', { timeout: 60000 }, async () => {
  const page = await newPage(browser);
  try {
    await page.goto(`${base}web/index.html?test`);
    assert.equal(await settle(page), 'done');
    const picker = page.locator('#model');
    await picker.waitFor({ state: 'visible' });
    const options = await picker.locator('option').evaluateAll((os) => os.map((o) => ({ value: o.value, text: o.textContent })));
    assert.deepEqual(options.map((o) => o.value), ['', ...index.models.map((m) => `../models/out/${m.file}`)]);
    assert.equal(await picker.inputValue(), `../models/out/${model(DEFAULT_MODEL).file}`, 'the default model is shown as picked');
    const m = index.models.find((x) => x.name !== DEFAULT_MODEL);
    assert.match(options.find((o) => o.value.endsWith(m.file)).text, new RegExp(`^${m.name} \\(${m.points.toLocaleString('en-US')} points\\)$`));
    await picker.selectOption(`../models/out/${m.file}`);
    await page.waitForFunction((src) => window.__ptz.state === 'done' && window.__ptz.src === src, `../models/out/${m.file}`);
    const r = await page.evaluate(() => ({ ...window.__ptz }));
    assert.equal(r.points, m.points);
    assert.equal(new URL(page.url()).searchParams.get('src'), `../models/out/${m.file}`);
    assert.ok(new URL(page.url()).searchParams.has('test'), 'other parameters are kept');
    // A file from elsewhere shows as "other file".
    const other = await page.evaluate((url) => window.__ptzLoad(url).then((st) => ({ ...st })), `../models/out/${m.file}?copy`);
    assert.equal(other.state, 'done');
    assert.equal(await picker.inputValue(), '');
    assert.deepEqual(page.problems, []);
  } finally {
    await page.close();
  }
  // Served without the index (as an embedder might): no picker, the viewer works as before.
  const bare = await newPage(browser);
  try {
    await bare.route('**/models/out/index.json', (route) => route.fulfill({ status: 404, body: 'not here' }));
    await bare.goto(`${base}web/index.html?test`);
    assert.equal(await settle(bare), 'done');
    assert.equal(await bare.evaluate(() => window.__ptz.points), model(DEFAULT_MODEL).points);
    assert.equal(await bare.locator('#model').isVisible(), false);
    assert.deepEqual(bare.problems.filter((p) => !/404/.test(p)), []);
  } finally {
    await bare.close();
  }
});

test('viewer shows errors for corrupt and missing files, then loads a good file', { timeout: 60000 }, async () => {
  const good = fs.readFileSync(path.join(ROOT, 'models/out', model(DEFAULT_MODEL).file));
  const corrupt = Buffer.from(good);
  for (let i = Math.floor(corrupt.length / 3); i < corrupt.length; i += 97) corrupt[i] ^= 0x5a;
  const page = await newPage(browser);
  const fake = (pathname, body) => page.route((url) => url.pathname === pathname,
    (route) => route.fulfill({ body, contentType: 'application/octet-stream' }));
  await fake('/test/corrupt.ptz', corrupt);
  await fake('/test/truncated.ptz', good.subarray(0, good.length >> 1));
  await fake('/test/garbage.ptz', Buffer.from('this is not a point cloud'));
  try {
    await page.goto(`${base}web/index.html?test&src=/test/corrupt.ptz`);
    assert.equal(await settle(page), 'error');
    let r = await page.evaluate(() => ({ ...window.__ptz }));
    assert.equal(r.state, 'error');
    assert.match(r.error, /^THREE\.PTZLoader: ./);
    assert.ok(await page.locator('#error').isVisible(), 'the error banner is visible');
    assert.equal(await page.locator('#error').textContent(), r.error);
    await page.screenshot({ path: path.join(ARTIFACTS, 'viewer-error.png') });

    for (const url of ['/test/truncated.ptz', '/test/garbage.ptz', '/models/out/does-not-exist.ptz']) {
      r = await page.evaluate((u) => window.__ptzLoad(u).then((s) => ({ ...s })), url);
      assert.equal(r.state, 'error', url);
      assert.ok(r.error.length > 10, `${url}: message "${r.error}"`);
      assert.equal(await page.title(), 'error');
    }
    assert.match(r.error, /404/);

    // The worker survived: a good file still decodes and the banner goes away.
    r = await page.evaluate(() => window.__ptzLoad('../models/out/bunny-scan00.ptz').then((s) => ({ ...s })));
    assert.equal(r.state, 'done', r.error);
    assert.equal(r.points, model(DEFAULT_MODEL).points);
    assert.equal(await page.title(), 'done');
    assert.equal(await page.locator('#error').isVisible(), false);
    // A failure after it takes that cloud off the screen: left there, it would pass
    // for the file that failed.
    assert.ok((await page.evaluate(() => window.__ptzLitPixels().litPixels)) > 0);
    r = await page.evaluate(() => window.__ptzLoad('/test/garbage.ptz').then((s) => ({ ...s })));
    assert.equal(r.state, 'error');
    assert.equal(await page.evaluate(() => window.__ptzLitPixels().litPixels), 0);
    // The only console errors allowed are the browser's own log line for the 404.
    assert.deepEqual(page.problems.filter((p) => !/404/.test(p)), []);
  } finally {
    await page.close();
  }
});

test('viewer loads files from the file input and from drag and drop', { timeout: 60000 }, async () => {
  const small = [...index.models].sort((a, b) => a.bytes - b.bytes)[0];
  const other = index.models.find((m) => m.name !== small.name);
  const page = await newPage(browser);
  try {
    await page.goto(`${base}web/index.html?test`);
    await settle(page);
    await page.evaluate(() => { document.title = 'loading'; });
    await page.setInputFiles('#file', path.join(ROOT, 'models/out', other.file));
    await settle(page);
    let r = await page.evaluate(() => ({ ...window.__ptz }));
    assert.equal(r.state, 'done', r.error);
    assert.equal(r.points, other.points);
    assert.equal(r.src, other.file);

    const bytes = [...fs.readFileSync(path.join(ROOT, 'models/out', small.file))];
    const dataTransfer = await page.evaluateHandle(({ bytes, name }) => {
      const dt = new DataTransfer();
      dt.items.add(new File([new Uint8Array(bytes)], name));
      return dt;
    }, { bytes, name: small.file });
    await page.evaluate(() => { document.title = 'loading'; });
    await page.dispatchEvent('body', 'drop', { dataTransfer });
    await settle(page);
    r = await page.evaluate(() => ({ ...window.__ptz }));
    assert.equal(r.state, 'done', r.error);
    assert.equal(r.points, small.points);
    assert.equal(r.bytes, small.bytes);
    assert.deepEqual(page.problems, []);
  } finally {
    await page.close();
  }
});

test('PTZLoader: loadAsync, parseAsync, worker pool, bounds, errors, dispose', { timeout: 90000 }, async () => {
  const page = await newPage(browser);
  try {
    await page.goto(`${base}web/index.html?test`);
    await settle(page);
    const models = index.models.map((m) => ({ name: m.name, url: `/models/out/${m.file}`, points: m.points }));
    const r = await page.evaluate(async (models) => {
      const { PTZLoader } = await import('/web/PTZLoader.js');
      const loader = new PTZLoader().setDecoderPath('/web/lib/').setWorkerLimit(2);
      const out = { models: [] };
      // All at once: the pool must spread them over two workers and keep the accounting right.
      const geometries = await Promise.all(models.map((m) => loader.loadAsync(m.url)));
      out.workers = loader.workerPool.length;
      out.taskLoadAfter = loader.taskLoad;
      geometries.forEach((g, i) => {
        const p = g.attributes.position.array;
        const box = g.boundingBox, s = g.boundingSphere;
        let outside = 0, outsideSphere = 0;
        for (let k = 0; k < p.length; k += 3) {
          if (p[k] < box.min.x || p[k] > box.max.x || p[k + 1] < box.min.y || p[k + 1] > box.max.y ||
              p[k + 2] < box.min.z || p[k + 2] > box.max.z) outside++;
          const dx = p[k] - s.center.x, dy = p[k + 1] - s.center.y, dz = p[k + 2] - s.center.z;
          if (dx * dx + dy * dy + dz * dz > s.radius * s.radius * (1 + 1e-6)) outsideSphere++;
        }
        // Tight box: computing it from the floats gives (almost) the same one.
        const exact = g.clone(); exact.computeBoundingBox();
        const slack = exact.boundingBox.min.distanceTo(box.min) + exact.boundingBox.max.distanceTo(box.max);
        const ud = g.userData.ptz;
        out.models.push({
          name: models[i].name, count: g.attributes.position.count, itemSize: g.attributes.position.itemSize,
          isFloat32: p instanceof Float32Array, outside, outsideSphere, slack, step: ud.step,
          ud: { count: ud.count, bits: ud.bits, origin: ud.origin, decodeMs: ud.decodeMs, parts: ud.parts },
        });
      });

      const errorOf = (p) => p.then(() => 'resolved', (e) => String(e.message));
      const garbage = new TextEncoder().encode('definitely not a ptz file').buffer;
      out.garbage = await errorOf(loader.parseAsync(garbage));
      out.detached = garbage.byteLength;   // the buffer was transferred to the worker
      out.again = await errorOf(loader.parseAsync(new ArrayBuffer(0)));
      out.missing = await errorOf(loader.loadAsync('/models/out/nope.ptz'));
      out.notBuffer = await errorOf(loader.parseAsync('nope'));
      // parse() with callbacks, after the errors: the workers still work.
      const buf = await (await fetch(models[0].url)).arrayBuffer();
      out.callbackCount = await new Promise((resolve, reject) => loader.parse(buf, (g) => resolve(g.attributes.position.count), reject));
      // Grid coordinates through the same workers.
      const qbuf = await (await fetch(models[0].url)).arrayBuffer();
      const q = await loader.decodeQuantized(qbuf);
      out.gridLength = q.grid.length; out.gridIsU32 = q.grid instanceof Uint32Array;
      loader.dispose();
      out.workersAfterDispose = loader.workerPool.length;
      return out;
    }, models);

    assert.equal(r.workers, 2);
    assert.deepEqual(r.taskLoadAfter, [0, 0]);
    for (const [i, g] of r.models.entries()) {
      assert.equal(g.count, models[i].points, g.name);
      assert.equal(g.ud.count, models[i].points, g.name);
      assert.equal(g.itemSize, 3);
      assert.ok(g.isFloat32);
      assert.equal(g.outside, 0, `${g.name}: points outside boundingBox`);
      assert.equal(g.outsideSphere, 0, `${g.name}: points outside boundingSphere`);
      assert.ok(g.slack < 0.01 * g.step + 1e-9, `${g.name}: box slack ${g.slack}`);
      assert.equal(g.ud.origin.length, 3);
      assert.ok(g.ud.bits >= 4 && g.ud.bits <= 21);
    }
    assert.match(r.garbage, /^THREE\.PTZLoader: ./);
    assert.equal(r.detached, 0);
    assert.match(r.again, /^THREE\.PTZLoader: .*(empty|transferred)/);
    assert.match(r.missing, /^THREE\.PTZLoader: .*404/);
    assert.match(r.notBuffer, /^THREE\.PTZLoader: .*ArrayBuffer/);
    assert.equal(r.callbackCount, models[0].points);
    assert.equal(r.gridLength, models[0].points * 3);
    assert.ok(r.gridIsU32);
    assert.equal(r.workersAfterDispose, 0);
    assert.deepEqual(page.problems.filter((p) => !/404/.test(p)), []);
  } finally {
    await page.close();
  }
});

test('PTZLoader: an aborted download, dispose() at any moment, bad input and a new decoder folder all settle with a clear error', { timeout: 90000 }, async () => {
  const page = await newPage(browser);
  const glue = fs.readFileSync(path.join(ROOT, 'web/lib/ptz_decoder.js'));
  // A folder whose glue is there but whose .wasm is not.
  await page.route((url) => url.pathname === '/nowasm/ptz_decoder.js',
    (route) => route.fulfill({ body: glue, contentType: 'text/javascript' }));
  try {
    await page.goto(`${base}web/index.html?test`);
    await settle(page);
    const url = `/models/out/${model(DEFAULT_MODEL).file}`;
    const r = await page.evaluate(async (url) => {
      const THREE = await import('three');
      const { PTZLoader } = await import('/web/PTZLoader.js');
      const errorOf = (p) => p.then(() => 'resolved', (e) => String(e && e.message));
      const fetchBytes = async () => (await fetch(url)).arrayBuffer();
      const out = {};

      // An aborted download: a DOMException, whose message cannot be rewritten.
      const manager = new THREE.LoadingManager();
      const aborted = new PTZLoader(manager).setDecoderPath('/web/lib/');
      const abortedLoad = errorOf(aborted.loadAsync(url));
      manager.abort();
      out.aborted = await Promise.race([abortedLoad, new Promise((r) => setTimeout(() => r('pending'), 5000))]);
      aborted.dispose();

      // dispose() in the same tick as parseAsync(): rejected, not pending for ever; the
      // buffer was never sent, so another loader can still decode it.
      const buffer = await fetchBytes();
      const early = new PTZLoader().setDecoderPath('/web/lib/');
      const parse = errorOf(early.parseAsync(buffer));
      early.dispose();
      out.disposedParse = await Promise.race([parse, new Promise((r) => setTimeout(() => r('pending'), 5000))]);
      const other = new PTZLoader().setDecoderPath('/web/lib/');
      out.reused = (await other.parseAsync(buffer)).attributes.position.count;

      // dispose() while downloading: rejected, and no worker started for it afterwards.
      const downloading = new PTZLoader().setDecoderPath('/web/lib/');
      const load = errorOf(downloading.loadAsync(url));
      downloading.dispose();
      out.disposedLoad = await load;
      out.poolAfterLoad = downloading.workerPool.length;

      // decodeQuantized() checks its input as parseAsync() does.
      out.typedArray = await errorOf(other.decodeQuantized(new Uint8Array(8)));
      try { out.nullInput = await errorOf(other.decodeQuantized(null)); } catch (e) { out.nullInput = `threw ${e.message}`; }
      out.taskLoad = other.taskLoad;

      // A new decoder folder: the running worker retires, the next one loads both files
      // from the new folder (a missing .wasm is named, with its HTTP status).
      other.setDecoderPath('/nowasm/');
      out.poolAfterPath = other.workerPool.length;
      out.noWasm = await errorOf(other.parseAsync(await fetchBytes()));
      other.setDecoderPath('/web/lib/');
      out.back = (await other.parseAsync(await fetchBytes())).attributes.position.count;
      out.workers = (await other.parseAsync(await fetchBytes())).userData.ptz.workers;

      // The fetch options of Loader reach the FileLoader.
      let seen = null;
      const original = THREE.FileLoader.prototype.load;
      THREE.FileLoader.prototype.load = function (...args) { seen = { cache: this.cache, priority: this.priority }; return original.apply(this, args); };
      try {
        await other.setCache('no-store').setPriority('low').loadAsync(url);
      } finally {
        THREE.FileLoader.prototype.load = original;
      }
      out.fetchOptions = seen;
      other.dispose();
      return out;
    }, url);
    assert.match(r.aborted, /^THREE\.PTZLoader: ./);
    assert.equal(r.disposedParse, 'THREE.PTZLoader: disposed');
    assert.equal(r.reused, model(DEFAULT_MODEL).points);
    assert.equal(r.disposedLoad, 'THREE.PTZLoader: disposed');
    assert.equal(r.poolAfterLoad, 0);
    assert.match(r.typedArray, /^THREE\.PTZLoader: decodeQuantized\(\) expects an ArrayBuffer/);
    assert.match(r.nullInput, /^THREE\.PTZLoader: decodeQuantized\(\) expects an ArrayBuffer/);
    assert.ok(r.taskLoad.every((x) => x === 0), JSON.stringify(r.taskLoad));
    assert.equal(r.poolAfterPath, 0);
    assert.match(r.noWasm, /^THREE\.PTZLoader: cannot load the decoder .*\/nowasm\/ptz_decoder\.wasm: HTTP 404/);
    assert.equal(r.back, model(DEFAULT_MODEL).points);
    assert.equal(r.workers, 1);
    assert.deepEqual(r.fetchOptions, { cache: 'no-store', priority: 'low' });
    assert.deepEqual(page.problems.filter((p) => !/404|abort/i.test(p)), []);
  } finally {
    await page.close();
  }
});

test('viewer without WebGL shows an error instead of a blank page', { timeout: 60000 }, async () => {
  const noGL = await launch(['--disable-3d-apis']);
  try {
    const page = await newPage(noGL);
    await page.goto(`${base}web/index.html?test`);
    assert.equal(await settle(page), 'error');
    assert.ok(await page.locator('#error').isVisible(), 'the error banner is visible');
    assert.match(await page.locator('#error').textContent(), /WebGL/);
  } finally {
    await noGL.close();
  }
});

test('embed.html, the minimal PTZLoader page: draws the file it is given and shows a failed load as text', { timeout: 60000 }, async () => {
  const m = model(DEFAULT_MODEL);
  const page = await newPage(browser);
  try {
    await page.goto(`${base}web/embed.html?src=/models/out/${m.file}`);
    assert.equal(await settle(page), 'done', JSON.stringify(await page.evaluate(() => window.__embed)));
    const r = await page.evaluate(() => window.__embed);
    assert.equal(r.points, m.points);
    assert.equal(r.ptz.count, m.points);
    assert.ok(r.radius > 0);
    // The frame the page's animation loop has just drawn: a callback queued now runs
    // after the loop's in the next frame, before the buffer is shown and cleared.
    const lit = await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => {
      const gl = document.querySelector('canvas').getContext('webgl2');
      const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
      const px = new Uint8Array(w * h * 4);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
      let n = 0;  // pixels that are not the background, 0x101418
      for (let i = 0; i < px.length; i += 4) {
        if (Math.abs(px[i] - 0x10) + Math.abs(px[i + 1] - 0x14) + Math.abs(px[i + 2] - 0x18) > 24) n++;
      }
      resolve({ lit: n, total: w * h });
    })));
    assert.ok(lit.lit > 0.02 * lit.total, `only ${lit.lit} of ${lit.total} pixels lit`);
    assert.ok(lit.lit < 0.9 * lit.total, `${lit.lit} of ${lit.total} pixels lit: a blob?`);
    assert.equal(await page.locator('#error').textContent(), '');
    await page.screenshot({ path: path.join(ARTIFACTS, 'embed.png') });
    assert.deepEqual(page.problems, []);
  } finally {
    await page.close();
  }
  const missing = await newPage(browser);
  try {
    await missing.goto(`${base}web/embed.html?src=/models/out/no-such-file.ptz`);
    assert.equal(await settle(missing), 'error');
    assert.match(await missing.locator('#error').textContent(), /^THREE\.PTZLoader: .*404/);
  } finally {
    await missing.close();
  }
});

test('PTZLoader: a file of several chunks is spread over the pool and joins to exactly the one-worker result', { timeout: 90000 }, async () => {
  assert.ok(hasNative(), 'the native CLI makes the chunked file');
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ptz-split-'));
  const file = path.join(dir, 'sheet.ptz');
  execFileSync(ptzBin(), ['encode', '-q', '--chunk-points', '20000', path.join(ROOT, 'models', 'src', 'synth-wavy-sheet.ply'), '-o', file]);
  const bytes = [...fs.readFileSync(file)];
  fs.rmSync(dir, { recursive: true, force: true });
  const page = await newPage(browser);
  try {
    await page.goto(`${base}web/index.html?test`);
    await settle(page);
    const r = await page.evaluate(async (bytes) => {
      const { PTZLoader } = await import('/web/PTZLoader.js');
      const buffer = () => new Uint8Array(bytes).buffer;
      const one = new PTZLoader().setDecoderPath('/web/lib/').setWorkerLimit(1);
      const three = new PTZLoader().setDecoderPath('/web/lib/').setWorkerLimit(3);
      const g1 = await one.parseAsync(buffer());
      const g3 = await three.parseAsync(buffer());
      const q1 = await one.decodeQuantized(buffer());
      const q3 = await three.decodeQuantized(buffer());
      const same = (a, b) => a.length === b.length && a.every((v, i) => v === b[i]);
      const out = {
        count1: g1.attributes.position.count, count3: g3.attributes.position.count,
        samePositions: same(g1.attributes.position.array, g3.attributes.position.array),
        sameGrid: same(q1.grid, q3.grid), gridIsU32: q3.grid instanceof Uint32Array,
        box1: [g1.boundingBox.min.toArray(), g1.boundingBox.max.toArray()],
        box3: [g3.boundingBox.min.toArray(), g3.boundingBox.max.toArray()],
        workers1: g1.userData.ptz.workers, workers3: g3.userData.ptz.workers, pool3: three.workerPool.length,
        chunks: g3.userData.ptz.chunks, predictors1: g1.userData.ptz.predictors, predictors3: g3.userData.ptz.predictors,
        taskLoad3: three.taskLoad,
      };
      // A damaged chunk fails the whole load, with the decoder's message.
      const bad = new Uint8Array(bytes);
      bad[bad.length - 10] ^= 0x20;
      out.bad = await three.parseAsync(bad.buffer).then(() => 'resolved', (e) => String(e.message));
      one.dispose();
      three.dispose();
      return out;
    }, bytes);
    assert.equal(r.chunks, 6);
    assert.equal(r.count1, 120000);
    assert.equal(r.count3, 120000);
    assert.ok(r.samePositions, 'split positions differ from one worker');
    assert.ok(r.sameGrid, 'split grid differs from one worker');
    assert.ok(r.gridIsU32);
    assert.deepEqual(r.box3, r.box1);
    assert.deepEqual(r.predictors3, r.predictors1);
    assert.equal(r.workers1, 1);   // one worker says so too
    assert.equal(r.workers3, 3);
    assert.equal(r.pool3, 3);
    assert.deepEqual(r.taskLoad3, [0, 0, 0]);
    assert.match(r.bad, /^THREE\.PTZLoader: .*checksum/);
    assert.deepEqual(page.problems, []);
  } finally {
    await page.close();
  }
});

test('PTZLoader.preload(): one worker loads and warms up the decoder before any file, then takes the first load', { timeout: 60000 }, async () => {
  const page = await newPage(browser);
  try {
    await page.goto(`${base}web/index.html?test`);
    await settle(page);
    const model = index.models[0];
    const r = await page.evaluate(async (url) => {
      const { PTZLoader } = await import('/web/PTZLoader.js');
      const loader = new PTZLoader().setDecoderPath('/web/lib/').setWorkerLimit(4);
      loader.preload();
      const out = { workersAfterPreload: loader.workerPool.length };
      // The worker says when its warm-up is done, with the points it decoded.
      out.ready = await new Promise((resolve) => loader.workerPool[0].addEventListener('message', (e) => {
        if (e.data.type === 'ready') resolve(e.data);
      }));
      const g = await loader.loadAsync(url);
      out.count = g.attributes.position.count;
      out.workersAfterLoad = loader.workerPool.length;   // the idle, warm worker took it
      loader.dispose();
      return out;
    }, `/models/out/${model.file}`);
    assert.equal(r.workersAfterPreload, 1);
    assert.equal(r.ready.warmUpPoints, 12 * 2304);
    assert.equal(r.count, model.points);
    assert.equal(r.workersAfterLoad, 1);
    assert.deepEqual(page.problems, []);
  } finally {
    await page.close();
  }
});

test('speed page decodes every model and reports a table', { timeout: 180000 }, async () => {
  const page = await newPage(browser, { width: 1200, height: 900 });
  try {
    await page.goto(`${base}web/speed.html?runs=3&warmup=1`);
    const title = await settle(page, 150000);
    const speed = await page.evaluate(() => window.__speed);
    assert.equal(title, 'done', speed.error);
    assert.equal(speed.models.length, index.models.length);
    const pre = JSON.parse(await page.locator('#result').textContent());
    assert.equal(pre.models.length, index.models.length);
    for (const [i, m] of speed.models.entries()) {
      const expected = index.models[i];
      assert.equal(m.name, expected.name);
      assert.equal(m.points, expected.points);
      assert.equal(m.ptz.times.length, 3);
      assert.ok(m.ptz.medianMs > 0 && m.ptz.mpps > 0, JSON.stringify(m.ptz));
      if (expected.drc) {
        assert.ok(m.draco && !m.draco.error, `${m.name}: draco ${m.draco?.error}`);
        assert.equal(m.draco.points, m.points, `${m.name}: Draco point count`);
        assert.ok(m.draco.mpps > 0);
      }
    }
    assert.equal(await page.locator('#rows tr').count(), index.models.length);
    await page.screenshot({ path: path.join(ARTIFACTS, 'speed.png'), fullPage: true });
    fs.writeFileSync(path.join(ARTIFACTS, 'speed-browser.json'), JSON.stringify(speed, null, 2) + '\n');
    assert.deepEqual(page.problems, []);
  } finally {
    await page.close();
  }
});
