// tools/serve.mjs: MIME types, Range requests, HEAD, 404/403, directories, COOP/COEP.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { parseRange, serve } from '../../tools/serve.mjs';

let dir, server, coiServer;
const bytes = Buffer.from(Array.from({ length: 1000 }, (_, i) => i & 255));

before(async () => {
  dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ptz-serve-'));
  fs.mkdirSync(path.join(dir, 'sub'));
  fs.writeFileSync(path.join(dir, 'm.ptz'), bytes);
  fs.writeFileSync(path.join(dir, 'd.drc'), bytes.subarray(0, 10));
  fs.writeFileSync(path.join(dir, 'x.wasm'), Buffer.from([0, 97, 115, 109, 1, 0, 0, 0]));
  fs.writeFileSync(path.join(dir, 'a.js'), 'export {};\n');
  fs.writeFileSync(path.join(dir, 'e.txt'), '');
  fs.writeFileSync(path.join(dir, 'sub', 'index.html'), '<!doctype html><title>sub</title>');
  fs.writeFileSync(path.join(os.tmpdir(), 'ptz-serve-outside.txt'), 'secret');
  fs.symlinkSync(path.join(os.tmpdir(), 'ptz-serve-outside.txt'), path.join(dir, 'link.txt'));
  server = await serve(dir, 0);
  coiServer = await serve(dir, 0, { coi: true });
});
after(() => {
  server?.close();
  coiServer?.close();
  fs.rmSync(dir, { recursive: true, force: true });
  fs.rmSync(path.join(os.tmpdir(), 'ptz-serve-outside.txt'), { force: true });
});

/** Raw request (no URL normalisation by a client): resolves {status, headers, body}. */
function request(srv, rawPath, { method = 'GET', headers = {} } = {}) {
  return new Promise((resolve, reject) => {
    const req = http.request({ host: '127.0.0.1', port: srv.address().port, path: rawPath, method, headers }, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(chunks) }));
    });
    req.on('error', reject);
    req.end();
  });
}

test('binds 127.0.0.1 on a free port and exposes its URL', () => {
  assert.equal(server.address().address, '127.0.0.1');
  assert.ok(server.address().port > 0);
  assert.equal(server.url, `http://127.0.0.1:${server.address().port}/`);
});

test('MIME types; .ptz/.drc bytes sent as is, uncompressed', async () => {
  const wasm = await request(server, '/x.wasm');
  assert.equal(wasm.headers['content-type'], 'application/wasm');
  assert.match((await request(server, '/a.js')).headers['content-type'], /^text\/javascript/);
  const ptz = await request(server, '/m.ptz', { headers: { 'Accept-Encoding': 'gzip, br' } });
  assert.equal(ptz.status, 200);
  assert.equal(ptz.headers['content-type'], 'application/octet-stream');
  assert.equal(ptz.headers['content-encoding'], undefined);
  assert.equal(ptz.headers['content-length'], '1000');
  assert.equal(ptz.headers['accept-ranges'], 'bytes');
  assert.ok(ptz.body.equals(bytes));
  assert.equal((await request(server, '/d.drc')).headers['content-type'], 'application/octet-stream');
  const empty = await request(server, '/e.txt');
  assert.equal(empty.status, 200);
  assert.equal(empty.body.length, 0);
});

test('Range requests: 206 with Content-Range, suffix and open ranges, 416 when unsatisfiable', async () => {
  let r = await request(server, '/m.ptz', { headers: { Range: 'bytes=10-19' } });
  assert.equal(r.status, 206);
  assert.equal(r.headers['content-range'], 'bytes 10-19/1000');
  assert.equal(r.headers['content-length'], '10');
  assert.ok(r.body.equals(bytes.subarray(10, 20)));
  r = await request(server, '/m.ptz', { headers: { Range: 'bytes=990-' } });
  assert.equal(r.status, 206);
  assert.ok(r.body.equals(bytes.subarray(990)));
  r = await request(server, '/m.ptz', { headers: { Range: 'bytes=-5' } });
  assert.equal(r.headers['content-range'], 'bytes 995-999/1000');
  assert.ok(r.body.equals(bytes.subarray(995)));
  r = await request(server, '/m.ptz', { headers: { Range: 'bytes=900-5000' } });
  assert.equal(r.headers['content-range'], 'bytes 900-999/1000');
  r = await request(server, '/m.ptz', { headers: { Range: 'bytes=1000-' } });
  assert.equal(r.status, 416);
  assert.equal(r.headers['content-range'], 'bytes */1000');
  r = await request(server, '/m.ptz', { headers: { Range: 'bytes=20-10' } });
  assert.equal(r.status, 416);
  r = await request(server, '/m.ptz', { headers: { Range: 'bytes=0-1,5-6' } });   // multi-range: whole file
  assert.equal(r.status, 200);
  assert.equal(parseRange('bytes=0-0', 1).end, 0);
  assert.equal(parseRange('bytes=-0', 10), false);
  assert.equal(parseRange('items=0-1', 10), null);
});

test('HEAD sends headers only', async () => {
  const r = await request(server, '/m.ptz', { method: 'HEAD' });
  assert.equal(r.status, 200);
  assert.equal(r.headers['content-length'], '1000');
  assert.equal(r.body.length, 0);
  assert.equal((await request(server, '/m.ptz', { method: 'POST' })).status, 405);
});

test('404, no path traversal, no symlinks out of the root, directories serve index.html', async () => {
  assert.equal((await request(server, '/nope.ptz')).status, 404);
  for (const p of ['/../../etc/passwd', '/..%2f..%2fetc%2fpasswd', '/%2e%2e/%2e%2e/etc/passwd', '/sub/../../etc/passwd']) {
    const r = await request(server, p);
    assert.ok([403, 404].includes(r.status), `${p}: ${r.status}`);
    assert.doesNotMatch(r.body.toString(), /root:/);
  }
  assert.equal((await request(server, '/link.txt')).status, 403);
  assert.equal((await request(server, '/bad%zz')).status, 400);
  let r = await request(server, '/sub/');
  assert.equal(r.status, 200);
  assert.match(r.headers['content-type'], /^text\/html/);
  assert.match(r.body.toString(), /<title>sub<\/title>/);
  r = await request(server, '/sub?x=1');
  assert.equal(r.status, 301);
  assert.equal(r.headers.location, '/sub/?x=1');
  assert.equal((await request(server, '/')).status, 404);   // no index.html at the root of this folder
});

test('cross-origin isolation headers only when asked for', async () => {
  const plain = await request(server, '/a.js');
  assert.equal(plain.headers['cross-origin-opener-policy'], undefined);
  const coi = await request(coiServer, '/a.js');
  assert.equal(coi.headers['cross-origin-opener-policy'], 'same-origin');
  assert.equal(coi.headers['cross-origin-embedder-policy'], 'require-corp');
});
