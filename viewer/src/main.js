// synergy view: the page script. Reads the JSON document that `synergy view` embedded
// (study/view.hpp), draws the captured and synthesised arms of the selected run with three.js,
// plays them back against a timeline, and plots the hand speed profiles and the per-frame distance.
// Every string from the archive reaches the page through textContent, never as markup.
//
// window.synergyViewer is the page's interface for scripts and tests (viewer/test/page_test.mjs).
import {
  AmbientLight,
  BufferAttribute,
  BufferGeometry,
  Color,
  DirectionalLight,
  GridHelper,
  Line,
  LineBasicMaterial,
  Mesh,
  MeshStandardMaterial,
  PerspectiveCamera,
  Scene,
  SphereGeometry,
  Vector3,
  WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

import { Chart } from './chart.js';
import { loadDocument, pointAt, toScene, toTrunk } from './data.js';
import { CSS } from './style.js';

const COLOR = { captured: '#1f77b4', a: '#e6550d', b: '#2ca02c', target: '#d62728' };
const SPEEDS = [0.1, 0.25, 0.5, 1, 2];

function el(tag, attrs = {}, text = undefined) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = String(text);
  return e;
}

/** One arm in a scene: bones as a polyline, joints as spheres, the hand's whole path. */
class ArmView {
  constructor(scene, motion, color, radius) {
    this.scene = scene;
    this.motion = motion;
    this.objects = [];
    const n = motion.order.length;
    this.bones = new Float32Array(n * 3);
    this.boneGeometry = new BufferGeometry();
    this.boneGeometry.setAttribute('position', new BufferAttribute(this.bones, 3));
    this.add(new Line(this.boneGeometry, new LineBasicMaterial({ color })));
    const sphere = new SphereGeometry(radius, 16, 12);
    const material = new MeshStandardMaterial({ color, roughness: 0.6 });
    this.joints = motion.order.map(() => this.add(new Mesh(sphere, material)));
    this.handSlot = motion.order.indexOf(motion.hand);
    if (motion.hand >= 0) {
      const path = new Float32Array(motion.frames * 3);
      for (let f = 0; f < motion.frames; ++f) path.set(toScene(...pointAt(motion, f, motion.hand)), f * 3);
      const g = new BufferGeometry();
      g.setAttribute('position', new BufferAttribute(path, 3));
      this.add(new Line(g, new LineBasicMaterial({ color, transparent: true, opacity: 0.45 })));
    }
  }

  add(object) {
    this.scene.add(object);
    this.objects.push(object);
    return object;
  }

  setFrame(k) {
    const f = Math.max(0, Math.min(k, this.motion.frames - 1));
    this.motion.order.forEach((p, i) => {
      const s = toScene(...pointAt(this.motion, f, p));
      this.bones.set(s, i * 3);
      this.joints[i].position.set(s[0], s[1], s[2]);
    });
    this.boneGeometry.attributes.position.needsUpdate = true;
  }

  /** Trunk-frame position of the hand as drawn. */
  hand() {
    if (this.handSlot < 0) return null;
    const p = this.joints[this.handSlot].position;
    return toTrunk(p.x, p.y, p.z);
  }

  dispose() {
    for (const o of this.objects) {
      this.scene.remove(o);
      if (o.geometry) o.geometry.dispose();
    }
  }
}

/** A scene of one run's synthesis beside its captured motion. */
class RunScene {
  constructor() {
    this.scene = new Scene();
    this.scene.background = new Color('#ffffff');
    this.scene.add(new AmbientLight('#ffffff', 1.2));
    const sun = new DirectionalLight('#ffffff', 1.6);
    sun.position.set(1, 2, 1.5);
    this.scene.add(sun);
    const grid = new GridHelper(1.6, 16, '#bbbbbb', '#e4e4e4');
    grid.position.y = -0.75;
    this.scene.add(grid);
    this.views = [];
    this.targets = [];
  }

  show(captured, synthesis, color) {
    this.clear();
    if (captured) this.captured = this.track(new ArmView(this.scene, captured, COLOR.captured, 0.014));
    this.synthesis = this.track(new ArmView(this.scene, synthesis, color, 0.016));
    const ball = new SphereGeometry(0.02, 16, 12);
    const red = new MeshStandardMaterial({ color: COLOR.target, transparent: true, opacity: 0.8 });
    for (const t of synthesis.targets || []) {
      const m = new Mesh(ball, red);
      const s = toScene(...t.target);
      m.position.set(s[0], s[1], s[2]);
      this.scene.add(m);
      this.targets.push(m);
    }
  }

  track(view) {
    this.views.push(view);
    return view;
  }

  clear() {
    for (const v of this.views) v.dispose();
    for (const t of this.targets) this.scene.remove(t);
    this.views = [];
    this.targets = [];
    this.captured = null;
    this.synthesis = null;
  }

  setFrame(k) {
    for (const v of this.views) v.setFrame(k);
  }
}

function formatCm(m) {
  return Number.isFinite(m) ? (m * 100).toFixed(2) : '—';
}

function start() {
  const style = document.createElement('style');
  style.textContent = CSS;
  document.head.appendChild(style);

  const doc = loadDocument(document.getElementById('synergy-data').textContent);
  const header = el('header');
  header.append(el('h1', {}, 'synergy view'), el('span', { class: 'title', id: 'archive-title' }, doc.title),
    el('span', {}, `${doc.runs.length} runs · ${doc.generator}`));
  document.body.append(header);
  const layout = el('div', { id: 'layout' });
  document.body.append(layout);
  const leftCol = el('div');
  const rightCol = el('div');
  layout.append(leftCol, rightCol);

  const stage = el('div', { id: 'stage' });
  const labelA = el('div', { class: 'label', style: 'left:4px' });
  const labelB = el('div', { class: 'label', style: 'left:50%' });
  stage.append(labelA, labelB);
  leftCol.append(stage);
  const controls = el('div', { id: 'controls' });
  const play = el('button', { id: 'play', type: 'button' }, 'Play');
  const scrub = el('input', { id: 'timeline', type: 'range', min: '0', max: '0', value: '0', step: '1' });
  const speed = el('select', { id: 'speed', title: 'playback speed' });
  for (const s of SPEEDS) {
    const o = el('option', { value: String(s) }, `${s}×`);
    if (s === 1) o.selected = true;
    speed.append(o);
  }
  const frameLabel = el('span', { id: 'frame-label' });
  controls.append(play, scrub, speed, frameLabel);
  leftCol.append(controls);
  const legend = el('div', { class: 'legend panel' });
  leftCol.append(legend);
  const speedPanel = el('div', { class: 'panel' });
  const speedCanvas = el('canvas', { class: 'chart', id: 'speed-chart' });
  speedPanel.append(el('h2', {}, 'Hand speed'), speedCanvas);
  const distPanel = el('div', { class: 'panel' });
  const distCanvas = el('canvas', { class: 'chart', id: 'distance-chart' });
  distPanel.append(el('h2', {}, 'Distance to the captured motion, per frame'), distCanvas);
  leftCol.append(speedPanel, distPanel);

  const pick = el('div', { class: 'panel' });
  const motionSelect = el('select', { id: 'motion' });
  const compareSelect = el('select', { id: 'compare' });
  pick.append(el('h2', {}, 'Selection'), el('span', {}, 'motion '), motionSelect, el('span', {}, '  compare with '),
    compareSelect);
  const params = el('div', { class: 'params', id: 'params' });
  pick.append(params);
  rightCol.append(pick);
  const runsPanel = el('div', { class: 'panel' });
  const runsWrap = el('div', { id: 'runs-wrap' });
  const table = el('table', { id: 'runs' });
  const head = el('tr');
  for (const h of ['run', 'model', 'ik', 'searcher', 'seed', 'training set', 'motion', 'distance (cm)']) head.append(el('th', {}, h));
  const thead = el('thead');
  thead.append(head);
  const tbody = el('tbody');
  table.append(thead, tbody);
  runsWrap.append(table);
  runsPanel.append(el('h2', {}, 'Runs (click to show; the compare list offers runs of the same motion)'), runsWrap);
  rightCol.append(runsPanel);

  doc.runs.forEach((r, i) => {
    const tr = el('tr', { class: 'run', 'data-index': String(i) });
    const motions = r.syntheses.map((s) => s.motion);
    const motionText = motions.length === 0 ? '(none)' : motions[0] + (motions.length > 1 ? ` +${motions.length - 1}` : '');
    for (const [v, cls] of [[r.id], [r.model], [r.ik], [r.searcher], [r.seed, 'num'], [r.training_set, 'clip'], [motionText, 'clip'],
      [formatCm(r.distance_m), 'num']]) {
      tr.append(el('td', cls ? { class: cls, title: String(v) } : {}, v));
    }
    tr.addEventListener('click', () => api.select(i));
    tbody.append(tr);
  });

  // three.js: one renderer, one camera, one or two scenes side by side.
  const renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  stage.append(renderer.domElement);
  const webgl = !!renderer.getContext();
  const camera = new PerspectiveCamera(40, 1, 0.01, 20);
  camera.position.set(-0.9, 0.35, 1.5);
  const orbit = new OrbitControls(camera, renderer.domElement);
  orbit.target.set(-0.1, -0.2, 0.25);
  orbit.update();
  const sceneA = new RunScene();
  const sceneB = new RunScene();
  const speedChart = new Chart(speedCanvas, 'm/s');
  const distChart = new Chart(distCanvas, 'cm');

  const state = { a: -1, synthesis: 0, b: -1, frame: 0, frames: 1, rate: 100, playing: false, lastTime: 0, clock: 0 };

  function synthesisOf(runIndex, motionId) {
    const r = doc.runs[runIndex];
    if (!r) return null;
    return motionId === undefined ? r.syntheses[state.synthesis] : r.syntheses.find((s) => s.motion === motionId) || null;
  }

  function render() {
    const w = stage.clientWidth, h = stage.clientHeight;
    const size = renderer.getSize(new Vector3());
    if (size.x !== w || size.y !== h) renderer.setSize(w, h, false);
    const split = state.b >= 0;
    renderer.setScissorTest(true);
    const halves = split ? [[sceneA, 0, w / 2], [sceneB, w / 2, w / 2]] : [[sceneA, 0, w]];
    for (const [s, x, width] of halves) {
      camera.aspect = width / h;
      camera.updateProjectionMatrix();
      renderer.setViewport(x, 0, width, h);
      renderer.setScissor(x, 0, width, h);
      renderer.render(s.scene, camera);
    }
    labelB.style.display = split ? '' : 'none';
  }

  function setFrame(k) {
    state.frame = Math.max(0, Math.min(Math.round(k), state.frames - 1));
    sceneA.setFrame(state.frame);
    sceneB.setFrame(state.frame);
    scrub.value = String(state.frame);
    const t = state.frame / state.rate;
    frameLabel.textContent = `frame ${state.frame} / ${state.frames - 1} · ${t.toFixed(2)} s`;
    speedChart.setCursor(t);
    distChart.setCursor(t);
    render();
  }

  function refreshCharts() {
    const a = synthesisOf(state.a);
    if (!a) return;
    const captured = doc.motions.get(a.motion);
    const b = state.b >= 0 ? synthesisOf(state.b, a.motion) : null;
    const runA = doc.runs[state.a], runB = state.b >= 0 ? doc.runs[state.b] : null;
    const speeds = [];
    if (captured && captured.speed) speeds.push({ label: 'captured', color: COLOR.captured, values: captured.speed, dt: 1 / captured.rate, scale: 1 });
    if (a.speed) speeds.push({ label: `${runA.model}/${runA.ik}`, color: COLOR.a, values: a.speed, dt: 1 / a.rate, scale: 1 });
    if (b && b.speed) speeds.push({ label: `${runB.model}/${runB.ik} (compared)`, color: COLOR.b, values: b.speed, dt: 1 / b.rate, scale: 1 });
    speedChart.setSeries(speeds);
    const dists = [];
    if (a.frameDistance) dists.push({ label: `${runA.model}/${runA.ik}`, color: COLOR.a, values: a.frameDistance, dt: 1 / a.rate, scale: 100 });
    if (b && b.frameDistance) dists.push({ label: `${runB.model}/${runB.ik} (compared)`, color: COLOR.b, values: b.frameDistance, dt: 1 / b.rate, scale: 100 });
    distChart.setSeries(dists);
  }

  function describe(run, s) {
    const lines = [`${run.id}: ${run.model} · ${run.ik} · ${run.searcher} · seed ${run.seed} · ${run.status}`,
      `distance ${formatCm(s ? s.distance_m : run.distance_m)} cm on ${s ? s.motion : '(no synthesis)'}` +
        (s ? ` · stop ${s.stop_reason}${s.held_from_frame >= 0 ? `, held from frame ${s.held_from_frame}` : ''}` : ''),
      run.parameters.map(([n, v]) => `${n}=${Number(v).toPrecision(4)}`).join(' ')];
    if (run.message) lines.push(run.message);
    return lines.join('\n');
  }

  function refresh() {
    const runA = doc.runs[state.a];
    const a = synthesisOf(state.a);
    for (const tr of tbody.children) {
      const i = Number(tr.getAttribute('data-index'));
      tr.classList.toggle('selected', i === state.a);
      tr.classList.toggle('compared', i === state.b);
    }
    if (!a) {
      params.textContent = runA ? describe(runA, null) : '';
      sceneA.clear();
      sceneB.clear();
      render();
      return;
    }
    const captured = doc.motions.get(a.motion) || null;
    sceneA.show(captured, a, COLOR.a);
    const b = state.b >= 0 ? synthesisOf(state.b, a.motion) : null;
    if (b) sceneB.show(captured, b, COLOR.b);
    else sceneB.clear();
    state.rate = a.rate;
    state.frames = Math.max(a.frames, captured ? captured.frames : 0, b ? b.frames : 0);
    scrub.max = String(state.frames - 1);
    labelA.textContent = `${runA.model} / ${runA.ik} / ${runA.searcher}: ${formatCm(a.distance_m)} cm`;
    if (b) labelB.textContent = `${doc.runs[state.b].model} / ${doc.runs[state.b].ik} / ${doc.runs[state.b].searcher}: ${formatCm(b.distance_m)} cm`;
    params.textContent = describe(runA, a) + (b ? `\n\ncompared: ${describe(doc.runs[state.b], b)}` : '');
    legend.replaceChildren();
    for (const [name, color] of [['captured', COLOR.captured], [`synthesised (${runA.id})`, COLOR.a],
      ...(b ? [[`compared (${doc.runs[state.b].id})`, COLOR.b]] : []), ['targets', COLOR.target]]) {
      const item = el('span');
      item.append(el('span', { class: 'swatch', style: `background:${color}` }), document.createTextNode(name));
      legend.append(item);
    }
    refreshCharts();
    setFrame(Math.min(state.frame, state.frames - 1));
  }

  function fillMotionSelect() {
    motionSelect.replaceChildren();
    const runA = doc.runs[state.a];
    (runA ? runA.syntheses : []).forEach((s, i) => motionSelect.append(el('option', { value: String(i) }, s.motion)));
    motionSelect.value = String(state.synthesis);
  }

  function fillCompareSelect() {
    compareSelect.replaceChildren(el('option', { value: '-1' }, '(none)'));
    const a = synthesisOf(state.a);
    if (!a) return;
    doc.runs.forEach((r, i) => {
      if (i !== state.a && r.syntheses.some((s) => s.motion === a.motion))
        compareSelect.append(el('option', { value: String(i) }, `${r.id} (${r.model}/${r.ik})`));
    });
    compareSelect.value = String(state.b);
  }

  motionSelect.addEventListener('change', () => {
    state.synthesis = Number(motionSelect.value);
    state.b = -1;
    fillCompareSelect();
    refresh();
  });
  compareSelect.addEventListener('change', () => api.compare(Number(compareSelect.value)));
  scrub.addEventListener('input', () => {
    state.playing = false;
    play.textContent = 'Play';
    setFrame(Number(scrub.value));
  });
  play.addEventListener('click', () => {
    state.playing = !state.playing;
    play.textContent = state.playing ? 'Pause' : 'Play';
    if (state.playing) {
      if (state.frame >= state.frames - 1) setFrame(0);
      state.clock = state.frame / state.rate;
      state.lastTime = performance.now();
      requestAnimationFrame(tick);
    }
  });
  orbit.addEventListener('change', render);
  window.addEventListener('resize', () => {
    render();
    speedChart.draw();
    distChart.draw();
  });

  function tick(now) {
    if (!state.playing) return;
    state.clock += ((now - state.lastTime) / 1000) * Number(speed.value);
    state.lastTime = now;
    const k = Math.floor(state.clock * state.rate);
    if (k >= state.frames - 1) {
      setFrame(state.frames - 1);
      state.playing = false;
      play.textContent = 'Play';
      return;
    }
    if (k !== state.frame) setFrame(k);
    requestAnimationFrame(tick);
  }

  const api = {
    ready: false,
    webgl,
    title: doc.title,
    runs: () => doc.runs.map((r) => r.id),
    tableRows: () => tbody.children.length,
    select(i, synthesis = 0) {
      if (i < 0 || i >= doc.runs.length) throw new Error(`no run ${i}`);
      state.a = i;
      state.synthesis = Math.min(synthesis, Math.max(0, doc.runs[i].syntheses.length - 1));
      if (state.b === i || (state.b >= 0 && !synthesisOf(state.b, (synthesisOf(i) || {}).motion))) state.b = -1;
      fillMotionSelect();
      fillCompareSelect();
      refresh();
    },
    compare(j) {
      const a = synthesisOf(state.a);
      state.b = j >= 0 && a && j !== state.a && synthesisOf(j, a.motion) ? j : -1;
      compareSelect.value = String(state.b);
      refresh();
    },
    selected: () => ({ a: state.a, b: state.b, synthesis: state.synthesis }),
    setFrame,
    frame: () => state.frame,
    frames: () => state.frames,
    /** Trunk-frame hand of the displayed synthesis ('a' or 'b') or of the captured arm ('captured'). */
    hand(which = 'a') {
      const view = which === 'b' ? sceneB.synthesis : which === 'captured' ? sceneA.captured : sceneA.synthesis;
      return view ? view.hand() : null;
    },
    /** Canvas pixel (device pixels, origin top left) where the hand of 'a', 'b' or 'captured' is drawn. */
    screenOf(which = 'a') {
      const view = which === 'b' ? sceneB.synthesis : which === 'captured' ? sceneA.captured : sceneA.synthesis;
      if (!view || view.handSlot < 0) return null;
      const w = renderer.domElement.width, h = renderer.domElement.height;
      const vw = state.b >= 0 ? w / 2 : w;
      camera.aspect = vw / h;
      camera.updateProjectionMatrix();
      const p = view.joints[view.handSlot].position.clone().project(camera);
      return [(which === 'b' ? vw : 0) + ((p.x + 1) / 2) * vw, ((1 - p.y) / 2) * h];
    },
    /** Milliseconds per played frame (frame update and render) over n frames. */
    timeFrames(n) {
      const t0 = performance.now();
      for (let i = 0; i < n; ++i) setFrame(i % state.frames);
      renderer.getContext().finish();
      return (performance.now() - t0) / n;
    },
  };
  window.synergyViewer = api;
  if (doc.runs.length > 0) {
    const first = doc.runs.findIndex((r) => r.syntheses.length > 0);
    api.select(first >= 0 ? first : 0);
  }
  api.ready = true;
}

try {
  start();
} catch (e) {
  const box = document.createElement('div');
  box.id = 'error';
  box.textContent = `synergy view: ${e.message}`;
  document.body.append(box);
  console.error(e);
  window.synergyViewer = { ready: true, error: String(e.message) };
}
