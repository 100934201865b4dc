#!/usr/bin/env node
// The README's picture: the viewer (web/index.html) in headless Chromium, showing one
// model of models/out, saved as a PNG.  pngquant, when installed, reduces it to 64
// colours, which keeps the committed file to a few tens of KB.
//
//   node tools/screenshot.mjs [--model bunny] [--size 960x540] [--out docs/viewer.png]
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { launch, newPage, settle } from './browser.mjs';
import { MODELS_OUT, ROOT } from './ptz-node.mjs';
import { serve } from './serve.mjs';

const args = process.argv.slice(2);
let model = 'bunny', size = '960x540', out = path.join(ROOT, 'docs', 'viewer.png');
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--model') model = args[++i];
  else if (args[i] === '--size') size = args[++i];
  else if (args[i] === '--out') out = path.resolve(args[++i]);
  else { console.error('usage: node tools/screenshot.mjs [--model NAME] [--size WxH] [--out FILE.png]'); process.exit(2); }
}
const [width, height] = size.split('x').map(Number);
if (!(width > 0 && height > 0)) { console.error(`screenshot: --size ${size} is not WIDTHxHEIGHT`); process.exit(2); }
if (!fs.existsSync(path.join(MODELS_OUT, `${model}.ptz`))) {
  console.error(`screenshot: models/out/${model}.ptz missing (sh models/build.sh)`);
  process.exit(1);
}

const server = await serve(ROOT, 0);
const browser = await launch();
const raw = `${out}.tmp-${process.pid}.png`;
try {
  const page = await newPage(browser, { width, height });
  await page.goto(`${server.url}web/index.html?src=../models/out/${model}.ptz`);
  if (await settle(page, 60000) !== 'done') throw new Error(`the viewer failed: ${page.problems.join('; ')}`);
  await page.waitForTimeout(300);   // let the last frame settle
  await page.screenshot({ path: raw });
  if (page.problems.length) throw new Error(page.problems.join('; '));
} finally {
  await browser.close();
  server.close();
}
const quant = spawnSync('pngquant', ['64', '--speed', '1', '--force', '--output', out, raw]);
if (quant.error || quant.status !== 0) {
  fs.renameSync(raw, out);
  console.error('screenshot: pngquant not available, the PNG is not reduced (apt-get install pngquant)');
} else {
  fs.rmSync(raw);
}
console.log(`${path.relative(ROOT, out)}: ${fs.statSync(out).size} bytes`);
