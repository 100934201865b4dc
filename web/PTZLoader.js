import { Box3, BufferAttribute, BufferGeometry, FileLoader, Loader, Sphere, Vector3 } from 'three';

/**
 * A loader for .ptz point clouds, in the style of three's DRACOLoader.
 *
 * Decoding runs in a small pool of Web Workers (web/ptz.worker.js, a classic worker that
 * loads the Emscripten decoder ptz_decoder.js/.wasm).  The result is a BufferGeometry
 * with a `position` attribute relative to the file's origin (float32 stays precise for
 * georeferenced scans); `geometry.userData.ptz` holds the origin and the header fields.
 * Place it in the world with `points.position.fromArray(geometry.userData.ptz.origin)`
 * when the origin is small enough for float32, or keep it relative.
 *
 * ```js
 * const loader = new PTZLoader().setDecoderPath('lib/');
 * const geometry = await loader.loadAsync('bunny.ptz');
 * scene.add(new THREE.Points(geometry, material));
 * loader.dispose();
 * ```
 *
 * Points come out in the codec's spanning-tree order, not the order they were encoded in.
 */
const _taskCache = new WeakMap();

const DEFAULT_DECODER_PATH = new URL('./lib/', import.meta.url).href;
const DEFAULT_WORKER_URL = new URL('./ptz.worker.js', import.meta.url).href;

class PTZLoader extends Loader {
  constructor(manager) {
    super(manager);
    this.decoderPath = DEFAULT_DECODER_PATH;
    this.workerURL = DEFAULT_WORKER_URL;
    this.workerLimit = 4;
    this.workerPool = [];
    this.workerNextTaskID = 1;
    this._generation = 0;   // dispose() counts up: work begun before it is refused
    this._retiredWorkers = new Set();   // out of the pool, finishing their tasks
  }

  /**
   * Folder (URL) holding ptz_decoder.js and ptz_decoder.wasm. Resolved against the page.
   * Workers already started keep the decoder they loaded: they finish their tasks and
   * stop, and new tasks go to workers that load both files from the new folder.
   */
  setDecoderPath(path) {
    const decoderPath = new URL(path.endsWith('/') ? path : path + '/', globalThis.location?.href).href;
    if (decoderPath !== this.decoderPath) this._retireWorkers();
    this.decoderPath = decoderPath;
    return this;
  }

  /** URL of ptz.worker.js, if it is not served next to this module (running workers retire as above). */
  setWorkerURL(url) {
    const workerURL = new URL(url, globalThis.location?.href).href;
    if (workerURL !== this.workerURL) this._retireWorkers();
    this.workerURL = workerURL;
    return this;
  }

  setWorkerLimit(workerLimit) {
    this.workerLimit = Math.max(1, workerLimit | 0);
    return this;
  }

  load(url, onLoad, onProgress, onError = (e) => console.error(e)) {
    const loader = new FileLoader(this.manager);
    loader.setPath(this.path);
    loader.setResponseType('arraybuffer');
    loader.setRequestHeader(this.requestHeader);
    loader.setWithCredentials(this.withCredentials);
    // The fetch options of Loader (three r160 and later), as DRACOLoader passes them on.
    if (typeof loader.setCache === 'function' && this.cache !== undefined) loader.setCache(this.cache);
    if (typeof loader.setPriority === 'function' && this.priority !== undefined) loader.setPriority(this.priority);
    const generation = this._generation;
    this.preload();   // the worker warms up during the download
    loader.load(url, (buffer) => {
      // Disposed while downloading: no new worker for it.
      if (generation !== this._generation) onError(new Error('THREE.PTZLoader: disposed'));
      else this.parse(buffer, onLoad, onError);
    }, onProgress, (e) => {
      // A new Error rather than a prefix written into e: a DOMException (an aborted
      // fetch) has a read-only message, and writing it threw instead of reporting.
      onError(new Error(`THREE.PTZLoader: ${e && e.message !== undefined ? e.message : String(e)}`, { cause: e }));
    });
  }

  // loadAsync() comes from Loader and wraps load().

  /**
   * Decodes a .ptz file. The ArrayBuffer is transferred to a worker (it is detached
   * afterwards); pass `buffer.slice(0)` to keep a copy.
   */
  parse(buffer, onLoad, onError = (e) => console.error(e)) {
    this.decodeGeometry(buffer).then(onLoad).catch(onError);
  }

  parseAsync(buffer) {
    return this.decodeGeometry(buffer);
  }

  /** Decodes to the integer grid coordinates instead: resolves to {grid: Uint32Array, info}. */
  decodeQuantized(buffer) {
    if (!(buffer instanceof ArrayBuffer)) {
      return Promise.reject(new Error('THREE.PTZLoader: decodeQuantized() expects an ArrayBuffer'));
    }
    return this._decode(buffer, true).then((m) => ({ grid: m.grid, info: m.info }));
  }

  decodeGeometry(buffer) {
    if (!(buffer instanceof ArrayBuffer)) {
      return Promise.reject(new Error('THREE.PTZLoader: parse() expects an ArrayBuffer'));
    }
    // A buffer can be transferred only once: decoding it again returns the same task.
    if (_taskCache.has(buffer)) return _taskCache.get(buffer);
    const pending = this._decode(buffer, false).then((message) => this._createGeometry(message));
    _taskCache.set(buffer, pending);
    // A task refused before its buffer was sent (the loader was disposed) may be asked again.
    pending.catch(() => {
      if (buffer.byteLength > 0 && _taskCache.get(buffer) === pending) _taskCache.delete(buffer);
    });
    return pending;
  }

  // One task; or, for a file of several chunks (ptz cuts clouds of over a million
  // points) and a pool of several workers, one task per worker, each over a run of
  // the chunks with about the same number of points, joined in chunk order.  Each
  // worker gets its own copy of the file: workers share no memory.
  _decode(buffer, quantized) {
    const split = this.workerLimit > 1 ? chunkRanges(buffer, this.workerLimit) : null;  // callers checked the buffer
    if (!split) return this._runTask(buffer, quantized ? { quantized: true } : {});
    const { ranges, points } = split;
    const copies = ranges.map((_, i) => (i === ranges.length - 1 ? buffer : buffer.slice(0)));
    const tasks = ranges.map((chunks, i) => this._runTask(copies[i], { quantized, chunks }));
    // The joined array is made while the workers decode (once they have their
    // messages): a fresh array's pages are touched as it is zeroed, which costs as
    // much as copying into it.
    const joined = new Promise((resolve) => setTimeout(resolve, 0))
      .then(() => (quantized ? new Uint32Array(points * 3) : new Float32Array(points * 3)));
    return Promise.all([joined, ...tasks]).then(([array, ...parts]) => joinParts(parts, quantized, array));
  }

  _runTask(buffer, options) {
    if (buffer.byteLength === 0) {
      return Promise.reject(new Error('THREE.PTZLoader: empty or already transferred buffer'));
    }
    const taskID = this.workerNextTaskID++;
    const taskCost = buffer.byteLength;
    const generation = this._generation;
    let worker;
    const pending = this._getWorker(taskID, taskCost).then((w) => {
      worker = w;
      // dispose() may have run between the two: its workers are gone.
      if (generation !== this._generation) throw new Error('THREE.PTZLoader: disposed');
      return new Promise((resolve, reject) => {
        worker._callbacks[taskID] = { resolve, reject };
        worker.postMessage({ type: 'decode', id: taskID, buffer, ...options }, [buffer]);
      });
    });
    pending.catch(() => true).then(() => {
      if (worker) this._releaseTask(worker, taskID);
    });
    return pending;
  }

  _createGeometry({ positions, info, decodeMs, copyMs }) {
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(positions, 3));

    // Bounds come from the decoder's integer min/max, so no pass over the floats here.
    // The sphere around the box is conservative (not minimal), which culling and framing tolerate.
    const pad = info.step * 1e-3;
    const box = new Box3(
      new Vector3().fromArray(info.bounds.min).subScalar(pad),
      new Vector3().fromArray(info.bounds.max).addScalar(pad));
    geometry.boundingBox = box;
    geometry.boundingSphere = box.isEmpty() || info.count === 0
      ? new Sphere(new Vector3(), 0)
      : box.getBoundingSphere(new Sphere());

    geometry.userData.ptz = { workers: 1, ...info, decodeMs, copyMs };
    return geometry;
  }

  /**
   * Starts a worker now, as DRACOLoader.preload() does: it loads the decoder and warms
   * it up (a small built-in scan, about 20 ms) while the page is still fetching, which
   * about halves the first decode.  load() calls it before its download starts.
   */
  preload() {
    if (this.workerPool.length === 0) this._spawnWorker();
    return this;
  }

  _spawnWorker() {
    const worker = new Worker(this.workerURL);   // classic worker: importScripts is available
    worker._callbacks = {};
    worker._taskCosts = {};
    worker._taskLoad = 0;
    worker.postMessage({ type: 'init', decoderPath: this.decoderPath });
    worker.onmessage = (e) => {
      const message = e.data;
      const callback = worker._callbacks[message.id];
      if (!callback) return;
      if (message.type === 'error') callback.reject(new Error(`THREE.PTZLoader: ${message.message}`));
      else callback.resolve(message);
    };
    worker.onerror = (e) => {
      // The worker script itself failed (404, syntax error): fail its tasks, drop it from the pool.
      e.preventDefault?.();
      const error = new Error(`THREE.PTZLoader: worker failed (${e.message || 'cannot load ' + this.workerURL})`);
      for (const id in worker._callbacks) worker._callbacks[id].reject(error);
      worker._callbacks = {};
      const i = this.workerPool.indexOf(worker);
      if (i >= 0) this.workerPool.splice(i, 1);
      worker.terminate();
    };
    worker.onmessageerror = () => {
      for (const id in worker._callbacks) worker._callbacks[id].reject(new Error('THREE.PTZLoader: message could not be read'));
      worker._callbacks = {};
    };
    this.workerPool.push(worker);
  }

  _getWorker(taskID, taskCost) {
    // A new worker while the pool has room and every worker is busy (an idle one,
    // such as the preloaded one, takes the task).
    const idle = this.workerPool.some((w) => w._taskLoad === 0);
    if (this.workerPool.length < this.workerLimit && !idle) this._spawnWorker();
    this.workerPool.sort((a, b) => (a._taskLoad > b._taskLoad ? -1 : 1));
    const worker = this.workerPool[this.workerPool.length - 1];
    worker._taskCosts[taskID] = taskCost;
    worker._taskLoad += taskCost;
    return Promise.resolve(worker);
  }

  _releaseTask(worker, taskID) {
    worker._taskLoad -= worker._taskCosts[taskID] || 0;
    delete worker._callbacks[taskID];
    delete worker._taskCosts[taskID];
    if (this._retiredWorkers.has(worker) && Object.keys(worker._taskCosts).length === 0) {
      worker.terminate();
      this._retiredWorkers.delete(worker);
    }
  }

  // Takes the workers out of the pool; each stops once its tasks are done.
  _retireWorkers() {
    for (const worker of this.workerPool) {
      if (Object.keys(worker._taskCosts).length === 0) worker.terminate();
      else this._retiredWorkers.add(worker);
    }
    this.workerPool.length = 0;
  }

  /** Pending tasks per worker (for tests and debugging). */
  get taskLoad() {
    return this.workerPool.map((w) => w._taskLoad);
  }

  dispose() {
    this._generation++;
    for (const worker of [...this.workerPool, ...this._retiredWorkers]) {
      const error = new Error('THREE.PTZLoader: disposed');
      for (const id in worker._callbacks) worker._callbacks[id].reject(error);
      worker.terminate();
    }
    this.workerPool.length = 0;
    this._retiredWorkers.clear();
    return this;
  }
}

// The container's layout, as FORMAT.md section 1 gives it: a 64-byte header (1.1),
// one 40-byte entry per chunk (1.2), the chunks' streams, a 4-byte CRC-32 (1.3).
// All integers little-endian.
const MAGIC = 0x8950545a; // bytes 89 50 54 5A, read big-endian at offset 0
const VERSION_MAJOR_AT = 4; // u8; this loader reads the table of version 1
const CHUNK_COUNT_AT = 20; // u32
const HEADER_BYTES = 64;
const CHUNK_ENTRY_BYTES = 40;
const ENTRY_POINTS_AT = 0; // u64, duplicates included
const ENTRY_UNIQUE_POINTS_AT = 8; // u64
const ENTRY_PARTS_AT = 16; // u32
const ENTRY_TREE_BYTES_AT = 24; // u32
const ENTRY_GEOMETRY_BYTES_AT = 28; // u32
const ENTRY_DUPLICATE_BYTES_AT = 32; // u32
const CHECKSUM_BYTES = 4;

const u64 = (view, at) => view.getUint32(at, true) + view.getUint32(at + 4, true) * 2 ** 32;

/**
 * The chunk table of a .ptz file (FORMAT.md 1.2), read without decoding anything:
 * one `{points, uniquePoints, parts, treeBytes, geometryBytes, duplicateBytes}` per
 * chunk, in file order.  Returns null when the bytes are not a version-1 file whose
 * table fits and whose stream lengths add up to the bytes between the table and the
 * checksum; the decoder, which checks everything else (checksum included), then
 * reports what is wrong.  It is what the loader needs to split a file over its workers.
 */
function readChunkTable(buffer) {
  if (buffer.byteLength < HEADER_BYTES + CHUNK_ENTRY_BYTES + CHECKSUM_BYTES) return null;
  const view = new DataView(buffer);
  if (view.getUint32(0, false) !== MAGIC || view.getUint8(VERSION_MAJOR_AT) !== 1) return null;
  const count = view.getUint32(CHUNK_COUNT_AT, true);
  const tableEnd = HEADER_BYTES + CHUNK_ENTRY_BYTES * count;
  if (count < 1 || tableEnd + CHECKSUM_BYTES > buffer.byteLength) return null;
  const chunks = [];
  let streamBytes = 0;
  for (let i = 0; i < count; i++) {
    const at = HEADER_BYTES + CHUNK_ENTRY_BYTES * i;
    const chunk = {
      points: u64(view, at + ENTRY_POINTS_AT),
      uniquePoints: u64(view, at + ENTRY_UNIQUE_POINTS_AT),
      parts: view.getUint32(at + ENTRY_PARTS_AT, true),
      treeBytes: view.getUint32(at + ENTRY_TREE_BYTES_AT, true),
      geometryBytes: view.getUint32(at + ENTRY_GEOMETRY_BYTES_AT, true),
      duplicateBytes: view.getUint32(at + ENTRY_DUPLICATE_BYTES_AT, true),
    };
    streamBytes += chunk.treeBytes + chunk.geometryBytes + chunk.duplicateBytes;
    chunks.push(chunk);
  }
  return streamBytes === buffer.byteLength - tableEnd - CHECKSUM_BYTES ? chunks : null;
}

// The chunk runs [first, count] to give `workers` workers and the file's point count;
// or null for one task: one chunk, one worker, or bytes that are not a well-formed
// table (the worker then reports the error).
function chunkRanges(buffer, workers) {
  const table = readChunkTable(buffer);
  if (!table || table.length < 2) return null;
  const chunks = table.length;
  const points = table.map((c) => c.points);
  const total = points.reduce((a, b) => a + b, 0);
  const parts = Math.min(workers, chunks);
  const ranges = [];
  let first = 0, done = 0;
  for (let i = 0; i < chunks; i++) {
    done += points[i];
    const left = chunks - i - 1, wanted = parts - ranges.length - 1;   // chunks still to place, runs still to open
    if (wanted === 0) continue;
    if (left === wanted || done >= (total * (ranges.length + 1)) / parts) {
      ranges.push([first, i + 1 - first]);
      first = i + 1;
    }
  }
  ranges.push([first, chunks - first]);
  return ranges.length > 1 && total <= 2 ** 31 ? { ranges, points: total } : null;
}

// One decode result from the parts of a split one: the arrays end to end (in
// `joined`, made beforehand for the file's point count), the counts
// and predictor tallies summed, the bounds merged; decodeMs and copyMs are the slowest
// part's (the time the parts took side by side), and `workers` says how many there were.
function joinParts(parts, quantized, joined) {
  const key = quantized ? 'grid' : 'positions';
  const length = parts.reduce((n, p) => n + p[key].length, 0);
  const array = joined.length === length ? joined : quantized ? new Uint32Array(length) : new Float32Array(length);
  let at = 0;
  for (const p of parts) {
    array.set(p[key], at);
    at += p[key].length;
  }
  const info = { ...parts[0].info, count: at / 3, workers: parts.length };
  const merge = (name) => {
    if (!parts.every((p) => p.info[name])) return;
    const min = [...parts[0].info[name].min], max = [...parts[0].info[name].max];
    for (const p of parts)
      for (let k = 0; k < 3; k++) {
        min[k] = Math.min(min[k], p.info[name].min[k]);
        max[k] = Math.max(max[k], p.info[name].max[k]);
      }
    info[name] = { min, max };
  };
  merge('bounds');
  merge('gridBounds');
  if (parts.every((p) => Array.isArray(p.info.predictors)))
    info.predictors = parts[0].info.predictors.map((_, k) => parts.reduce((n, p) => n + p.info.predictors[k], 0));
  return {
    [key]: array, info,
    decodeMs: Math.max(...parts.map((p) => p.decodeMs)),
    copyMs: Math.max(...parts.map((p) => p.copyMs)),
  };
}

export { PTZLoader, readChunkTable };
