// Import of a BicycleParameters file: BrowserMeasured.txt from the data set, read by the server
// (POST /api/v1/convert), gives the editor the 26 parameters the API computes from it, and the
// band table writes the weave and capsize speeds with their first-order standard deviations;
// a broken file shows the error naming the file, the line and the rule.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { run, config } from './harness.mjs';

run('bicycleparameters_import', async (t) => {
  const { page } = t;
  await t.open();
  const text = readFileSync(path.join(config.testData, '..', '..', 'data', 'bicycleparameters', 'bicycles', 'Browser',
    'RawData', 'BrowserMeasured.txt'), 'utf8');
  // The page edits the 26 numbers with their standard deviations (not the file's covariance): its
  // band is that of the converted bicycle with "std_dev".
  const conv = (await t.api('POST', '/api/v1/convert', { bicycle: { bicycleparameters: { measured_txt: text } }, to: 'benchmark' })).data;
  const band = (await t.api('POST', '/api/v1/band', { bicycle: { parameters: conv.parameters, std_dev: conv.std_dev } })).data;
  t.check('the API gives the band of the file with its uncertainty', band.uncertainty?.method === 'first-order', JSON.stringify(band.uncertainty));

  const rev = await t.rev();
  await page.locator('#import-bp-file').setInputFiles({ name: 'BrowserMeasured.txt', mimeType: 'text/plain', buffer: Buffer.from(text) });
  await t.idle(rev + 1);
  t.check('the imported bicycle is named Browser', (await t.text('#bike-name')) === 'Browser', await t.text('#bike-name'));
  t.check(`the page writes the API's description ("${band.description}")`, (await t.text('#band-text')) === band.description);
  const table = await t.text('#band-table');
  const ten = (x) => String(Number(x.toPrecision(10)));
  const three = (x) => String(Number(x.toPrecision(3)));
  const w = `${ten(band.weave_speed)} ± ${three(band.uncertainty.weave_speed.std)} m/s`;
  const c = `${ten(band.capsize_speed)} ± ${three(band.uncertainty.capsize_speed.std)} m/s`;
  t.check(`the weave speed is written with its std (${w})`, table.includes(w), table);
  t.check(`the capsize speed is written with its std (${c})`, table.includes(c), table);
  await t.shot('imported');

  // a period of zero: the error names the file, the line and the rule; the page keeps the bicycle
  const bad = text.replace('TcB1 = 1.71730688911', 'TcB1 = 0');
  await page.locator('#import-bp-file').setInputFiles({ name: 'BadMeasured.txt', mimeType: 'text/plain', buffer: Buffer.from(bad) });
  await page.waitForFunction(() => document.getElementById('import-error').textContent !== '' && document.body.dataset.busy === '0');
  const msg = await t.text('#import-error');
  t.check('the error names the file and line (BadMeasured.txt:38: TcB1)', msg.includes('BadMeasured.txt:38: TcB1'), msg);
  t.check('and the rule', msg.includes('a period must be positive'), msg);
  t.check('the bicycle being edited is still Browser', (await t.text('#bike-name')) === 'Browser');
});
