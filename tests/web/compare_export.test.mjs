// Export keeps every stored digit (the steer-axis tilt is shown in degrees, stored in radians);
// import of the export gives the same bicycle; the sweep downloads as CSV and JSON; a second
// bicycle overlays the plots, the band text and the side view.
import { readFileSync } from 'node:fs';
import { run } from './harness.mjs';

async function downloaded(page, button) {
  const [d] = await Promise.all([page.waitForEvent('download'), page.locator(button).click()]);
  return { name: d.suggestedFilename(), text: readFileSync(await d.path(), 'utf8') };
}

run('compare_export', async (t) => {
  const { page } = t;
  await t.open();
  const benchmark = (await t.api('GET', '/api/v1/bicycles/benchmark')).data.parameters;

  const exp = await downloaded(page, '#export-btn');
  const doc = JSON.parse(exp.text);
  t.check('Export JSON downloads benchmark.json', exp.name === 'benchmark.json', exp.name);
  t.check('the export holds the 26 parameters exactly as the API gave them',
    Object.keys(benchmark).every((k) => doc.parameters[k] === benchmark[k]) && Object.keys(doc.parameters).length === 26);
  t.check('lam is exported in radians to the last digit (pi/10)', doc.parameters.lam === Math.PI / 10, String(doc.parameters.lam));

  // degrees in, radians stored
  const rev = await t.rev();
  await t.setField('#p-lam', '20');
  await t.idle(rev + 1);
  const lam = await page.evaluate(() => window.bikestab.state.params.lam);
  t.check('typing 20° stores 20*pi/180 rad', lam === (20 * Math.PI) / 180, String(lam));
  const band20 = (await t.api('POST', '/api/v1/band', { bicycle: { parameters: { ...benchmark, lam: (20 * Math.PI) / 180 } } })).data;
  t.check('the band is the API\'s for lam = 20°', (await t.text('#band-text')) === band20.description);

  // re-import the first export: the benchmark comes back exactly
  const rev2 = await t.rev();
  await page.locator('#import-file').setInputFiles({ name: 'benchmark.json', mimeType: 'application/json', buffer: Buffer.from(exp.text) });
  await t.idle(rev2 + 1);
  const back = await page.evaluate(() => window.bikestab.state.params);
  t.check('importing the export restores every parameter bit for bit', Object.keys(benchmark).every((k) => back[k] === benchmark[k]));
  t.check('and the benchmark band', (await t.text('#band-text')) === 'self-stable from 4.2924 to 6.0243 m/s');

  // the sweep as CSV and JSON
  const sweep = (await t.api('POST', '/api/v1/sweep', { bicycle: { parameters: benchmark }, speeds: { from: 0, to: 10, step: 0.01 } })).data;
  const csv = await downloaded(page, '#dl-csv');
  const lines = csv.text.trim().split('\n');
  t.check('the CSV has a header and one line per speed', lines.length === sweep.speeds.length + 1, String(lines.length));
  t.check('the CSV header names every mode', lines[0] === 'speed,weave_re,weave_im,weave2_re,weave2_im,capsize_re,capsize_im,castor_re,castor_im,stable', lines[0]);
  const row = lines[501].split(',');
  t.check('a CSV row carries the API\'s numbers in full (v = 5 m/s)', Number(row[0]) === sweep.speeds[500] && Number(row[1]) === sweep.modes[0].re[500] && row[9] === 'true', lines[501]);
  const js = JSON.parse((await downloaded(page, '#dl-json')).text);
  t.check('the JSON download holds the sweep and the exact band', js.sweep.speeds.length === sweep.speeds.length && js.band.stable_intervals[0][0] === 4.292382536341103);

  // compare with another preset
  const yellow = (await t.api('POST', '/api/v1/band', { bicycle: { preset: 'yellow' } })).data;
  const rev3 = await t.rev();
  await page.locator('#compare-source').selectOption('preset:yellow');
  await t.idle(rev3 + 1);
  const ctext = await t.text('#compare-band-text');
  t.check(`the comparison band is written ("${yellow.description}")`, ctext.includes(yellow.description), ctext);
  const legend = await page.locator('#plot-re .u-legend .u-series .u-label').allInnerTexts();
  t.check('the legend lists the comparison modes', legend.includes('yellow: weave') && legend.includes('yellow: capsize'), legend.join(', '));
  t.check('the side view draws the comparison bicycle', (await page.locator('#side-view [data-bike="compare"] circle.sv-wheel').count()) === 2);
  await t.shot('compare-yellow');

  // a snapshot of the current bicycle, then an edit: before and after on one plot
  await page.locator('#compare-snapshot').click();
  await page.waitForFunction(() => document.getElementById('compare-band-text').textContent.includes('snapshot') && document.body.dataset.busy === '0');
  const rev4 = await t.rev();
  await t.setField('#p-c', '0.05');
  await t.idle(rev4 + 1);
  const snap = await t.text('#compare-band-text');
  t.check('the snapshot keeps the band before the edit', snap.includes('self-stable from 4.2924 to 6.0243 m/s'), snap);
  t.check('the edited bicycle has its own band', (await t.text('#band-text')) !== 'self-stable from 4.2924 to 6.0243 m/s');
  await t.shot('compare-snapshot');
  await t.shot('compare-snapshot-side', page.locator('#side-panel'));
  const rev5 = await t.rev();
  await page.locator('#compare-clear').click();
  await t.idle(rev5 + 1);
  t.check('Clear removes the comparison', await page.locator('#compare-band-text').isHidden()
    && (await page.locator('#side-view [data-bike="compare"]').count()) === 0);
});
