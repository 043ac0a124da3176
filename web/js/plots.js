// Eigenvalues against speed: real parts and imaginary parts by mode, drawn with uPlot (loaded
// as the global `uPlot` from vendor/). The stable intervals are shaded from the API's exact
// band, never from the sampled grid: an interval narrower than a grid step is still drawn, at
// least a few pixels wide, with its edges where the band says they are.

import { errorBars, drawErrorBars } from './band_errors.js';

export const MODE_COLORS = { weave: '#1f6fb4', capsize: '#c0392b', castor: '#2e8b3e' };
const OTHER_COLOR = '#7f5fa8';
const BAND_FILL = 'rgba(46, 160, 67, 0.17)';
const BAND_EDGE = '#2e7d32';
const COMPARE_FILL = 'rgba(230, 126, 34, 0.13)';
const COMPARE_EDGE = '#d35400';
const MIN_BAND_CSS_PX = 3;

// "weave", "weave 2", ... as the legend names each branch of a mode.
export function modeLabel(m) {
  return m.branch > 0 ? `${m.mode} ${m.branch + 1}` : m.mode;
}

function fmt4(u, v) {
  return v === null || v === undefined ? '—' : v.toFixed(4);
}

// Draws the stable intervals of one band into the plotting area (canvas pixels).
function shadeIntervals(u, intervals, fill, edge, dashed, labels) {
  if (!intervals?.length) return;
  const { ctx } = u;
  const { left, top, width, height } = u.bbox;
  const minPx = MIN_BAND_CSS_PX * devicePixelRatio;
  ctx.save();
  ctx.beginPath();
  ctx.rect(left, top, width, height);
  ctx.clip();
  for (const [lo, hi] of intervals) {
    let x0 = u.valToPos(lo, 'x', true);
    let x1 = hi === null ? left + width + 10 : u.valToPos(hi, 'x', true);
    if (x1 - x0 < minPx) {
      const mid = (x0 + x1) / 2;
      x0 = mid - minPx / 2;
      x1 = mid + minPx / 2;
    }
    ctx.fillStyle = fill;
    ctx.fillRect(x0, top, x1 - x0, height);
    ctx.strokeStyle = edge;
    ctx.lineWidth = devicePixelRatio;
    ctx.setLineDash(dashed ? [4 * devicePixelRatio, 3 * devicePixelRatio] : []);
    for (const [x, v] of [[u.valToPos(lo, 'x', true), lo], [hi === null ? null : u.valToPos(hi, 'x', true), hi]]) {
      if (v === null) continue;
      ctx.beginPath();
      ctx.moveTo(x, top);
      ctx.lineTo(x, top + height);
      ctx.stroke();
    }
  }
  if (labels) labelEdges(u, intervals, edge);
  ctx.restore();
}

// The exact edge speeds written at the top of the plot, skipping any that would overlap.
function labelEdges(u, intervals, color) {
  const { ctx } = u;
  const { left, top, width } = u.bbox;
  const dpr = devicePixelRatio;
  ctx.font = `${11 * dpr}px system-ui, sans-serif`;
  ctx.fillStyle = color;
  ctx.textBaseline = 'top';
  ctx.textAlign = 'left';  // uPlot leaves the alignment of its last axis label behind
  let lastRight = -Infinity;
  for (const [lo, hi] of intervals) {
    for (const [v, side] of [[lo, 'lo'], [hi, 'hi']]) {
      if (v === null) continue;
      const x = u.valToPos(v, 'x', true);
      if (x < left || x > left + width) continue;
      const text = v.toFixed(4);
      const w = ctx.measureText(text).width;
      const x0 = side === 'lo' ? x - w - 3 * dpr : x + 3 * dpr;
      if (x0 < lastRight + 4 * dpr || x0 < left || x0 + w > left + width) continue;
      ctx.fillStyle = 'rgba(255, 255, 255, 0.85)';
      ctx.fillRect(x0 - dpr, top + 2 * dpr, w + 2 * dpr, 13 * dpr);
      ctx.fillStyle = color;
      ctx.fillText(text, x0, top + 3 * dpr);
      lastRight = x0 + w;
    }
  }
}

function zeroLine(u) {
  const y = u.valToPos(0, 'y', true);
  const { left, top, width, height } = u.bbox;
  if (y < top || y > top + height) return;
  const { ctx } = u;
  ctx.save();
  ctx.strokeStyle = '#555';
  ctx.lineWidth = devicePixelRatio;
  ctx.beginPath();
  ctx.moveTo(left, y);
  ctx.lineTo(left + width, y);
  ctx.stroke();
  ctx.restore();
}

export class EigenPlots {
  // reEl, imEl: containers of the two plots; readoutEl: where the hover read-out is written.
  constructor(reEl, imEl, readoutEl) {
    this.reEl = reEl;
    this.imEl = imEl;
    this.readoutEl = readoutEl;
    this.re = null;
    this.im = null;
    this.clip = true;  // real parts: clip the axis to ±clipLimit so the weave and capsize stay readable
    this.clipLimit = 10;
    this.view = null;  // {sweep, band, compare}
    this.syncing = false;
    this.rev = 0;
    new ResizeObserver(() => this.resize()).observe(reEl);
  }

  // view: {sweep, band, compare: {label, sweep, band} | null}; keeps the zoom when keepZoom.
  render(view, { keepZoom = true } = {}) {
    const zoom = keepZoom && this.re && this.zoomed ? { min: this.re.scales.x.min, max: this.re.scales.x.max } : null;
    this.view = view;
    this.destroy();
    const { sweep } = view;
    const compare = view.compare && view.compare.sweep && view.compare.sweep.speeds.length === sweep.speeds.length
      ? view.compare : null;
    const modes = sweep.modes.map((m) => ({ m, prefix: '', dash: m.branch > 0 ? [7, 4] : undefined, alpha: '' }));
    if (compare) {
      for (const m of compare.sweep.modes)
        modes.push({ m, prefix: `${compare.label}: `, dash: m.branch > 0 ? [2, 3] : [9, 3, 2, 3], alpha: 'aa' });
    }
    const series = (part) => [
      { label: 'speed', value: (u, v) => (v === null || v === undefined ? '—' : `${v.toFixed(3)} m/s`) },
      ...modes.map(({ m, prefix, dash, alpha }) => ({
        label: prefix + modeLabel(m),
        stroke: (MODE_COLORS[m.mode] || OTHER_COLOR) + alpha,
        width: prefix ? 1.5 : 2,
        dash,
        spanGaps: false,
        pxAlign: 0,  // no snapping of the curves to whole pixels (it draws shallow slopes as stairs)
        value: fmt4,
        points: { show: false },
      })),
    ];
    const data = (part) => [sweep.speeds, ...modes.map(({ m }) => m[part])];
    const intervals = view.band?.stable_intervals || [];
    const compareIntervals = compare?.band?.stable_intervals || [];
    const bars = errorBars(view.band);  // how sure the edges are, when the band answer says
    const width = Math.max(320, this.reEl.clientWidth);
    const make = (el, part, ylabel) => {
      const opts = {
        width,
        height: 270,
        cursor: { sync: { key: 'bikestab-eig', setSeries: true }, drag: { x: true, y: false, setScale: true } },
        legend: { live: true },
        scales: {
          x: { time: false },
          y: part === 're'
            ? { range: (u, min, max) => this.realRange(min, max) }
            : { range: (u, min, max) => uPlot.rangeNum(min, max, 0.1, true) },
        },
        axes: [
          { label: 'forward speed v [m/s]', grid: { stroke: '#eee' } },
          { label: ylabel, grid: { stroke: '#eee' }, size: 55 },
        ],
        series: series(part),
        hooks: {
          drawClear: [(u) => {
            shadeIntervals(u, compareIntervals, COMPARE_FILL, COMPARE_EDGE, true);
            shadeIntervals(u, intervals, BAND_FILL, BAND_EDGE, false, true);
            drawErrorBars(u, bars, BAND_EDGE);
          }],
          draw: [zeroLine],
          setScale: [(u, key) => this.onScale(u, key)],
          setCursor: [(u) => this.onCursor(u)],
        },
      };
      return new uPlot(opts, data(part), el);
    };
    this.re = make(this.reEl, 're', 'Re(s) [1/s]');
    this.im = make(this.imEl, 'im', 'Im(s) [1/s]');
    if (zoom && zoom.max > zoom.min) this.setX(zoom.min, zoom.max);
    else this.zoomed = false;
    this.rev += 1;
    this.reEl.dataset.rev = String(this.rev);
    this.reEl.dataset.intervals = JSON.stringify(intervals);
    this.reEl.dataset.errorBars = JSON.stringify(bars);
    this.reEl.dataset.series = String(modes.length);
    this.onCursor(this.re);
  }

  realRange(min, max) {
    let lo = min;
    let hi = max;
    if (this.clip) {
      lo = Math.max(lo, -this.clipLimit);
      hi = Math.min(hi, this.clipLimit);
    }
    if (!(hi > lo)) return [-1, 1];
    return uPlot.rangeNum(lo, hi, 0.05, true);
  }

  setClip(on) {
    this.clip = on;
    if (this.view) this.render(this.view);
  }

  onScale(u, key) {
    if (key !== 'x' || this.syncing) return;
    const other = u === this.re ? this.im : this.re;
    if (!other) return;
    const { min, max } = u.scales.x;
    const speeds = this.view.sweep.speeds;
    this.zoomed = min > speeds[0] + 1e-12 || max < speeds[speeds.length - 1] - 1e-12;
    this.syncing = true;
    other.setScale('x', { min, max });
    this.syncing = false;
  }

  setX(min, max) {
    this.re.setScale('x', { min, max });
  }

  resetZoom() {
    if (!this.re) return;
    const s = this.view.sweep.speeds;
    this.setX(s[0], s[s.length - 1]);
    this.zoomed = false;
  }

  onCursor(u) {
    if (!this.readoutEl || !this.view) return;
    const i = u.cursor.idx;
    const { sweep } = this.view;
    if (i === null || i === undefined) {
      this.readoutEl.textContent = 'Hover over a plot to read the eigenvalues at a speed; drag to zoom, double-click to zoom out.';
      return;
    }
    const parts = sweep.modes.map((m) => {
      const re = m.re[i];
      const im = m.im[i];
      if (re === null || re === undefined) return null;
      const sign = im < 0 ? '−' : '+';
      return `${modeLabel(m)} ${re.toFixed(4)} ${sign} ${Math.abs(im).toFixed(4)}i`;
    }).filter(Boolean);
    const stable = sweep.stable?.[i];
    this.readoutEl.textContent = `v = ${sweep.speeds[i].toFixed(3)} m/s: ${stable ? 'stable' : 'unstable'}; ${parts.join('; ')} [1/s]`;
  }

  resize() {
    const width = Math.max(320, this.reEl.clientWidth);
    for (const p of [this.re, this.im]) if (p && Math.abs(p.width - width) > 2) p.setSize({ width, height: 270 });
  }

  destroy() {
    for (const p of [this.re, this.im]) if (p) p.destroy();
    this.re = null;
    this.im = null;
  }
}
