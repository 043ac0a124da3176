// The page's only door to the server: JSON over fetch, every request bounded by a timeout,
// problem documents (application/problem+json) turned into ApiError with their field errors,
// and a count of requests in flight that drives the busy indicator.

const DEFAULT_TIMEOUT_MS = 60000;

export class ApiError extends Error {
  // status: HTTP status (0 when the server did not answer); problem: the problem document.
  constructor(status, problem, message) {
    super(message || problem?.detail || problem?.title || `HTTP ${status}`);
    this.status = status;
    this.problem = problem || null;
    this.errors = Array.isArray(problem?.errors) ? problem.errors : [];
  }
}

// ---- busy indicator ----

const busy = { count: 0, labels: new Map(), next: 1 };

function showBusy() {
  const el = document.getElementById('busy');
  if (!el) return;
  const labels = [...busy.labels.values()];
  el.hidden = busy.count === 0;
  document.body.dataset.busy = String(busy.count);
  const text = document.getElementById('busy-text');
  if (text) text.textContent = labels.length ? `${[...new Set(labels)].join(', ')}…` : '';
}

// Marks the page busy while `promise` runs; returns the promise.
export function whileBusy(label, promise) {
  const id = busy.next++;
  busy.count += 1;
  busy.labels.set(id, label);
  showBusy();
  const done = () => {
    busy.count -= 1;
    busy.labels.delete(id);
    showBusy();
  };
  promise.then(done, done);
  return promise;
}

// ---- requests ----

export async function request(method, path, body, { timeoutMs = DEFAULT_TIMEOUT_MS, label, signal } = {}) {
  const controller = new AbortController();
  const timer = setTimeout(() => controller.abort(new DOMException('timeout', 'TimeoutError')), timeoutMs);
  if (signal) signal.addEventListener('abort', () => controller.abort(signal.reason), { once: true });
  const run = (async () => {
    let res;
    try {
      res = await fetch(path, {
        method,
        headers: body === undefined ? {} : { 'Content-Type': 'application/json' },
        body: body === undefined ? undefined : JSON.stringify(body),
        signal: controller.signal,
      });
    } catch (e) {
      const timedOut = controller.signal.reason?.name === 'TimeoutError';
      if (!timedOut && signal?.aborted) throw e;
      throw new ApiError(0, null, timedOut
        ? `the server did not answer ${method} ${path} within ${Math.round(timeoutMs / 1000)} s`
        : `the server could not be reached (${e.message})`);
    } finally {
      clearTimeout(timer);
    }
    const type = res.headers.get('Content-Type') || '';
    const text = await res.text();
    let data = null;
    if (type.includes('json') && text) {
      try {
        data = JSON.parse(text);
      } catch {
        throw new ApiError(res.status, null, `the server sent malformed JSON for ${method} ${path}`);
      }
    }
    if (!res.ok) throw new ApiError(res.status, data, data?.detail || `${method} ${path} answered HTTP ${res.status}`);
    return { data, status: res.status, headers: res.headers };
  })();
  return label ? whileBusy(label, run) : run;
}

export const getJson = async (path, opts) => (await request('GET', path, undefined, opts)).data;
export const postJson = async (path, body, opts) => (await request('POST', path, body, opts)).data;

export const api = {
  health: () => getJson('/api/v1/health', { timeoutMs: 10000 }),
  bicycles: () => getJson('/api/v1/bicycles', { label: 'loading the presets' }),
  bicycle: (name) => getJson(`/api/v1/bicycles/${encodeURIComponent(name)}`, { label: `loading ${name}` }),
  band: (bicycle, uncertainty) => postJson('/api/v1/band', uncertainty ? { bicycle, uncertainty } : { bicycle },
    { label: 'computing the band' }),
  sweep: (bicycle, speeds) => postJson('/api/v1/sweep', { bicycle, speeds }, { label: 'sweeping the speeds' }),
  openapi: () => getJson('/api/v1/openapi.json', { timeoutMs: 10000 }),
};
