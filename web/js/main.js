// The bikestab page: a parameter editor, the exact stability band, eigenvalues against speed,
// a side view, a comparison bicycle and the studies panel. All numbers come from the HTTP API;
// the page computes nothing of the physics itself except the side view's drawing geometry.

import { api, ApiError } from './api.js';
import { GROUPS, FIELD_BY_NAME, NAMES, displayValue, parseInput, parameterOf, fmt } from './params.js';
import { EigenPlots } from './plots.js';
import { drawSideView } from './sideview.js';
import { sweepCsv, download, slug } from './export.js';
import { Studies } from './studies.js';
import { TurnsPanel } from './turns.js';
import { Simulation } from './simulation.js';
import { readBicycleParametersFile, importErrorText } from './bicycleparameters.js';
import { Loads } from './loads.js';

const $ = (id) => document.getElementById(id);

const state = {
  name: '',
  parametrisation: 'benchmark',
  params: {},          // the bicycle being edited: name -> number (radians for lam)
  fields: [],          // the editor's fields for the current parametrisation
  edited: false,
  speeds: { from: 0, to: 10, step: 0.01 },
  localErrors: new Set(),  // fields whose text is not a number (never sent)
  result: null,        // last valid analysis: {bicycle, params, parametrisation, speeds, band, sweep}
  compare: null,       // {label, bicycle, params|null, band, sweep, speedsKey}
  presets: [],
  seq: 0,
  rev: 0,
};

let plots = null;
let studies = null;
let turns = null;  // the steady-turns panel (web/js/turns.js)
let loads = null;  // the list of loads on the bicycle (loads.js)
let debounce = null;

// ---- the bicycle ----

function currentBicycle(params = state.params, parametrisation = state.parametrisation) {
  const b = { parameters: { ...params } };
  if (parametrisation !== 'benchmark') b.parametrisation = parametrisation;
  // the standard deviations of an imported BicycleParameters file: the band says how sure it is
  else if (state.stdDev && params === state.params) b.std_dev = { ...state.stdDev };
  const l = loads && parametrisation === 'benchmark' ? loads.json() : undefined;
  if (l) b.loads = l;
  return b;
}

function fieldsFor(parametrisation, params) {
  if (parametrisation === 'benchmark') return GROUPS;
  return [{
    id: 'raw',
    title: `Parameters (${parametrisation} parametrisation)`,
    fields: Object.keys(params).sort().map((name) => ({ name, label: name, unit: '' })),
  }];
}

function fieldOf(name) {
  return FIELD_BY_NAME[name] && state.parametrisation === 'benchmark'
    ? FIELD_BY_NAME[name]
    : state.fields.find((f) => f.name === name);
}

// A parameter of the bicycle being edited named by an API error field, or null.
function paramOfError(field) {
  if (state.parametrisation === 'benchmark') return parameterOf(field);
  const f = String(field).replace(/^bicycle\./, '').replace(/^parameters\./, '');
  return state.params[f] !== undefined ? f : null;
}

function renderForm() {
  const form = $('params');
  form.replaceChildren();
  const groups = fieldsFor(state.parametrisation, state.params);
  state.fields = groups.flatMap((g) => g.fields);
  for (const g of groups) {
    const fs = document.createElement('fieldset');
    fs.className = `group group-${g.id}`;
    const lg = document.createElement('legend');
    lg.textContent = g.title;
    fs.append(lg);
    for (const f of g.fields) {
      const row = document.createElement('div');
      row.className = 'field';
      row.dataset.field = f.name;
      const label = document.createElement('label');
      label.htmlFor = `p-${f.name}`;
      label.innerHTML = `<span class="fname"></span> <code></code>`;
      label.querySelector('.fname').textContent = f.label;
      label.querySelector('code').textContent = f.label === f.name ? '' : (f.name === 'lam' ? 'λ' : f.name);
      if (f.hint) label.title = f.hint;
      const input = document.createElement('input');
      input.id = `p-${f.name}`;
      input.name = f.name;
      input.inputMode = 'decimal';
      input.spellcheck = false;
      input.value = displayValue(f, state.params[f.name]);
      input.setAttribute('aria-describedby', `err-${f.name}`);
      const unit = document.createElement('span');
      unit.className = 'unit';
      unit.textContent = f.unit;
      const err = document.createElement('div');
      err.className = 'field-error';
      err.id = `err-${f.name}`;
      err.setAttribute('role', 'alert');
      row.append(label, input, unit, err);
      fs.append(row);
    }
    form.append(fs);
  }
  state.localErrors.clear();
}

function setFieldError(name, message) {
  const err = $(`err-${name}`);
  const input = $(`p-${name}`);
  if (!err || !input) return false;
  err.textContent = message;
  input.classList.toggle('invalid', Boolean(message));
  input.setAttribute('aria-invalid', message ? 'true' : 'false');
  return true;
}

function clearServerErrors() {
  for (const f of state.fields) if (!state.localErrors.has(f.name)) setFieldError(f.name, '');
  $('bike-errors').textContent = '';
  $('speeds-error').textContent = '';
  for (const id of ['speed-from', 'speed-to', 'speed-step']) $(id).classList.remove('invalid');
  $('app-error').hidden = true;
  if (loads) loads.showErrors([]);
}

function onParamInput(e) {
  const input = e.target;
  if (!input.name) return;
  const f = fieldOf(input.name);
  if (!f) return;
  const parsed = parseInput(f, input.value);
  if (parsed.error) {
    state.localErrors.add(f.name);
    setFieldError(f.name, parsed.error);
    setStale(true);
    return;
  }
  state.localErrors.delete(f.name);
  setFieldError(f.name, '');
  state.params[f.name] = parsed.value;
  state.edited = true;
  $('bike-modified').hidden = false;
  scheduleAnalyse(e.type === 'change' ? 0 : 400);
}

function setBicycle({ name, parametrisation, parameters, std_dev: stdDev }) {
  state.stdDev = stdDev && Object.values(stdDev).some((x) => x > 0) ? { ...stdDev } : null;
  state.name = name || 'imported';
  state.parametrisation = parametrisation || 'benchmark';
  state.params = { ...parameters };
  state.edited = false;
  $('bike-name').textContent = state.name;
  $('bike-modified').hidden = true;
  const opt = [...$('preset').options].find((o) => o.value === name);
  $('preset').value = opt ? name : '';
  renderForm();
  clearServerErrors();
  return analyse();
}

async function loadPreset(name) {
  $('import-error').textContent = '';
  try {
    const b = await api.bicycle(name);
    await setBicycle({ name: b.name, parametrisation: b.parametrisation, parameters: b.parameters });
  } catch (e) {
    showAppError(`Could not load the preset ${name}: ${e.message}`);
  }
}

// ---- analysis: band + sweep of the bicycle being edited ----

function scheduleAnalyse(ms) {
  clearTimeout(debounce);
  debounce = setTimeout(() => { analyse(); }, ms);
}

function setStale(on) {
  $('band-stale').hidden = !on || !state.result;
  document.body.classList.toggle('is-stale', on);
}

function speedsKey(s) {
  return `${s.from}|${s.to}|${s.step}`;
}

async function analyse() {
  clearTimeout(debounce);
  if (state.localErrors.size) {
    setStale(true);
    return;
  }
  const seq = ++state.seq;
  const bicycle = currentBicycle();
  const speeds = { ...state.speeds };
  const params = { ...state.params };
  const parametrisation = state.parametrisation;
  let band;
  let sweep;
  try {
    [band, sweep] = await Promise.all([bandOf(bicycle), api.sweep(bicycle, speeds)]);
  } catch (e) {
    if (seq === state.seq) showRequestError(e);
    return;
  }
  if (seq !== state.seq) return;  // a newer edit is on its way
  clearServerErrors();
  setStale(false);
  state.result = { bicycle, params, parametrisation, speeds, band, sweep };
  if (state.compare && state.compare.speedsKey !== speedsKey(speeds)) await refreshCompare();
  render();
}

// The band, with how sure it is when the "how sure" control asks (error bars on the plot's edges,
// web/js/band_errors.js): an unedited preset is sent as itself, so that its own standard
// deviations and their covariance (a rider preset's, docs/RIDERS.md) are used; a bicycle without
// standard deviations gets its band and the API's reason beside the control.
async function bandOf(bicycle) {
  const method = $('band-uncertainty').value;
  $('band-uncertainty-note').textContent = '';
  if (!method) return api.band(bicycle);
  const preset = !state.edited && state.parametrisation === 'benchmark' && $('preset').value === state.name
    ? state.name : null;
  const asked = preset ? { preset, ...(bicycle.loads ? { loads: bicycle.loads } : {}) } : bicycle;
  try {
    return await api.band(asked, method === 'monte-carlo' ? { method, samples: 10000 } : { method });
  } catch (e) {
    if (!(e instanceof ApiError) || !e.errors.length || !e.errors.every((x) => /^uncertainty/.test(x.field || ''))) throw e;
    $('band-uncertainty-note').textContent = e.errors.map((x) => x.message).join('; ');
    return api.band(bicycle);
  }
}

function showRequestError(e) {
  setStale(true);
  if (!(e instanceof ApiError) || !e.errors.length) {
    showAppError(e.message || String(e));
    return;
  }
  clearServerErrors();
  setStale(true);
  const general = [];
  if (loads) loads.showErrors(e.errors);
  for (const err of e.errors) {
    if (/^bicycle\.loads/.test(err.field || '')) continue;  // shown beside the load
    const name = paramOfError(err.field);
    const text = `${err.message} (got ${err.value})`;
    if (name && setFieldError(name, text)) continue;
    const sp = /^speeds\.(from|to|step)$/.exec(err.field || '');
    if (sp) {
      $(`speed-${sp[1]}`).classList.add('invalid');
      $('speeds-error').textContent += `${sp[1]}: ${err.message} (got ${err.value}). `;
      continue;
    }
    if (/^speeds/.test(err.field || '')) {
      $('speeds-error').textContent += `${err.field}: ${err.message}. `;
      continue;
    }
    general.push(`${err.field}: ${err.message} (got ${err.value})`);
  }
  $('bike-errors').textContent = general.join('\n');
  const first = document.querySelector('#params input.invalid');
  if (first) first.scrollIntoView({ block: 'nearest' });
}

function showAppError(message) {
  const el = $('app-error');
  el.textContent = message;
  el.hidden = false;
}

// ---- rendering ----

const num10 = (x) => (x === null || x === undefined ? '—' : String(Number(x.toPrecision(10))));

function bandRows(band) {
  const rows = [];
  (band.stable_intervals || []).forEach(([lo, hi], i) => {
    const width = hi === null ? 'no upper limit' : `width ${fmt(hi - lo, 4)} m/s`;
    rows.push([`stable interval ${i + 1}`, `${num10(lo)} to ${hi === null ? '∞' : num10(hi)} m/s`, width]);
  });
  // with the first-order standard deviation when the bicycle carries them (docs/BICYCLEPARAMETERS.md)
  const pm = (key) => {
    const u = band.uncertainty && band.uncertainty[key];
    return u ? ` ± ${fmt(u.std, 3)}` : '';
  };
  rows.push(['weave speed v_w', band.weave_speed === null ? 'none' : `${num10(band.weave_speed)}${pm('weave_speed')} m/s`, 'weave becomes stable']);
  rows.push(['capsize speed v_c', band.capsize_speed === null ? 'none' : `${num10(band.capsize_speed)}${pm('capsize_speed')} m/s`, 'capsize becomes unstable']);
  rows.push(['weave pair born v_d', band.weave_birth_speed === null ? 'none' : `${num10(band.weave_birth_speed)} m/s`, '']);
  return rows;
}

function renderBand() {
  const { band } = state.result;
  $('band-text').textContent = band.description;
  $('band-text').classList.toggle('never', !(band.stable_intervals || []).length);
  const table = $('band-table');
  table.replaceChildren();
  for (const [k, v, note] of bandRows(band)) {
    const tr = table.insertRow();
    tr.insertCell().textContent = k;
    const td = tr.insertCell();
    td.textContent = v;
    td.className = 'num';
    tr.insertCell().textContent = note;
  }
  const cmp = $('compare-band-text');
  if (state.compare) {
    cmp.hidden = false;
    cmp.textContent = `Comparison (${state.compare.about}): ${state.compare.band.description}`;
  } else {
    cmp.hidden = true;
  }
}

function renderSideView() {
  const svg = $('side-view');
  const note = $('side-note');
  const { params, parametrisation } = state.result;
  svg.style.display = parametrisation === 'benchmark' ? '' : 'none';
  if (parametrisation !== 'benchmark') {
    svg.replaceChildren();
    svg.removeAttribute('viewBox');
    note.hidden = false;
    note.textContent = `The side view is drawn from benchmark parameters; this bicycle is in the ${parametrisation} parametrisation.`;
    return;
  }
  note.hidden = true;
  drawSideView(svg, params, state.compare?.params || null);
}

function render() {
  if (!state.result) return;
  renderBand();
  plots.render({ sweep: state.result.sweep, band: state.result.band, compare: state.compare });
  $('compare-swatch').hidden = !state.compare;
  renderSideView();
  state.rev += 1;
  $('band-panel').dataset.rev = String(state.rev);
  document.body.dataset.ready = '1';
}

// ---- speeds ----

function readSpeeds() {
  const out = {};
  let ok = true;
  $('speeds-error').textContent = '';
  for (const k of ['from', 'to', 'step']) {
    const input = $(`speed-${k}`);
    const t = input.value.trim();
    const x = Number(t);
    const bad = t === '' || !Number.isFinite(x);
    input.classList.toggle('invalid', bad);
    if (bad) {
      ok = false;
      $('speeds-error').textContent += `${k}: must be a number (got "${t}"). `;
    }
    out[k] = x;
  }
  return ok ? out : null;
}

function onSpeeds(e) {
  e.preventDefault();
  const s = readSpeeds();
  if (!s) return;
  state.speeds = s;
  analyse().then(() => plots.resetZoom());
}

// ---- import / export ----

// A bicycle from a JSON document: {"parameters": {...}} (with "name", "parametrisation"),
// {"preset": name, "overrides": {...}}, or the flat object of the 26 numbers.
async function importBicycle(text, fileName) {
  const errEl = $('import-error');
  errEl.textContent = '';
  let j;
  try {
    j = JSON.parse(text);
  } catch (e) {
    errEl.textContent = `${fileName}: not JSON (${e.message})`;
    return;
  }
  if (!j || typeof j !== 'object' || Array.isArray(j)) {
    errEl.textContent = `${fileName}: must be a JSON object`;
    return;
  }
  if (typeof j.preset === 'string') {
    try {
      const b = await api.bicycle(j.preset);
      await setBicycle({ name: b.name, parametrisation: b.parametrisation, parameters: { ...b.parameters, ...(j.overrides || {}) } });
      state.edited = Boolean(j.overrides);
      $('bike-modified').hidden = !state.edited;
    } catch (e) {
      errEl.textContent = `${fileName}: ${e.message}`;
    }
    return;
  }
  const parametrisation = typeof j.parametrisation === 'string' ? j.parametrisation : 'benchmark';
  const raw = j.parameters && typeof j.parameters === 'object' ? j.parameters : j;
  const parameters = {};
  const problems = [];
  for (const [k, v] of Object.entries(raw)) {
    if (raw === j && ['name', 'description', 'source', 'parametrisation', 'std_dev'].includes(k)) continue;
    const key = parametrisation === 'benchmark' && k === 'lambda' ? 'lam' : k;
    if (parametrisation === 'benchmark' && !NAMES.includes(key)) problems.push(`unknown parameter "${k}"`);
    else if (typeof v !== 'number' || !Number.isFinite(v)) problems.push(`${k} must be a number`);
    else parameters[key] = v;
  }
  if (parametrisation === 'benchmark') {
    const missing = NAMES.filter((n) => parameters[n] === undefined);
    if (missing.length) problems.push(`missing ${missing.join(', ')}`);
  }
  if (problems.length) {
    errEl.textContent = `${fileName}: ${problems.join('; ')}`;
    return;
  }
  const name = typeof j.name === 'string' && j.name ? j.name : fileName.replace(/\.json$/i, '');
  await setBicycle({ name, parametrisation, parameters, std_dev: j.std_dev });
}

function exportBicycle() {
  const doc = { name: state.name, parametrisation: state.parametrisation, parameters: state.params };
  download(`${slug(state.name)}.json`, `${JSON.stringify(doc, null, 1)}\n`, 'application/json');
}

// ---- comparison ----

async function computeCompare(label, bicycle, params) {
  const speeds = { ...state.speeds };
  const [band, sweep] = await Promise.all([api.band(bicycle), api.sweep(bicycle, speeds)]);
  return { label, bicycle, params, band, sweep, speedsKey: speedsKey(speeds) };
}

async function setCompare(label, bicycle, params, about = label) {
  $('compare-error').textContent = '';
  try {
    state.compare = { ...await computeCompare(label, bicycle, params), about };
    $('compare-status').textContent = `Comparing with ${about}: dashed lines, orange band.`;
  } catch (e) {
    $('compare-error').textContent = `Could not compute ${label}: ${e.message}`;
    return;
  }
  render();
}

async function refreshCompare() {
  const c = state.compare;
  try {
    state.compare = { ...await computeCompare(c.label, c.bicycle, c.params), about: c.about };
  } catch (e) {
    $('compare-error').textContent = `Could not recompute ${c.label}: ${e.message}`;
    state.compare = null;
  }
}

function clearCompare() {
  state.compare = null;
  $('compare-source').value = '';
  $('compare-status').textContent = '';
  $('compare-error').textContent = '';
  render();
}

async function onCompareSource() {
  const v = $('compare-source').value;
  if (!v) {
    clearCompare();
    return;
  }
  if (v.startsWith('preset:')) {
    const name = v.slice(7);
    try {
      const b = await api.bicycle(name);
      const params = b.parametrisation === 'benchmark' ? b.parameters : null;
      await setCompare(name, currentBicycle(b.parameters, b.parametrisation), params);
    } catch (e) {
      $('compare-error').textContent = `Could not load ${name}: ${e.message}`;
    }
  }
}

// ---- start ----

function wire() {
  $('params').addEventListener('input', onParamInput);
  $('params').addEventListener('change', onParamInput);
  $('params').addEventListener('submit', (e) => { e.preventDefault(); analyse(); });
  $('preset').addEventListener('change', () => { if ($('preset').value) loadPreset($('preset').value); });
  $('import-btn').addEventListener('click', () => $('import-file').click());
  $('import-bp-btn').addEventListener('click', () => $('import-bp-file').click());
  $('import-bp-file').addEventListener('change', async () => {
    const file = $('import-bp-file').files[0];
    $('import-bp-file').value = '';
    if (!file) return;
    $('import-error').textContent = '';
    try {
      await setBicycle(await readBicycleParametersFile(await file.text(), file.name));
    } catch (e) {
      $('import-error').textContent = `${file.name}: ${importErrorText(e)}`;
    }
  });
  $('import-file').addEventListener('change', async () => {
    const file = $('import-file').files[0];
    if (file) await importBicycle(await file.text(), file.name);
    $('import-file').value = '';
  });
  $('export-btn').addEventListener('click', exportBicycle);
  $('speeds').addEventListener('submit', onSpeeds);
  $('speeds').addEventListener('change', onSpeeds);
  $('reset-zoom').addEventListener('click', () => plots.resetZoom());
  $('clip-re').addEventListener('change', () => plots.setClip($('clip-re').checked));
  $('band-uncertainty').addEventListener('change', () => analyse());
  $('dl-csv').addEventListener('click', () => {
    if (!state.result) return;
    download(`${slug(state.name)}-sweep.csv`, sweepCsv(state.result.sweep), 'text/csv');
  });
  $('dl-json').addEventListener('click', () => {
    if (!state.result) return;
    const { bicycle, speeds, band, sweep } = state.result;
    download(`${slug(state.name)}-sweep.json`, `${JSON.stringify({ bicycle, speeds, band, sweep })}\n`, 'application/json');
  });
  $('compare-source').addEventListener('change', onCompareSource);
  $('compare-snapshot').addEventListener('click', () => {
    if (!state.result) return;
    const r = state.result;
    setCompare('snapshot', r.bicycle, r.parametrisation === 'benchmark' ? r.params : null,
      `snapshot of ${state.name} taken at ${new Date().toLocaleTimeString()}`);
  });
  $('compare-clear').addEventListener('click', clearCompare);
  window.addEventListener('error', (e) => showAppError(`Page error: ${e.message}`));
  window.addEventListener('unhandledrejection', (e) => showAppError(`Page error: ${e.reason?.message || e.reason}`));
}

async function start() {
  plots = new EigenPlots($('plot-re'), $('plot-im'), $('hover-readout'));
  wire();
  studies = new Studies({
    current: () => ({ bicycle: currentBicycle(), params: { ...state.params }, name: state.name,
      parametrisation: state.parametrisation, speeds: { ...state.speeds }, hasErrors: state.localErrors.size > 0 }),
    loadDesign: (name, params) => setBicycle({ name, parametrisation: 'benchmark', parameters: params })
      .then(() => { state.edited = true; $('bike-modified').hidden = false; }),
    compare: (label, params, about, bicycle) => setCompare(label, bicycle || currentBicycle(params, 'benchmark'), params, about),
    setLoadField: (name, value) => Boolean(loads && loads.setField(name, value)),
    fieldError: (name, message) => setFieldError(name, message),
  });
  turns = new TurnsPanel({ current: () => ({ bicycle: currentBicycle(), hasErrors: state.localErrors.size > 0 }) });
  turns.init();
  new Simulation({ current: () => ({ bicycle: currentBicycle() }) }).init();
  api.health().then((h) => {
    $('server-status').textContent = `engine ${h.engine}`;
  }).catch((e) => showAppError(`The server does not answer: ${e.message}`));
  try {
    state.presets = await api.bicycles();
  } catch (e) {
    showAppError(`Could not list the presets: ${e.message}`);
    return;
  }
  const sel = $('preset');
  sel.replaceChildren(new Option('(custom)', ''));
  const cmp = $('compare-source');
  for (const p of state.presets) {
    const o = new Option(p.name, p.name);
    o.title = p.description;
    sel.append(o);
    cmp.append(new Option(`preset ${p.name}`, `preset:${p.name}`));
  }
  await loadPreset(state.presets.some((p) => p.name === 'benchmark') ? 'benchmark' : state.presets[0].name);
  loads = new Loads($('loads'), () => { scheduleAnalyse(300); studies.renderRows(); });  // the study form lists the loads' fields
  studies.init();  // after the first bicycle: the default bounds are taken from it
}

// For the browser tests and for curious designers at the console.
window.bikestab = { state, get plots() { return plots; }, analyse, get turns() { return turns; } };
start();
