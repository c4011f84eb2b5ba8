// A small line chart on a 2-D canvas: several series over time, axes with ticks, a legend in its
// own row above the curves (never on them), and a cursor at the current time. Redrawn whole on
// every change (a few hundred points per series).

function niceStep(range, target) {
  const raw = range / Math.max(1, target);
  const mag = 10 ** Math.floor(Math.log10(raw));
  for (const m of [1, 2, 5, 10]) if (m * mag >= raw) return m * mag;
  return 10 * mag;
}

export class Chart {
  /**
   * @param {HTMLCanvasElement} canvas
   * @param {string} yLabel axis label, with its unit
   */
  constructor(canvas, yLabel) {
    this.canvas = canvas;
    this.yLabel = yLabel;
    this.series = [];
    this.cursor = 0;
  }

  /** series: [{label, color, values (array-like), dt (s per sample), scale}] */
  setSeries(series) {
    this.series = series.filter((s) => s.values && s.values.length > 0);
    this.draw();
  }

  setCursor(t) {
    this.cursor = t;
    this.draw();
  }

  draw() {
    const c = this.canvas;
    const ratio = window.devicePixelRatio || 1;
    const w = c.clientWidth || 300;
    const h = c.clientHeight || 150;
    if (c.width !== Math.round(w * ratio) || c.height !== Math.round(h * ratio)) {
      c.width = Math.round(w * ratio);
      c.height = Math.round(h * ratio);
    }
    const g = c.getContext('2d');
    g.setTransform(ratio, 0, 0, ratio, 0, 0);
    g.clearRect(0, 0, w, h);
    g.font = '11px sans-serif';
    // The legend's rows first, one entry per series, wrapped to the width; the curves below them.
    const left = 52, right = 8, bottom = 30, rowH = 15, legendTop = 2;
    const entries = [];
    let lx = left, row = 0;
    for (const s of this.series) {
      const width = 16 + g.measureText(s.label).width;
      if (lx > left && lx + width > w - right) {
        lx = left;
        ++row;
      }
      entries.push({ s, x: lx, row });
      lx += width + 14;
    }
    const rows = this.series.length ? row + 1 : 0;
    const top = legendTop + rows * rowH + 8;
    const pw = w - left - right, ph = h - top - bottom;
    let tmax = 0, ymax = 0;
    for (const s of this.series) {
      tmax = Math.max(tmax, (s.values.length - 1) * s.dt);
      for (let i = 0; i < s.values.length; ++i) if (Number.isFinite(s.values[i])) ymax = Math.max(ymax, s.values[i] * s.scale);
    }
    if (tmax <= 0) tmax = 1;
    if (ymax <= 0) ymax = 1;
    ymax *= 1.05;
    const x = (t) => left + (t / tmax) * pw;
    const y = (v) => top + ph - (v / ymax) * ph;
    g.fillStyle = '#555';
    g.strokeStyle = '#ddd';
    g.lineWidth = 1;
    const ty = niceStep(ymax, 4);
    g.textAlign = 'right';
    for (let v = 0; v <= ymax; v += ty) {
      g.beginPath();
      g.moveTo(left, y(v));
      g.lineTo(left + pw, y(v));
      g.stroke();
      g.fillText(v.toFixed(ty < 0.1 ? 2 : ty < 1 ? 1 : 0), left - 4, y(v) + 4);
    }
    g.textAlign = 'center';
    const tx = niceStep(tmax, 6);
    for (let t = 0; t <= tmax + 1e-9; t += tx) g.fillText(t.toFixed(tx < 1 ? 1 : 0), x(t), top + ph + 14);
    g.textAlign = 'right';
    g.fillText('time (s)', left + pw, top + ph + 27);
    g.save();
    g.translate(12, top + ph / 2);
    g.rotate(-Math.PI / 2);
    g.textAlign = 'center';
    g.fillText(this.yLabel, 0, 0);
    g.restore();
    g.textAlign = 'left';
    for (const s of this.series) {
      g.strokeStyle = s.color;
      g.lineWidth = 1.6;
      g.beginPath();
      let pen = false;
      for (let i = 0; i < s.values.length; ++i) {
        const v = s.values[i] * s.scale;
        if (!Number.isFinite(v)) {
          pen = false;
          continue;
        }
        if (pen) g.lineTo(x(i * s.dt), y(v));
        else g.moveTo(x(i * s.dt), y(v));
        pen = true;
      }
      g.stroke();
    }
    let legendRight = left;
    for (const { s, x: ex, row: r } of entries) {
      const yy = legendTop + r * rowH + rowH / 2;
      g.fillStyle = s.color;
      g.fillRect(ex, yy - 1.5, 12, 3);
      g.fillStyle = '#333';
      g.fillText(s.label, ex + 16, yy + 4);
      legendRight = Math.max(legendRight, ex + 16 + g.measureText(s.label).width);
    }
    /** CSS pixels [x0, y0, x1, y1] of the curves' box and of the legend (null without series). */
    this.layout = { plot: [left, top, left + pw, top + ph], legend: rows ? [left, legendTop, legendRight, legendTop + rows * rowH] : null };
    g.strokeStyle = '#c00';
    g.lineWidth = 1;
    g.beginPath();
    g.moveTo(x(Math.min(this.cursor, tmax)), top);
    g.lineTo(x(Math.min(this.cursor, tmax)), top + ph);
    g.stroke();
  }
}
