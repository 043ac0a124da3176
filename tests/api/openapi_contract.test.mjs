// The API contract: GET /api/v1/openapi.json is valid OpenAPI 3.1 (swagger-parser), and every
// operation it lists answers, for successful and failing requests alike, with a status the
// document lists for that operation, the content type it gives, and a body valid against its
// schema (Ajv2020, strict: a keyword neither JSON Schema 2020-12 nor OpenAPI 3.1 knows fails,
// and so does OpenAPI 3.0's `nullable`).
// At the end every (path, method) of the document must have been called, and every status it
// documents must have been seen (except the few listed in NOT_PRODUCED), so the document
// stays true both ways as routes are added.
//
// Runs against a real `bikestab serve` on a free loopback port with a temporary database
// (tests/web/harness.mjs startServer), registered with ctest in web/CMakeLists.txt:
//   ctest --test-dir build/release -R api_openapi_contract --output-on-failure
// BIKESTAB_CONTRACT_DOC=source takes the contract from server/openapi.json and
// server/studies_openapi.json and server/simulation_openapi.json (merged as the server merges them) instead of the served
// document: for editing the document without rebuilding the binary.
import { after, before, describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { config, startServer } from '../web/harness.mjs';

const SOURCE_DIR = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const FROM_SOURCE = process.env.BIKESTAB_CONTRACT_DOC === 'source';
const REQUEST_MS = 15000;    // one request
const STUDY_MS = 30000;      // a small study to its end
const WATCHDOG_MS = 100000;  // the whole run (ctest's TIMEOUT is 150 s)
const METHODS = ['get', 'put', 'post', 'delete', 'options', 'head', 'patch', 'trace'];
const DOC_ID = 'bikestab:openapi.json';
const LONG_URI_PAD = 'a'.repeat(9000);  // beyond the server's 8192-byte URI limit
// Documented statuses that this test does not produce on purpose: 500 (a bug of ours) and
// 202 on DELETE (a running study that did not stop within a second).
// 401, 403 and 507 on the studies' writes need a server with a token, a foreign page, a full
// database: tests/security_test.cpp produces each against a real server.
const NOT_PRODUCED = new Set([
  '* 500', 'delete /api/v1/studies/{id} 202',
  'post /api/v1/studies 401', 'delete /api/v1/studies/{id} 401',
  'post /api/v1/studies 403', 'delete /api/v1/studies/{id} 403', 'post /api/v1/studies 507',
]);

const watchdog = setTimeout(() => {
  console.error(`openapi_contract: still running after ${WATCHDOG_MS / 1000} s; giving up`);
  process.exit(1);  // the server child gets SIGTERM from the 'exit' handler below
}, WATCHDOG_MS);
watchdog.unref();

const importModule = (rel) => import(pathToFileURL(path.join(config.nodeModules, rel)).href);

// ---- The document and its schemas ----

let doc;         // the contract
let served;      // the served document
let ajv;
const validators = new Map();
const seen = new Map();  // "method template" -> Set of statuses
let requests = 0;        // checked against the document

const escapePointer = (s) => encodeURIComponent(String(s).replace(/~/g, '~0').replace(/\//g, '~1'));
const pointer = (...segments) => `#/${segments.map(escapePointer).join('/')}`;

function sourceDocument() {
  const base = JSON.parse(readFileSync(path.join(SOURCE_DIR, 'server', 'openapi.json'), 'utf8'));
  // as server/api.cpp openapi_document(): the parts' paths and schemas, nothing else of theirs
  for (const part of ['studies_openapi.json', 'simulation_openapi.json']) {
    const add = JSON.parse(readFileSync(path.join(SOURCE_DIR, 'server', part), 'utf8'));
    for (const [p, ops] of Object.entries(add.paths)) base.paths[p] = ops;
    for (const [name, schema] of Object.entries(add.components.schemas)) base.components.schemas[name] = schema;
  }
  return base;
}

// The document's object at a local reference ("#/components/responses/X").
function at(ref) {
  assert.ok(ref.startsWith('#/'), `only local references are expected: ${ref}`);
  let node = doc;
  for (const raw of ref.slice(2).split('/')) {
    const key = decodeURIComponent(raw).replace(/~1/g, '/').replace(/~0/g, '~');
    node = node?.[key];
  }
  assert.ok(node !== undefined, `dangling reference ${ref}`);
  return node;
}

// Follows $ref; returns [object, its pointer].
function deref(obj, ptr) {
  while (obj && typeof obj.$ref === 'string') {
    ptr = obj.$ref;
    obj = at(ptr);
  }
  return [obj, ptr];
}

function validatorAt(ptr) {
  if (!validators.has(ptr)) validators.set(ptr, ajv.compile({ $ref: DOC_ID + ptr }));
  return validators.get(ptr);
}

function templateOf(urlPath) {
  for (const tmpl of Object.keys(doc.paths)) {
    const re = new RegExp(`^${tmpl.replace(/[.*+?^$()|[\]\\]/g, '\\$&').replace(/\{[^}]+\}/g, '[^/]+')}$`);
    if (re.test(urlPath)) return tmpl;
  }
  return null;
}

const operationsOf = (tmpl) => METHODS.filter((m) => doc.paths[tmpl][m]);

// A concrete path for a template: each {parameter} by the document's example of it.
function examplePath(tmpl) {
  return tmpl.replace(/\{([^}]+)\}/g, (_, name) => {
    for (const m of operationsOf(tmpl)) {
      const p = (doc.paths[tmpl][m].parameters || []).find((q) => q.name === name && q.in === 'path');
      if (p && p.example !== undefined) return encodeURIComponent(String(p.example));
    }
    return '1';
  });
}

function record(method, tmpl, status) {
  const key = `${method} ${tmpl}`;
  if (!seen.has(key)) seen.set(key, new Set());
  seen.get(key).add(String(status));
}

const mediaType = (h) => (h || '').split(';')[0].trim().toLowerCase();

// The response's status, content type, headers and body against what the document says for
// this path and method. A method the path does not have (405) is checked against every
// operation of the path: each must document it the same way.
function checkResponse(method, tmpl, res, text, what) {
  const status = String(res.status);
  assert.ok(res.headers.get('x-bikestab-engine'), `${what}: no X-Bikestab-Engine header`);
  const ops = doc.paths[tmpl][method] ? [method] : operationsOf(tmpl);
  let data;
  for (const op of ops) {
    const responses = doc.paths[tmpl][op].responses;
    const key = [status, `${status[0]}XX`, 'default'].find((k) => responses[k] !== undefined);
    assert.ok(key, `${what}: status ${status} is not documented for ${op.toUpperCase()} ${tmpl} `
      + `(documented: ${Object.keys(responses).join(', ')}); body ${text.slice(0, 300)}`);
    const [response, ptr] = deref(responses[key], pointer('paths', tmpl, op, 'responses', key));
    for (const [name, h] of Object.entries(response.headers || {})) {
      const [header, hptr] = deref(h, `${ptr}/headers/${escapePointer(name)}`);
      const value = res.headers.get(name);
      if (header.required) assert.ok(value !== null, `${what}: the required header ${name} is missing`);
      if (value !== null && header.schema) {
        const v = validatorAt(`${hptr}/schema`);
        assert.ok(v(value), `${what}: header ${name}: ${JSON.stringify(value)} ${ajv.errorsText(v.errors)}`);
      }
    }
    if (!response.content) {
      assert.equal(text, '', `${what}: ${status} documents no body, got ${text.slice(0, 200)}`);
      continue;
    }
    const type = mediaType(res.headers.get('content-type'));
    assert.ok(response.content[type], `${what}: content type ${type || '(none)'} is not documented for ${status} `
      + `(documented: ${Object.keys(response.content).join(', ')})`);
    data = JSON.parse(text);
    if (response.content[type].schema) {
      const v = validatorAt(`${ptr}/content/${escapePointer(type)}/schema`);
      assert.ok(v(data), `${what}: the ${status} body does not match its schema: ${ajv.errorsText(v.errors, { separator: '; ' })}; `
        + `body ${text.slice(0, 400)}`);
    }
  }
  return data;
}

let baseUrl;

// One request: sent, answered, checked against the document and recorded.
async function call(method, route, { json, body, headers = {}, expect } = {}) {
  const init = { method: method.toUpperCase(), headers: { ...headers }, signal: AbortSignal.timeout(REQUEST_MS) };
  if (json !== undefined) {
    init.body = JSON.stringify(json);
    init.headers['Content-Type'] ??= 'application/json';
  } else if (body !== undefined) {
    init.body = body;
  }
  const res = await fetch(baseUrl + route, init);
  const text = await res.text();
  const urlPath = new URL(baseUrl + route).pathname;
  const what = `${method.toUpperCase()} ${urlPath.length > 80 ? `${urlPath.slice(0, 80)}...` : urlPath}${route.includes('?') ? '?...' : ''}`;
  const tmpl = templateOf(urlPath);
  let data = null;
  if (tmpl) {
    data = checkResponse(method, tmpl, res, text, what);
    requests += 1;
    record(doc.paths[tmpl][method] ? method : '*', tmpl, res.status);
  } else {
    // not a documented path: still a problem document
    assert.equal(mediaType(res.headers.get('content-type')), 'application/problem+json', what);
    data = JSON.parse(text);
    const v = validatorAt(pointer('components', 'schemas', 'Problem'));
    assert.ok(v(data), `${what}: ${ajv.errorsText(v.errors)}`);
  }
  if (expect !== undefined) {
    const ok = Array.isArray(expect) ? expect.includes(res.status) : res.status === expect;
    assert.ok(ok, `${what}: expected ${expect}, got ${res.status}: ${text.slice(0, 300)}`);
  }
  if (res.status >= 400 && data && typeof data === 'object') {
    assert.equal(data.status, res.status, `${what}: the problem's status is the response's`);
    assert.match(data.type, /^\/problems\/[a-z-]+$/, `${what}: problem type`);
  }
  return { status: res.status, data, headers: res.headers };
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// The failures every JSON-body POST route shares: 400 (not JSON, empty, nested too deep),
// 415, 413, and 405 for a method the path does not have.
async function commonPostFailures(route, valid) {
  const malformed = await call('post', route, { body: '{"bicycle": {"preset": "benchmark"}', headers: { 'Content-Type': 'application/json' }, expect: 400 });
  assert.equal(malformed.data.type, '/problems/malformed-json');
  await call('post', route, { body: '', headers: { 'Content-Type': 'application/json' }, expect: 400 });
  await call('post', route, { body: `${'['.repeat(40)}${']'.repeat(40)}`, headers: { 'Content-Type': 'application/json' }, expect: 400 });
  const media = await call('post', route, { body: JSON.stringify(valid), headers: { 'Content-Type': 'text/plain' }, expect: 415 });
  assert.equal(media.data.type, '/problems/unsupported-media-type');
  const big = await call('post', route, { json: { ...valid, pad: 'x'.repeat(300000) }, expect: 413 });
  assert.equal(big.data.type, '/problems/payload-too-large');
  const other = doc.paths[templateOf(route)].get ? 'put' : 'get';
  const wrong = await call(other, route, other === 'put' ? { json: valid, expect: 405 } : { expect: 405 });
  assert.match(wrong.headers.get('allow') || '', /POST/);
}

// ---- The run ----

describe('OpenAPI contract of bikestab serve', { concurrency: false }, () => {
  let server;
  let tmp;
  let SwaggerParser;

  before(async () => {
    tmp = mkdtempSync(path.join(os.tmpdir(), 'bikestab-contract-'));
    ({ default: SwaggerParser } = await importModule('@apidevtools/swagger-parser/lib/index.js'));
    const { default: Ajv2020 } = await importModule('ajv/dist/2020.js');
    // strict: unknown keywords fail (OpenAPI 3.1 adds only these to JSON Schema 2020-12)
    ajv = new Ajv2020({ strict: true, allowUnionTypes: true, allErrors: true });
    ajv.addVocabulary(['example', 'discriminator', 'xml', 'externalDocs']);
    // the fields of the OpenAPI object: the document is added whole, as the root of its $refs
    ajv.addVocabulary(['openapi', 'info', 'jsonSchemaDialect', 'servers', 'paths', 'webhooks', 'components', 'security', 'tags']);
    server = await startServer(tmp);
    baseUrl = server.url;
    process.on('exit', () => server.stop());
  });

  after(async () => {
    if (server) {
      const code = await server.stop();
      if (code !== 0) console.log(`# last server lines:\n#   ${server.log.slice(-8).join('\n#   ')}`);
      assert.equal(code, 0, 'bikestab serve stops with exit status 0');
    }
    if (tmp) rmSync(tmp, { recursive: true, force: true });
    clearTimeout(watchdog);
  });

  it('serves a valid OpenAPI 3.1 document (swagger-parser)', async () => {
    const res = await fetch(`${baseUrl}/api/v1/openapi.json`, { signal: AbortSignal.timeout(REQUEST_MS) });
    assert.equal(res.status, 200);
    assert.equal(mediaType(res.headers.get('content-type')), 'application/json');
    served = await res.json();
    const source = sourceDocument();
    doc = FROM_SOURCE ? source : served;
    if (FROM_SOURCE) console.log('# BIKESTAB_CONTRACT_DOC=source: the contract is server/openapi.json + server/studies_openapi.json + server/simulation_openapi.json');
    ajv.addSchema(doc, DOC_ID);  // first: the other tests check against it whatever fails here
    if (!FROM_SOURCE) {
      assert.deepEqual(served, source, 'the served document is server/openapi.json + server/studies_openapi.json + server/simulation_openapi.json (rebuild the binary)');
    }
    assert.match(doc.openapi, /^3\.1\./, 'OpenAPI 3.1');
    // OpenAPI 3.0's `nullable` is no keyword of 3.1 (JSON Schema 2020-12): a 3.1 tool ignores it
    // and refuses the null. Ajv would honour it, so it is looked for here.
    const nullable = [];
    const walk = (node, at) => {
      if (!node || typeof node !== 'object') return;
      if (!Array.isArray(node) && typeof node.nullable === 'boolean') nullable.push(at);
      for (const [k, v] of Object.entries(node)) walk(v, `${at}/${k}`);
    };
    walk(doc, '#');
    assert.deepEqual(nullable, [], 'OpenAPI 3.0 "nullable" (write "type": ["object", "null"])');
    // validate() dereferences its argument in place: give it a copy
    await SwaggerParser.validate(structuredClone(doc));
    // every schema of the document compiles in strict mode
    for (const name of Object.keys(doc.components.schemas)) validatorAt(pointer('components', 'schemas', name));
    // and GET /api/v1/openapi.json itself, through the checks every route gets
    await call('get', '/api/v1/openapi.json', { expect: 200 });
  });

  it('every operation answers 414 to a URI beyond 8192 bytes', async () => {
    for (const tmpl of Object.keys(doc.paths)) {
      const route = examplePath(tmpl);
      for (const m of operationsOf(tmpl)) {
        const r = await call(m, `${route}?pad=${LONG_URI_PAD}`, { expect: 414 });
        assert.equal(r.data.type, '/problems/uri-too-long');
      }
    }
  });

  it('every operation answers 431 to a request head beyond 32 KiB', async () => {
    for (const tmpl of Object.keys(doc.paths)) {
      const route = examplePath(tmpl);
      for (const m of operationsOf(tmpl)) {
        const r = await call(m, route, { headers: { 'X-Pad': 'a'.repeat(40000) }, expect: 431 });
        assert.equal(r.data.type, '/problems/headers-too-large');
      }
    }
  });

  it('GET /api/v1/health, /api/v1/openapi.json, /api/v1/bicycles', async () => {
    const health = await call('get', '/api/v1/health', { expect: 200 });
    assert.equal(health.data.status, 'ok');
    await call('put', '/api/v1/health', { expect: 405 });
    await call('post', '/api/v1/openapi.json', { json: {}, expect: 405 });
    const list = await call('get', '/api/v1/bicycles', { expect: 200 });
    assert.ok(list.data.length >= 2);
    await call('delete', '/api/v1/bicycles', { expect: 405 });
  });

  it('GET /api/v1/bicycles/{name}: every preset, an unknown one (404)', async () => {
    const list = await call('get', '/api/v1/bicycles', { expect: 200 });
    const kinds = new Set();
    for (const p of list.data) {
      const one = await call('get', `/api/v1/bicycles/${encodeURIComponent(p.name)}`, { expect: 200 });
      assert.equal(one.data.name, p.name);
      kinds.add(one.data.parametrisation);
    }
    assert.ok(kinds.has('benchmark') && kinds.has('sevilla'), [...kinds].join(', '));
    const missing = await call('get', '/api/v1/bicycles/penny-farthing', { expect: 404 });
    assert.equal(missing.data.type, '/problems/not-found');
    await call('post', '/api/v1/bicycles/benchmark', { json: {}, expect: 405 });
  });

  it('POST /api/v1/eigenvalues', async () => {
    const ok = await call('post', '/api/v1/eigenvalues', { json: { bicycle: { preset: 'benchmark' }, speed: 5, model: 'closed-form' }, expect: 200 });
    assert.equal(ok.data.stable, true);
    await call('post', '/api/v1/eigenvalues', { json: { bicycle: { preset: 'benchmark' }, speed: 0, model: 'multibody' }, expect: 200 });
    await call('post', '/api/v1/eigenvalues', { json: { bicycle: { preset: 'sevilla-thesis' }, speed: 4 }, expect: 200 });
    const invalid = await call('post', '/api/v1/eigenvalues', {
      json: { bicycle: { preset: 'benchmark', overrides: { mB: -85 } }, speed: 'fast', sped: 5 }, expect: 422,
    });
    assert.equal(invalid.data.type, '/problems/invalid-input');
    assert.equal(invalid.data.errors.length, 3);
    await call('post', '/api/v1/eigenvalues', { json: { bicycle: { preset: 'benchmark' }, speed: 150 }, expect: 422 });
    await call('post', '/api/v1/eigenvalues', { body: '{"bicycle": {"preset": "benchmark"}, "speed": 1e400}', headers: { 'Content-Type': 'application/json' }, expect: 422 });
    await call('post', '/api/v1/eigenvalues', { json: [1, 2], expect: 422 });
    await commonPostFailures('/api/v1/eigenvalues', { bicycle: { preset: 'benchmark' }, speed: 5 });
  });

  it('POST /api/v1/sweep (a miss, then the same speeds as an array: a hit)', async () => {
    const range = await call('post', '/api/v1/sweep', { json: { bicycle: { preset: 'benchmark' }, speeds: { from: 0, to: 6, step: 3 } }, expect: 200 });
    assert.equal(range.headers.get('x-bikestab-cache'), 'miss');
    const array = await call('post', '/api/v1/sweep', { json: { bicycle: { preset: 'benchmark' }, speeds: [0, 3, 6] }, expect: 200 });
    assert.equal(array.headers.get('x-bikestab-cache'), 'hit');
    assert.deepEqual(array.data, range.data);
    await call('post', '/api/v1/sweep', { json: { bicycle: { preset: 'sevilla-thesis' }, speeds: [1, 5] }, expect: 200 });
    await call('post', '/api/v1/sweep', { json: { bicycle: { preset: 'benchmark' }, speeds: { from: 0, to: 10, step: 0.0001 } }, expect: 422 });
    await call('post', '/api/v1/sweep', { json: { bicycle: { preset: 'benchmark' }, speeds: [] }, expect: 422 });
    await call('post', '/api/v1/sweep', { json: { bicycle: { preset: 'benchmark' } }, expect: 422 });
    await commonPostFailures('/api/v1/sweep', { bicycle: { preset: 'benchmark' }, speeds: [1] });
  });

  it('POST /api/v1/band', async () => {
    const bench = await call('post', '/api/v1/band', { json: { bicycle: { preset: 'benchmark' } }, expect: 200 });
    assert.ok(bench.data.sensitivities, 'a benchmark-parametrised band has sensitivities');
    const open = await call('post', '/api/v1/band', { json: { bicycle: { preset: 'yellowrev' } }, expect: 200 });
    assert.equal(open.data.capsize_speed, null);
    const sevilla = await call('post', '/api/v1/band', { json: { bicycle: { preset: 'sevilla-thesis' } }, expect: 200 });
    assert.equal(sevilla.data.sensitivities, undefined);
    const params = (await call('get', '/api/v1/bicycles/benchmark', { expect: 200 })).data.parameters;
    await call('post', '/api/v1/band', { json: { bicycle: { parameters: params }, model: 'multibody' }, expect: 200 });
    const zB = await call('post', '/api/v1/band', { json: { bicycle: { preset: 'benchmark', overrides: { zB: 0.2 } } }, expect: 422 });
    assert.equal(zB.data.errors[0].field, 'bicycle.overrides.zB');
    await call('post', '/api/v1/band', { json: { bicycle: { preset: 'benchmark' }, model: 'euler' }, expect: 422 });
    await commonPostFailures('/api/v1/band', { bicycle: { preset: 'benchmark' } });
  });

  it('POST /api/v1/matrices', async () => {
    await call('post', '/api/v1/matrices', { json: { bicycle: { preset: 'benchmark', overrides: { c: 0.1 } } }, expect: 200 });
    await call('post', '/api/v1/matrices', { json: { bicycle: { preset: 'sevilla-thesis' } }, expect: 200 });
    const unknown = await call('post', '/api/v1/matrices', { json: { bicycle: { preset: 'penny-farthing' } }, expect: 422 });
    assert.equal(unknown.data.type, '/problems/invalid-input');
    await commonPostFailures('/api/v1/matrices', { bicycle: { preset: 'benchmark' } });
  });

  it('POST /api/v1/convert', async () => {
    const conv = await call('post', '/api/v1/convert', { json: { bicycle: { preset: 'browser' }, to: 'benchmark' }, expect: 200 });
    assert.equal(Object.keys(conv.data.parameters).length, 26);
    await call('post', '/api/v1/convert', { json: { bicycle: { preset: 'sevilla-thesis' }, to: 'benchmark' }, expect: 200 });
    await call('post', '/api/v1/convert', { json: { bicycle: { preset: 'benchmark' }, to: 'yaml' }, expect: 422 });
    await commonPostFailures('/api/v1/convert', { bicycle: { preset: 'benchmark' }, to: 'benchmark' });
  });

  it('POST /api/v1/simulate, /accelerations and /fit-eigenvalues (docs/SIMULATION.md)', async () => {
    const example = (route) => doc.paths[route].post.requestBody.content['application/json'].example;
    const sim = await call('post', '/api/v1/simulate', { json: example('/api/v1/simulate'), expect: 200 });
    assert.ok(sim.data.nonlinear || sim.data.samples || Object.keys(sim.data).length > 0);
    const tooLong = await call('post', '/api/v1/simulate', { json: { ...example('/api/v1/simulate'), duration: 1e6 }, expect: 422 });
    assert.equal(tooLong.data.errors[0].field, 'duration');
    await commonPostFailures('/api/v1/simulate', example('/api/v1/simulate'));
    await call('post', '/api/v1/accelerations', { json: example('/api/v1/accelerations'), expect: 200 });
    const badSpeed = await call('post', '/api/v1/accelerations', { json: { ...example('/api/v1/accelerations'), speed: 'fast' }, expect: 422 });
    assert.equal(badSpeed.data.errors[0].field, 'speed');
    await commonPostFailures('/api/v1/accelerations', example('/api/v1/accelerations'));
    await call('post', '/api/v1/fit-eigenvalues', { json: example('/api/v1/fit-eigenvalues'), expect: 200 });
    await call('post', '/api/v1/fit-eigenvalues', { json: { csv: 'time,roll_rate\n0,x\n' }, expect: 422 });
    await commonPostFailures('/api/v1/fit-eigenvalues', example('/api/v1/fit-eigenvalues'));
  });

  it('POST /api/v1/turn and POST /api/v1/turn-map (steady turns, docs/TURNS.md)', async () => {
    const t = await call('post', '/api/v1/turn', { json: { bicycle: { preset: 'benchmark' }, speed: 5, lean_deg: 10 }, expect: 200 });
    assert.equal(t.data.free_rolling.eigenvalues.length, 4);
    await call('post', '/api/v1/turn', { json: { bicycle: { preset: 'benchmark' }, speed: 5, radius: -20 }, expect: 200 });
    await call('post', '/api/v1/turn', { json: { bicycle: { preset: 'sevilla-thesis' }, lean_deg: 4, hands_free: true }, expect: 200 });
    const none = await call('post', '/api/v1/turn', { json: { bicycle: { preset: 'benchmark' }, speed: 0.3, lean_deg: 59 }, expect: 422 });
    assert.equal(none.data.errors[0].field, 'lean_deg');
    await call('post', '/api/v1/turn', { json: { bicycle: { preset: 'benchmark' }, speed: 5 }, expect: 422 });
    await commonPostFailures('/api/v1/turn', { bicycle: { preset: 'benchmark' }, speed: 5, lean_deg: 10 });
    const req = { bicycle: { preset: 'benchmark' }, speed_min: 1, speed_max: 8, lean_max_deg: 15 };
    const miss = await call('post', '/api/v1/turn-map', { json: req, expect: 200 });
    assert.equal(miss.headers.get('x-bikestab-cache'), 'miss');
    const hit = await call('post', '/api/v1/turn-map', { json: req, expect: 200 });
    assert.equal(hit.headers.get('x-bikestab-cache'), 'hit');
    assert.deepEqual(hit.data, miss.data);
    const big = await call('post', '/api/v1/turn-map', { json: { bicycle: { preset: 'benchmark' }, lean_max_deg: 80 }, expect: 422 });
    assert.equal(big.data.errors[0].field, 'lean_max_deg');
    await commonPostFailures('/api/v1/turn-map', req);
  });

  it('the studies: submit, poll, result, list, cancel, and their failures', async () => {
    const waitEnded = async (id) => {
      const until = Date.now() + STUDY_MS;
      for (;;) {
        const s = await call('get', `/api/v1/studies/${id}`, { expect: 200 });
        if (['succeeded', 'failed', 'cancelled'].includes(s.data.status)) return s.data;
        assert.ok(Date.now() < until, `study ${id} still ${s.data.status} after ${STUDY_MS / 1000} s`);
        await sleep(100);
      }
    };
    const submit = async (spec) => {
      const r = await call('post', '/api/v1/studies', { json: spec, expect: 202 });
      assert.equal(r.headers.get('location'), `/api/v1/studies/${r.data.id}`);
      return r.data;
    };

    // a small sweep and a small optimisation, to their end
    const sweep = await submit({
      kind: 'sweep', name: 'contract: trail', base: { preset: 'benchmark' },
      sweep: { axes: [{ parameter: 'c', from: 0, to: 0.1, steps: 3 }] },
    });
    const optimise = await submit({
      kind: 'optimise', name: 'contract: optimise', base: { preset: 'benchmark' },
      optimise: { variables: { c: { min: 0.0, max: 0.15 } }, objective: 'stable_range', max_evaluations: 30, seed: 1 },
    });
    for (const s of [sweep, optimise]) {
      const end = await waitEnded(s.id);
      assert.equal(end.status, 'succeeded', JSON.stringify(end));
      const result = await call('get', `/api/v1/studies/${s.id}/result`, { expect: 200 });
      assert.equal(result.data.kind, s.kind);
    }
    const list = await call('get', '/api/v1/studies', { expect: 200 });
    assert.deepEqual(list.data.slice(0, 2).map((s) => s.id), [optimise.id, sweep.id], 'newest first');
    // an ended study is deleted with its result
    const gone = await call('delete', `/api/v1/studies/${optimise.id}`, { expect: 200 });
    assert.deepEqual(gone.data, { id: optimise.id, deleted: true });
    await call('get', `/api/v1/studies/${optimise.id}`, { expect: 404 });

    // unknown ids, wrong methods, invalid specs
    for (const id of ['999999', 'abc', '0']) {
      await call('get', `/api/v1/studies/${id}`, { expect: 404 });
      await call('get', `/api/v1/studies/${id}/result`, { expect: 404 });
      await call('delete', `/api/v1/studies/${id}`, { expect: 404 });
    }
    await call('put', '/api/v1/studies', { json: {}, expect: 405 });
    await call('post', `/api/v1/studies/${sweep.id}`, { json: {}, expect: 405 });
    await call('delete', `/api/v1/studies/${sweep.id}/result`, { expect: 405 });
    const invalid = await call('post', '/api/v1/studies', { json: { kind: 'dance', base: { preset: 'benchmark' } }, expect: 422 });
    assert.equal(invalid.data.type, '/problems/invalid-input');
    await call('post', '/api/v1/studies', { json: {}, expect: 422 });
    await commonPostFailures('/api/v1/studies', { kind: 'sweep', base: { preset: 'benchmark' }, sweep: { axes: [{ parameter: 'c', values: [0.08] }] } });

    // long optimisations (distinct seeds: no cache hits) until the queue is full (429); the
    // first one's result is not ready (409); then every one is cancelled
    const long = (seed) => ({
      kind: 'optimise', name: `contract: long ${seed}`, base: { preset: 'benchmark' },
      optimise: {
        variables: { c: { min: 0.0, max: 0.15 }, lam: { min: 0.2, max: 0.45 } },
        max_evaluations: 100000, seed, xtol_rel: 0, ftol_abs: 0,
      },
    });
    const ids = [];
    let full = null;
    try {
      ids.push((await submit(long(1))).id);
      const early = await call('get', `/api/v1/studies/${ids[0]}/result`, { expect: 409 });
      assert.equal(early.data.type, '/problems/result-not-ready');
      for (let seed = 2; seed <= 300 && !full; seed += 1) {
        const r = await call('post', '/api/v1/studies', { json: long(seed), expect: [202, 429] });
        if (r.status === 202) ids.push(r.data.id);
        else full = r.data;
      }
      assert.ok(full, `no 429 after ${ids.length} queued studies`);
      assert.equal(full.type, '/problems/too-many-studies');
    } finally {
      // newest first: the queued ones go at once, the running ones stop within a second
      for (const id of ids.reverse()) {
        const r = await call('delete', `/api/v1/studies/${id}`, { expect: [200, 202] });
        assert.ok(['cancelled', 'queued', 'running'].includes(r.data.status), JSON.stringify(r.data));
      }
    }
    for (const id of ids) assert.equal((await waitEnded(id)).status, 'cancelled');
    // the first one ran (it keeps what it computed) or not: 200 or 409, both documented
    await call('get', `/api/v1/studies/${ids[ids.length - 1]}/result`, { expect: [200, 409] });
    await call('get', `/api/v1/studies/${ids[0]}/result`, { expect: [200, 409] });
    const again = await call('delete', `/api/v1/studies/${ids[0]}`, { expect: 200 });
    assert.deepEqual(again.data, { id: ids[0], deleted: true }, 'deleting a cancelled study');
    await call('get', '/api/v1/studies', { expect: 200 });
  });

  it('an unknown path answers a 404 problem document', async () => {
    const r = await call('get', '/api/v2/health', { expect: 404 });
    assert.equal(r.data.type, '/problems/not-found');
  });

  it('OPTIONS: the Allow header of every path lists exactly the documented methods', async () => {
    for (const tmpl of Object.keys(doc.paths)) {
      const route = examplePath(tmpl);
      const res = await fetch(baseUrl + route, { method: 'OPTIONS', signal: AbortSignal.timeout(REQUEST_MS) });
      await res.text();
      assert.equal(res.status, 204, `OPTIONS ${route}`);
      const allow = (res.headers.get('allow') || '').split(',').map((m) => m.trim().toLowerCase()).filter(Boolean);
      const routed = allow.filter((m) => m !== 'options' && m !== 'head').sort();
      assert.deepEqual(routed, operationsOf(tmpl).sort(), `OPTIONS ${route}: Allow ${allow.join(', ')}`);
      assert.equal(allow.includes('head'), operationsOf(tmpl).includes('get'), `OPTIONS ${route}: HEAD with GET`);
    }
  });

  it('every operation was called, and every documented status was seen', () => {
    const missing = [];
    for (const tmpl of Object.keys(doc.paths)) {
      const pathSeen = seen.get(`* ${tmpl}`) || new Set();
      for (const m of operationsOf(tmpl)) {
        const opSeen = seen.get(`${m} ${tmpl}`) || new Set();
        const all = new Set([...opSeen, ...pathSeen]);
        assert.ok([...opSeen].some((s) => s.startsWith('2')), `${m.toUpperCase()} ${tmpl} was never answered with success`);
        assert.ok([...all].some((s) => s.startsWith('4')), `${m.toUpperCase()} ${tmpl} was never answered with a failure`);
        for (const status of Object.keys(doc.paths[tmpl][m].responses)) {
          if (NOT_PRODUCED.has(`* ${status}`) || NOT_PRODUCED.has(`${m} ${tmpl} ${status}`)) continue;
          if (!all.has(status)) missing.push(`${m.toUpperCase()} ${tmpl} ${status}`);
        }
        console.log(`# ${m.toUpperCase()} ${tmpl}: ${[...opSeen].sort().join(' ')}${pathSeen.size ? ` (other methods: ${[...pathSeen].sort().join(' ')})` : ''}`);
      }
    }
    console.log(`# ${requests} answers checked against the document`);
    assert.deepEqual(missing, [], 'documented statuses that no request produced');
  });
});
