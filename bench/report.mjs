// Where the benchmark commands write their markdown: docs/benchmarks/NAME.md, headed by
// the command line, the machine and the date.  The README and the docs quote these files,
// so a figure is always one that a command printed, never hand-edited prose.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { ROOT } from '../tools/ptz-node.mjs';

export const BENCH_DOCS = path.join(ROOT, 'docs', 'benchmarks');

/** The machine, as the first lines of every report give it. */
export function machine() {
  const cpuinfo = fs.existsSync('/proc/cpuinfo') ? fs.readFileSync('/proc/cpuinfo', 'utf8') : '';
  const cpuModel = (/^model name\s*:\s*(.*)$/m.exec(cpuinfo) || [])[1] ?? os.cpus()[0]?.model;
  return { cpus: os.availableParallelism(), arch: os.machine(), cpuModel, os: `${os.type()} ${os.release()}`, node: process.version };
}

export function machineLine(m = machine()) {
  return `${m.cpus} CPUs, ${m.arch}, ${m.cpuModel}; ${m.os}; Node ${m.node}`;
}

/** The command as typed, from the repository root: `node bench/NAME.mjs ARGS`. */
export function commandLine(argv = process.argv) {
  const quote = (a) => (/^[\w@%+=:,./-]+$/.test(a) ? a : `'${a.replace(/'/g, "'\\''")}'`);
  return ['node', path.relative(ROOT, argv[1]), ...argv.slice(2)].map(quote).join(' ');
}

/**
 * Takes `--md-out FILE` (or `--md-out=FILE`) out of `args`, before the bench reads its
 * own options: FILE, null for `--md-out -` (stdout only), undefined when not given.
 */
export function takeMdOut(args) {
  let out;
  for (let i = 0; i < args.length; i++) {
    if (args[i] !== '--md-out' && !args[i].startsWith('--md-out=')) continue;
    const inline = args[i].includes('=');
    const value = inline ? args[i].slice(args[i].indexOf('=') + 1) : args[i + 1];
    if (!value) throw new Error('--md-out needs a file name (or - for none)');
    args.splice(i, inline ? 1 : 2);
    out = value === '-' ? null : path.resolve(value);
    i--;
  }
  return out;
}

/**
 * Where the report goes: the --md-out value, else docs/benchmarks/NAME.md; but a run
 * over a subset of the inputs (`partial`) writes no file unless --md-out names one, so
 * that a quick check does not replace the full table.
 */
export function reportFile(mdOut, name, partial = false) {
  if (mdOut !== undefined) return mdOut;
  return partial ? null : path.join(BENCH_DOCS, `${name}.md`);
}

/** The bench's own markdown under its title, the command, the machine and the date. */
export function formatReport(title, markdown, { started = new Date(), command = commandLine() } = {}) {
  return [
    `# ${title}`,
    '',
    `command: \`${command}\``,
    '',
    `machine: ${machineLine()}`,
    '',
    `date: ${started.toISOString()}`,
    '',
    markdown.trimEnd(),
    '',
  ].join('\n');
}

/**
 * Writes a report made by formatReport to `file` (nothing when `file` is null), through a
 * temporary file and a rename, so an interrupted run leaves the previous report whole.
 */
export function writeReport(file, report, { command = commandLine() } = {}) {
  if (!file) return;
  fs.mkdirSync(path.dirname(file), { recursive: true });
  const tmp = `${file}.tmp-${process.pid}`;
  fs.writeFileSync(tmp, `<!-- Written by \`${command}\`. Do not edit: run the command again. -->\n\n${report}`);
  fs.renameSync(tmp, file);
  const shown = file.startsWith(ROOT + path.sep) ? path.relative(ROOT, file) : file;
  process.stderr.write(`wrote ${shown}\n`);
}
