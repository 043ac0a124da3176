// The studies panel: start an optimisation or a parameter sweep from the bicycle being edited,
// follow its progress, and show the result (base against best band, changed parameters,
// convergence; or the heat map of band width of a sweep). Routes: POST /api/v1/studies,
// GET /api/v1/studies/{id}, GET /api/v1/studies/{id}/result, DELETE /api/v1/studies/{id}.
// A server without studies answers 404: the panel says so and the rest of the page works on.

import { request, getJson, ApiError } from './api.js';
import { NAMES, FIELD_BY_NAME, displayValue, parseInput, fmt } from './params.js';
import { drawHeatmap } from './heatmap.js';
import { showSampled } from './sampled.js';

const $ = (id) => document.getElementById(id);
const POLL_MS = 300;
const MAX_POLL_FAILURES = 8;
const MAX_WIND_DOWN_POLLS = 30;
const FINAL = new Set(['succeeded', 'failed', 'cancelled']);
const DEFAULT_OBJECTIVES = ['stable_range', 'weave_speed', 'capsize_speed'];
const MINIMISED = new Set(['weave_speed']);  // the others are maximised (studies/spec.h)

function labelOf(name) {
  const m = LOAD_FIELD.exec(name);
  if (m) return `Load ${Number(m[1]) + 1} ${LOAD_LABELS[m[2]]} (${name})`;
  const f = FIELD_BY_NAME[name];
  return f ? `${f.label} (${name === 'lam' ? 'λ, °' : name})` : name;
}

// The fields of the bicycle's loads a study can vary (docs/STUDIES.md, "Loads as study
// variables"): loads[i].mass, loads[i].position.x, loads[i].position.z.
const LOAD_FIELD = /^loads\[(\d+)\]\.(mass|position\.x|position\.z)$/;
const LOAD_LABELS = { mass: 'mass [kg]', 'position.x': 'x [m]', 'position.z': 'z [m]' };

function loadTargets(bicycle) {
  return (bicycle?.loads || []).flatMap((_, i) => Object.keys(LOAD_LABELS).map((f) => `loads[${i}].${f}`));
}

// The bicycle's value of a load field (undefined when it has no such load).
function loadValue(name, bicycle) {
  const m = LOAD_FIELD.exec(name);
  const l = m && bicycle?.loads?.[Number(m[1])];
  if (!l) return undefined;
  if (m[2] === 'mass') return l.mass;
  return m[2] === 'position.x' ? l.position[0] : l.position[l.position.length - 1];
}

// Value shown in the bounds inputs: degrees for lam, like the editor.
const shown = (name, v) => (FIELD_BY_NAME[name] ? displayValue(FIELD_BY_NAME[name], v) : String(v));

export class Studies {
  // host: {current(), loadDesign(name, params), compare(label, params), fieldError(name, message)}
  constructor(host) {
    this.host = host;
    this.rows = [];
    this.job = null;     // {id, token}
    this.token = 0;
    this.result = null;
    this.convergence = null;
    this.available = null;
  }

  init() {
    $('study-kind').addEventListener('change', () => this.onKind());
    $('study-add-var').addEventListener('click', () => this.addRow());
    $('study-form').addEventListener('submit', (e) => { e.preventDefault(); this.start(); });
    $('study-cancel').addEventListener('click', () => this.cancel());
    $('study-load-best').addEventListener('click', () => this.loadBest());
    $('study-compare').addEventListener('click', () => this.compareBest());
    this.setObjectives(DEFAULT_OBJECTIVES);
    this.onKind();
    this.probe();
  }

  // Reads the OpenAPI document: are the study routes there, and which objectives exist.
  async probe() {
    try {
      const doc = await getJson('/api/v1/openapi.json', { timeoutMs: 10000 });
      const paths = Object.keys(doc.paths || {});
      this.available = paths.includes('/api/v1/studies');
      const text = JSON.stringify(doc.components || {});
      const m = /"objective"\s*:\s*\{[^{}]*"enum"\s*:\s*(\[[^\]]*\])/.exec(text);
      if (m) this.setObjectives(JSON.parse(m[1]));
    } catch {
      this.available = null;
    }
    if (this.available === false) {
      this.unavailable('This server has no studies yet (GET /api/v1/openapi.json lists no /api/v1/studies); you can still try, the rest of the page works.');
    }
  }

  unavailable(text) {
    const el = $('studies-unavailable');
    el.hidden = false;
    el.textContent = text;
  }

  setObjectives(list) {
    const sel = $('study-objective');
    const keep = sel.value;
    sel.replaceChildren(...list.map((o) => new Option(o.replace(/_/g, ' '), o)));
    if (list.includes(keep)) sel.value = keep;
  }

  kind() {
    return $('study-kind').value;
  }

  onKind() {
    const opt = this.kind() !== 'sweep';  // optimise, sample: variables with bounds
    for (const el of document.querySelectorAll('#study-form .opt-only')) el.hidden = !opt;
    for (const el of document.querySelectorAll('#study-form .multistart-only')) el.hidden = this.kind() !== 'multistart';
    let help = opt
      ? 'The optimiser changes the chosen parameters within their bounds, starting from the bicycle in the editor.'
      : 'The sweep evaluates the band over a grid of one or two parameters, starting from the bicycle in the editor.';
    if (this.kind() === 'multistart') {
      help = 'One local search (Subplex) from each of "Starts" scrambled Sobol starts within the bounds, each with "Max evaluations"; the best of all runs.';
    }
    if (this.kind() === 'sample') {
      help = 'A scrambled Sobol sample of designs (as many as "Max evaluations") over the chosen bounds, with the statistics of each objective.';
    }
    $('study-help').textContent = help;
    this.rows = [];
    const cur = this.host.current().params;
    if (opt) this.addRow('c', cur);
    else {
      this.addRow('c', cur);
      this.addRow('w', cur);
    }
  }

  // A variable (or axis) for `name` with bounds at half and one and a half times its value.
  defaultRow(name, cur) {
    const v = cur[name] ?? loadValue(name, this.host.current().bicycle) ?? 0;
    const mass = /\.mass$/.test(name);  // a load's mass: >= 0
    const lo = mass ? 0 : v === 0 ? -0.1 : Math.min(v * 0.5, v * 1.5);
    const hi = mass ? Math.max(2 * v, 10) : v === 0 ? 0.1 : Math.max(v * 0.5, v * 1.5);
    const r4 = (x) => Number(x.toPrecision(4));
    return this.kind() !== 'sweep'
      ? { name, min: r4(lo), max: r4(hi) }
      : { name, from: r4(lo), to: r4(hi), steps: 11 };
  }

  addRow(name, cur = this.host.current().params) {
    const used = new Set(this.rows.map((r) => r.name));
    const pick = name || NAMES.find((n) => !used.has(n) && n !== 'g') || 'c';
    this.rows.push(this.defaultRow(pick, cur));
    if (this.kind() === 'sweep' && this.rows.length > 2) this.rows.length = 2;
    this.renderRows();
  }

  renderRows() {
    const t = $('study-vars');
    t.replaceChildren();
    const opt = this.kind() !== 'sweep';
    const head = t.createTHead().insertRow();
    for (const h of opt ? ['parameter', 'min', 'max', ''] : ['parameter', 'from', 'to', 'steps', '']) {
      const th = document.createElement('th');
      th.textContent = h;
      head.append(th);
    }
    const body = t.createTBody();
    this.rows.forEach((row, i) => {
      const tr = body.insertRow();
      tr.dataset.index = String(i);
      const sel = document.createElement('select');
      sel.className = 'var-name';
      for (const n of [...NAMES, ...loadTargets(this.host.current().bicycle)]) sel.append(new Option(labelOf(n), n));
      sel.value = row.name;
      sel.addEventListener('change', () => {
        this.rows[i] = this.defaultRow(sel.value, this.host.current().params);
        this.renderRows();
      });
      tr.insertCell().append(sel);
      for (const key of opt ? ['min', 'max'] : ['from', 'to', 'steps']) {
        const input = document.createElement('input');
        input.className = `var-${key}`;
        input.inputMode = 'decimal';
        input.size = 8;
        input.value = key === 'steps' ? String(row[key]) : shown(row.name, row[key]);
        input.addEventListener('change', () => { row[`${key}Text`] = input.value; });
        input.addEventListener('input', () => { row[`${key}Text`] = input.value; });
        const cell = tr.insertCell();
        cell.append(input);
        const err = document.createElement('div');
        err.className = 'field-error';
        err.dataset.for = key;
        cell.append(err);
      }
      const rm = document.createElement('button');
      rm.type = 'button';
      rm.textContent = 'remove';
      rm.disabled = this.rows.length <= 1;
      rm.addEventListener('click', () => {
        this.rows.splice(i, 1);
        this.renderRows();
      });
      tr.insertCell().append(rm);
    });
    $('study-add-var').disabled = !opt && this.rows.length >= 2;
  }

  rowError(i, key, message) {
    const cell = document.querySelector(`#study-vars tbody tr[data-index="${i}"] .field-error[data-for="${key}"]`);
    if (cell) cell.textContent = message;
    return Boolean(cell);
  }

  clearErrors() {
    for (const e of document.querySelectorAll('#study-vars .field-error')) e.textContent = '';
    $('study-error').textContent = '';
  }

  // The study document, or null (the errors shown) when a bound is not a number.
  spec() {
    const cur = this.host.current();
    const opt = this.kind() !== 'sweep';
    let ok = true;
    const read = (row, i, key) => {
      const text = row[`${key}Text`] ?? (key === 'steps' ? String(row[key]) : shown(row.name, row[key]));
      if (key === 'steps') {
        const n = Number(text);
        if (!Number.isInteger(n)) {
          ok = false;
          this.rowError(i, key, 'must be a whole number');
        }
        return n;
      }
      const f = FIELD_BY_NAME[row.name] || { name: row.name };
      const p = parseInput(f, text);
      if (p.error) {
        ok = false;
        this.rowError(i, key, p.error);
        return NaN;
      }
      return p.value;
    };
    const items = this.rows.map((row, i) => (opt
      ? { name: row.name, min: read(row, i, 'min'), max: read(row, i, 'max') }
      : { name: row.name, from: read(row, i, 'from'), to: read(row, i, 'to'), steps: read(row, i, 'steps') }));
    if (!ok) return null;
    const range = this.host.current().speeds;
    const common = { kind: this.kind(), base: cur.bicycle, speed_range: [range.from, range.to] };
    if (this.kind() === 'sample') {
      return {
        ...common,
        sample: {
          variables: Object.fromEntries(items.map((v) => [v.name, { min: v.min, max: v.max }])),
          sampling: 'sobol',
          designs: Number($('study-max-evals').value),
          seed: Number($('study-seed').value),
          objective: $('study-objective').value,
        },
      };
    }
    if (this.kind() === 'multistart') {
      return {
        ...common,
        multistart: {
          variables: Object.fromEntries(items.map((v) => [v.name, { min: v.min, max: v.max }])),
          objective: $('study-objective').value,
          max_evaluations: Number($('study-max-evals').value),
          seed: Number($('study-seed').value),
          starts: Number($('study-starts').value),
          sampling: 'sobol',
          algorithm: 'LN_SBPLX',  // local searches (Subplex) from the starts; one global search is "optimise"
        },
      };
    }
    if (opt) {
      return {
        ...common,
        optimise: {
          variables: Object.fromEntries(items.map((v) => [v.name, { min: v.min, max: v.max }])),
          objective: $('study-objective').value,
          max_evaluations: Number($('study-max-evals').value),
          seed: Number($('study-seed').value),
        },
      };
    }
    return { ...common, sweep: { axes: items.map((a) => ({ parameter: a.name, from: a.from, to: a.to, steps: a.steps })) } };
  }

  async start() {
    this.clearErrors();
    if (this.host.current().hasErrors) {
      $('study-error').textContent = 'Correct the bicycle first: a parameter is not a number.';
      return;
    }
    const spec = this.spec();
    if (!spec) return;
    const token = ++this.token;
    $('study-result').hidden = true;
    $('study-start').disabled = true;
    this.showProgress({ status: 'starting', progress: { done: 0, total: 0 } });
    let created;
    try {
      created = await request('POST', '/api/v1/studies', spec, { label: 'starting the study' });
    } catch (e) {
      $('study-start').disabled = false;
      $('study-progress').hidden = true;
      this.showError(e);
      return;
    }
    const data = created.data || {};
    const id = data.id ?? (created.headers.get('Location') || '').split('/').pop();
    this.job = { id, token, spec, base: this.host.current() };
    $('studies-unavailable').hidden = true;
    $('study-cancel').hidden = false;
    this.showProgress(data);
    this.poll(token);
  }

  showError(e) {
    if (e instanceof ApiError && e.status === 404) {
      this.unavailable('Studies are not available on this server: POST /api/v1/studies answered 404.');
      return;
    }
    if (e instanceof ApiError && e.errors.length) {
      const general = [];
      for (const err of e.errors) {
        const f = String(err.field || '');
        const text = `${err.message} (got ${err.value})`;
        const v = /^(?:optimise|sample)\.variables\.(.+?)(?:\.(min|max))?$/.exec(f);
        if (v) {
          const i = this.rows.findIndex((r) => r.name === v[1]);
          if (i >= 0 && this.rowError(i, v[2] || 'min', text)) continue;
        }
        const a = /^sweep\.axes\[(\d+)\]\.(from|to|steps|values(?:\[\d+\])?|parameter)$/.exec(f);
        if (a && this.rowError(Number(a[1]), ['from', 'to', 'steps'].includes(a[2]) ? a[2] : 'from', text)) continue;
        const base = /^base\.(?:parameters\.|overrides\.)?(\w+)$/.exec(f);
        if (base && this.host.fieldError(base[1], text)) continue;
        general.push(`${f}: ${text}`);
      }
      $('study-error').textContent = general.join('\n');
      return;
    }
    $('study-error').textContent = e.message || String(e);
  }

  async poll(token) {
    let failures = 0;
    let winding = 0;
    while (token === this.token) {
      let st;
      try {
        st = await getJson(`/api/v1/studies/${encodeURIComponent(this.job.id)}`, { timeoutMs: 15000 });
        failures = 0;
      } catch (e) {
        failures += 1;
        if (failures >= MAX_POLL_FAILURES || (e instanceof ApiError && e.status === 404)) {
          this.finish();
          $('study-error').textContent = `Lost the study ${this.job.id}: ${e.message}`;
          return;
        }
      }
      if (token !== this.token) return;
      if (st) {
        this.showProgress(st);
        // A cancelled study that was running is final once its worker has stored what it
        // computed ("finished" set); a few polls at most.
        const windingDown = st.status === 'cancelled' && !st.finished && (winding += 1) <= MAX_WIND_DOWN_POLLS;
        if (FINAL.has(st.status) && !windingDown) {
          await this.done(st, token);
          return;
        }
      }
      await new Promise((r) => setTimeout(r, POLL_MS));
    }
  }

  showProgress(st) {
    $('study-progress').hidden = false;
    const done = st.progress?.done ?? 0;
    const total = st.progress?.total ?? 0;
    const bar = $('study-bar');
    bar.max = Math.max(1, total);
    bar.value = Math.min(done, bar.max);
    bar.dataset.done = String(done);
    bar.dataset.total = String(total);
    const best = st.best?.objective ?? st.best?.stable_range;
    const bestText = typeof best === 'number' ? `, best so far ${fmt(best, 6)}` : '';
    $('study-progress-text').textContent = `${st.status || 'queued'}: ${done} of ${total || '?'} evaluations${bestText}`;
    $('study-progress').dataset.status = st.status || 'queued';
  }

  finish() {
    $('study-start').disabled = false;
    $('study-cancel').hidden = true;
  }

  async cancel() {
    if (!this.job) return;
    try {
      await request('DELETE', `/api/v1/studies/${encodeURIComponent(this.job.id)}`, undefined, { label: 'cancelling the study' });
    } catch (e) {
      $('study-error').textContent = `Could not cancel: ${e.message}`;
    }
  }

  async done(st, token) {
    this.finish();
    const partial = st.status === 'cancelled' && st.links?.result;
    if (st.status !== 'succeeded' && !partial) {
      const why = typeof st.error === 'string' ? st.error : st.error?.detail || '';
      $('study-error').textContent = `The study ${st.status}${why ? `: ${why}` : ''}.`;
      return;
    }
    let result;
    try {
      result = await getJson(`/api/v1/studies/${encodeURIComponent(this.job.id)}/result`, { label: 'loading the result' });
    } catch (e) {
      $('study-error').textContent = `Could not load the result: ${e.message}`;
      return;
    }
    if (token !== this.token) return;
    this.result = result;
    $('study-result').hidden = false;
    $('study-sampled-result').hidden = true;
    if (this.job.spec.kind === 'sweep') this.showSweep(result);
    else if (this.job.spec.kind === 'sample' || this.job.spec.kind === 'multistart') {
      $('study-opt-result').hidden = true;
      $('study-sweep-result').hidden = true;
      $('study-sampled-result').hidden = false;
      $('study-summary').textContent = showSampled($('study-sampled-result'), result);
    } else this.showOptimise(result);
    if (partial) {
      $('study-summary').textContent = `Cancelled after ${st.progress.done} of ${st.progress.total} evaluations: `
        + `the result of those. ${$('study-summary').textContent}`;
    }
  }

  // ---- optimisation result ----

  // The best design as the editor holds it: its 26 parameters (the result's best.parameters;
  // the base where none) and, in this.bestLoads, the load fields it varied. A base with loads:
  // the editor's parameters (before the loads) with the parameter variables, since
  // best.parameters have the loads combined in already.
  bestParams(r) {
    const base = this.job.base;
    const best = Array.isArray(r.best) ? { values: r.best[0]?.values } : (r.best || {});  // a sample: its first
    const values = best.values || best.variables || {};
    this.bestLoads = Object.fromEntries(Object.entries(values).filter(([k]) => LOAD_FIELD.test(k)));
    const params = Object.fromEntries(Object.entries(values).filter(([k]) => NAMES.includes(k)));
    if (best.parameters && !base.bicycle?.loads) return { ...best.parameters };
    return { ...base.params, ...params };
  }

  // The best design's load fields into the editor's list of loads.
  applyBestLoads() {
    for (const [k, v] of Object.entries(this.bestLoads || {})) this.host.setLoadField?.(k, v);
  }

  showOptimise(r) {
    $('study-opt-result').hidden = false;
    $('study-sweep-result').hidden = true;
    const base = this.job.base.params;
    const best = this.bestParams(r);
    this.best = best;
    const baseBand = r.base?.band;
    const bestBand = r.best?.band;
    const desc = (b) => b?.description || '—';
    const objective = (x) => (typeof x === 'number' ? `${fmt(x, 6)} ${r.objective?.unit || ''}`.trim() : '—');
    const name = (r.objective?.name || this.job.spec.optimise.objective).replace(/_/g, ' ');
    const sense = r.objective?.sense ? ` (${r.objective.sense})` : '';
    const stop = r.stop?.message || r.stop?.reason || '';
    $('study-summary').textContent = `${name}${sense}: ${objective(r.base?.objective)} → ${objective(r.best?.objective)}`
      + ` after ${r.evaluations} evaluations${stop ? `; ${stop}` : ''}.`;
    const t = $('study-bands');
    t.replaceChildren();
    for (const [k, b] of [['base', baseBand], ['best', bestBand]]) {
      const tr = t.insertRow();
      tr.insertCell().textContent = k;
      tr.insertCell().textContent = desc(b);
      tr.className = `band-${k}`;
    }
    const ch = $('study-changes');
    ch.replaceChildren();
    const head = ch.createTHead().insertRow();
    for (const h of ['parameter', 'base', 'best', 'change']) {
      const th = document.createElement('th');
      th.textContent = h;
      head.append(th);
    }
    const body = ch.createTBody();
    for (const n of NAMES) {
      if (base[n] === best[n]) continue;
      const tr = body.insertRow();
      const f = FIELD_BY_NAME[n];
      tr.insertCell().textContent = labelOf(n);
      tr.insertCell().textContent = shown(n, base[n]);
      tr.insertCell().textContent = shown(n, best[n]);
      const rel = base[n] !== 0 ? ` (${fmt((100 * (best[n] - base[n])) / Math.abs(base[n]), 3)} %)` : '';
      tr.insertCell().textContent = `${f.degrees ? fmt(((best[n] - base[n]) * 180) / Math.PI, 4) : fmt(best[n] - base[n], 4)}${rel}`;
    }
    for (const [n, v] of Object.entries(this.bestLoads || {})) {
      const b = loadValue(n, this.job.base.bicycle);
      if (b === v) continue;
      const tr = body.insertRow();
      tr.insertCell().textContent = labelOf(n);
      tr.insertCell().textContent = fmt(b);
      tr.insertCell().textContent = fmt(v);
      tr.insertCell().textContent = fmt(v - b, 4);
    }
    if (!body.rows.length) body.insertRow().insertCell().textContent = 'no parameter changed';
    this.drawConvergence(r);
  }

  drawConvergence(r) {
    const el = $('study-convergence');
    if (this.convergence) this.convergence.destroy();
    this.convergence = null;
    el.replaceChildren();
    const ys = r.history?.objective || [];
    if (!ys.length) {
      el.textContent = 'The result has no history of evaluations.';
      return;
    }
    const xs = ys.map((_, i) => i + 1);
    let best = r.history.best;
    if (!best || best.length !== ys.length) {
      let runBest = null;
      const lower = r.objective?.sense === 'minimise' || MINIMISED.has(this.job.spec.optimise?.objective);
      best = ys.map((y) => {
        if (y !== null && (runBest === null || (lower ? y < runBest : y > runBest))) runBest = y;
        return runBest;
      });
    }
    this.convergence = new uPlot({
      width: Math.max(320, el.clientWidth),
      height: 220,
      scales: { x: { time: false } },
      axes: [{ label: 'evaluation' }, { label: `${(r.objective?.name || 'objective').replace(/_/g, ' ')} [${r.objective?.unit || ''}]`, size: 60 }],
      series: [
        { label: 'evaluation' },
        { label: 'objective', stroke: '#9aa5b1', width: 0, paths: () => null, points: { show: true, size: 5, fill: '#9aa5b1' }, value: (u, v) => (v === null ? '—' : fmt(v, 5)) },
        { label: 'best so far (feasible)', stroke: '#1f6fb4', width: 2, points: { show: false }, value: (u, v) => (v === null ? '—' : fmt(v, 5)) },
      ],
    }, [xs, ys, best], el);
  }

  loadBest() {
    if (!this.best) return;
    this.applyBestLoads();
    this.host.loadDesign(`${this.job.base.name} (study best)`, this.best);
  }

  compareBest() {
    if (!this.best) return;
    // The best design goes into the editor, the base (with its own loads) becomes the comparison.
    this.applyBestLoads();
    this.host.loadDesign(`${this.job.base.name} (study best)`, this.best)
      .then(() => this.host.compare('base', this.job.base.params, `the study's base design (${this.job.base.name})`,
        this.job.base.bicycle));
  }

  // ---- sweep result ----

  // The map of a sweep: stable range (m/s of self-stable speeds inside the range) of every
  // grid point; points come first axis slowest (studies/runner.h).
  showSweep(r) {
    $('study-opt-result').hidden = true;
    $('study-sweep-result').hidden = false;
    const axes = r.axes.map((a) => ({ name: a.parameter, values: a.values }));
    const nx = axes[0].values.length;
    const ny = axes[1] ? axes[1].values.length : 1;
    const width = (pt) => (pt && pt.realisable !== false && typeof pt.stable_range === 'number' ? pt.stable_range : null);
    // Three or more axes: each cell of the first two shows the widest band over the others.
    const rest = Math.max(1, Math.round(r.points.length / (nx * ny)));
    const cell = (ix, iy) => {
      let w = null;
      for (let k = 0; k < rest; ++k) {
        const v = width(r.points[(ix * ny + iy) * rest + k]);
        if (v !== null && (w === null || v > w)) w = v;
      }
      return w;
    };
    const z = Array.from({ length: ny }, (_, iy) => Array.from({ length: nx }, (_, ix) => cell(ix, iy)));
    const deg = (a) => (FIELD_BY_NAME[a.name]?.degrees ? a.values.map((x) => (x * 180) / Math.PI) : a.values);
    const names = axes.map((a) => (FIELD_BY_NAME[a.name]?.degrees ? `${a.name} [°]` : a.name));
    const range = r.spec?.speed_range || [];
    const over = names.length > 2 ? ` (the widest over ${names.slice(2).join(', ')})` : '';
    $('study-map-title').textContent = `Band width over ${names.slice(0, 2).join(' × ')}${over}: self-stable speeds within ${range.join(' to ')} m/s`;
    drawHeatmap($('study-heatmap'), $('study-heatmap-readout'), {
      xName: names[0], xValues: deg(axes[0]),
      yName: names[1] || null, yValues: axes[1] ? deg(axes[1]) : null,
      z, zLabel: 'band width [m/s]',
    });
    const unrealisable = r.points.filter((p) => p && p.realisable === false).length;
    const show6 = (k, v) => (FIELD_BY_NAME[k]?.degrees ? `${fmt((v * 180) / Math.PI, 6)}°` : fmt(v, 6));
    const best = r.best ? Object.entries(r.best.values).map(([k, v]) => `${k} = ${show6(k, v)}`).join(', ') : null;
    $('study-summary').textContent = `${r.evaluations} designs evaluated${unrealisable ? ` (${unrealisable} unrealisable, grey)` : ''}.`
      + (best ? ` Widest band: ${fmt(r.best.stable_range, 5)} m/s at ${best}.` : '');
    this.best = r.best ? this.bestParams(r) : null;
  }
}
