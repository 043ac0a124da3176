// A heat map on a plain canvas (uPlot has none): a grid of values over one or two swept
// parameters, a viridis-like colour scale with its bar, axis ticks, and a hover read-out.

const STOPS = [
  [0.0, [68, 1, 84]], [0.25, [59, 82, 139]], [0.5, [33, 145, 140]], [0.75, [94, 201, 98]], [1.0, [253, 231, 37]],
];

export function colour(t) {
  const x = Math.min(1, Math.max(0, t));
  for (let i = 1; i < STOPS.length; i += 1) {
    const [t1, c1] = STOPS[i];
    const [t0, c0] = STOPS[i - 1];
    if (x <= t1) {
      const f = (x - t0) / (t1 - t0);
      return `rgb(${c0.map((c, k) => Math.round(c + f * (c1[k] - c))).join(',')})`;
    }
  }
  return 'rgb(253,231,37)';
}

const short = (v) => String(Number(v.toPrecision(4)));

// map: {xName, xValues, yName|null, yValues|null, z: rows[iy][ix] (null = no value), zLabel}
export function drawHeatmap(canvas, readout, map) {
  const dpr = devicePixelRatio || 1;
  const cssW = Math.max(320, canvas.parentElement.clientWidth);
  const cssH = map.yValues ? 320 : 140;
  canvas.style.width = `${cssW}px`;
  canvas.style.height = `${cssH}px`;
  canvas.width = Math.round(cssW * dpr);
  canvas.height = Math.round(cssH * dpr);
  const ctx = canvas.getContext('2d');
  ctx.scale(dpr, dpr);
  ctx.clearRect(0, 0, cssW, cssH);
  const pad = { l: 70, r: 90, t: 10, b: 42 };
  const W = cssW - pad.l - pad.r;
  const H = cssH - pad.t - pad.b;
  const nx = map.xValues.length;
  const ny = map.yValues ? map.yValues.length : 1;
  const flat = map.z.flat().filter((v) => v !== null && Number.isFinite(v));
  const zmin = flat.length ? Math.min(...flat) : 0;
  const zmax = flat.length ? Math.max(...flat) : 1;
  const span = zmax > zmin ? zmax - zmin : 1;
  const cw = W / nx;
  const ch = H / ny;
  for (let iy = 0; iy < ny; iy += 1) {
    for (let ix = 0; ix < nx; ix += 1) {
      const v = map.z[iy][ix];
      ctx.fillStyle = v === null || !Number.isFinite(v) ? '#ddd' : colour((v - zmin) / span);
      // row 0 at the bottom: y grows upwards like a plot
      ctx.fillRect(pad.l + ix * cw, pad.t + (ny - 1 - iy) * ch, Math.ceil(cw) + 0.5, Math.ceil(ch) + 0.5);
    }
  }
  ctx.strokeStyle = '#444';
  ctx.strokeRect(pad.l, pad.t, W, H);
  ctx.fillStyle = '#222';
  ctx.font = '12px system-ui, sans-serif';
  ctx.textAlign = 'center';
  const xticks = nx <= 12 ? nx : 6;
  for (let k = 0; k < xticks; k += 1) {
    const ix = Math.round((k * (nx - 1)) / Math.max(1, xticks - 1));
    ctx.fillText(short(map.xValues[ix]), pad.l + (ix + 0.5) * cw, pad.t + H + 15);
  }
  ctx.fillText(map.xName, pad.l + W / 2, pad.t + H + 34);
  if (map.yValues) {
    ctx.textAlign = 'right';
    const yticks = ny <= 12 ? ny : 6;
    for (let k = 0; k < yticks; k += 1) {
      const iy = Math.round((k * (ny - 1)) / Math.max(1, yticks - 1));
      ctx.fillText(short(map.yValues[iy]), pad.l - 6, pad.t + (ny - 1 - iy + 0.5) * ch + 4);
    }
    ctx.save();
    ctx.translate(14, pad.t + H / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.textAlign = 'center';
    ctx.fillText(map.yName, 0, 0);
    ctx.restore();
  }
  // colour bar
  const bx = pad.l + W + 18;
  for (let i = 0; i < H; i += 1) {
    ctx.fillStyle = colour(1 - i / H);
    ctx.fillRect(bx, pad.t + i, 14, 1.5);
  }
  ctx.strokeRect(bx, pad.t, 14, H);
  ctx.fillStyle = '#222';
  ctx.textAlign = 'left';
  ctx.fillText(short(zmax), bx + 18, pad.t + 10);
  ctx.fillText(short(zmin), bx + 18, pad.t + H);
  ctx.save();
  ctx.translate(bx + 62, pad.t + H / 2);
  ctx.rotate(Math.PI / 2);
  ctx.textAlign = 'center';
  ctx.fillText(map.zLabel, 0, 0);
  ctx.restore();

  canvas.onmousemove = (e) => {
    const r = canvas.getBoundingClientRect();
    const ix = Math.floor((e.clientX - r.left - pad.l) / cw);
    const iyFromTop = Math.floor((e.clientY - r.top - pad.t) / ch);
    const iy = ny - 1 - iyFromTop;
    if (ix < 0 || ix >= nx || iy < 0 || iy >= ny) {
      readout.textContent = '';
      return;
    }
    const v = map.z[iy][ix];
    const at = `${map.xName} = ${short(map.xValues[ix])}` + (map.yValues ? `, ${map.yName} = ${short(map.yValues[iy])}` : '');
    readout.textContent = `${at}: ${map.zLabel} ${v === null ? '— (no value)' : short(v)}`;
  };
  canvas.onmouseleave = () => { readout.textContent = ''; };
}
