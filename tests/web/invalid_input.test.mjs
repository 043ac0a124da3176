// Invalid values: a word where a number belongs is caught on the page, a number the engine
// refuses comes back as a problem document whose message (the rule) is shown next to the
// field; the page stays usable, and correcting the field brings the band back.
import { run } from './harness.mjs';

run('invalid_input', async (t) => {
  const { page } = t;
  await t.open();
  const benchmarkText = 'self-stable from 4.2924 to 6.0243 m/s';
  let requests = 0;
  page.on('request', (r) => { if (r.url().includes('/api/v1/band')) requests += 1; });

  // not a number: refused on the page, nothing is sent
  await t.setField('#p-mB', 'heavy');
  const local = await t.text('#err-mB');
  t.check('"heavy" for the rear-frame mass shows an inline error', local.includes('must be a finite number'), local);
  t.check('the field is marked invalid', (await page.locator('#p-mB').getAttribute('aria-invalid')) === 'true');
  t.check('no band request is sent for it', requests === 0, String(requests));
  t.check('the page says the results are for the last valid bicycle', await page.locator('#band-stale').isVisible());
  await t.setField('#p-mB', '85');
  await page.waitForFunction(() => document.getElementById('err-mB').textContent === '');
  t.check('correcting it clears the error', (await t.text('#err-mB')) === '');

  // a rule of the engine: the rear-frame mass centre must be above the ground (z < 0)
  const rev = await t.rev();
  const problem = await t.api('POST', '/api/v1/band', { bicycle: { preset: 'benchmark', overrides: { zB: 0.3 } } });
  t.check('the API refuses zB = 0.3 with 422 naming the field', problem.status === 422 && problem.data.errors?.[0]?.field.endsWith('zB'), JSON.stringify(problem.data));
  await t.setField('#p-zB', '0.3');
  await page.waitForFunction(() => document.getElementById('err-zB').textContent !== '' && document.body.dataset.busy === '0');
  const msg = await t.text('#err-zB');
  t.check(`the rule is shown next to zB ("${problem.data.errors[0].message}")`, msg.includes(problem.data.errors[0].message), msg);
  t.check('the value is named in the message', msg.includes('0.3'), msg);
  t.check('no other parameter shows an error', (await page.locator('#params .field-error:not(:empty)').count()) === 1);
  t.check('the busy indicator is gone', await page.locator('#busy').isHidden());
  t.check('the last valid band is still shown', (await t.text('#band-text')) === benchmarkText);
  t.check('the stale notice is shown', await page.locator('#band-stale').isVisible());
  await t.shot('error-zB');
  await t.shot('error-zB-editor', page.locator('#bicycle-panel'));

  // two fields at once: both errors at their fields
  await t.setField('#p-mH', '-4');
  await page.waitForFunction(() => document.getElementById('err-mH').textContent !== '' && document.body.dataset.busy === '0');
  const mh = await t.text('#err-mH');
  t.check('a negative front-frame mass shows "must be > 0" at mH', mh.includes('must be > 0'), mh);
  t.check('the zB error stays while zB is still wrong', (await t.text('#err-zB')).includes('above the ground'));

  // the page keeps working: correct both, the band is back
  await t.setField('#p-zB', '-0.9');
  await t.setField('#p-mH', '4');
  await t.idle(rev + 1);
  await page.waitForFunction((s) => document.getElementById('band-text').textContent === s
    && document.querySelectorAll('#params .field-error:not(:empty)').length === 0 && document.body.dataset.busy === '0', benchmarkText);
  t.check('after correcting, the benchmark band is back and no error is shown', true);
  t.check('the stale notice is gone', await page.locator('#band-stale').isHidden());

  // an invalid speed step: the API's rule next to the step field
  await page.locator('#speed-step').fill('0');
  await page.locator('#speed-apply').click();
  await page.waitForFunction(() => document.getElementById('speeds-error').textContent !== '' && document.body.dataset.busy === '0');
  const sp = await t.text('#speeds-error');
  t.check('step 0 shows "step: must be a finite number > 0" by the speed range', sp.includes('step: must be a finite number > 0'), sp);
  t.check('the step field is marked', await page.locator('#speed-step.invalid').count() === 1);
  await t.shot('error-step');
  const rev3 = await t.rev();
  await page.locator('#speed-step').fill('0.02');
  await page.locator('#speed-apply').click();
  await t.idle(rev3 + 1);
  t.check('a valid step sweeps again and clears the error', (await t.text('#speeds-error')) === ''
    && (await page.evaluate(() => window.bikestab.state.result.sweep.speeds.length)) === 501);

  // the busy indicator while the server works: hold the next band answer until it is seen
  let release;
  const held = new Promise((r) => { release = r; });
  await page.route('**/api/v1/band', async (route) => { await held; await route.continue(); }, { times: 1 });
  const rev5 = await t.rev();
  await t.setField('#p-w', '1.05');
  await page.waitForFunction(() => !document.getElementById('busy').hidden);
  const busyText = await t.text('#busy');
  t.check('the busy indicator shows while the band is computed', busyText.includes('computing the band'), busyText);
  await t.shot('busy', page.locator('header'));
  release();
  await t.idle(rev5 + 1);
  t.check('and goes away when the answer is in', await page.locator('#busy').isHidden());

  // a server failure (500) is shown in a banner; the next edit works again
  t.allowConsole(/status of 500/);
  await page.route('**/api/v1/sweep', (route) => route.fulfill({
    status: 500, contentType: 'application/problem+json',
    body: JSON.stringify({ type: '/problems/internal-error', title: 'Internal server error', status: 500, detail: 'internal error: injected by the test' }),
  }), { times: 1 });
  await t.setField('#p-w', '1.1');
  await page.waitForFunction(() => !document.getElementById('app-error').hidden && document.body.dataset.busy === '0');
  const banner = await t.text('#app-error');
  t.check('a 500 answer is shown in the error banner with its detail', banner.includes('injected by the test'), banner);
  const rev6 = await t.rev();
  await t.setField('#p-w', '1.02');
  await t.idle(rev6 + 1);
  t.check('the next edit works and clears the banner', await page.locator('#app-error').isHidden()
    && (await t.text('#band-text')) === benchmarkText);

  // and another preset loads after all this
  const rev4 = await t.rev();
  await page.locator('#preset').selectOption('yellow');
  await t.idle(rev4 + 1);
  const yellow = (await t.api('POST', '/api/v1/band', { bicycle: { preset: 'yellow' } })).data.description;
  t.check(`the preset "yellow" then loads with its band ("${yellow}")`, (await t.text('#band-text')) === yellow);

  // an import that is not a bicycle: an error by the import button, the bicycle stays
  await page.locator('#import-file').setInputFiles({ name: 'broken.json', mimeType: 'application/json', buffer: Buffer.from('{"parameters": {"w": 1}}') });
  await page.waitForFunction(() => document.getElementById('import-error').textContent !== '');
  const imp = await t.text('#import-error');
  t.check('importing an incomplete bicycle names the missing parameters', imp.includes('missing c, lam'), imp);
  t.check('the bicycle being edited is kept', (await t.text('#bike-name')) === 'yellow');
});
