// Editing the trail: the band text, the shading, the plotted eigenvalues and the side view all
// follow, and they equal what the API says for the edited bicycle.
import { run, shadeAt } from './harness.mjs';

run('edit_trail', async (t) => {
  const { page } = t;
  await t.open();
  const benchmark = (await t.api('GET', '/api/v1/bicycles/benchmark')).data.parameters;
  const edited = { ...benchmark, c: 0.12 };
  const band = (await t.api('POST', '/api/v1/band', { bicycle: { parameters: edited } })).data;
  const sweep = (await t.api('POST', '/api/v1/sweep', { bicycle: { parameters: edited }, speeds: { from: 0, to: 10, step: 0.01 } })).data;
  t.check('the API gives the c = 0.12 m bicycle a different band', band.description !== 'self-stable from 4.2924 to 6.0243 m/s', band.description);

  const before = await t.rev();
  const reBefore = await page.evaluate(() => window.bikestab.plots.re.data[1].slice());
  await t.setField('#p-c', '0.12');
  await t.idle(before + 1);
  const text = await t.text('#band-text');
  t.check(`the band text follows the trail ("${band.description}")`, text === band.description, text);
  const drawn = JSON.parse(await page.locator('#plot-re').getAttribute('data-intervals'));
  t.check('the shading is the API\'s band of the edited bicycle', JSON.stringify(drawn) === JSON.stringify(band.stable_intervals), JSON.stringify(drawn));
  const plotted = await page.evaluate(() => ({
    speeds: window.bikestab.plots.re.data[0], re: window.bikestab.plots.re.data.slice(1), im: window.bikestab.plots.im.data.slice(1),
  }));
  const same = (a, b) => a.length === b.length && a.every((x, i) => x === b[i]);
  t.check('the plotted speeds are the sweep\'s', same(plotted.speeds, sweep.speeds));
  t.check('the plotted real parts equal the API sweep of the edited bicycle', sweep.modes.every((m, k) => same(plotted.re[k], m.re)));
  t.check('the plotted imaginary parts equal the API sweep of the edited bicycle', sweep.modes.every((m, k) => same(plotted.im[k], m.im)));
  t.check('the plot changed', !same(plotted.re[0], reBefore));
  const [lo, hi] = band.stable_intervals[0];
  const mid = hi === null ? lo + 1 : (lo + hi) / 2;
  t.check('the shading moved to the new band', (await shadeAt(page, mid)).green && !(await shadeAt(page, lo - 0.3)).green);
  const c = await page.locator('#side-view').getAttribute('data-c');
  t.check('the side view is redrawn with the new trail', c === '0.12', c);
  const trailLabel = await page.locator('#side-view .sv-trail text').textContent();
  t.check('the side view labels the trail c = 120 mm', trailLabel === 'c = 120 mm', trailLabel);
  t.check('the editor marks the bicycle as edited', await page.locator('#bike-modified').isVisible());
  const lam = await page.evaluate(() => window.bikestab.state.params.lam);
  t.check('the stored steer-axis tilt is untouched (pi/10 exactly)', lam === Math.PI / 10, String(lam));
  await t.shot('trail-0.12');

  // typing without leaving the field updates too (debounced)
  const rev2 = await t.rev();
  await page.locator('#p-c').fill('0.1');
  await t.idle(rev2 + 1);
  const band2 = (await t.api('POST', '/api/v1/band', { bicycle: { parameters: { ...benchmark, c: 0.1 } } })).data;
  const text2 = await t.text('#band-text');
  t.check(`typing 0.1 updates the band without leaving the field ("${band2.description}")`, text2 === band2.description, text2);
});
