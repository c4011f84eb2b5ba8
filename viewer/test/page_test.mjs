// Browser test of a `synergy view` page in headless Chromium (Debian's chromium, driven by
// puppeteer-core, software WebGL through SwiftShader). Run by scripts/check_viewer.sh, which
// writes the page and, with h5py, the expectations read from the archive:
//   node viewer/test/page_test.mjs PAGE.html EXPECT.json OUT_DIR
// EXPECT.json: {title, runs: [ids], run, last_frame, hand: [x, y, z], compare (a run id or null)}.
// Checks: a WebGL context exists; no console errors; the run table lists every run; clicking a
// run's row and scrubbing the timeline to the last frame puts the synthesised hand where the
// archive says; screenshots at two frames differ around the hand; a hostile archive name and run
// id stay text.
// Prints one JSON line of figures (load time, milliseconds per played frame).
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

import puppeteer from 'puppeteer-core';

const [pagePath, expectPath, outDir] = process.argv.slice(2);
if (!pagePath || !expectPath || !outDir) {
  console.error('usage: node page_test.mjs PAGE.html EXPECT.json OUT_DIR');
  process.exit(2);
}
const expected = JSON.parse(readFileSync(expectPath, 'utf8'));
const chromium = process.env.CHROMIUM || '/usr/bin/chromium';

const failures = [];
function check(ok, what) {
  if (!ok) failures.push(what);
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
}

const profile = mkdtempSync(join(tmpdir(), 'synergy-view-'));
const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  userDataDir: profile,
  args: [
    '--no-sandbox',
    '--disable-dev-shm-usage',
    '--use-angle=swiftshader',
    '--enable-unsafe-swiftshader',
    '--ignore-gpu-blocklist',
    '--disable-background-networking',
    '--disable-component-update',
    '--disable-sync',
    '--disable-quic',
    '--no-first-run',
    '--window-size=1400,1000',
  ],
});
let figures = {};
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1400, height: 1000 });
  const errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()}`));
  const requests = [];
  page.on('request', (r) => requests.push(r.url()));

  const t0 = Date.now();
  await page.goto(pathToFileURL(resolve(pagePath)).href, { waitUntil: 'load' });
  await page.waitForFunction(() => window.synergyViewer && window.synergyViewer.ready, { timeout: 60000 });
  const loadMs = Date.now() - t0;
  const error = await page.evaluate(() => window.synergyViewer.error || null);
  check(error === null, `the page started (${error || 'no error'})`);
  if (error) throw new Error(error);

  const gl = await page.evaluate(() => {
    const c = document.querySelector('#stage canvas');
    const ctx = c && (c.getContext('webgl2') || c.getContext('webgl'));
    return { api: window.synergyViewer.webgl, context: !!ctx, renderer: ctx ? String(ctx.getParameter(ctx.VERSION)) : '' };
  });
  check(gl.api && gl.context, `a WebGL context exists (${gl.renderer})`);
  check(requests.every((u) => u.startsWith('file:') || u.startsWith('data:')), 'the page fetches nothing from the network');

  // The title: shown as text, never as markup.
  const title = await page.evaluate(() => ({ doc: document.title, shown: document.getElementById('archive-title').textContent,
    pwned: window.__pwned === 1, images: document.querySelectorAll('img').length }));
  check(title.shown === expected.title, `the archive's name is shown as text: ${JSON.stringify(title.shown)}`);
  check(title.doc === `synergy view: ${expected.title}`, 'the document title holds the name as text');
  check(!title.pwned && title.images === 0, 'no markup from the archive ran');

  // The run table lists every run.
  const ids = await page.evaluate(() => window.synergyViewer.runs());
  const rows = await page.$$eval('#runs tbody tr', (trs) => trs.map((tr) => tr.children[0].textContent));
  check(rows.length === expected.runs.length, `the run table has ${rows.length} rows for ${expected.runs.length} runs`);
  check(JSON.stringify([...rows].sort()) === JSON.stringify([...expected.runs].sort()), 'the run table lists every run id');
  check(JSON.stringify(ids) === JSON.stringify(rows), 'table order is the page data order');

  // Click the run's row, then scrub the timeline to the last frame.
  const index = rows.indexOf(expected.run);
  check(index >= 0, `run ${expected.run} is in the table`);
  const rowsHandles = await page.$$('#runs tbody tr');
  await rowsHandles[index].click();
  const selected = await page.evaluate(() => window.synergyViewer.selected().a);
  check(selected === index, 'clicking a row selects its run');
  const frames = await page.evaluate(() => window.synergyViewer.frames());
  check(frames === expected.last_frame + 1, `the timeline has ${frames} frames (archive: ${expected.last_frame + 1})`);
  const scrub = async (k) => {
    await page.$eval('#timeline', (e, v) => {
      e.value = String(v);
      e.dispatchEvent(new Event('input', { bubbles: true }));
    }, k);
  };
  const pixels = () => page.evaluate(() => {
    const src = document.querySelector('#stage canvas');
    const c = document.createElement('canvas');
    c.width = src.width;
    c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    return { w: c.width, h: c.height, data: Array.from(g.getImageData(0, 0, c.width, c.height).data) };
  });
  await scrub(0);
  const first = await pixels();
  await page.screenshot({ path: join(outDir, 'view_frame0.png') });
  await scrub(expected.last_frame);
  const last = await pixels();
  await page.screenshot({ path: join(outDir, 'view_last.png') });
  const hand = await page.evaluate(() => window.synergyViewer.hand('a'));
  const err = hand ? Math.hypot(hand[0] - expected.hand[0], hand[1] - expected.hand[1], hand[2] - expected.hand[2]) : Infinity;
  check(err < 1e-5, `at the last frame the synthesised hand is where the archive says (${(err * 1e3).toFixed(6)} mm off)`);
  const label = await page.$eval('#frame-label', (e) => e.textContent);
  check(label.startsWith(`frame ${expected.last_frame} `), `the frame label follows the scrubber: ${label}`);

  // Screenshots differ, and they differ around where the hand went.
  let changed = 0;
  let box = [Infinity, Infinity, -Infinity, -Infinity];
  for (let i = 0; i < first.data.length; i += 4) {
    const d = Math.abs(first.data[i] - last.data[i]) + Math.abs(first.data[i + 1] - last.data[i + 1]) + Math.abs(first.data[i + 2] - last.data[i + 2]);
    if (d > 30) {
      ++changed;
      const p = i / 4, x = p % first.w, y = Math.floor(p / first.w);
      box = [Math.min(box[0], x), Math.min(box[1], y), Math.max(box[2], x), Math.max(box[3], y)];
    }
  }
  const handPx = await page.evaluate(() => window.synergyViewer.screenOf('a'));
  const inside = handPx && handPx[0] >= box[0] - 5 && handPx[0] <= box[2] + 5 && handPx[1] >= box[1] - 5 && handPx[1] <= box[3] + 5;
  check(changed > 200, `the frames differ in ${changed} pixels`);
  check(inside, `the changed region [${box.join(', ')}] holds the hand at pixel [${handPx}]`);

  // Side-by-side comparison of another run of the same motion.
  if (expected.compare) {
    const j = rows.indexOf(expected.compare);
    await page.select('#compare', String(j));
    const state = await page.evaluate(() => ({ sel: window.synergyViewer.selected(), b: window.synergyViewer.hand('b'),
      label: getComputedStyle(document.querySelectorAll('#stage .label')[1]).display }));
    check(state.sel.b === j && state.b !== null && state.label !== 'none', `comparison with ${expected.compare} shows a second arm`);
  }

  const after = await page.evaluate(() => ({ pwned: window.__pwned === 1, images: document.querySelectorAll('img').length }));
  check(!after.pwned && after.images === 0, 'after every interaction, still no markup from the archive ran');

  const msPerFrame = await page.evaluate(() => window.synergyViewer.timeFrames(300));
  figures = { load_ms: loadMs, ms_per_frame: Number(msPerFrame.toFixed(3)), page_bytes: readFileSync(pagePath).length,
    gl: gl.renderer };
  check(errors.length === 0, `no console errors${errors.length ? `: ${errors.join(' | ')}` : ''}`);
} catch (e) {
  failures.push(String(e));
  console.log(`FAIL ${e}`);
} finally {
  await browser.close();
  rmSync(profile, { recursive: true, force: true });
}
console.log(`figures ${JSON.stringify(figures)}`);
writeFileSync(join(outDir, 'view_figures.json'), JSON.stringify(figures) + '\n');
if (failures.length) {
  console.log(`${failures.length} check(s) failed`);
  process.exit(1);
}
console.log('all checks passed');
