// The list of loads (web/js/loads.js): adding a load sends it as the bicycle's "loads" and the
// band becomes the API's band of the loaded bicycle; a load the engine refuses shows its rule
// beside the load; removing it brings the unloaded band back.
import { run } from './harness.mjs';

run('loads', async (t) => {
  const { page } = t;
  await t.open();
  const benchmarkText = 'self-stable from 4.2924 to 6.0243 m/s';
  const loaded = await t.api('POST', '/api/v1/band', { bicycle: { preset: 'benchmark', loads: [
    { body: 'rear', shape: 'point', mass: 10, position: [0.2, -0.8] }] } });
  t.check('the API takes a bicycle with a load', loaded.status === 200, JSON.stringify(loaded.data));

  let rev = await t.rev();
  await page.locator('#loads .add-load').click();
  await t.idle(rev + 1);
  const text = await t.text('#band-text');
  t.check(`the band is the loaded bicycle's (${loaded.data.description})`, text === loaded.data.description, text);

  // a negative mass: the rule beside the load, the page stays usable
  await page.locator('#loads .load [data-key="mass"]').fill('-3');
  await page.locator('#loads .load [data-key="mass"]').dispatchEvent('change');
  await page.waitForFunction(() => document.querySelector('#loads .load .field-error').textContent !== ''
    && document.body.dataset.busy === '0');
  const err = await t.text('#loads .load .field-error');
  t.check('the rule is shown beside the load, naming its field', err.includes('bicycle.loads[0].mass') && err.includes('>= 0'), err);
  await t.shot('load-error', page.locator('#bicycle-panel'));

  rev = await t.rev();
  await page.locator('#loads .remove-load').click();
  await t.idle(rev + 1);
  await page.waitForFunction((s) => document.getElementById('band-text').textContent === s, benchmarkText);
  t.check('removing the load brings the benchmark band back', true);
  t.check('no load error is left', (await page.locator('#loads .field-error:not(:empty)').count()) === 0);
});
