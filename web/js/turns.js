// The steady-turns panel (docs/TURNS.md): the map of stable steady turns of the bicycle being
// edited in (speed, lean), from POST /api/v1/turn-map: the stable region shaded, bounded by the
// Hopf (weave) curve and the fold curve, which meet at the Bogdanov-Takens point; the hands-free
// curve; the upright band (core's exact band) as the map's lower edge. A click on the map asks
// POST /api/v1/turn for the turn at that point and shows its steer, torque, radius and
// eigenvalues, and draws it from above.

import { postJson } from './api.js';

const $ = (id) => document.getElementById(id);
const SVG = 'http://www.w3.org/2000/svg';
const W = 560, H = 300, PAD = { l: 48, r: 12, t: 10, b: 34 };

function el(name, attrs = {}, text) {
  const e = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

const f = (x, d = 4) => (x === null || x === undefined ? '—' : Number(x).toFixed(d));

export class TurnsPanel {
  // host: {current(): {bicycle, hasErrors}}
  constructor(host) {
    this.host = host;
    this.map = null;
    this.turn = null;
  }

  init() {
    $('turn-map-form').addEventListener('submit', (e) => { e.preventDefault(); this.compute(); });
    $('turn-map').addEventListener('click', (e) => this.onClick(e));
  }

  rect() {
    const r = this.map.rectangle;
    return { v0: r.speed_min, v1: r.speed_max, l0: 0, l1: r.lean_max_deg };
  }
  x(v) { const r = this.rect(); return PAD.l + (v - r.v0) / (r.v1 - r.v0) * (W - PAD.l - PAD.r); }
  y(l) { const r = this.rect(); return H - PAD.b - (l - r.l0) / (r.l1 - r.l0) * (H - PAD.t - PAD.b); }

  async compute() {
    const cur = this.host.current();
    $('turn-error').textContent = '';
    if (cur.hasErrors) { $('turn-error').textContent = 'Correct the highlighted field first.'; return; }
    const body = { bicycle: cur.bicycle };
    for (const [id, key] of [['turn-vmin', 'speed_min'], ['turn-vmax', 'speed_max'], ['turn-lmax', 'lean_max_deg']]) {
      const t = $(id).value.trim();
      if (t !== '') body[key] = Number(t);
    }
    try {
      this.map = await postJson('/api/v1/turn-map', body, { label: 'computing the map of steady turns', timeoutMs: 120000 });
    } catch (e) {
      $('turn-error').textContent = e.message;
      return;
    }
    this.draw();
  }

  draw() {
    const m = this.map, svg = $('turn-map');
    svg.replaceChildren();
    svg.setAttribute('viewBox', `0 0 ${W} ${H}`);
    const r = this.rect();
    // axes
    svg.append(el('rect', { x: PAD.l, y: PAD.t, width: W - PAD.l - PAD.r, height: H - PAD.t - PAD.b, class: 'frame', fill: 'none', stroke: '#999' }));
    for (let v = Math.ceil(r.v0); v <= r.v1; v += 1) {
      svg.append(el('text', { x: this.x(v), y: H - PAD.b + 14, 'text-anchor': 'middle', 'font-size': 10 }, String(v)));
    }
    for (let l = 0; l <= r.l1; l += 5) {
      svg.append(el('text', { x: PAD.l - 4, y: this.y(l) + 3, 'text-anchor': 'end', 'font-size': 10 }, String(l)));
    }
    svg.append(el('text', { x: (W + PAD.l) / 2, y: H - 4, 'text-anchor': 'middle', 'font-size': 11 }, 'speed [m/s]'));
    svg.append(el('text', { x: 12, y: H / 2, 'font-size': 11, transform: `rotate(-90 12 ${H / 2})`, 'text-anchor': 'middle' }, 'lean [°]'));
    const path = (pts) => pts.map((p, i) => `${i ? 'L' : 'M'}${this.x(p[0]).toFixed(2)},${this.y(p[1]).toFixed(2)}`).join(' ');
    // the stable region: Hopf curve to BT, fold curve back to lean 0, closed along the band
    if (m.hopf.length && m.fold.length && m.bogdanov_takens) {
      const region = [...m.hopf, ...[...m.fold].reverse()];
      svg.append(el('path', { d: `${path(region)} Z`, id: 'turn-stable', fill: 'rgba(40,160,70,0.25)', stroke: 'none' }));
    }
    svg.append(el('path', { d: path(m.hopf), id: 'turn-hopf', fill: 'none', stroke: '#2659c9', 'stroke-width': 2 }));
    svg.append(el('path', { d: path(m.fold), id: 'turn-fold', fill: 'none', stroke: '#c0392b', 'stroke-width': 2 }));
    svg.append(el('path', { d: path(m.hands_free), id: 'turn-hands-free', fill: 'none', stroke: '#555', 'stroke-dasharray': '5 3' }));
    const band = m.upright_band;
    if (band.weave_speed !== null && band.capsize_speed !== null) {
      svg.append(el('line', { id: 'turn-band', x1: this.x(band.weave_speed), x2: this.x(band.capsize_speed), y1: this.y(0), y2: this.y(0), stroke: '#1e8c3a', 'stroke-width': 5 }));
    }
    if (m.bogdanov_takens) {
      const b = m.bogdanov_takens;
      svg.append(el('circle', { id: 'turn-bt', cx: this.x(b.speed), cy: this.y(b.lean_deg), r: 4, fill: '#000' }));
    }
    if (this.turn) svg.append(el('circle', { id: 'turn-picked', cx: this.x(this.turn.speed), cy: this.y(this.turn.lean_deg), r: 4, fill: 'none', stroke: '#e67e22', 'stroke-width': 2 }));
    svg.dataset.hopf = m.hopf.length;
    svg.dataset.fold = m.fold.length;
    const bt = m.bogdanov_takens;
    const lines = [
      `Upright band ${f(band.weave_speed)} to ${f(band.capsize_speed)} m/s (the map's lower edge).`,
      bt ? `Bogdanov-Takens point: lean ${f(bt.lean_deg, 4)}° at ${f(bt.speed, 4)} m/s, steer torque ${f(bt.steer_torque, 4)} N m, radius ${f(bt.radius, 3)} m.` : 'No Bogdanov-Takens point in the rectangle.',
      m.largest_stable_lean ? `Largest stable lean ${f(m.largest_stable_lean.lean_deg, 3)}° at ${f(m.largest_stable_lean.speed, 3)} m/s; largest lateral acceleration ${f(m.largest_lateral_acceleration && m.largest_lateral_acceleration.g, 4)} g.` : '',
      `${m.evaluations} turn evaluations. Click the map for a turn.`,
    ];
    $('turn-summary').textContent = lines.filter(Boolean).join(' ');
  }

  async onClick(e) {
    if (!this.map) return;
    const svg = $('turn-map');
    const box = svg.getBoundingClientRect();
    const px = (e.clientX - box.left) / box.width * W, py = (e.clientY - box.top) / box.height * H;
    const r = this.rect();
    const v = r.v0 + (px - PAD.l) / (W - PAD.l - PAD.r) * (r.v1 - r.v0);
    const l = r.l0 + (H - PAD.b - py) / (H - PAD.t - PAD.b) * (r.l1 - r.l0);
    if (v <= 0 || l < 0 || v > r.v1 || l > r.l1) return;
    await this.showTurn(v, l);
  }

  async showTurn(speed, lean) {
    const cur = this.host.current();
    $('turn-error').textContent = '';
    try {
      this.turn = await postJson('/api/v1/turn', { bicycle: cur.bicycle, speed, lean_deg: lean }, { label: 'computing the turn' });
    } catch (e) {
      this.turn = null;
      $('turn-error').textContent = e.message;
      $('turn-detail').replaceChildren();
      return;
    }
    this.draw();
    const t = this.turn;
    const rows = [
      ['speed', `${f(t.speed)} m/s`], ['lean', `${f(t.lean_deg, 3)}°`], ['steer', `${f(t.steer, 5)} rad`],
      ['steer torque', `${f(t.steer_torque, 5)} N m`], ['radius (rear contact)', `${f(t.radius, 3)} m`],
      ['lateral acceleration', `${f(t.lateral_acceleration_g, 4)} g`], ['stable (free rolling)', t.stable ? 'yes' : 'no'],
    ];
    for (const ev of t.free_rolling.eigenvalues) rows.push([`${ev.mode}`, `${f(ev.re)} ${ev.im >= 0 ? '+' : '−'} ${f(Math.abs(ev.im))}i 1/s`]);
    const table = $('turn-detail');
    table.replaceChildren(...rows.map(([k, val]) => {
      const tr = document.createElement('tr');
      const th = document.createElement('th'); th.textContent = k;
      const td = document.createElement('td'); td.textContent = val;
      tr.append(th, td);
      return tr;
    }));
    this.drawTop(t);
  }

  // From above: the rear and front contact paths (circles about the turn centre), the
  // bicycle as the line from the rear to the front contact. Ground axes: x forward, y right.
  drawTop(t) {
    const svg = $('turn-top');
    svg.replaceChildren();
    const S = 240;
    svg.setAttribute('viewBox', `0 0 ${S} ${S}`);
    const c = t.top_view.centre, fc = t.top_view.front_contact;
    if (c[0] === null || c[1] === null) return;
    const R = Math.abs(t.radius), Rf = t.front_radius;
    const scale = (S / 2 - 10) / Math.max(R, Rf);
    // screen: centre of the turn in the middle; x forward up the screen, y right to the right
    const sx = (p) => S / 2 + (p[1] - c[1]) * scale, sy = (p) => S / 2 - (p[0] - c[0]) * scale;
    svg.append(el('circle', { cx: S / 2, cy: S / 2, r: R * scale, fill: 'none', stroke: '#2659c9', id: 'turn-rear-path' }));
    svg.append(el('circle', { cx: S / 2, cy: S / 2, r: Rf * scale, fill: 'none', stroke: '#c0392b', 'stroke-dasharray': '3 2', id: 'turn-front-path' }));
    const len = Math.max(Math.hypot(fc[0], fc[1]) * scale, 6);
    const k = len / Math.max(Math.hypot(fc[0], fc[1]) * scale, 1e-9);
    const rear = [0, 0], front = [fc[0] * k, fc[1] * k];
    svg.append(el('line', { x1: sx(rear), y1: sy(rear), x2: sx(front), y2: sy(front), stroke: '#000', 'stroke-width': 3, id: 'turn-bike' }));
    svg.append(el('circle', { cx: S / 2, cy: S / 2, r: 2, fill: '#000' }));
  }
}
