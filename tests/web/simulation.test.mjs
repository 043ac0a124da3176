// The simulation panel: Meijaard's example (4.6 m/s, roll rate 0.5 rad/s) from the benchmark in
// the editor draws roll and steer against time and the animation, plays and pauses, and a bad
// duration shows the API's field error.
import { run } from './harness.mjs';

run('simulation', async (t) => {
  const { page } = t;
  await t.open();
  await page.locator('#sim-speed').fill('4.6');
  await page.locator('#sim-push').selectOption('roll-rate');
  await page.locator('#sim-magnitude').fill('0.5');
  await page.locator('#sim-duration').fill('5');
  await page.locator('#sim-run').click();
  await page.waitForFunction(() => ['done', 'error'].includes(document.getElementById('sim-panel').dataset.status));
  t.check('the run succeeds', (await page.locator('#sim-panel').getAttribute('data-status')) === 'done', await t.text('#sim-error'));
  t.check('251 samples (5 s at 0.02 s)', (await page.locator('#sim-panel').getAttribute('data-samples')) === '251');
  const status = await t.text('#sim-status');
  t.check('no fall', status.includes('no fall'), status);
  const api = (await t.api('POST', '/api/v1/simulate', { bicycle: { preset: 'benchmark' }, speed: 4.6, duration: 5, interval: 0.02,
    setting: 'free-rolling', initial: { roll_rate: 0.5 } })).data;
  const v = api.samples.speed[api.samples.speed.length - 1];
  t.check('the final speed is the API\'s', status.includes(v.toFixed(4)), `${status} vs ${v}`);
  const painted = await page.evaluate(() => ['sim-roll', 'sim-steer', 'sim-top', 'sim-rear'].map((id) => {
    const c = document.getElementById(id);
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 3; i < d.length; i += 4) if (d[i] > 0) n += 1;
    return n;
  }));
  t.check('the plots and both views are drawn', painted.every((n) => n > 100), JSON.stringify(painted));
  await page.locator('#sim-play').click();
  await page.waitForFunction(() => Number(document.getElementById('sim-scrub').value) > 10);
  await page.locator('#sim-pause').click();
  const a = await page.locator('#sim-scrub').inputValue();
  await page.waitForTimeout(200);
  t.check('play advances the scrubber, pause stops it', a === (await page.locator('#sim-scrub').inputValue()) && Number(a) > 10, a);
  await page.locator('#sim-scrub').fill('200');
  t.check('the scrubber moves the time', (await t.text('#sim-time')) === 't = 4.00 s', await t.text('#sim-time'));
  await page.locator('#fit-sim').click();
  await page.waitForFunction(() => ['done', 'error'].includes(document.getElementById('sim-panel').dataset.fit));
  const fit = await t.text('#fit-status');
  t.check('fitting the run gives the weave', fit.startsWith('weave') && fit.includes('4.6'), `${fit} ${await t.text('#fit-error')}`);
  await t.shot('simulation', page.locator('#sim-panel'));
  await page.locator('#sim-duration').fill('100');
  await page.locator('#sim-run').click();
  await page.waitForFunction(() => document.getElementById('sim-panel').dataset.status === 'error');
  const err = await t.text('#sim-error');
  t.check('a duration over the limit names the field', err.includes('duration'), err);
});
