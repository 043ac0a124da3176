// Shared by the browser tests: starts the real `bikestab serve` on a free loopback port with a
// temporary database, launches Debian's chromium headless through playwright-core, lets only
// 127.0.0.1 through, prints one line per check, saves screenshots, and stops everything.
//
//   run('benchmark_band', async (t) => { await t.open(); t.check('...', cond, detail); await t.shot('state'); });
//
// Paths come from the environment that ctest sets (web/CMakeLists.txt): BIKESTAB_BIN,
// BIKESTAB_WEB_DIR, BIKESTAB_NODE_MODULES, BIKESTAB_SCREENSHOTS, BIKESTAB_TEST_DATA; CHROMIUM
// overrides /usr/bin/chromium.

import { spawn } from 'node:child_process';
import { mkdtempSync, mkdirSync, rmSync, existsSync, readdirSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

export const SKIP = 77;  // ctest SKIP_RETURN_CODE of the web tests
const WAIT_MS = 90000;   // generous for the sanitizer build, but bounded
const SERVER_START_MS = 60000;

function required(name) {
  const v = process.env[name];
  if (!v) {
    console.error(`FAIL - environment: ${name} is not set (run the test through ctest)`);
    process.exit(1);
  }
  return v;
}

export const config = {
  bin: required('BIKESTAB_BIN'),
  webDir: required('BIKESTAB_WEB_DIR'),
  nodeModules: required('BIKESTAB_NODE_MODULES'),
  screenshots: required('BIKESTAB_SCREENSHOTS'),
  testData: process.env.BIKESTAB_TEST_DATA || '',
  chromium: process.env.CHROMIUM || '/usr/bin/chromium',
};

const CHROMIUM_FLAGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--disable-dev-shm-usage',
];

// `bikestab serve --port 0`: the server picks a free port and logs it in its "listening" line.
export async function startServer(tmp) {
  const args = ['serve', '--host', '127.0.0.1', '--port', '0', '--db', path.join(tmp, 'test.db'), '--web', config.webDir];
  const child = spawn(config.bin, args, { stdio: ['ignore', 'ignore', 'pipe'] });
  const log = [];
  let buffer = '';
  const url = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`bikestab serve did not log "listening" within ${SERVER_START_MS / 1000} s`)), SERVER_START_MS);
    child.on('error', (e) => { clearTimeout(timer); reject(e); });
    child.on('exit', (code, sig) => { clearTimeout(timer); reject(new Error(`bikestab serve exited (${code ?? sig}) before listening: ${log.slice(-5).join(' | ')}`)); });
    child.stderr.on('data', (chunk) => {
      buffer += chunk.toString();
      let nl;
      while ((nl = buffer.indexOf('\n')) >= 0) {
        const line = buffer.slice(0, nl);
        buffer = buffer.slice(nl + 1);
        log.push(line);
        if (log.length > 200) log.shift();
        try {
          const j = JSON.parse(line);
          if (j.event === 'listening') {
            clearTimeout(timer);
            resolve(j.url);
          }
        } catch { /* not a JSON line */ }
      }
    });
  });
  child.removeAllListeners('exit');
  const exited = new Promise((resolve) => child.on('exit', (code, sig) => resolve(code ?? sig)));
  return {
    url,
    log,
    async stop() {
      if (child.exitCode !== null) return child.exitCode;
      child.kill('SIGTERM');
      const timer = setTimeout(() => child.kill('SIGKILL'), 20000);
      const code = await exited;
      clearTimeout(timer);
      return code;
    },
  };
}

export function run(name, body) {
  const t = new TestRun(name);
  t.main(body).then((code) => process.exit(code));
}

class TestRun {
  constructor(name) {
    this.name = name;
    this.passed = 0;
    this.failed = 0;
    this.blocked = [];
    this.consoleErrors = [];
    this.allowedConsole = [/status of 4\d\d/];  // 4xx answers are expected where a test sends invalid input
  }

  // Console errors matching `re` are expected (e.g. an answer the test injects on purpose).
  allowConsole(re) {
    this.allowedConsole.push(re);
  }

  async main(body) {
    const tmp = mkdtempSync(path.join(os.tmpdir(), `bikestab-web-${this.name}-`));
    mkdirSync(config.screenshots, { recursive: true });
    for (const f of readdirSync(config.screenshots)) {
      if (f.startsWith(`${this.name}-`) && f.endsWith('.png')) rmSync(path.join(config.screenshots, f));
    }
    let code = 0;
    let server = null;
    let context = null;
    try {
      if (!existsSync(config.chromium)) throw new Error(`${config.chromium} is missing: scripts/deps.sh installs chromium`);
      server = await startServer(tmp);
      this.server = server;
      this.url = server.url;
      console.log(`# ${this.name}: server ${server.url}, screenshots in ${config.screenshots}`);
      const { chromium } = await import(pathToFileURL(path.join(config.nodeModules, 'playwright-core', 'index.mjs')).href);
      context = await chromium.launchPersistentContext(path.join(tmp, 'profile'), {
        executablePath: config.chromium,
        headless: true,
        args: CHROMIUM_FLAGS,
        viewport: { width: 1400, height: 1000 },
        acceptDownloads: true,
        timeout: WAIT_MS,
      });
      context.setDefaultTimeout(WAIT_MS);
      // Only the server under test: anything else would mean the page needs the internet.
      await context.route('**/*', (route) => {
        const u = new URL(route.request().url());
        if (u.protocol === 'data:' || u.protocol === 'blob:' || u.hostname === '127.0.0.1') return route.continue();
        this.blocked.push(route.request().url());
        return route.abort();
      });
      // Every Content-Security-Policy violation the page reports (the server sends one policy
      // on every answer: server/server.cpp), collected before any of the page's scripts run.
      await context.addInitScript(() => {
        window.__cspViolations = [];
        document.addEventListener('securitypolicyviolation', (e) => {
          window.__cspViolations.push(`${e.violatedDirective}: ${e.blockedURI || 'inline'} (${e.sourceFile}:${e.lineNumber})`);
        });
      });
      this.context = context;
      this.page = context.pages()[0] || await context.newPage();
      this.page.on('response', (r) => {
        if (new URL(r.url()).pathname === '/' && r.request().resourceType() === 'document') this.pagePolicy = r.headers()['content-security-policy'] || '';
      });
      this.page.on('console', (m) => {
        if (m.type() === 'error' && !this.allowedConsole.some((re) => re.test(m.text()))) this.consoleErrors.push(m.text());
      });
      this.page.on('pageerror', (e) => this.consoleErrors.push(`page error: ${e.message}`));
      const result = await body(this);
      if (result === SKIP) code = SKIP;
      if (code !== SKIP) {
        this.check('no request left 127.0.0.1', this.blocked.length === 0, this.blocked.join(', '));
        this.check('no errors in the browser console', this.consoleErrors.length === 0, this.consoleErrors.join(' | '));
        if (this.pagePolicy !== undefined) {
          this.check('the page came with a Content-Security-Policy', /default-src 'self'/.test(this.pagePolicy), this.pagePolicy);
          const violations = await this.page.evaluate(() => window.__cspViolations || []);
          this.check('no Content-Security-Policy violation', violations.length === 0, violations.join(' | '));
        }
      }
    } catch (e) {
      this.failed += 1;
      console.log(`FAIL - ${this.name}: ${e.stack || e}`);
      if (this.page) await this.shot('failure').catch(() => {});
      if (server) console.log(`# last server lines:\n#   ${server.log.slice(-8).join('\n#   ')}`);
    } finally {
      if (context) await context.close().catch(() => {});
      if (server) {
        const exit = await server.stop();
        if (exit === 0) {
          console.log('# bikestab serve stopped (exit 0)');
        } else {
          this.failed += 1;
          console.log(`FAIL - bikestab serve stopped with ${exit}: ${server.log.slice(-3).join(' | ')}`);
        }
      }
      rmSync(tmp, { recursive: true, force: true });
    }
    if (code === SKIP) return SKIP;
    if (this.failed) code = 1;
    console.log(`${this.name}: ${this.passed} passed, ${this.failed} failed`);
    return code;
  }

  // One line per check; a failed check stops the test (later checks build on it).
  check(what, ok, detail = '') {
    if (ok) {
      this.passed += 1;
      console.log(`ok - ${what}`);
      return;
    }
    throw new Error(`${what}${detail ? `: ${detail}` : ''}`);
  }

  // A screenshot of `locator`, of the viewport ('viewport'), or of the whole page (default).
  async shot(step, locator) {
    const file = path.join(config.screenshots, `${this.name}-${step}.png`);
    if (locator === 'viewport') {
      await this.page.evaluate(() => window.scrollTo(0, 0));
      await this.page.screenshot({ path: file });
    } else if (locator) {
      await locator.screenshot({ path: file });
    } else {
      await this.page.evaluate(() => window.scrollTo(0, 0));  // the sticky editor at its place
      await this.page.screenshot({ path: file, fullPage: true });
    }
    console.log(`# screenshot ${file}`);
    return file;
  }

  // The API, called from the test itself (node's fetch, loopback only) for independent expectations.
  async api(method, route, body) {
    const res = await fetch(this.url + route, {
      method,
      headers: body === undefined ? {} : { 'Content-Type': 'application/json' },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    const text = await res.text();
    let data = null;
    try { data = JSON.parse(text); } catch { data = text; }
    return { status: res.status, data, headers: res.headers };
  }

  // Opens the page and waits until the first bicycle has been analysed.
  async open() {
    await this.page.goto(`${this.url}/`);
    await this.idle(1);
  }

  // Waits until the page has rendered at least revision `rev` and no request is in flight.
  async idle(rev) {
    await this.page.waitForFunction((r) => Number(document.getElementById('band-panel').dataset.rev || 0) >= r
      && document.body.dataset.busy === '0', rev, { timeout: WAIT_MS });
  }

  async rev() {
    return this.page.evaluate(() => Number(document.getElementById('band-panel').dataset.rev || 0));
  }

  // Types into a field and leaves it (the change event), as a user would.
  async setField(selector, text) {
    const input = this.page.locator(selector);
    await input.fill(text);
    await input.press('Tab');
  }

  text(selector) {
    return this.page.locator(selector).innerText();
  }
}

// Is the real-part plot shaded (the band's green) at speed v? A column of 24 pixels spanning
// the plotting area is sampled below the edge labels; most of it is shaded where the band is
// (the curves and grid lines cross it only at a few pixels).
export async function shadeAt(page, v) {
  return page.evaluate((speed) => {
    const u = window.bikestab.plots.re;
    const x = Math.round(u.valToPos(speed, 'x', true));
    const top = u.bbox.top + 20 * devicePixelRatio;
    const h = u.bbox.height - 24 * devicePixelRatio;
    let green = 0;
    const n = 24;
    for (let k = 0; k < n; k += 1) {
      const [r, g, b] = u.ctx.getImageData(x, Math.round(top + (k * h) / (n - 1)), 1, 1).data;
      if (g > r + 10 && g > b + 5) green += 1;
    }
    return { x, samples: n, shaded: green, green: green > n / 2 };
  }, v);
}
