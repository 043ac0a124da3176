// The benchmark bicycle: the page shows the exact band 4.2924 to 6.0243 m/s, the plots carry
// every mode with a legend, the shading sits on the exact edges, hover reads out the
// eigenvalues, and a drag zooms both plots together.
import { run, shadeAt } from './harness.mjs';

run('benchmark_band', async (t) => {
  const { page } = t;
  await t.open();
  const api = await t.api('POST', '/api/v1/band', { bicycle: { preset: 'benchmark' } });
  t.check('the API answers the benchmark band', api.status === 200, JSON.stringify(api.data));

  t.check('the page title names bikestab', (await page.title()).includes('bikestab'));
  t.check('the benchmark preset is selected', (await page.locator('#preset').inputValue()) === 'benchmark');
  const bandText = await t.text('#band-text');
  t.check('the band reads "self-stable from 4.2924 to 6.0243 m/s"', bandText === 'self-stable from 4.2924 to 6.0243 m/s', bandText);
  const table = await t.text('#band-table');
  t.check('the exact edges are written (4.292382536 to 6.024262015 m/s)', table.includes('4.292382536 to 6.024262015 m/s'), table);
  const drawn = JSON.parse(await page.locator('#plot-re').getAttribute('data-intervals'));
  t.check('the shaded intervals are the API\'s exact stable_intervals', JSON.stringify(drawn) === JSON.stringify(api.data.stable_intervals),
    `${JSON.stringify(drawn)} vs ${JSON.stringify(api.data.stable_intervals)}`);

  const legend = await page.locator('#plot-re .u-legend .u-series .u-label').allInnerTexts();
  t.check('the legend names weave, capsize and castor', ['weave', 'capsize', 'castor'].every((m) => legend.includes(m)), legend.join(', '));
  const lam = await page.locator('#p-lam').inputValue();
  t.check('the steer-axis tilt is shown in degrees (18)', lam === '18', lam);
  const groups = await page.locator('#params legend').allInnerTexts();
  t.check('the parameter groups start with the geometry', groups[0] === 'Geometry' && groups.length === 5, groups.join(', '));
  const geom = await page.locator('.group-geometry input').evaluateAll((els) => els.map((e) => e.name));
  t.check('geometry holds wheelbase, trail and steer-axis tilt', geom.join(',') === 'w,c,lam', geom.join(','));

  const inside = await shadeAt(page, 5.2);
  const outside = await shadeAt(page, 3.0);
  t.check('the plot is shaded inside the band (5.2 m/s)', inside.green, JSON.stringify(inside));
  t.check('the plot is not shaded outside the band (3.0 m/s)', !outside.green, JSON.stringify(outside));
  const sides = await page.locator('#side-view circle.sv-wheel').count();
  t.check('the side view draws two wheels', sides === 2, String(sides));
  await t.shot('loaded');

  // hover read-out
  const box = await page.locator('#plot-re .u-over').boundingBox();
  const xAt = (v) => page.evaluate((s) => window.bikestab.plots.re.valToPos(s, 'x'), v);
  await page.mouse.move(box.x + await xAt(5), box.y + box.height / 2);
  await page.waitForFunction(() => /^v = /.test(document.getElementById('hover-readout').textContent));
  const readout = await t.text('#hover-readout');
  const at = Number(/^v = ([\d.]+) m\/s/.exec(readout)?.[1]);
  t.check('hovering at 5 m/s reads out the speed under the cursor', Math.abs(at - 5) <= 0.02, readout);
  t.check('the read-out says stable and gives the weave eigenvalue', /: stable; weave -0\.7\d{3} \+ 4\.\d{4}i/.test(readout), readout);
  const legendValue = await page.locator('#plot-re .u-legend .u-series').nth(1).locator('.u-value').innerText();
  t.check('the legend shows the hovered value', /^-0\.7\d{3}$/.test(legendValue), legendValue);
  await t.shot('hover');
  await t.shot('hover-viewport', 'viewport');
  await t.shot('hover-plots', page.locator('#plot-panel'));

  // drag to zoom from 4 to 7 m/s: both plots follow
  await page.mouse.move(box.x + await xAt(4), box.y + 40);
  await page.mouse.down();
  await page.mouse.move(box.x + await xAt(5.5), box.y + 60, { steps: 5 });
  await page.mouse.move(box.x + await xAt(7), box.y + 60, { steps: 5 });
  await page.mouse.up();
  const scales = await page.evaluate(() => {
    const { re, im } = window.bikestab.plots;
    return { re: [re.scales.x.min, re.scales.x.max], im: [im.scales.x.min, im.scales.x.max] };
  });
  t.check('dragging zooms the real parts to about 4..7 m/s', Math.abs(scales.re[0] - 4) < 0.1 && Math.abs(scales.re[1] - 7) < 0.1, JSON.stringify(scales));
  t.check('the imaginary parts zoom with them', scales.im[0] === scales.re[0] && scales.im[1] === scales.re[1], JSON.stringify(scales));
  await t.shot('zoomed', page.locator('#plot-panel'));
  await page.locator('#reset-zoom').click();
  const reset = await page.evaluate(() => [window.bikestab.plots.re.scales.x.min, window.bikestab.plots.re.scales.x.max]);
  t.check('reset zoom shows 0..10 m/s again', reset[0] === 0 && reset[1] === 10, JSON.stringify(reset));

  // the speed range the user sets
  await page.locator('#speed-from').fill('2');
  await page.locator('#speed-to').fill('8');
  const before = await t.rev();
  await page.locator('#speed-step').fill('0.05');
  await page.locator('#speed-apply').click();
  await t.idle(before + 1);
  const range = await page.evaluate(() => { const s = window.bikestab.state.result.sweep.speeds; return [s[0], s[s.length - 1], s.length]; });
  t.check('the speed range 2..8 m/s step 0.05 is swept (121 speeds)', range[0] === 2 && Math.abs(range[1] - 8) < 1e-9 && range[2] === 121, JSON.stringify(range));
  t.check('the band text does not depend on the grid', (await t.text('#band-text')) === 'self-stable from 4.2924 to 6.0243 m/s');
});
