// Headless Chromium for the browser tests (flags from ../shared/web-recipe.md sections 6-7).
import { chromium } from 'playwright-core';

export const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';

export const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader',
  '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update',
  '--disable-sync', '--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1',
];

/** Headless Chromium with the recipe's flags, and `extraArgs` after them. */
export function launch(extraArgs = []) {
  return chromium.launch({ executablePath: CHROMIUM, args: [...CHROMIUM_ARGS, ...extraArgs], timeout: 30000 });
}

/** A new page that records console errors, page errors and failed requests. */
export async function newPage(browser, viewport = { width: 800, height: 600 }) {
  const page = await browser.newPage({ viewport });
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  page.on('response', (r) => { if (r.status() >= 400) problems.push(`http ${r.status()}: ${r.url()}`); });
  page.problems = problems;
  return page;
}

/** Waits until document.title is 'done' or 'error' and returns it. */
export async function settle(page, timeout = 30000) {
  await page.waitForFunction(() => ['done', 'error'].includes(document.title), null, { timeout });
  return page.title();
}
