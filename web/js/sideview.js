// A side view of the bicycle drawn to scale from its benchmark parameters (SVG in metres):
// the wheels, the steer axis through its ground point w + c, the trail, the fork offset that
// follows from them, the mass centres of B (rear frame with rider) and H (front frame) sized
// by mass, and the mass centre of the whole bicycle. x forward to the right, z down (SVG's y
// is down too, so z maps to y unchanged; the ground is y = 0).

const NS = 'http://www.w3.org/2000/svg';

function el(name, attrs = {}, text) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text !== undefined) e.textContent = text;
  return e;
}

const r4 = (x) => Math.round(x * 1e4) / 1e4;

// Points of the drawing for parameters p.
export function geometry(p) {
  const ground = { x: p.w + p.c, z: 0 };  // where the steer axis meets the ground
  const u = { x: -Math.sin(p.lam), z: -Math.cos(p.lam) };  // up the steer axis
  const hub = { x: p.w, z: -p.rF };
  const t = (hub.x - ground.x) * u.x + (hub.z - ground.z) * u.z;
  const crown = { x: ground.x + t * u.x, z: ground.z + t * u.z };  // foot of the fork offset
  // signed distance of the hub from the axis along the forward normal (cos lam, -sin lam)
  const offset = (hub.x - ground.x) * Math.cos(p.lam) - (hub.z - ground.z) * Math.sin(p.lam);
  const topZ = Math.min(p.zH - 0.12, crown.z - 0.3);
  const s = Math.abs(u.z) > 1e-9 ? (topZ - ground.z) / u.z : t + 0.4;
  const head = { x: ground.x + s * u.x, z: ground.z + s * u.z };
  const m = p.mR + p.mB + p.mH + p.mF;
  const total = {
    x: (p.mB * p.xB + p.mH * p.xH + p.mF * p.w) / m,
    z: (-p.mR * p.rR + p.mB * p.zB + p.mH * p.zH - p.mF * p.rF) / m,
  };
  return { ground, u, hub, rearHub: { x: 0, z: -p.rR }, crown, head, offset, total, m };
}

function bounds(p, g) {
  const xs = [-p.rR, p.w + p.rF, g.ground.x, g.head.x, p.xB, p.xH, p.w];
  const zs = [-2 * p.rR, -2 * p.rF, g.head.z, p.zB, p.zH];
  return { x0: Math.min(...xs), x1: Math.max(...xs), z0: Math.min(...zs) };
}

function centreOfMass(parent, x, z, r, color, label, cls) {
  const g = el('g', { class: cls });
  g.append(el('circle', { cx: x, cy: z, r, fill: '#fff', stroke: color, 'stroke-width': r * 0.18 }));
  // quartered disc: the drafting symbol of a mass centre
  g.append(el('path', { d: `M${x},${z} L${x + r},${z} A${r},${r} 0 0 1 ${x},${z + r} Z`, fill: color }));
  g.append(el('path', { d: `M${x},${z} L${x - r},${z} A${r},${r} 0 0 1 ${x},${z - r} Z`, fill: color }));
  if (label) g.append(el('text', { x: x + r * 1.3, y: z - r * 0.4, class: 'sv-label' }, label));
  parent.append(g);
}

function dimension(parent, x0, x1, z, text, cls) {
  const g = el('g', { class: `sv-dim ${cls || ''}` });
  const a = 0.018;
  const dir = x1 >= x0 ? 1 : -1;
  g.append(el('line', { x1: x0, y1: z, x2: x1, y2: z }));
  g.append(el('path', { d: `M${x0},${z} l${dir * a},${-a / 2} v${a} Z` }));
  g.append(el('path', { d: `M${x1},${z} l${-dir * a},${-a / 2} v${a} Z` }));
  g.append(el('line', { x1: x0, y1: z - 0.03, x2: x0, y2: z + 0.01, class: 'sv-ext' }));
  g.append(el('line', { x1: x1, y1: z - 0.03, x2: x1, y2: z + 0.01, class: 'sv-ext' }));
  g.append(el('text', { x: (x0 + x1) / 2, y: z + 0.05, 'text-anchor': 'middle', class: 'sv-label' }, text));
  parent.append(g);
}

// The bicycle's outline: wheels, frame triangle, steer axis, fork. `ghost` draws it as the
// comparison bicycle (dashed, no labels).
function drawBike(svg, p, g, { ghost = false } = {}) {
  const cls = ghost ? 'sv-ghost' : 'sv-bike';
  const root = el('g', { class: cls, 'data-bike': ghost ? 'compare' : 'current' });
  root.append(el('circle', { cx: g.rearHub.x, cy: g.rearHub.z, r: p.rR, class: 'sv-wheel' }));
  root.append(el('circle', { cx: g.hub.x, cy: g.hub.z, r: p.rF, class: 'sv-wheel' }));
  root.append(el('path', {
    d: `M${g.rearHub.x},${g.rearHub.z} L${g.head.x},${g.head.z} L${g.crown.x},${g.crown.z} Z`, class: 'sv-frame' }));
  root.append(el('path', { d: `M${g.crown.x},${g.crown.z} L${g.hub.x},${g.hub.z}`, class: 'sv-fork' }));
  root.append(el('path', {
    d: `M${g.head.x},${g.head.z} l${-0.12},${-0.02}`, class: 'sv-fork' }));
  for (const h of [g.rearHub, g.hub]) root.append(el('circle', { cx: h.x, cy: h.z, r: 0.012, class: 'sv-hub' }));
  // the steer axis on top of the head tube, from below the ground to above the head
  root.append(el('line', { x1: g.ground.x - 0.06 * g.u.x, y1: g.ground.z - 0.06 * g.u.z,
    x2: g.head.x + 0.1 * g.u.x, y2: g.head.z + 0.1 * g.u.z, class: 'sv-axis' }));
  svg.append(root);
  const scale = (m) => 0.022 + 0.008 * Math.cbrt(Math.max(m, 0));
  const color = ghost ? '#d35400' : '#222';
  centreOfMass(svg, p.xB, p.zB, scale(p.mB), color, ghost ? '' : `B ${r4(p.mB)} kg`, `${cls} sv-com-B`);
  centreOfMass(svg, p.xH, p.zH, scale(p.mH), color, ghost ? '' : `H ${r4(p.mH)} kg`, `${cls} sv-com-H`);
  centreOfMass(svg, g.total.x, g.total.z, 0.02, ghost ? color : '#8e44ad', '', `${cls} sv-com-total`);
  if (!ghost) {
    svg.append(el('text', { x: g.total.x + 0.03, y: g.total.z + 0.05, class: 'sv-label sv-small sv-total-label' },
      `total ${r4(g.m)} kg`));
  }
}

// Draws parameters p (and the comparison bicycle q, if any) into the <svg> element.
export function drawSideView(svg, p, q) {
  while (svg.firstChild) svg.firstChild.remove();
  const g = geometry(p);
  const b = bounds(p, g);
  let gq = null;
  if (q) {
    gq = geometry(q);
    const bq = bounds(q, gq);
    b.x0 = Math.min(b.x0, bq.x0);
    b.x1 = Math.max(b.x1, bq.x1);
    b.z0 = Math.min(b.z0, bq.z0);
  }
  const pad = 0.12;
  const x0 = b.x0 - pad;
  const z0 = b.z0 - pad;
  const width = b.x1 - b.x0 + 2 * pad + 0.25;
  const height = -z0 + 0.24;
  svg.setAttribute('viewBox', `${x0} ${z0} ${width} ${height}`);
  svg.setAttribute('data-w', String(p.w));
  svg.setAttribute('data-c', String(p.c));
  svg.append(el('line', { x1: x0, y1: 0, x2: x0 + width, y2: 0, class: 'sv-ground' }));
  if (q) drawBike(svg, q, gq, { ghost: true });
  drawBike(svg, p, g);

  // trail and wheelbase
  const mm = (x) => `${r4(x * 1000)} mm`;
  dimension(svg, p.w, p.w + p.c, 0.045, `c = ${mm(p.c)}`, 'sv-trail');
  dimension(svg, 0, p.w, 0.135, `w = ${r4(p.w)} m`, 'sv-wheelbase');
  // steer-axis tilt: an arc from the vertical to the axis at the ground point
  const R = 0.22;
  const a = el('path', {
    d: `M${g.ground.x},${-R} A${R},${R} 0 0 0 ${g.ground.x + R * g.u.x},${R * g.u.z}`, class: 'sv-angle' });
  svg.append(el('line', { x1: g.ground.x, y1: 0, x2: g.ground.x, y2: -R - 0.04, class: 'sv-ext' }));
  svg.append(a);
  const deg = (p.lam * 180) / Math.PI;
  svg.append(el('text', { x: g.ground.x + 0.03, y: -R - 0.02, class: 'sv-label' }, `λ = ${r4(deg)}°`));
  svg.append(el('text', { x: g.hub.x - 0.03, y: g.hub.z + 0.065, 'text-anchor': 'end', class: 'sv-label sv-small' },
    `fork offset ${mm(g.offset)}`));
  // scale bar: 0.5 m
  const sx = x0 + 0.05;
  const sz = -z0 > 0 ? z0 + 0.06 : 0.2;
  svg.append(el('path', { d: `M${sx},${sz} h0.5 M${sx},${sz - 0.015} v0.03 M${sx + 0.5},${sz - 0.015} v0.03`,
    class: 'sv-scale' }));
  svg.append(el('text', { x: sx + 0.25, y: sz - 0.025, 'text-anchor': 'middle', class: 'sv-label sv-small' }, '0.5 m'));
  if (q) {
    svg.append(el('text', { x: x0 + width - 0.05, y: sz, 'text-anchor': 'end', class: 'sv-label sv-small sv-ghost-label' },
      'dashed: comparison'));
  }
}
