// Error bars on the band's edges (docs/WEB.md): how sure the weave and capsize speeds are, from
// the band answer's "uncertainty" (docs/API.md). First order: the speed ± one standard deviation.
// Monte Carlo: the samples' mean ± one standard deviation, and the 2.5 and 97.5 percentiles as a
// thinner whisker below it. Drawn near the top of each plot, across the edge line, in the band's
// colour; the bars drawn are also written to the plot element's data-error-bars (the tests read
// it) as {edge, kind, lo, hi, at}.

const EDGES = [['weave_speed', 'weave'], ['capsize_speed', 'capsize']];

// The bars of a band answer: [] when it carries no uncertainty.
export function errorBars(band) {
  const u = band?.uncertainty;
  if (!u) return [];
  const mc = u.method === 'monte-carlo';
  const bars = [];
  for (const [key, edge] of EDGES) {
    const s = u[key];
    if (!s || band[key] === null || band[key] === undefined) continue;
    const at = mc ? s.mean : s.value;
    bars.push({ edge, kind: mc ? 'mean ± std' : 'first-order ± std', lo: at - s.std, hi: at + s.std, at });
    if (mc && s.p2_5 !== undefined && s.p97_5 !== undefined)
      bars.push({ edge, kind: '95% of the samples', lo: s.p2_5, hi: s.p97_5, at: s.p50 });
  }
  return bars;
}

// Draws `bars` into uPlot `u` (canvas pixels); `color` as the band's edges.
export function drawErrorBars(u, bars, color) {
  if (!bars.length) return;
  const { ctx } = u;
  const { left, top, width, height } = u.bbox;
  const dpr = devicePixelRatio;
  ctx.save();
  ctx.beginPath();
  ctx.rect(left, top, width, height);
  ctx.clip();
  ctx.strokeStyle = color;
  ctx.fillStyle = color;
  ctx.setLineDash([]);
  for (const b of bars) {
    const thin = b.kind === '95% of the samples';
    const y = top + (thin ? 34 : 26) * dpr;
    const x0 = u.valToPos(b.lo, 'x', true);
    const x1 = u.valToPos(b.hi, 'x', true);
    const xa = u.valToPos(b.at, 'x', true);
    const cap = (thin ? 3 : 5) * dpr;
    ctx.lineWidth = (thin ? 1 : 2) * dpr;
    ctx.beginPath();
    ctx.moveTo(x0, y);
    ctx.lineTo(x1, y);
    for (const x of [x0, x1]) {
      ctx.moveTo(x, y - cap);
      ctx.lineTo(x, y + cap);
    }
    ctx.stroke();
    ctx.beginPath();
    ctx.arc(xa, y, (thin ? 1.5 : 2.5) * dpr, 0, 2 * Math.PI);
    ctx.fill();
  }
  ctx.restore();
}
