#!/usr/bin/env node
// Static file server for the viewer, the speed page and the browser tests.
// Root = the project root, so that web/, models/out/ and node_modules/ are all reachable.
//
//   node tools/serve.mjs [--port N] [--root DIR] [--coi]      (PORT env also works; 0 = free port)
//
// Binds 127.0.0.1 only.  Supports GET/HEAD, single HTTP Range requests (206/416),
// directory -> index.html, 403 on path traversal, and optional cross-origin isolation
// headers (COOP/COEP, needed later for SharedArrayBuffer).  Nothing is compressed:
// .ptz/.drc go out byte for byte, so Content-Length is the real file size.
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const MIME = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.map': 'application/json; charset=utf-8',
  '.txt': 'text/plain; charset=utf-8',
  '.md': 'text/plain; charset=utf-8',
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
  '.jpg': 'image/jpeg',
  '.ico': 'image/x-icon',
  '.wasm': 'application/wasm',
  '.ptz': 'application/octet-stream',
  '.drc': 'application/octet-stream',
  '.bin': 'application/octet-stream',
  '.ply': 'application/octet-stream',
  '.xyz': 'text/plain; charset=utf-8',
};

/** Parses one "bytes=a-b" range against a file of `size` bytes: {start, end} (inclusive), null = ignore, false = 416. */
export function parseRange(header, size) {
  const m = /^bytes=(\d*)-(\d*)$/.exec(header.trim());
  if (!m) return null;                       // multi-range or junk: serve the whole file (allowed by RFC 9110)
  let start, end;
  if (m[1] === '' && m[2] === '') return null;
  if (m[1] === '') {                         // suffix range: last N bytes
    const n = Number(m[2]);
    if (n === 0) return false;
    start = Math.max(0, size - n); end = size - 1;
  } else {
    start = Number(m[1]);
    end = m[2] === '' ? size - 1 : Math.min(Number(m[2]), size - 1);
    if (m[2] !== '' && Number(m[2]) < start) return false;
  }
  if (start >= size || size === 0) return false;
  return { start, end };
}

/**
 * Starts a server. Resolves to the http.Server once listening; `server.url` is its base URL.
 * @param {string} root  directory to serve
 * @param {number} port  0 = any free port
 * @param {{coi?: boolean, host?: string, log?: boolean}} options
 */
export function serve(root, port = 0, { coi = false, host = '127.0.0.1', log = false } = {}) {
  root = fs.realpathSync(path.resolve(root));
  const server = http.createServer((req, res) => {
    const done = (status, headers = {}, body) => {
      res.writeHead(status, headers);
      res.end(req.method === 'HEAD' ? undefined : body);
      if (log) console.log(`${status} ${req.method} ${req.url}`);
    };
    if (req.method !== 'GET' && req.method !== 'HEAD') return done(405, { Allow: 'GET, HEAD' }, 'method not allowed\n');

    let url, rel;
    try {
      url = new URL(req.url, 'http://x');
      rel = decodeURIComponent(url.pathname);
    } catch {
      return done(400, {}, 'bad request\n');
    }
    if (rel.includes('\0')) return done(400, {}, 'bad request\n');
    let file = path.join(root, path.normalize(rel));
    if (file !== root && !file.startsWith(root + path.sep)) return done(403, {}, 'forbidden\n');

    let st;
    try {
      st = fs.statSync(file);
      if (st.isDirectory()) {
        if (!rel.endsWith('/')) return done(301, { Location: url.pathname + '/' + url.search });
        file = path.join(file, 'index.html');
        st = fs.statSync(file);
      }
      // Symlinks must not lead out of the root either.
      const real = fs.realpathSync(file);
      if (real !== root && !real.startsWith(root + path.sep)) return done(403, {}, 'forbidden\n');
    } catch {
      return done(404, { 'Content-Type': 'text/plain; charset=utf-8' }, 'not found\n');
    }
    if (!st.isFile()) return done(403, {}, 'forbidden\n');

    const headers = {
      'Content-Type': MIME[path.extname(file).toLowerCase()] || 'application/octet-stream',
      'Accept-Ranges': 'bytes',
      'Cache-Control': 'no-cache',
      'Last-Modified': st.mtime.toUTCString(),
    };
    if (coi) {
      headers['Cross-Origin-Opener-Policy'] = 'same-origin';
      headers['Cross-Origin-Embedder-Policy'] = 'require-corp';
      headers['Cross-Origin-Resource-Policy'] = 'same-origin';
    }

    let start = 0, end = st.size - 1, status = 200;
    if (req.headers.range) {
      const r = parseRange(req.headers.range, st.size);
      if (r === false) return done(416, { ...headers, 'Content-Range': `bytes */${st.size}` });
      if (r) { ({ start, end } = r); status = 206; headers['Content-Range'] = `bytes ${start}-${end}/${st.size}`; }
    }
    headers['Content-Length'] = String(st.size === 0 ? 0 : end - start + 1);
    res.writeHead(status, headers);
    if (log) console.log(`${status} ${req.method} ${req.url}`);
    if (req.method === 'HEAD' || st.size === 0) return res.end();
    const stream = fs.createReadStream(file, { start, end });
    stream.on('error', () => res.destroy());
    stream.pipe(res);
  });
  return new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(port, host, () => {
      server.url = `http://${host}:${server.address().port}/`;
      resolve(server);
    });
  });
}

const projectRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const args = process.argv.slice(2);
  let port = process.env.PORT !== undefined ? Number(process.env.PORT) : 8080;
  let root = projectRoot, coi = false, quiet = false;
  for (let i = 0; i < args.length; i++) {
    const a = args[i];
    if (a === '--port' || a === '-p') port = Number(args[++i]);
    else if (a.startsWith('--port=')) port = Number(a.slice(7));
    else if (a === '--root') root = args[++i];
    else if (a === '--coi') coi = true;
    else if (a === '--quiet' || a === '-q') quiet = true;
    else if (a === '--help' || a === '-h') {
      console.log('usage: node tools/serve.mjs [--port N] [--root DIR] [--coi] [--quiet]');
      process.exit(0);
    } else { console.error(`serve: unknown argument ${a}`); process.exit(1); }
  }
  if (!Number.isInteger(port) || port < 0 || port > 65535) { console.error('serve: bad port'); process.exit(1); }
  const server = await serve(root, port, { coi, log: !quiet });
  console.log(`serving ${root} at ${server.url}  (viewer: ${server.url}web/index.html, speed: ${server.url}web/speed.html)`);
}
