// The Kubernetes manifests of docker/k8s/ checked offline against the Kubernetes schema: every
// document is built as the model of its apiVersion and kind from `kubernetes-models` (npm, the
// JSON schemas generated from Kubernetes 1.27's OpenAPI document, validated with Ajv) and
// validated; then what the sharded study needs of them: an Indexed Job of N pods each running
// `bikestab study run --shards N` into its own file on one shared claim, and a merge that names
// every shard 0..N-1 on the same claim. A broken manifest must fail the same validation, so the
// check can fail. Registered with ctest in tests/CMakeLists.txt (npm ci of tests/k8s/package-lock.json).
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { createRequire } from 'node:module';

const modules = process.env.BIKESTAB_K8S_NODE_MODULES;
assert.ok(modules, 'BIKESTAB_K8S_NODE_MODULES: the node_modules of tests/k8s/package.json');
const require = createRequire(path.join(modules, 'noop.js'));
const YAML = require('yaml');
// The package is ES modules only; its files by path (its exports map lists API groups, not files).
const model = async (file, name) =>
  (await import(pathToFileURL(path.join(modules, 'kubernetes-models', `${file}.js`)).href))[name];
const models = {
  'v1/PersistentVolumeClaim': await model('v1/PersistentVolumeClaim', 'PersistentVolumeClaim'),
  'v1/ConfigMap': await model('v1/ConfigMap', 'ConfigMap'),
  'batch/v1/Job': await model('batch/v1/Job', 'Job'),
};

const DIR = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..', 'docker', 'k8s');
const load = (file) => YAML.parseAllDocuments(readFileSync(path.join(DIR, file), 'utf8')).map((d) => {
  assert.deepEqual(d.errors, [], `${file}: YAML errors`);
  return d.toJS();
});
const validate = (doc) => {
  const Model = models[`${doc.apiVersion}/${doc.kind}`];
  assert.ok(Model, `no schema model for ${doc.apiVersion} ${doc.kind}`);
  new Model(doc).validate();  // throws with Ajv's errors
};

const shards = load('shards-job.yaml');
const merge = load('merge-job.yaml');

describe('docker/k8s against the Kubernetes schema', () => {
  for (const [file, docs] of [['shards-job.yaml', shards], ['merge-job.yaml', merge]])
    for (const doc of docs)
      it(`${file}: ${doc.kind} ${doc.metadata.name} is valid`, () => validate(doc));

  it('a broken manifest fails the same validation', () => {
    const job = structuredClone(shards.find((d) => d.kind === 'Job'));
    job.spec.completions = 'four';
    assert.throws(() => validate(job), /completions/);
    const noImage = structuredClone(job);
    noImage.spec.completions = 4;
    delete noImage.spec.template.spec.containers[0].name;
    assert.throws(() => validate(noImage), /name/);
  });
});

describe('the sharded study in the manifests', () => {
  const job = shards.find((d) => d.kind === 'Job');
  const claim = shards.find((d) => d.kind === 'PersistentVolumeClaim').metadata.name;
  const mergeJob = merge.find((d) => d.kind === 'Job');
  const n = job.spec.completions;
  const command = job.spec.template.spec.containers[0].command;

  it('an Indexed Job of N pods, each a shard of N into its own file', () => {
    assert.equal(job.spec.completionMode, 'Indexed');
    assert.equal(job.spec.parallelism, n);
    assert.deepEqual(command.slice(0, 3), ['bikestab', 'study', 'run']);
    assert.equal(command[command.indexOf('--shards') + 1], String(n));
    assert.match(command[command.indexOf('--db') + 1], /shard-\$\(JOB_COMPLETION_INDEX\)\.db$/);
  });

  it('the spec is the ConfigMap mounted where the command reads it, a valid sweep of at most 100,000 points a shard', () => {
    const spec = JSON.parse(shards.find((d) => d.kind === 'ConfigMap').data['spec.json']);
    assert.equal(spec.kind, 'sweep');
    const points = spec.sweep.axes.reduce((p, a) => p * a.steps, 1);
    assert.ok(Math.ceil(points / n) <= 100000, `${points} points in ${n} shards`);
    assert.equal(command[3], '/etc/bikestab/spec.json');
  });

  it('the merge names every shard 0..N-1 on the same claim', () => {
    const m = mergeJob.spec.template.spec.containers[0].command;
    assert.deepEqual(m.slice(0, 3), ['bikestab', 'study', 'merge']);
    const dir = command[command.indexOf('--db') + 1].replace(/\/[^/]*$/, '');
    assert.deepEqual(m.slice(4), Array.from({ length: n }, (_, k) => `${dir}/shard-${k}.db`));
    for (const j of [job, mergeJob]) {
      const vols = j.spec.template.spec.volumes.filter((v) => v.persistentVolumeClaim);
      assert.deepEqual(vols.map((v) => v.persistentVolumeClaim.claimName), [claim]);
      const mount = j.spec.template.spec.containers[0].volumeMounts.find((v) => v.name === vols[0].name);
      assert.equal(mount.mountPath, dir);
    }
  });
});
