// Browser test of a `synergy view` page in headless Chromium (Debian's chromium, driven by
// puppeteer-core, software WebGL through SwiftShader). Run by scripts/check_viewer.sh, which
// writes the page and, with h5py, the expectations read from the archive:
//   node viewer/test/page_test.mjs PAGE.html EXPECT.json OUT_DIR
// EXPECT.json: {title, runs: [ids], run, last_frame, hand: [x, y, z], compare (a run id or null),
// distances: {id: best distance (m) or null}, initial: {motion, runs (the best on it), frame (the
// captured hand's peak speed)}, min_z (m, the lowest point of the page's motions)}.
// Checks: a WebGL context exists; no console errors; the page opens on the best run of the first
// motion at the frame of peak hand speed; the scene's axes point forward, left and up in the trunk
// frame with a 10 cm ruler and a 10 cm floor grid below every motion, "up" drawn up; the run table
// fits its panel (distance column unclipped, ids abbreviated with the whole id as tooltip) and sorts
// by a click on a heading, both ways; chart legends sit outside the curves; the status text has no
// internal words; clicking a run's row and scrubbing the timeline to the last frame puts the
// synthesised hand where the archive says; screenshots at two frames differ around the hand; a
// hostile archive name and run id stay text. Screenshots: view_initial.png (the page as it opens),
// view_frame0.png, view_last.png, view_sorted.png.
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

  // Where the page opens: the best run of the first motion, at the captured hand's peak speed.
  const opening = await page.evaluate(() => {
    const v = window.synergyViewer, sel = v.selected();
    const row = document.querySelector(`#runs tbody tr[data-index="${sel.a}"]`);
    return { id: v.runs()[sel.a], motion: sel.motion, frame: v.frame(), label: document.getElementById('frame-label').textContent,
      highlighted: !!row && row.classList.contains('selected'), status: document.getElementById('params').textContent };
  });
  check(expected.initial.runs.includes(opening.id) && opening.motion === expected.initial.motion,
    `the page opens on the best run of the first motion ${expected.initial.motion}: ${opening.id} (archive: ${expected.initial.runs.join(' or ')})`);
  check(opening.frame === expected.initial.frame && opening.label.startsWith(`frame ${expected.initial.frame} `),
    `it opens at the frame of the captured hand's peak speed: ${opening.label} (archive: frame ${expected.initial.frame})`);
  check(opening.highlighted, 'the opening run is highlighted in the table');
  check(!/frames_complete|frame_limit|numerical_failure|held_from|stop_reason|\bstop [a-z_]+/.test(opening.status) &&
    /frames synthesised|stopped/.test(opening.status), `the status text is in plain words: ${JSON.stringify(opening.status.split('\n').find((l) => /synthesised|stopped/.test(l)) || '')}`);
  await page.screenshot({ path: join(outDir, 'view_initial.png') });

  // The scale: axes, ruler and grid as drawn, read back from the scene in trunk coordinates.
  const marks = await page.evaluate(() => {
    const v = window.synergyViewer;
    return { ...v.markers(), origin: v.screenOfTrunk([0, 0, 0]), upTip: v.screenOfTrunk([0, 0, 0.3]),
      caption: document.getElementById('frame-caption').textContent };
  });
  const near = (a, b, tol = 1e-6) => a.length === b.length && a.every((x, i) => Math.abs(x - b[i]) <= tol);
  const unit = { forward: [1, 0, 0], left: [0, 1, 0], up: [0, 0, 1] };
  for (const [name, dir] of Object.entries(unit)) {
    const axis = marks.axes.find((a) => a.name === name);
    const length = axis ? Math.hypot(...axis.to) : 0;
    check(!!axis && near(axis.from, [0, 0, 0]) && near(axis.to, dir.map((c) => c * length)) && length >= 0.1 &&
      axis.text.includes(name === 'left' ? "subject's left" : name) && axis.label.reduce((d, c, i) => d + c * dir[i], 0) > length,
    `the ${name} axis runs from the origin along trunk ${JSON.stringify(dir)} and is labelled ${JSON.stringify(axis && axis.text)} at its end`);
  }
  check(marks.ticks.length >= 2 && marks.ticks.every((t) => {
    const cm = Number(/^(\d+) cm$/.exec(t.text)?.[1]);
    return Number.isFinite(cm) && Math.abs(t.at[2] - cm / 100) < 1e-6;
  }), `the ruler's labels sit at their heights on the up axis: ${marks.ticks.map((t) => t.text).join(', ')}`);
  check(Math.abs(marks.grid.cell_m - 0.1) < 1e-6 && Math.abs(marks.grid.max_cell_m - 0.1) < 1e-6 &&
    marks.grid.lines_x_m.every((x) => Math.abs(x * 10 - Math.round(x * 10)) < 1e-5),
  `the floor grid has 10 cm squares on whole multiples of 10 cm (${(marks.grid.cell_m * 100).toFixed(3)} cm)`);
  check(marks.grid.z_m < expected.min_z && marks.grid.z_m > expected.min_z - 0.15,
    `the floor grid (z = ${marks.grid.z_m.toFixed(2)} m) lies below every point (lowest z = ${expected.min_z.toFixed(3)} m)`);
  check(marks.upTip[1] < marks.origin[1] - 20, `"up" is drawn up (origin at pixel y ${marks.origin[1].toFixed(0)}, 30 cm up at ${marks.upTip[1].toFixed(0)})`);
  check(['x forward', "y the subject's left", 'z up', '10 cm'].every((w) => marks.caption.includes(w)),
    `the caption names the frame and the scale: ${JSON.stringify(marks.caption)}`);

  // Chart legends sit outside the curves' box.
  const charts = await page.evaluate(() => window.synergyViewer.chartLayout());
  check(Object.values(charts).every((c) => c && c.legend && c.legend[3] <= c.plot[1]),
    `the chart legends sit above the curves (${Object.entries(charts).map(([k, c]) => `${k}: legend to y ${c.legend?.[3]}, curves from ${c.plot[1]}`).join('; ')})`);

  // The run table fits its panel at this width: no sideways scrolling, the distance column whole.
  const tableFit = async (what) => {
    const fit = await page.evaluate(() => {
      const wrap = document.getElementById('runs-wrap'), wr = wrap.getBoundingClientRect();
      const th = document.querySelector('#runs th[data-key="distance"]'), tr = th.getBoundingClientRect();
      const last = [...document.querySelectorAll('#runs tbody tr')].map((r) => r.lastChild);
      const ids = [...document.querySelectorAll('#runs tbody td.id')];
      return { scroll: wrap.scrollWidth, client: wrap.clientWidth, right: tr.right, wrapRight: wr.right, viewport: window.innerWidth,
        clipped: [th, ...last].filter((e) => e.scrollWidth > e.clientWidth).length,
        ids: ids.map((e) => ({ text: e.textContent, title: e.getAttribute('title'), clipped: e.scrollWidth > e.clientWidth })) };
    });
    check(fit.scroll <= fit.client && fit.right <= fit.wrapRight + 0.5 && fit.right <= fit.viewport && fit.clipped === 0,
      `${what}: at ${fit.viewport} px the run table fits (${fit.scroll} of ${fit.client} px wide) and its distance column is whole (right edge ${fit.right.toFixed(0)} px)`);
    check(fit.ids.every((c) => !c.clipped && (c.text === c.title || (c.text.includes('…') && c.text.length < c.title.length))),
      `${what}: run ids are abbreviated to fit, the whole id on hover (${fit.ids.map((c) => c.text).slice(0, 3).join(', ')}${fit.ids.length > 3 ? ', …' : ''})`);
  };
  await tableFit('as it opens');

  // The title: shown as text, never as markup.
  const title = await page.evaluate(() => ({ doc: document.title, shown: document.getElementById('archive-title').textContent,
    pwned: window.__pwned === 1, images: document.querySelectorAll('img').length }));
  check(title.shown === expected.title, `the archive's name is shown as text: ${JSON.stringify(title.shown)}`);
  check(title.doc === `synergy view: ${expected.title}`, 'the document title holds the name as text');
  check(!title.pwned && title.images === 0, 'no markup from the archive ran');

  // The run table lists every run.
  const ids = await page.evaluate(() => window.synergyViewer.runs());
  const rows = await page.$$eval('#runs tbody tr', (trs) => trs.map((tr) => tr.children[0].getAttribute('title')));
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

  // Sorting: a click on a heading sorts by it, a second click the other way; failed runs (no
  // distance) stay last.
  const order = () => page.$$eval('#runs tbody tr', (trs) => trs.map((tr) => tr.children[0].getAttribute('title')));
  const byDistance = (dir) => [...expected.runs].sort((x, y) => {
    const a = expected.distances[x], b = expected.distances[y];
    if (a === null || b === null) return a === b ? rows.indexOf(x) - rows.indexOf(y) : a === null ? 1 : -1;
    return (a - b) * dir || rows.indexOf(x) - rows.indexOf(y);
  });
  const cmList = (ids) => `${ids.slice(0, 6).map((id) => (expected.distances[id] === null ? '—' : (expected.distances[id] * 100).toFixed(2))).join(' ')}${ids.length > 6 ? ' …' : ''} cm`;
  const heading = (key) => page.click(`#runs th[data-key="${key}"]`);
  const sortState = (key) => page.$eval(`#runs th[data-key="${key}"]`, (e) => e.getAttribute('aria-sort'));
  await heading('distance');
  const up = await order();
  check(JSON.stringify(up) === JSON.stringify(byDistance(1)) && (await sortState('distance')) === 'ascending',
    `a click on "distance" sorts the runs by distance, ascending (${cmList(up)})`);
  await heading('distance');
  const down = await order();
  const headClipped = await page.$eval('#runs th[data-key="distance"]', (e) => e.scrollWidth > e.clientWidth);
  check(JSON.stringify(down) === JSON.stringify(byDistance(-1)) && (await sortState('distance')) === 'descending' && !headClipped,
    `a second click sorts it descending (${cmList(down)}), the heading with its arrow unclipped`);
  await page.screenshot({ path: join(outDir, 'view_sorted.png') });
  // Narrower windows: the columns shrink, the ids shorten further, the distance stays whole.
  await page.setViewport({ width: 1000, height: 1000 });
  await page.evaluate(() => new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done))));
  await tableFit('sorted, in a narrower window');
  await page.setViewport({ width: 1400, height: 1000 });
  await heading('model');
  const models = await page.$$eval('#runs tbody tr', (trs) => trs.map((tr) => tr.children[1].textContent));
  check(models.every((m, i) => i === 0 || models[i - 1] <= m) && (await sortState('distance')) === 'none',
    `a click on "model" sorts by model (${[...new Set(models)].join(', ')})`);
  const stillSelected = await page.evaluate(() => {
    const sel = window.synergyViewer.selected();
    return document.querySelector(`#runs tbody tr[data-index="${sel.a}"]`).classList.contains('selected');
  });
  check(stillSelected, 'sorting keeps the selected run highlighted');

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
