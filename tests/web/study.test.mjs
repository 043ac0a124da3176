// Studies from the page: an optimisation of the trail runs to completion with its progress bar,
// its result (base against best band, the changed parameters, the convergence plot) loads the
// best design into the editor; a sweep over two parameters shows its heat map of band width.
// Skipped (exit 77) only when the server answers POST /api/v1/studies with 404.
import { run, SKIP } from './harness.mjs';

run('study', async (t) => {
  const { page } = t;
  const probe = await t.api('POST', '/api/v1/studies', {});
  if (probe.status === 404) {
    console.log('SKIP - POST /api/v1/studies answers 404: this server has no studies yet');
    return SKIP;
  }
  t.check('POST /api/v1/studies exists (an empty spec is refused, not unknown)', probe.status !== 404, String(probe.status));
  await t.open();

  // a small optimisation of the trail, from the benchmark
  await page.locator('#study-kind').selectOption('optimise');
  await page.locator('#study-objective').selectOption('stable_range');
  await page.locator('#study-vars tbody tr').first().locator('.var-name').selectOption('c');
  await page.locator('#study-vars .var-min').first().fill('0.02');
  await page.locator('#study-vars .var-max').first().fill('0.2');
  await page.locator('#study-max-evals').fill('30');
  await page.locator('#study-start').click();
  await page.waitForFunction(() => !document.getElementById('study-progress').hidden);
  t.check('the progress bar appears', await page.locator('#study-bar').isVisible());
  await page.waitForFunction(() => ['succeeded', 'failed', 'cancelled'].includes(document.getElementById('study-progress').dataset.status)
    && (!document.getElementById('study-result').hidden || document.getElementById('study-error').textContent !== ''));
  const status = await page.locator('#study-progress').getAttribute('data-status');
  t.check('the optimisation succeeds', status === 'succeeded', `${status}: ${await t.text('#study-error')}`);
  const bar = await page.locator('#study-bar').evaluate((b) => ({ value: b.value, max: b.max, done: b.dataset.done, total: b.dataset.total }));
  t.check('the progress bar is full at the end', bar.value === bar.max && bar.max >= 1, JSON.stringify(bar));
  const bands = await t.text('#study-bands');
  t.check('the result shows the base band', bands.includes('base') && bands.includes('self-stable from 4.2924 to 6.0243 m/s'), bands);
  const changes = await t.text('#study-changes');
  t.check('the table of changed parameters lists the trail', changes.includes('Trail (c)'), changes);
  t.check('only the trail changed', (await page.locator('#study-changes tbody tr').count()) === 1);
  t.check('the convergence plot is drawn', (await page.locator('#study-convergence .uplot').count()) === 1);
  await t.shot('optimise-result', page.locator('#studies-panel'));

  const bestRow = await page.locator('#study-bands tr.band-best').innerText();
  const rev = await t.rev();
  await page.locator('#study-load-best').click();
  await t.idle(rev + 1);
  const c = await page.evaluate(() => window.bikestab.state.params.c);
  t.check('loading the best design puts its trail into the editor', c !== 0.08 && c >= 0.02 && c <= 0.2, String(c));
  const text = await t.text('#band-text');
  t.check('the editor then shows the best design\'s band', bestRow.includes(text), `${text} vs ${bestRow}`);
  const band = (await t.api('POST', '/api/v1/band', { bicycle: { preset: 'benchmark', overrides: { c } } })).data;
  t.check('which is the API\'s band for that trail', text === band.description, `${text} vs ${band.description}`);
  await t.shot('optimise-loaded');
  const rev2 = await t.rev();
  await page.locator('#study-compare').click();
  await page.waitForFunction(() => !document.getElementById('compare-band-text').hidden && document.body.dataset.busy === '0');
  await t.idle(rev2 + 1);
  const cmp = await t.text('#compare-band-text');
  t.check('"Compare the best design with the base" overlays the base band', cmp.includes('base design') && cmp.includes('self-stable from 4.2924 to 6.0243 m/s'), cmp);
  t.check('the plots carry the base as a second bicycle', (await page.locator('#plot-re .u-legend .u-series .u-label').allInnerTexts()).includes('base: weave'));
  await t.shot('optimise-compare');

  // a sweep of trail and wheelbase: the heat map of band width
  await page.locator('#study-kind').selectOption('sweep');
  const rows = page.locator('#study-vars tbody tr');
  t.check('a sweep starts with two axes', (await rows.count()) === 2);
  await rows.nth(0).locator('.var-from').fill('0.02');
  await rows.nth(0).locator('.var-to').fill('0.14');
  await rows.nth(0).locator('.var-steps').fill('7');
  await rows.nth(1).locator('.var-from').fill('0.9');
  await rows.nth(1).locator('.var-to').fill('1.2');
  await rows.nth(1).locator('.var-steps').fill('5');
  await page.locator('#study-start').click();
  await page.waitForFunction(() => !document.getElementById('study-sweep-result').hidden
    || document.getElementById('study-error').textContent !== '');
  t.check('the sweep succeeds', (await page.locator('#study-progress').getAttribute('data-status')) === 'succeeded', await t.text('#study-error'));
  const bar2 = await page.locator('#study-bar').evaluate((b) => [b.value, b.max]);
  t.check('its progress bar counts 35 evaluations', bar2[0] === 35 && bar2[1] === 35, JSON.stringify(bar2));
  const heat = await page.locator('#study-heatmap').evaluate((cv) => {
    const ctx = cv.getContext('2d');
    const d = ctx.getImageData(Math.round(cv.width * 0.3), Math.round(cv.height * 0.4), 1, 1).data;
    return { w: cv.width, h: cv.height, painted: d[3] > 0 };
  });
  t.check('the heat map is painted', heat.w > 300 && heat.painted, JSON.stringify(heat));
  await page.locator('#study-heatmap').scrollIntoViewIfNeeded();
  const box = await page.locator('#study-heatmap').boundingBox();
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height * 0.4);
  await page.waitForFunction(() => document.getElementById('study-heatmap-readout').textContent !== '');
  const readout = await t.text('#study-heatmap-readout');
  t.check('hovering the heat map reads out the design and its band width', /c = .*, w = .*band width/.test(readout), readout);
  await t.shot('sweep-heatmap', page.locator('#studies-panel'));

  // a large sweep (200 x 200 designs): the progress bar moves while it runs, Cancel stops it,
  // and the designs computed until then are shown
  await rows.nth(0).locator('.var-steps').fill('200');
  await rows.nth(1).locator('.var-steps').fill('200');
  await page.locator('#study-start').click();
  await page.waitForFunction(() => {
    const st = document.getElementById('study-progress').dataset.status;
    const bar = document.getElementById('study-bar');
    return (st === 'running' && Number(bar.dataset.done) > 0 && Number(bar.dataset.done) < 40000)
      || ['succeeded', 'failed', 'cancelled'].includes(st);
  });
  // What it shows while it runs is read first and Cancel clicked at once: the whole sweep takes
  // about 2 s, and a screenshot in between could outlast it.
  const live = await page.locator('#study-bar').evaluate((b) => ({ done: Number(b.dataset.done), total: Number(b.dataset.total), value: b.value, max: b.max }));
  const progressText = await t.text('#study-progress-text');
  const cancelVisible = await page.locator('#study-cancel').isVisible();
  if (cancelVisible) await page.locator('#study-cancel').click();
  t.check('the progress bar shows a running study part way', live.done > 0 && live.done < 40000 && live.total === 40000 && live.value === live.done, JSON.stringify(live));
  t.check('the progress text counts the evaluations', /^running: \d+ of 40000 evaluations/.test(progressText), progressText);
  t.check('a Cancel button is offered while it runs', cancelVisible);
  await page.waitForFunction(() => ['succeeded', 'failed', 'cancelled'].includes(document.getElementById('study-progress').dataset.status)
    && document.body.dataset.busy === '0');
  const ended = await page.locator('#study-progress').getAttribute('data-status');
  t.check('Cancel stops the study', ended === 'cancelled', ended);
  await page.waitForFunction(() => /^Cancelled after/.test(document.getElementById('study-summary').textContent));
  t.check('the designs computed before the cancel are mapped', (await t.text('#study-summary')).includes('of 40000 evaluations'));
  t.check('the start button works again', await page.locator('#study-start').isEnabled());
  await t.shot('sweep-cancelled', page.locator('#studies-panel'));

  // a sample of 64 designs over the trail (scrambled Sobol): the statistics table and the best designs
  await page.locator('#study-kind').selectOption('sample');
  await page.locator('#study-objective').selectOption('stable_range');
  await page.locator('#study-vars .var-min').first().fill('0.02');
  await page.locator('#study-vars .var-max').first().fill('0.2');
  await page.locator('#study-max-evals').fill('64');
  await page.locator('#study-start').click();
  await page.waitForFunction(() => !document.getElementById('study-sampled-result').hidden
    || document.getElementById('study-error').textContent !== '');
  t.check('the sample succeeds', (await page.locator('#study-progress').getAttribute('data-status')) === 'succeeded', await t.text('#study-error'));
  const sampled = await t.text('#study-sampled-result');
  t.check('its table lists the statistics of the stable range', sampled.includes('stable range') && sampled.includes('median'), sampled);
  t.check('and the best designs', (await page.locator('#study-sampled-result table').nth(1).locator('tbody tr').count()) === 10);
  const summary = await t.text('#study-summary');
  t.check('the summary counts 64 designs', /^64 designs \(sobol, seed 1\)/.test(summary), summary);
  await t.shot('sample-result', page.locator('#studies-panel'));

  // a multi-start optimisation: 3 runs of at most 25 evaluations from Sobol starts over the trail
  await page.locator('#study-kind').selectOption('multistart');
  t.check('the multi-start form asks for the number of starts', await page.locator('#study-starts').isVisible());
  await page.locator('#study-objective').selectOption('stable_range');
  await page.locator('#study-vars .var-min').first().fill('0.02');
  await page.locator('#study-vars .var-max').first().fill('0.2');
  await page.locator('#study-max-evals').fill('25');
  await page.locator('#study-starts').fill('3');
  await page.locator('#study-start').click();
  // the sample's result stays on show until the multi-start's replaces it
  await page.waitForFunction(() => / runs of /.test(document.getElementById('study-summary').textContent)
    || document.getElementById('study-error').textContent !== '' || document.getElementById('study-progress').dataset.status === 'failed');
  t.check('the multi-start succeeds', (await page.locator('#study-progress').getAttribute('data-status')) === 'succeeded', await t.text('#study-error'));
  const runRows = await page.locator('#study-sampled-result table tbody tr').count();
  t.check('its table has one row a run', runRows === 3, String(runRows));
  const msSummary = await t.text('#study-summary');
  t.check('the summary names the runs and the best', /^3 runs of LN_SBPLX; best: run [0-2], stable range [0-9.]+ m\/s\.$/.test(msSummary), msSummary);
  // the best run's objective is the largest of the runs' (the API's own answer, read back)
  const best = await page.evaluate(async () => {
    const list = await (await fetch('/api/v1/studies')).json();
    const id = Math.max(...list.map((s) => s.id));  // the newest: this multi-start
    return (await (await fetch(`/api/v1/studies/${id}/result`)).json());
  });
  const runBest = Math.max(...best.runs.map((r) => r.best.objective));
  t.check('the page shows the best of the runs', best.kind === 'multistart' && best.best.objective === runBest
    && msSummary.includes(`run ${best.best_run}`), JSON.stringify({ best_run: best.best_run, runBest }));
  await t.shot('multistart-result', page.locator('#studies-panel'));
});
