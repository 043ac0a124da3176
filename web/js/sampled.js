// A sampled study's result (docs/STUDIES.md, "Sampled designs", "Multi-start optimisation"):
// the summary statistics of each objective as a small table, and the best designs (or runs).
import { fmt } from './params.js';

function table(el, head, rows) {
  const t = document.createElement('table');
  t.className = 'numbers';
  const h = t.createTHead().insertRow();
  for (const text of head) {
    const th = document.createElement('th');
    th.textContent = text;
    h.append(th);
  }
  const body = t.createTBody();
  for (const r of rows) {
    const tr = body.insertRow();
    for (const c of r) tr.insertCell().textContent = c;
  }
  el.append(t);
  return t;
}

const num = (x) => (typeof x === 'number' ? fmt(x, 4) : '—');
const values = (v) => Object.entries(v || {}).map(([k, x]) => `${k} = ${fmt(x, 5)}`).join(', ');

// Fills `el` (emptied first) and returns the summary line.
export function showSampled(el, r) {
  el.replaceChildren();
  if (r.kind === 'multistart') {
    const runs = r.runs || [];
    table(el, ['run', 'start', 'best', 'objective', 'evaluations', 'stop'],
      runs.map((run) => [String(run.run), values(run.start), values(run.best?.variables),
        num(run.best?.objective), String(run.evaluations), run.stop?.reason || '']));
    const b = r.best;
    return `${runs.length} runs of ${r.algorithm?.name || ''}; best: run ${r.best_run ?? '—'}, `
      + `${(r.objective?.name || '').replace(/_/g, ' ')} ${num(b?.objective)} m/s.`;
  }
  const s = r.summary || {};
  const obj = s.objectives || {};
  table(el, ['m/s', 'designs', 'mean', 'std', 'min', '5 %', 'median', '95 %', 'max'],
    Object.entries(obj).map(([name, d]) => [name.replace(/_/g, ' '), String(d.count), num(d.mean), num(d.std),
      num(d.min), num(d.quantiles?.['0.05']), num(d.quantiles?.['0.5']), num(d.quantiles?.['0.95']), num(d.max)]));
  const best = document.createElement('h4');
  best.textContent = 'Best designs';
  el.append(best);
  table(el, ['design', 'values', 'stable range (m/s)'],
    (r.best || []).map((p) => [String(p.design), values(p.values), num(p.stable_range)]));
  return `${s.designs} designs (${r.sampling?.method || ''}, seed ${r.sampling?.seed ?? ''}): `
    + `${fmt(100 * (s.fraction_self_stable || 0), 3)} % self-stable somewhere in the speed range, `
    + `${s.not_realisable} not realisable.`;
}
