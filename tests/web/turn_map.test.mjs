// The steady-turns panel: the map of the benchmark bicycle drawn from POST /api/v1/turn-map
// (the stable region shaded between the Hopf and fold curves, the BT point, the hands-free curve,
// the upright band as the lower edge), and a click on the map shows that turn (the numbers of
// POST /api/v1/turn at the clicked point) and draws it from above.
import { run } from './harness.mjs';

run('turn_map', async (t) => {
  const { page } = t;
  await t.open();
  const api = await t.api('POST', '/api/v1/turn-map', { bicycle: { preset: 'benchmark' }, speed_min: 0.5, speed_max: 10, lean_max_deg: 20 });
  t.check('the API answers the map', api.status === 200, JSON.stringify(api.data).slice(0, 300));
  await page.locator('#turn-map-btn').click();
  await page.locator('#turn-bt').waitFor({ timeout: 60000 });
  const svg = page.locator('#turn-map');
  t.check('the Hopf curve has the API\'s points', Number(await svg.getAttribute('data-hopf')) === api.data.hopf.length);
  t.check('the fold curve has the API\'s points', Number(await svg.getAttribute('data-fold')) === api.data.fold.length);
  t.check('the stable region is shaded', (await page.locator('#turn-stable').count()) === 1);
  t.check('the hands-free curve is drawn', (await page.locator('#turn-hands-free').count()) === 1);
  t.check('the upright band is the lower edge', (await page.locator('#turn-band').count()) === 1);
  const summary = await t.text('#turn-summary');
  t.check('the summary gives the BT point (9.2572° at 2.7896 m/s)', summary.includes('9.2572°') && summary.includes('2.7896 m/s'), summary);
  t.check('the summary gives the largest stable lean (12.472°)', summary.includes('12.472°'), summary);
  t.check('the summary gives the upright band (4.2924 to 6.0243 m/s)', summary.includes('4.2924 to 6.0243 m/s'), summary);

  // Click inside the stable region at about (5 m/s, 6 deg): the turn shown is stable and is the
  // API's turn at the clicked point.
  const box = await svg.boundingBox();
  const W = 560, H = 300, PAD = { l: 48, r: 12, t: 10, b: 34 };
  const px = PAD.l + (5 - 0.5) / 9.5 * (W - PAD.l - PAD.r), py = H - PAD.b - 6 / 20 * (H - PAD.t - PAD.b);
  await page.mouse.click(box.x + px / W * box.width, box.y + py / H * box.height);
  await page.locator('#turn-bike').waitFor({ timeout: 30000 });
  const detail = await t.text('#turn-detail');
  t.check('the clicked turn is stable', /stable \(free rolling\)\s*yes/.test(detail), detail);
  const turn = await page.evaluate(() => window.bikestab.turns.turn);
  t.check('the clicked point is near (5 m/s, 6°)', Math.abs(turn.speed - 5) < 0.05 && Math.abs(turn.lean_deg - 6) < 0.2, `${turn.speed} ${turn.lean_deg}`);
  const again = await t.api('POST', '/api/v1/turn', { bicycle: { preset: 'benchmark' }, speed: turn.speed, lean_deg: turn.lean_deg });
  t.check('the panel shows the API\'s steer for that point', detail.includes(Number(again.data.steer).toFixed(5)), `${again.data.steer} in ${detail}`);
  t.check('the top view draws both contact paths', (await page.locator('#turn-rear-path').count()) === 1 && (await page.locator('#turn-front-path').count()) === 1);
  await t.shot('turn-map', page.locator('#turns-panel'));
});
