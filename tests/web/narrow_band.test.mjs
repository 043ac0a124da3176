// A band narrower than the plotted grid: tests/data/several_bands.json's second design has a
// first stable interval about 5 mm/s wide. Its edges on the page come from the API's exact
// band, the shading shows it at the full speed range, and zooming in shows both edges.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { run, shadeAt, config } from './harness.mjs';

run('narrow_band', async (t) => {
  const { page } = t;
  await t.open();
  const designs = JSON.parse(readFileSync(path.join(config.testData, 'several_bands.json'), 'utf8')).designs;
  const design = { name: 'two-bands', parameters: designs[1].parameters };
  const band = (await t.api('POST', '/api/v1/band', { bicycle: { parameters: design.parameters } })).data;
  const [lo, hi] = band.stable_intervals[0];
  t.check(`the API's first band is narrower than the 0.01 m/s grid (${(hi - lo).toFixed(6)} m/s)`, hi - lo < 0.01 && band.stable_intervals.length === 2);

  const rev = await t.rev();
  await page.locator('#import-file').setInputFiles({ name: 'two-bands.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(design)) });
  await t.idle(rev + 1);
  t.check('the imported bicycle is named', (await t.text('#bike-name')) === 'two-bands');
  const text = await t.text('#band-text');
  t.check(`the page writes the API's description ("${band.description}")`, text === band.description, text);
  const table = await t.text('#band-table');
  const ten = (x) => String(Number(x.toPrecision(10)));
  t.check(`the exact edges ${ten(lo)} to ${ten(hi)} m/s are written`, table.includes(`${ten(lo)} to ${ten(hi)} m/s`), table);
  t.check('the second, open-ended interval is written', table.includes(`${ten(band.stable_intervals[1][0])} to ∞ m/s`), table);
  const drawn = JSON.parse(await page.locator('#plot-re').getAttribute('data-intervals'));
  t.check('the shading uses the exact intervals', JSON.stringify(drawn) === JSON.stringify(band.stable_intervals));

  // what a grid would have said: at most one grid speed falls inside the first band
  const grid = await page.evaluate(() => window.bikestab.state.result.sweep);
  const inside = grid.speeds.filter((v) => v >= lo && v <= hi);
  t.check(`the 0.01 m/s grid has ${inside.length} speed(s) inside the first band, so its edges cannot come from it`, inside.length <= 1);
  t.check('the shown edges are not grid speeds', !grid.speeds.includes(lo) && !grid.speeds.includes(hi));
  t.check('the narrow band is visible at the full range (shaded pixels at its centre)', (await shadeAt(page, (lo + hi) / 2)).green);
  t.check('no shading between the two bands (4.0 m/s)', !(await shadeAt(page, 4.0)).green);
  await t.shot('full-range');

  // zoom in around the narrow band: both edges sit where the API puts them
  await page.evaluate(([a, b]) => window.bikestab.plots.setX(a, b), [lo - 0.01, hi + 0.01]);
  t.check('zoomed in, inside the band is shaded', (await shadeAt(page, (lo + hi) / 2)).green);
  t.check('zoomed in, just below the lower edge is not', !(await shadeAt(page, lo - 0.002)).green);
  t.check('zoomed in, just above the upper edge is not', !(await shadeAt(page, hi + 0.002)).green);
  await t.shot('zoomed', page.locator('#plot-panel'));
});
