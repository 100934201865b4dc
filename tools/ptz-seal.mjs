// ptz-seal.mjs: recomputes a .ptz file's checksums after an edit, by FORMAT.md's rules
// (§1.1 prefix_crc, §1.2 chunk_crc, §1.3 the file's checksum), so that a test can
// build a file that gets past them to the rule it is about.  It reads the layout
// fields as they stand and checks nothing: the file may break any other rule.
import { crc32 } from './spec-decoder.mjs';

const view = (bytes) => new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);

/**
 * §1 where things are: the chunk table (start, entry size, end) and each chunk's
 * entry offset, payload offset and payload length (all its streams), from the
 * header's attribute_count and chunk_count.  Entries that lie past the end of the
 * file are left out.
 */
export function layout(bytes) {
  const v = view(bytes);
  const attributeCount = bytes[18], chunkCount = v.getUint32(20, true);
  const tableStart = 64 + 8 * attributeCount, entryBytes = 40 + 4 * attributeCount;
  const tableEnd = tableStart + entryBytes * chunkCount;
  const chunks = [];
  let offset = tableEnd;
  for (let c = 0; c < chunkCount && tableStart + entryBytes * (c + 1) <= bytes.length; c++) {
    const at = tableStart + entryBytes * c;
    let length = v.getUint32(at + 24, true) + v.getUint32(at + 28, true) + v.getUint32(at + 32, true);
    for (let k = 0; k < attributeCount; k++) length += v.getUint32(at + 40 + 4 * k, true);
    chunks.push({ at, offset, length });
    offset += length;
  }
  return { versionMinor: bytes[5], attributeCount, chunkCount, tableStart, entryBytes, tableEnd, chunks };
}

/**
 * Re-seals `bytes` in place and returns it.  When version_minor >= 1: every chunk_crc
 * whose payload lies inside the file (unless `chunks` is false), then prefix_crc
 * (unless `prefix` is false; it covers the chunk table, chunk_crc fields included, so
 * it comes after them).  Then, always, the file's checksum.
 */
export function reseal(bytes, { chunks = true, prefix = true } = {}) {
  const v = view(bytes), end = bytes.length - 4;
  const l = layout(bytes);
  if (l.versionMinor >= 1) {
    if (chunks) {
      for (const ch of l.chunks) {
        if (ch.offset + ch.length <= end) v.setUint32(ch.at + 36, crc32(bytes, ch.offset, ch.offset + ch.length), true);
      }
    }
    if (prefix && l.tableEnd <= end) v.setUint32(56, crc32(bytes, 64, l.tableEnd, crc32(bytes, 0, 56)), true);
  }
  v.setUint32(end, crc32(bytes, 0, end), true);
  return bytes;
}
