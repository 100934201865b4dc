/* ptz decoder worker (classic worker: importScripts works here and in every browser).
 *
 * Messages in:
 *   {type: 'init', decoderPath}            folder (absolute URL) holding ptz_decoder.js + .wasm;
 *                                          loads and warms up the decoder at once
 *   {type: 'decode', id, buffer, quantized, chunks}  buffer: ArrayBuffer of a .ptz file (transferred);
 *                                          chunks (optional): [first, count], decode only those
 *   {type: 'bench', id, buffer, runs, warmup}  decode `warmup + runs` times, report per-run ms
 * Messages out (every request gets exactly one answer, the worker never dies on bad input):
 *   {type: 'ready', warmUpPoints}          once the decoder is loaded and warmed up (no id)
 *   {type: 'decode', id, positions | grid, info, decodeMs, copyMs}  arrays transferred
 *   {type: 'bench', id, times, count, info}
 *   {type: 'error', id, message}
 */
'use strict';

let decoderPath = null;
let modulePending = null;

function getModule() {
  if (modulePending) return modulePending;
  modulePending = new Promise((resolve, reject) => {
    if (!decoderPath) throw new Error('worker not initialised (no decoder path)');
    const glue = new URL('ptz_decoder.js', decoderPath).href;
    if (typeof self.PTZModule !== 'function') {
      try {
        importScripts(glue);
      } catch (e) {
        throw new Error(`cannot load the decoder script ${glue}: ${e && e.message || e}`);
      }
    }
    // The classic glue would look for the .wasm next to this worker script; point it at its own folder.
    self.PTZModule({
      locateFile: (file) => new URL(file, decoderPath).href,
      print: () => {},
      printErr: (text) => console.warn('ptz decoder:', text),
    }).then((m) => {
      // Decode the module's built-in small scan a few times (about 20 ms) so that the
      // browser has optimised the decoder before the first real file arrives: 'init'
      // starts this while that file downloads, and the first decode takes about half
      // as long (wasm/bindings.cpp, warmUp).  0 means the warm-up itself failed,
      // which only costs that speed.
      const warmUpPoints = m.warmUp();
      if (warmUpPoints === 0) console.warn('ptz decoder: warm-up failed');
      self.postMessage({ type: 'ready', warmUpPoints });
      resolve(m);
    }, (e) => {
      // Emscripten only says the bytes were empty or bad: ask for the .wasm again to
      // say which URL failed and how (a 404 shows up as "BufferSource argument is empty").
      const wasm = new URL('ptz_decoder.wasm', decoderPath).href;
      const why = `${e && e.message || e}`;
      fetch(wasm).then(
        (r) => (r.ok ? `cannot instantiate the decoder ${wasm}: ${why}` : `cannot load the decoder ${wasm}: HTTP ${r.status}`),
        (f) => `cannot load the decoder ${wasm}: ${f && f.message || f}`,
      ).then((message) => reject(new Error(message)));
    });
  });
  // A failed start (404, offline, ...) is retried by the next request instead of poisoning the worker.
  modulePending.catch(() => { modulePending = null; });
  return modulePending;
}

function infoOf(result) {
  const info = {};
  for (const key in result) {
    if (key !== 'positions' && key !== 'grid') info[key] = result[key];
  }
  return info;
}

function decodeOnce(m, bytes, quantized, chunks) {
  const t0 = performance.now();
  const result = chunks
    ? (quantized ? m.decodeQuantizedChunks(bytes, chunks[0], chunks[1]) : m.decodeChunks(bytes, chunks[0], chunks[1]))
    : (quantized ? m.decodeQuantized(bytes) : m.decode(bytes));
  const t1 = performance.now();
  if (result.error !== undefined) {
    m.release();
    throw new Error(result.error);
  }
  // The typed array is a view of wasm memory: copy it out, then free the wasm side.
  const array = (quantized ? result.grid : result.positions).slice();
  m.release();
  const t2 = performance.now();
  return { array, info: infoOf(result), decodeMs: t1 - t0, copyMs: t2 - t1 };
}

async function handle(message) {
  const m = await getModule();
  const bytes = new Uint8Array(message.buffer);
  try {
    if (message.type === 'decode') {
      const chunks = message.chunks === undefined ? null : message.chunks;
      if (chunks !== null && !(Array.isArray(chunks) && chunks.length === 2)) throw new Error('chunks must be [first, count]');
      const r = decodeOnce(m, bytes, !!message.quantized, chunks);
      const reply = { type: 'decode', id: message.id, info: r.info, decodeMs: r.decodeMs, copyMs: r.copyMs };
      reply[message.quantized ? 'grid' : 'positions'] = r.array;
      self.postMessage(reply, [r.array.buffer]);
    } else if (message.type === 'bench') {
      const warmup = Math.max(0, message.warmup | 0), runs = Math.max(1, message.runs | 0);
      const times = [];
      let last = null;
      for (let i = 0; i < warmup + runs; i++) {
        const t0 = performance.now();
        last = decodeOnce(m, bytes, false);   // decode + copy out + release, as a real load does
        if (i >= warmup) times.push(performance.now() - t0);
      }
      self.postMessage({ type: 'bench', id: message.id, times, count: last.info.count, info: last.info });
    } else {
      throw new Error(`unknown message type '${message.type}'`);
    }
  } catch (e) {
    // An exception escaping the module (abort, out of memory) leaves it unusable: start afresh next time.
    if (!(e instanceof Error) || e instanceof WebAssembly.RuntimeError || /abort/i.test(e.message)) {
      modulePending = null;
      throw new Error(`decoder aborted: ${e && e.message || e}`);
    }
    throw e;
  }
}

self.onmessage = (event) => {
  const message = event.data || {};
  if (message.type === 'init') {
    decoderPath = message.decoderPath;  // once: PTZLoader gives a new path to new workers
    // Load and warm up the decoder now, not on the first request; a failure here is
    // reported by that request, which retries the load.
    getModule().catch(() => {});
    return;
  }
  handle(message).catch((e) => {
    self.postMessage({ type: 'error', id: message.id, message: String(e && e.message || e) });
  });
};
