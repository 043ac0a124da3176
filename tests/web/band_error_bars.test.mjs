// Error bars on the band's edges: a rider preset (browser+jason) with the "how sure" control on
// first order draws the weave and capsize speeds ± their standard deviations (the API's answer for
// the preset itself, with its covariance) on the plot, and writes them in the band table; on
// Monte Carlo it draws mean ± std and the 2.5 to 97.5 percentile whisker; a bicycle without
// standard deviations gets its band, no bars, and the API's reason beside the control.
import { run } from './harness.mjs';

// The band's edge colour (#2e7d32) at the bar's height across [lo, hi] and not beyond it.
async function barPixels(page, bar, dy) {
  return page.evaluate(([b, yOff]) => {
    const u = window.bikestab.plots.re;
    const dpr = devicePixelRatio;
    const y = Math.round(u.bbox.top + yOff * dpr);
    // within a few levels of #2e7d32 (the castor curve, #2e8b3e, is not) on the bar's rows
    const isEdge = (x) => [-1, 0, 1].some((d) => {
      const [r, g, bl] = u.ctx.getImageData(Math.round(x), y + d, 1, 1).data;
      return Math.abs(r - 0x2e) < 12 && Math.abs(g - 0x7d) < 7 && Math.abs(bl - 0x32) < 12;
    });
    const x0 = u.valToPos(b.lo, 'x', true);
    const x1 = u.valToPos(b.hi, 'x', true);
    let inside = 0;
    const n = 9;
    for (let k = 0; k < n; k += 1) if (isEdge(x0 + ((k + 0.5) * (x1 - x0)) / n)) inside += 1;
    const gap = Math.max(4 * dpr, 0.5 * (x1 - x0));
    return { widthPx: x1 - x0, inside, n, outsideLeft: isEdge(x0 - gap), outsideRight: isEdge(x1 + gap) };
  }, [bar, dy]);
}

run('band_error_bars', async (t) => {
  const { page } = t;
  await t.open();
  const fo = (await t.api('POST', '/api/v1/band', { bicycle: { preset: 'browser+jason' }, uncertainty: { method: 'first-order' } })).data;
  t.check('the API gives the rider preset its ± (first order)', fo.uncertainty?.weave_speed?.std > 0 && fo.uncertainty?.capsize_speed?.std > 0,
    JSON.stringify(fo.uncertainty));

  let rev = await t.rev();
  await page.locator('#preset').selectOption('browser+jason');
  await t.idle(rev + 1);
  t.check('no error bars before they are asked for (a preset shows its ± on request)',
    JSON.parse(await page.locator('#plot-re').getAttribute('data-error-bars')).length === 0);

  rev = await t.rev();
  await page.locator('#band-uncertainty').selectOption('first-order');
  await t.idle(rev + 1);
  const bars = JSON.parse(await page.locator('#plot-re').getAttribute('data-error-bars'));
  for (const [key, edge] of [['weave_speed', 'weave'], ['capsize_speed', 'capsize']]) {
    const s = fo.uncertainty[key];
    const bar = bars.find((b) => b.edge === edge);
    t.check(`the ${edge} bar is the API's ${s.value.toFixed(4)} ± ${s.std.toExponential(3)} m/s`,
      bar && Math.abs(bar.lo - (s.value - s.std)) < 1e-12 && Math.abs(bar.hi - (s.value + s.std)) < 1e-12, JSON.stringify(bar));
    // zoomed in around the edge (the bar a tenth of the range), so that its span is wide in pixels
    await page.evaluate(([a, b]) => window.bikestab.plots.setX(a, b), [s.value - 10 * s.std, s.value + 10 * s.std]);
    const px = await barPixels(page, bar, 26);
    t.check(`the ${edge} bar is drawn across its ± (${px.inside}/${px.n} samples of ${px.widthPx.toFixed(1)} px) and not beyond`,
      px.inside >= px.n - 1 && !px.outsideLeft && !px.outsideRight, JSON.stringify(px));
  }
  await page.evaluate(() => window.bikestab.plots.resetZoom());
  const table = await t.text('#band-table');
  const three = (x) => String(Number(x.toPrecision(3)));
  t.check('the band table writes the weave ± too', table.includes(`± ${three(fo.uncertainty.weave_speed.std)} m/s`), table);
  await t.shot('first-order', page.locator('#plot-panel'));

  rev = await t.rev();
  await page.locator('#band-uncertainty').selectOption('monte-carlo');
  await t.idle(rev + 1);
  const mcBand = await page.evaluate(() => window.bikestab.state.result.band);
  const mc = JSON.parse(await page.locator('#plot-re').getAttribute('data-error-bars'));
  t.check('Monte Carlo: the band answer is the samples\'', mcBand.uncertainty?.method === 'monte-carlo' && mcBand.uncertainty.weave_speed.samples > 9900,
    JSON.stringify(mcBand.uncertainty));
  const whisker = mc.find((b) => b.edge === 'weave' && b.kind === '95% of the samples');
  t.check('Monte Carlo: a percentile whisker from p2.5 to p97.5 of the weave speed',
    whisker && whisker.lo === mcBand.uncertainty.weave_speed.p2_5 && whisker.hi === mcBand.uncertainty.weave_speed.p97_5, JSON.stringify(mc));
  t.check('Monte Carlo: mean ± std bars on both edges', mc.filter((b) => b.kind === 'mean ± std').length === 2, JSON.stringify(mc));
  await page.evaluate(([a, b]) => window.bikestab.plots.setX(a, b), [2 * whisker.lo - whisker.hi, 2 * whisker.hi - whisker.lo]);
  const wpx = await barPixels(page, whisker, 34);
  await t.shot('monte-carlo-zoomed', page.locator('#plot-panel'));
  await page.evaluate(() => window.bikestab.plots.resetZoom());
  t.check(`the whisker is drawn (${wpx.inside}/${wpx.n})`, wpx.inside >= wpx.n - 1, JSON.stringify(wpx));
  const ratio = whisker.hi - whisker.lo;
  const fow = fo.uncertainty.weave_speed.std;
  t.check(`the central 95% (${ratio.toFixed(4)} m/s) is about 3.92 first-order std (${(3.92 * fow).toFixed(4)})`,
    Math.abs(ratio - 3.92 * fow) < 0.1 * 3.92 * fow);
  await t.shot('monte-carlo', page.locator('#plot-panel'));

  // an edited bicycle carries no standard deviations: its band, no bars, the reason
  rev = await t.rev();
  const field = page.locator('#params input[name="c"]');
  await field.fill('0.09');
  await field.dispatchEvent('change');
  await t.idle(rev + 1);
  const none = JSON.parse(await page.locator('#plot-re').getAttribute('data-error-bars'));
  const note = await t.text('#band-uncertainty-note');
  t.check('an edited bicycle: no error bars', none.length === 0, JSON.stringify(none));
  t.check('and the API\'s reason beside the control', note.includes('standard deviations'), note);
  t.check('its band is still shown', (await t.text('#band-text')).length > 3);
});
