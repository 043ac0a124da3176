// The simulation panel: a nonlinear run of the bicycle in the editor (POST /api/v1/simulate)
// from a chosen push, roll and steer against time (nonlinear and linear overlaid), and an
// animation drawn from the simulated states: a top view with both contact paths and a rear
// view with the lean, with play, pause and a time scrubber.

import { request, ApiError } from './api.js';

const $ = (id) => document.getElementById(id);

function drawSeries(canvas, t, series, label) {
  const ctx = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height;
  ctx.clearRect(0, 0, w, h);
  let lo = Infinity, hi = -Infinity;
  for (const s of series) for (const y of s.y) { if (y < lo) lo = y; if (y > hi) hi = y; }
  if (!(hi > lo)) { hi = lo + 1e-9; }
  const pad = 0.1 * (hi - lo);
  lo -= pad; hi += pad;
  const T = t[t.length - 1] || 1;
  const X = (x) => 40 + (w - 50) * (x / T);
  const Y = (y) => h - 20 - (h - 30) * ((y - lo) / (hi - lo));
  ctx.strokeStyle = '#999'; ctx.lineWidth = 1;
  ctx.beginPath(); ctx.moveTo(40, Y(0)); ctx.lineTo(w - 10, Y(0)); ctx.stroke();
  ctx.fillStyle = '#333'; ctx.font = '11px sans-serif';
  ctx.fillText(label, 44, 12);
  ctx.fillText(hi.toPrecision(3), 2, 14); ctx.fillText(lo.toPrecision(3), 2, h - 22);
  ctx.fillText(`${T.toFixed(2)} s`, w - 48, h - 6);
  for (const s of series) {
    ctx.strokeStyle = s.color; ctx.lineWidth = s.width || 1.5; ctx.setLineDash(s.dash || []);
    ctx.beginPath();
    s.y.forEach((y, i) => (i ? ctx.lineTo(X(t[i]), Y(y)) : ctx.moveTo(X(t[i]), Y(y))));
    ctx.stroke();
  }
  ctx.setLineDash([]);
}

export class Simulation {
  // host: {current()} gives {bicycle} of the editor
  constructor(host) {
    this.host = host;
    this.result = null;
    this.frame = 0;
    this.timer = null;
  }

  init() {
    $('sim-run').addEventListener('click', () => this.run());
    $('sim-play').addEventListener('click', () => this.play());
    $('sim-pause').addEventListener('click', () => this.pause());
    $('sim-scrub').addEventListener('input', () => { this.frame = Number($('sim-scrub').value); this.drawFrame(); });
    $('fit-sim').addEventListener('click', () => this.fitRun());
    $('fit-upload').addEventListener('click', () => $('fit-file').click());
    $('fit-file').addEventListener('change', async () => {
      const f = $('fit-file').files[0];
      if (f) await this.fit(await f.text());
      $('fit-file').value = '';
    });
  }

  // The last run as CSV: time, roll rate, steer angle and speed (as Kooijman et al. measured).
  fitRun() {
    if (!this.result) { $('fit-error').textContent = 'simulate first'; return Promise.resolve(); }
    const s = this.result.samples;
    const rows = ['time,roll_rate,steer,speed'];
    s.t.forEach((t, i) => rows.push(`${t},${s.roll_rate[i]},${s.steer[i]},${s.speed[i]}`));
    return this.fit(rows.join('\n') + '\n');
  }

  async fit(csv) {
    $('fit-error').textContent = '';
    const bicycle = this.host.current().bicycle;
    try {
      const f = (await request('POST', '/api/v1/fit-eigenvalues', { csv, bicycle }, { label: 'fitting' })).data;
      const sweep = (await request('POST', '/api/v1/sweep', { bicycle, speeds: { from: 0, to: 10, step: 0.1 } })).data;
      this.drawFit(f, sweep);
      const w = f.weave;
      $('fit-status').textContent = w
        ? `weave re ${w.re.toFixed(4)} (± ${w.re_ci95.toFixed(4)}), im ±${w.im.toFixed(4)} (± ${w.im_ci95.toFixed(4)}) 1/s at ${f.speed ? f.speed.mean.toFixed(3) + ' m/s' : 'unknown speed'}`
        : 'no oscillatory eigenvalue in the fit';
      $('sim-panel').dataset.fit = 'done';
    } catch (e) {
      const fields = e instanceof ApiError ? e.errors.map((x) => `${x.field}: ${x.message}`).join('; ') : '';
      $('fit-error').textContent = fields || e.message;
      $('sim-panel').dataset.fit = 'error';
    }
  }

  // Re and |Im| of the model's eigenvalues against speed, the fitted ones as points with error bars.
  drawFit(f, sweep) {
    const c = $('fit-plot'), ctx = c.getContext('2d');
    ctx.clearRect(0, 0, c.width, c.height);
    const v = sweep.speeds;
    const lo = -10, hi = 10;
    const X = (x) => 40 + (c.width - 50) * (x / v[v.length - 1]);
    const Y = (y) => c.height - 20 - (c.height - 30) * ((Math.max(lo, Math.min(hi, y)) - lo) / (hi - lo));
    ctx.strokeStyle = '#999'; ctx.beginPath(); ctx.moveTo(40, Y(0)); ctx.lineTo(c.width - 10, Y(0)); ctx.stroke();
    ctx.fillStyle = '#333'; ctx.font = '11px sans-serif';
    ctx.fillText('eigenvalues [1/s] vs speed: re (solid), im (dotted); fit ● with 95 % bars', 44, 12);
    ctx.fillText(String(hi), 2, 14); ctx.fillText(String(lo), 2, c.height - 22);
    const colors = { weave: '#1f5fbf', capsize: '#2a9d3a', castor: '#d98e04' };
    for (const m of sweep.modes) {
      const color = colors[m.mode] || '#888';
      for (const [key, dash] of [['re', []], ['im', [2, 3]]]) {
        ctx.strokeStyle = color; ctx.setLineDash(dash); ctx.beginPath();
        let on = false;
        v.forEach((s, i) => {
          const y = m[key][i];
          if (y === null || !Number.isFinite(y)) { on = false; return; }
          const px = X(s), py = Y(key === 'im' ? Math.abs(y) : y);
          on ? ctx.lineTo(px, py) : ctx.moveTo(px, py);
          on = true;
        });
        ctx.stroke();
      }
    }
    ctx.setLineDash([]);
    if (!f.speed) return;
    const x = X(f.speed.mean);
    ctx.strokeStyle = '#c00'; ctx.fillStyle = '#c00';
    for (const e of f.eigenvalues) {
      for (const [y, h] of [[e.re, e.re_ci95], ...(e.oscillatory ? [[e.im, e.im_ci95]] : [])]) {
        ctx.beginPath(); ctx.arc(x, Y(y), 3, 0, 2 * Math.PI); ctx.fill();
        ctx.beginPath(); ctx.moveTo(x, Y(y - h)); ctx.lineTo(x, Y(y + h));
        ctx.moveTo(x - 4, Y(y - h)); ctx.lineTo(x + 4, Y(y - h)); ctx.moveTo(x - 4, Y(y + h)); ctx.lineTo(x + 4, Y(y + h));
        ctx.stroke();
      }
    }
  }

  body() {
    const num = (id) => Number($(id).value);
    const b = {
      bicycle: this.host.current().bicycle,
      speed: num('sim-speed'),
      duration: num('sim-duration'),
      interval: 0.02,
      setting: $('sim-setting').value,
    };
    const kind = $('sim-push').value;
    const mag = num('sim-magnitude');
    if (kind === 'roll-rate') b.initial = { roll_rate: mag };
    else if (kind === 'steer-torque') b.push = { steer_torque: { shape: 'pulse', magnitude: mag, start: 0.1, length: 0.1 } };
    else if (kind === 'lateral-force') b.push = { lateral_force: { shape: 'pulse', magnitude: mag, start: 0.1, length: 0.1 } };
    return b;
  }

  async run() {
    $('sim-error').textContent = '';
    this.pause();
    try {
      const r = await request('POST', '/api/v1/simulate', this.body(), { label: 'simulating' });
      this.show(r.data);
    } catch (e) {
      const fields = e instanceof ApiError ? e.errors.map((x) => `${x.field}: ${x.message}`).join('; ') : '';
      $('sim-error').textContent = fields || e.message;
      $('sim-panel').dataset.status = 'error';
    }
  }

  show(r) {
    this.result = r;
    const s = r.samples, l = r.linear;
    const deg = (a) => a.map((x) => (x * 180) / Math.PI);
    const withLinear = (y, ly) => [{ y: deg(y), color: '#1f5fbf' }].concat(ly ? [{ y: deg(ly), color: '#d9534f', dash: [5, 3] }] : []);
    drawSeries($('sim-roll'), s.t, withLinear(s.roll, l && l.roll), 'roll φ [°]: nonlinear (blue), linear (red, dashed)');
    drawSeries($('sim-steer'), s.t, withLinear(s.steer, l && l.steer), 'steer δ [°]');
    const fall = r.fall ? `fell at ${r.fall.time.toFixed(3)} s (${r.fall.reason})` : 'no fall';
    const v = s.speed[s.speed.length - 1];
    $('sim-status').textContent = `${s.t.length} samples, ${r.evaluations} evaluations; ${fall}; final speed ${v.toFixed(4)} m/s` +
      (r.stopped ? '; stopped by the evaluation budget' : '');
    const scrub = $('sim-scrub');
    scrub.max = String(s.t.length - 1);
    scrub.value = '0';
    this.frame = 0;
    this.drawFrame();
    $('sim-panel').dataset.status = 'done';
    $('sim-panel').dataset.samples = String(s.t.length);
  }

  play() {
    if (!this.result || this.timer) return;
    const n = this.result.samples.t.length;
    this.timer = setInterval(() => {
      this.frame = (this.frame + 1) % n;
      $('sim-scrub').value = String(this.frame);
      this.drawFrame();
    }, 20);
    $('sim-panel').dataset.playing = 'true';
  }

  pause() {
    if (this.timer) clearInterval(this.timer);
    this.timer = null;
    $('sim-panel').dataset.playing = 'false';
  }

  drawFrame() {
    const r = this.result;
    if (!r) return;
    const s = r.samples, k = this.frame;
    $('sim-time').textContent = `t = ${s.t[k].toFixed(2)} s`;
    // top view: both contact paths (x forward, benchmark y to the right = down the canvas)
    const c = $('sim-top'), ctx = c.getContext('2d');
    ctx.clearRect(0, 0, c.width, c.height);
    const xs = s.x.concat(s.x_front), ys = s.y.concat(s.y_front);
    const x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
    const scale = Math.min((c.width - 20) / Math.max(x1 - x0, 1e-6), (c.height - 20) / Math.max(y1 - y0, 0.5));
    const P = (x, y) => [10 + (x - x0) * scale, c.height / 2 + (y - (y0 + y1) / 2) * scale];
    const path = (X, Y, color) => {
      ctx.strokeStyle = color; ctx.beginPath();
      X.forEach((x, i) => { const [px, py] = P(x, Y[i]); i ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
      ctx.stroke();
    };
    ctx.lineWidth = 1;
    path(s.x, s.y, '#1f5fbf');
    path(s.x_front, s.y_front, '#2a9d3a');
    const [rx, ry] = P(s.x[k], s.y[k]), [fx, fy] = P(s.x_front[k], s.y_front[k]);
    ctx.strokeStyle = '#111'; ctx.lineWidth = 3;
    ctx.beginPath(); ctx.moveTo(rx, ry); ctx.lineTo(fx, fy); ctx.stroke();
    // rear view: the lean and the steer
    const b = $('sim-rear'), bx = b.getContext('2d');
    bx.clearRect(0, 0, b.width, b.height);
    const phi = s.roll[k], delta = s.steer[k];
    const gx = b.width / 2, gy = b.height - 10, L = b.height - 30;
    bx.strokeStyle = '#777'; bx.lineWidth = 1;
    bx.beginPath(); bx.moveTo(0, gy); bx.lineTo(b.width, gy); bx.stroke();
    bx.strokeStyle = '#111'; bx.lineWidth = 4;
    bx.beginPath(); bx.moveTo(gx, gy); bx.lineTo(gx + L * Math.sin(phi), gy - L * Math.cos(phi)); bx.stroke();
    const hx = gx + L * Math.sin(phi), hy = gy - L * Math.cos(phi);
    bx.strokeStyle = '#d9534f'; bx.lineWidth = 3;
    bx.beginPath(); bx.moveTo(hx - 25 * Math.cos(delta), hy - 8 * Math.sin(delta)); bx.lineTo(hx + 25 * Math.cos(delta), hy + 8 * Math.sin(delta)); bx.stroke();
    bx.fillStyle = '#333'; bx.font = '11px sans-serif';
    bx.fillText(`φ ${(phi * 180 / Math.PI).toFixed(2)}°  δ ${(delta * 180 / Math.PI).toFixed(2)}°`, 6, 14);
  }
}
