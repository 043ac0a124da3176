// A load's field as a study variable from the page (docs/STUDIES.md, "Loads as study variables"):
// with a load on the bicycle, the study form lists its mass and position; an optimisation of its
// x position runs, the table of changes lists it, "Load the best design" puts the best x into the
// list of loads and the band becomes the API's band of that loaded bicycle; a negative mass bound
// is refused with the rule beside the row. Skipped (exit 77) when the server has no studies.
import { run, SKIP } from './harness.mjs';

run('load_study', async (t) => {
  const { page } = t;
  const probe = await t.api('POST', '/api/v1/studies', {});
  if (probe.status === 404) {
    console.log('SKIP - POST /api/v1/studies answers 404');
    return SKIP;
  }
  await t.open();
  let rev = await t.rev();
  await page.locator('#loads .add-load').click();  // 10 kg at x 0.2, z -0.8 on the rear frame
  await t.idle(rev + 1);

  await page.locator('#study-kind').selectOption('optimise');
  const sel = page.locator('#study-vars tbody tr').first().locator('.var-name');
  const options = await sel.locator('option').evaluateAll((os) => os.map((o) => o.value));
  t.check('the form lists the load\'s fields', ['loads[0].mass', 'loads[0].position.x', 'loads[0].position.z'].every((n) => options.includes(n)), options.join(' '));

  // a negative mass bound: the engine's rule beside the row
  await sel.selectOption('loads[0].mass');
  await page.locator('#study-vars .var-min').first().fill('-1');
  await page.locator('#study-start').click();
  await page.waitForFunction(() => document.querySelector('#study-vars .field-error[data-for="min"]').textContent !== '');
  const err = await t.text('#study-vars .field-error[data-for="min"]');
  t.check('a negative mass is refused beside the row', err.includes("a load's mass must be >= 0 kg"), err);

  await sel.selectOption('loads[0].position.x');
  await page.locator('#study-objective').selectOption('weave_speed');
  await page.locator('#study-vars .var-min').first().fill('-0.4');
  await page.locator('#study-vars .var-max').first().fill('0.6');
  await page.locator('#study-max-evals').fill('40');
  await page.locator('#study-start').click();
  await page.waitForFunction(() => ['succeeded', 'failed', 'cancelled'].includes(document.getElementById('study-progress').dataset.status)
    && (!document.getElementById('study-result').hidden || document.getElementById('study-error').textContent !== ''));
  const status = await page.locator('#study-progress').getAttribute('data-status');
  t.check('the optimisation of the load\'s position succeeds', status === 'succeeded', `${status}: ${await t.text('#study-error')}`);
  const changes = await t.text('#study-changes');
  t.check('the table of changes lists the load\'s x', changes.includes('Load 1 x [m] (loads[0].position.x)'), changes);
  t.check('and no parameter (the base has the load: its parameters are the editor\'s)', (await page.locator('#study-changes tbody tr').count()) === 1, changes);
  await t.shot('load-study-result', page.locator('#studies-panel'));

  const bestRow = await page.locator('#study-bands tr.band-best').innerText();
  rev = await t.rev();
  await page.locator('#study-load-best').click();
  await t.idle(rev + 1);
  const x = Number(await page.locator('#loads .load [data-key="x"]').inputValue());
  t.check('loading the best design puts its x into the list of loads', x !== 0.2 && x >= -0.4 && x <= 0.6, String(x));
  const text = await t.text('#band-text');
  t.check('the editor then shows the best design\'s band', bestRow.includes(text), `${text} vs ${bestRow}`);
  const band = (await t.api('POST', '/api/v1/band', { bicycle: { preset: 'benchmark', loads: [
    { body: 'rear', shape: 'point', mass: 10, position: [x, -0.8] }] } })).data;
  t.check('which is the API\'s band for the bicycle with the load there', text === band.description, `${text} vs ${band.description}`);
  const mB = await page.evaluate(() => window.bikestab.state.params.mB);
  t.check('the editor\'s parameters stay those before the load (mB 85)', mB === 85, String(mB));
  await t.shot('load-study-loaded');
});
