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
  CanvasTexture,
  Color,
  DirectionalLight,
  GridHelper,
  Line,
  LineBasicMaterial,
  LineSegments,
  Mesh,
  MeshStandardMaterial,
  PerspectiveCamera,
  Scene,
  SphereGeometry,
  Sprite,
  SpriteMaterial,
  SRGBColorSpace,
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

// The trunk frame the positions are in (README "Frames and the trunk frame", io/hugmp.hpp,
// io/arm_extraction.hpp): metres, origin at the sterno-clavicular joint of the synthesised arm,
// x forward, y the subject's left, z up. The scene marks it with three labelled axes from the
// origin, a tick every 10 cm on each (numbered on the up axis) and a floor grid of 10 cm squares.
const AXES = [
  { name: 'forward', text: 'forward (+x)', dir: [1, 0, 0] },
  { name: 'left', text: "subject's left (+y)", dir: [0, 1, 0] },
  { name: 'up', text: 'up (+z)', dir: [0, 0, 1] },
];
const AXIS_LENGTH_M = 0.3;
const TICK_M = 0.1;
const GRID_CELL_M = 0.1;

/** Trunk-frame box [min xyz, max xyz] around every position of the page (captured and synthesised). */
function boundsOf(doc) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  const add = (m) => {
    for (let i = 0; i < m.positions.length; i += 3)
      for (let c = 0; c < 3; ++c) {
        const v = m.positions[i + c];
        if (Number.isFinite(v)) [lo[c], hi[c]] = [Math.min(lo[c], v), Math.max(hi[c], v)];
      }
  };
  for (const m of doc.motions.values()) add(m);
  for (const r of doc.runs) for (const s of r.syntheses) add(s);
  for (let c = 0; c < 3; ++c) if (!(lo[c] <= hi[c])) [lo[c], hi[c]] = [-0.5, 0.5];
  // The origin (where the axes start) is always inside.
  return [lo.map((v) => Math.min(v, 0)), hi.map((v) => Math.max(v, 0))];
}

/**
 * The floor grid under the motions: 10 cm squares, lines on whole multiples of 10 cm in x and y,
 * a margin of at least 10 cm around the motions, the floor on the first multiple of 10 cm at least
 * 2 cm below the lowest point.
 */
function gridFor(bounds) {
  const [lo, hi] = bounds;
  const cells = (v) => Math.round(v / GRID_CELL_M);
  const x0 = cells(Math.floor((lo[0] - GRID_CELL_M) / GRID_CELL_M) * GRID_CELL_M), x1 = cells(Math.ceil((hi[0] + GRID_CELL_M) / GRID_CELL_M) * GRID_CELL_M);
  const y0 = cells(Math.floor((lo[1] - GRID_CELL_M) / GRID_CELL_M) * GRID_CELL_M), y1 = cells(Math.ceil((hi[1] + GRID_CELL_M) / GRID_CELL_M) * GRID_CELL_M);
  let n = Math.max(x1 - x0, y1 - y0);
  n += n % 2;  // an even count puts the centre, and so every line, on a multiple of 10 cm
  const centre = [Math.round((x0 + x1) / 2), Math.round((y0 + y1) / 2)].map((c) => c * GRID_CELL_M);
  const z = Math.floor((lo[2] - 0.02) / GRID_CELL_M) * GRID_CELL_M;
  return { size_m: n * GRID_CELL_M, divisions: n, centre, z_m: z };
}

function frameCaption(grid) {
  return "Trunk frame, metres: origin at the sterno-clavicular joint; x forward, y the subject's left, z up. " +
    `Ruler ticks every ${TICK_M * 100} cm; floor grid in ${GRID_CELL_M * 100} cm squares, ` +
    `${(-grid.z_m).toFixed(2)} m below the origin.`;
}

/** A text label that stays facing the camera, `height` metres tall in the scene. */
function textSprite(text, height, color) {
  const canvas = document.createElement('canvas');
  const px = 64;
  const font = `${px}px system-ui, sans-serif`;
  let g = canvas.getContext('2d');
  g.font = font;
  canvas.width = Math.ceil(g.measureText(text).width) + 16;
  canvas.height = Math.round(px * 1.3);
  g = canvas.getContext('2d');
  g.font = font;
  g.textBaseline = 'middle';
  g.fillStyle = 'rgba(255,255,255,0.8)';
  g.fillRect(0, 0, canvas.width, canvas.height);
  g.fillStyle = color;
  g.fillText(text, 8, canvas.height / 2);
  const texture = new CanvasTexture(canvas);
  texture.colorSpace = SRGBColorSpace;
  const sprite = new Sprite(new SpriteMaterial({ map: texture, depthTest: false, transparent: true }));
  sprite.scale.set((height * canvas.width) / canvas.height, height, 1);
  sprite.renderOrder = 10;
  sprite.userData.text = text;
  return sprite;
}

/** A scene of one run's synthesis beside its captured motion, in the trunk frame's axes. */
class RunScene {
  constructor(grid) {
    this.scene = new Scene();
    this.scene.background = new Color('#ffffff');
    this.scene.add(new AmbientLight('#ffffff', 1.2));
    const sun = new DirectionalLight('#ffffff', 1.6);
    sun.position.set(1, 2, 1.5);
    this.scene.add(sun);
    this.grid = new GridHelper(grid.size_m, grid.divisions, '#bbbbbb', '#e4e4e4');
    this.grid.position.set(...toScene(grid.centre[0], grid.centre[1], grid.z_m));
    this.scene.add(this.grid);
    this.addAxes(grid);
    this.views = [];
    this.targets = [];
  }

  addAxes(grid) {
    const segments = [];
    const push = (a, b) => segments.push(...toScene(...a), ...toScene(...b));
    const half = 0.012;
    this.axisLabels = [];
    this.tickLabels = [];
    for (const axis of AXES) {
      const at = (d) => axis.dir.map((c) => c * d);
      push([0, 0, 0], at(AXIS_LENGTH_M));
      // Ticks across the axis, in the plane of the next axis.
      const across = [axis.dir[2], axis.dir[0], axis.dir[1]];
      for (let d = TICK_M; d <= AXIS_LENGTH_M + 1e-9; d += TICK_M) {
        const p = at(d);
        push(p.map((c, i) => c - across[i] * half), p.map((c, i) => c + across[i] * half));
      }
      const label = textSprite(axis.text, 0.05, '#222');
      label.position.set(...toScene(...at(AXIS_LENGTH_M + 0.065)));
      label.userData.axis = axis.name;
      this.scene.add(label);
      this.axisLabels.push(label);
    }
    // The ruler's numbers, along the up axis (upright on the screen from any camera on the orbit).
    for (let d = TICK_M; d <= AXIS_LENGTH_M + 1e-9; d += TICK_M) {
      const label = textSprite(`${Math.round(d * 100)} cm`, 0.04, '#555');
      label.position.set(...toScene(-0.05, 0, d));
      this.scene.add(label);
      this.tickLabels.push(label);
    }
    const corner = textSprite(`floor grid: ${GRID_CELL_M * 100} cm squares`, 0.045, '#666');
    corner.position.set(...toScene(grid.centre[0] + 0.1, grid.centre[1] + grid.size_m / 2 - 0.05, grid.z_m + 0.03));
    this.scene.add(corner);
    const g = new BufferGeometry();
    g.setAttribute('position', new BufferAttribute(new Float32Array(segments), 3));
    this.axes = new LineSegments(g, new LineBasicMaterial({ color: '#444444' }));
    this.scene.add(this.axes);
  }

  /** The drawn frame markers, read back from the scene objects in trunk coordinates. */
  markers() {
    const trunk = (o) => toTrunk(o.position.x, o.position.y, o.position.z);
    const p = this.axes.geometry.attributes.position.array;
    const ends = AXES.map((_, k) => {
      // Each axis is its line then its ticks: the line is the first segment of its block.
      const per = 2 + 2 * Math.round(AXIS_LENGTH_M / TICK_M);
      const i = k * per * 3;
      return { from: toTrunk(p[i], p[i + 1], p[i + 2]), to: toTrunk(p[i + 3], p[i + 4], p[i + 5]) };
    });
    // Grid line spacing from the grid's own vertices (lines parallel to scene z sit at fixed x).
    const gv = this.grid.geometry.attributes.position.array;
    const xs = [...new Set(Array.from({ length: gv.length / 3 }, (_, i) => gv[i * 3].toFixed(6)))].map(Number).sort((a, b) => a - b);
    const steps = xs.slice(1).map((x, i) => x - xs[i]);
    return {
      axes: this.axisLabels.map((l, k) => ({ name: l.userData.axis, text: l.userData.text, label: trunk(l), ...ends[k] })),
      ticks: this.tickLabels.map((l) => ({ text: l.userData.text, at: trunk(l) })),
      grid: { cell_m: Math.min(...steps), max_cell_m: Math.max(...steps), z_m: trunk(this.grid)[2],
        lines_x_m: xs.map((x) => x + this.grid.position.x) },
    };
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

/**
 * A run id short enough for its column: the model, IK, searcher and seed that end most ids have
 * columns of their own, so they are cut to "…", and a long rest keeps its head and tail. The full
 * id is the cell's tooltip.
 */
function abbreviateId(run, max = 15) {
  let id = String(run.id);
  const tail = `.${run.model}.${run.ik}.${run.searcher}.s${run.seed}`;
  let cut = '';
  if (id.length > max && id.endsWith(tail) && id.length > tail.length) {
    id = id.slice(0, id.length - tail.length);
    cut = max >= 12 ? '.…' : '';
  }
  return middleCut(id, max - cut.length) + cut;
}

/** Text cut to `max` characters in the middle ("S01_t4…m19+20"), for ids whose head and tail both matter. */
function middleCut(text, max) {
  const t = String(text);
  if (t.length <= max) return t;
  const keep = max - 1;
  return `${t.slice(0, Math.ceil(keep / 2))}…${t.slice(t.length - Math.floor(keep / 2))}`;
}

function motionsText(r, max = Infinity) {
  const motions = r.syntheses.map((s) => s.motion);
  if (motions.length === 0) return '(none)';
  const more = motions.length > 1 ? ` +${motions.length - 1}` : '';
  return middleCut(motions[0], max - more.length) + more;
}

// The run table's columns: what a cell shows (text), what it sorts by (value), its tooltip (hover).
const COLUMNS = [
  { key: 'id', label: 'run', title: 'run id, abbreviated: hover over a cell for the whole id', value: (r) => r.id,
    text: (r, max) => abbreviateId(r, max), fit: true, hover: (r) => String(r.id) },
  { key: 'model', label: 'model', title: 'synergy model', value: (r) => r.model },
  { key: 'ik', label: 'IK', title: 'inverse-kinematics optimiser', value: (r) => r.ik },
  { key: 'searcher', label: 'search', title: 'parameter searcher', value: (r) => r.searcher },
  { key: 'seed', label: 'seed', title: 'random seed', numeric: true, value: (r) => r.seed },
  { key: 'motion', label: 'motions', title: 'the motions the run was fitted on (hover for its training set)',
    value: (r) => motionsText(r), text: (r, max) => motionsText(r, max), fit: true,
    hover: (r) => `${r.syntheses.map((x) => x.motion).join(', ')} (training set ${r.training_set})` },
  { key: 'distance', label: 'distance (cm)', numeric: true, value: (r) => r.distance_m, text: (r) => formatCm(r.distance_m),
    title: 'd, the distance to the captured arm: mean over frames and arm points, averaged over the training motions' },
];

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
  const bounds = boundsOf(doc);
  const grid = gridFor(bounds);
  const caption = el('div', { class: 'caption', id: 'frame-caption' }, frameCaption(grid));
  stage.append(labelA, labelB);
  leftCol.append(stage, caption);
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
  distPanel.append(el('h2', {}, 'Distance to the captured arm, per frame (mean over the arm points)'), distCanvas);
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
  const colgroup = el('colgroup');
  const head = el('tr');
  for (const c of COLUMNS) {
    colgroup.append(el('col', { class: `col-${c.key}` }));
    const th = el('th', { 'data-key': c.key, title: c.title, 'aria-sort': 'none', class: c.numeric ? 'num' : '' });
    th.append(el('span', {}, c.label), el('span', { class: 'arrow' }, ''));
    th.setAttribute('tabindex', '0');
    th.addEventListener('click', () => api.sortBy(c.key));
    th.addEventListener('keydown', (e) => {
      if (e.key === 'Enter' || e.key === ' ') {
        e.preventDefault();
        api.sortBy(c.key);
      }
    });
    head.append(th);
  }
  const thead = el('thead');
  thead.append(head);
  const tbody = el('tbody');
  table.append(colgroup, thead, tbody);
  runsWrap.append(table);
  runsPanel.append(el('h2', {}, 'Runs (click a row to show it, a heading to sort; the compare list offers runs of the same motion)'),
    runsWrap);
  rightCol.append(runsPanel);

  doc.runs.forEach((r, i) => {
    const tr = el('tr', { class: 'run', 'data-index': String(i) });
    for (const c of COLUMNS) {
      const v = c.value(r);
      const text = c.text ? c.text(r) : v;
      const cls = [c.numeric ? 'num' : '', c.key === 'id' || c.key === 'motion' ? c.key : ''].filter(Boolean).join(' ');
      tr.append(el('td', { class: cls, title: c.hover ? c.hover(r) : String(text) }, text));
    }
    tr.addEventListener('click', () => api.select(i));
    tbody.append(tr);
  });
  const sort = { key: null, dir: 1 };

  // Ids and motion names shortened to as many characters as their column shows (monospace), so
  // that nothing is cut by the column's edge; again when the window is resized.
  function fitColumns() {
    const first = tbody.firstElementChild;
    if (!first) return;
    COLUMNS.forEach((c, k) => {
      if (!c.fit) return;
      const cell = first.children[k];
      const style = getComputedStyle(cell);
      const g = document.createElement('canvas').getContext('2d');
      g.font = `${style.fontSize} ${style.fontFamily}`;
      const room = cell.clientWidth - parseFloat(style.paddingLeft) - parseFloat(style.paddingRight);
      const max = Math.max(3, Math.floor(room / g.measureText('0').width));
      for (const tr of tbody.children) tr.children[k].textContent = c.text(doc.runs[Number(tr.getAttribute('data-index'))], max);
    });
  }
  fitColumns();

  function sortRows(key, dir) {
    const c = COLUMNS.find((x) => x.key === key);
    if (!c) throw new Error(`no column '${key}'`);
    sort.key = key;
    sort.dir = dir;
    const rows = [...tbody.children];
    const value = (tr) => c.value(doc.runs[Number(tr.getAttribute('data-index'))]);
    const index = (tr) => Number(tr.getAttribute('data-index'));
    rows.sort((x, y) => {
      const a = value(x), b = value(y);
      let d;
      if (c.numeric) {
        // Runs without a value (a failed run has no distance) stay last in either direction.
        const fa = Number.isFinite(a), fb = Number.isFinite(b);
        if (!fa || !fb) return fa === fb ? index(x) - index(y) : fa ? -1 : 1;
        d = a - b;
      } else {
        d = String(a) < String(b) ? -1 : String(a) > String(b) ? 1 : 0;
      }
      return d * dir || index(x) - index(y);
    });
    tbody.append(...rows);
    for (const th of head.children) {
      const on = th.getAttribute('data-key') === key;
      th.setAttribute('aria-sort', on ? (dir > 0 ? 'ascending' : 'descending') : 'none');
      th.lastChild.textContent = on ? (dir > 0 ? ' ▲' : ' ▼') : '';
    }
  }

  // three.js: one renderer, one camera, one or two scenes side by side.
  const renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  stage.append(renderer.domElement);
  const webgl = !!renderer.getContext();
  // Looking at the motions' box (with the axes' labels and the floor) from in front of the subject,
  // to its right and a little above, as close as keeps the box's corners inside the view.
  const camera = new PerspectiveCamera(35, 1, 0.01, 50);
  const orbit = new OrbitControls(camera, renderer.domElement);
  const framed = [bounds[0].map((v, c) => Math.min(v, c === 2 ? grid.z_m : v)), bounds[1].map((v) => Math.max(v, AXIS_LENGTH_M + 0.09))];
  const corners = [];
  for (let k = 0; k < 8; ++k) corners.push(new Vector3(...toScene(...[0, 1, 2].map((c) => framed[(k >> c) & 1][c]))));
  function frameCamera(aspect) {
    const view = new Vector3(...toScene(0.75, -1.3, 0.45)).normalize();
    const target = new Vector3(...toScene(...[0, 1, 2].map((c) => (framed[0][c] + framed[1][c]) / 2)));
    let distance = 2;
    camera.aspect = aspect;
    camera.updateProjectionMatrix();
    for (let pass = 0; pass < 6; ++pass) {
      camera.position.copy(target).addScaledVector(view, distance);
      camera.lookAt(target);
      camera.updateMatrixWorld();
      const ndc = corners.map((c) => c.clone().project(camera));
      const lo = [Math.min(...ndc.map((q) => q.x)), Math.min(...ndc.map((q) => q.y))];
      const hi = [Math.max(...ndc.map((q) => q.x)), Math.max(...ndc.map((q) => q.y))];
      // Re-centre on the box's image, then move in or out until it fills 92% of the view.
      const halfH = distance * Math.tan(((camera.fov / 2) * Math.PI) / 180), halfW = halfH * aspect;
      const right = new Vector3().setFromMatrixColumn(camera.matrixWorld, 0), up = new Vector3().setFromMatrixColumn(camera.matrixWorld, 1);
      target.addScaledVector(right, ((lo[0] + hi[0]) / 2) * halfW).addScaledVector(up, ((lo[1] + hi[1]) / 2) * halfH);
      distance *= Math.max((hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2) / 0.92;
    }
    camera.position.copy(target).addScaledVector(view, distance);
    orbit.target.copy(target);
    orbit.update();
  }
  // Framed again when one view becomes two side by side, or back (each half is narrower).
  let framedFor = null;
  const sceneA = new RunScene(grid);
  const sceneB = new RunScene(grid);
  const speedChart = new Chart(speedCanvas, 'hand speed (m/s)');
  const distChart = new Chart(distCanvas, 'distance (cm)');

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
    if (framedFor !== split) {
      framedFor = split;  // first: frameCamera's orbit.update() renders again
      frameCamera(Math.max(0.3, (split ? w / 2 : w) / Math.max(1, h)));
    }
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
    if (a.speed) speeds.push({ label: `synthesised (${runA.model}/${runA.ik})`, color: COLOR.a, values: a.speed, dt: 1 / a.rate, scale: 1 });
    if (b && b.speed) speeds.push({ label: `compared (${runB.model}/${runB.ik})`, color: COLOR.b, values: b.speed, dt: 1 / b.rate, scale: 1 });
    speedChart.setSeries(speeds);
    const dists = [];
    if (a.frameDistance) dists.push({ label: `synthesised (${runA.model}/${runA.ik})`, color: COLOR.a, values: a.frameDistance, dt: 1 / a.rate, scale: 100 });
    if (b && b.frameDistance) dists.push({ label: `compared (${runB.model}/${runB.ik})`, color: COLOR.b, values: b.frameDistance, dt: 1 / b.rate, scale: 100 });
    distChart.setSeries(dists);
  }

  /** The selected run in plain words: what it is, how far from the captured arm, how it ended. */
  function describe(run, s) {
    const lines = [`${run.model} model · ${run.ik} inverse kinematics · ${run.searcher} search · seed ${run.seed}` +
      (run.status === 'ok' ? '' : ` · the run failed`)];
    lines.push(`run ${run.id}`);
    if (s) {
      lines.push(`${formatCm(s.distance_m)} cm from the captured arm on ${s.motion} (mean over its frames and arm points)`);
      if (run.syntheses.length > 1)
        lines.push(`${formatCm(run.distance_m)} cm over the run's ${run.syntheses.length} training motions`);
      lines.push(stopWords(s));
    } else {
      lines.push('no synthesised motion stored');
    }
    if (run.parameters.length)
      lines.push(`parameters: ${run.parameters.map(([n, v]) => `${n} = ${Number(v).toPrecision(4)}`).join(', ')}`);
    if (run.message) lines.push(`note: ${run.message}`);
    return lines.join('\n');
  }

  /** Why a synthesis ended (core::StopReason), and whether the arm was held on the last target. */
  function stopWords(s) {
    const words = {
      frames_complete: `all ${s.frames} frames synthesised`,
      reached: `stopped at frame ${s.frames - 1}: the last target was reached`,
      stalled: `stopped at frame ${s.frames - 1}: the hand had stalled`,
      frame_limit: `stopped at the frame limit (${s.frames} frames)`,
      numerical_failure: `stopped at frame ${s.frames - 1}: the update became non-finite (numerical failure)`,
    }[s.stop_reason] || `stopped at frame ${s.frames - 1} (${s.stop_reason})`;
    const held = s.held_from_frame >= 0
      ? `; the arm held still from frame ${s.held_from_frame} (${(s.held_from_frame / s.rate).toFixed(2)} s), once the last target was reached`
      : '';
    return words + held;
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
    const stageLabel = (r, x) => `${r.model} · ${r.ik} · ${r.searcher}: ${formatCm(x.distance_m)} cm from the captured arm`;
    labelA.textContent = stageLabel(runA, a);
    if (b) labelB.textContent = stageLabel(doc.runs[state.b], b);
    params.textContent = describe(runA, a) + (b ? `\n\ncompared: ${describe(doc.runs[state.b], b)}` : '');
    legend.replaceChildren();
    const short = (r) => `${r.model} · ${r.ik} · ${r.searcher}, seed ${r.seed}`;
    for (const [name, color] of [[`captured (${a.motion})`, COLOR.captured], [`synthesised (${short(runA)})`, COLOR.a],
      ...(b ? [[`compared (${short(doc.runs[state.b])})`, COLOR.b]] : []), ['targets', COLOR.target]]) {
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
    fitColumns();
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

  /**
   * Where the page opens: the first motion (in motion-id order), the run closest to it (lowest
   * distance on that motion; the first such run in table order on a tie), at the frame of the
   * captured hand's peak speed, where the arms differ most visibly (frame 0 starts them together).
   */
  function initialView() {
    const ids = [...new Set(doc.runs.flatMap((r) => r.syntheses.map((s) => s.motion)))].sort();
    if (ids.length === 0) return { run: Math.max(0, doc.runs.findIndex((r) => r.syntheses.length > 0)), synthesis: 0, frame: 0, motion: null };
    const motion = ids[0];
    let run = -1, synthesis = 0, best = Infinity;
    doc.runs.forEach((r, i) => r.syntheses.forEach((s, k) => {
      if (s.motion !== motion) return;
      const d = Number.isFinite(s.distance_m) ? s.distance_m : Infinity;
      if (run < 0 || d < best) [run, synthesis, best] = [i, k, d];
    }));
    const captured = doc.motions.get(motion);
    const speedOf = captured && captured.speed ? captured.speed : doc.runs[run].syntheses[synthesis].speed;
    let frame = 0;
    if (speedOf) for (let f = 1; f < speedOf.length; ++f) if (speedOf[f] > speedOf[frame]) frame = f;
    return { run, synthesis, frame, motion };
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
    selected: () => ({ a: state.a, b: state.b, synthesis: state.synthesis,
      motion: (synthesisOf(state.a) || {}).motion || null }),
    /** Sorts the run table by a column ('id', 'model', 'ik', 'searcher', 'seed', 'motion', 'distance'):
     * ascending, or the other way when it is already sorted by it (as a click on its heading does). */
    sortBy(key, dir = undefined) {
      sortRows(key, dir !== undefined ? dir : sort.key === key ? -sort.dir : 1);
    },
    sorted: () => ({ key: sort.key, dir: sort.dir }),
    /** The frame markers as drawn (axes, ruler ticks, grid), in trunk coordinates. */
    markers: () => sceneA.markers(),
    /** Canvas pixel (device pixels) where a trunk-frame point is drawn in the left view. */
    screenOfTrunk(p) {
      const w = renderer.domElement.width, h = renderer.domElement.height;
      const vw = state.b >= 0 ? w / 2 : w;
      camera.aspect = vw / h;
      camera.updateProjectionMatrix();
      const q = new Vector3(...toScene(...p)).project(camera);
      return [((q.x + 1) / 2) * vw, ((1 - q.y) / 2) * h];
    },
    /** Where each chart draws its curves and its legend (CSS pixels in the canvas). */
    chartLayout: () => ({ speed: speedChart.layout, distance: distChart.layout }),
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
  const initial = initialView();
  api.initial = initial;
  if (doc.runs.length > 0) {
    api.select(initial.run, initial.synthesis);
    setFrame(initial.frame);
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
