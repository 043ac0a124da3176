"""A real nginx with the shipped configuration (docker/nginx/nginx.conf, rendered for loopback by
render_conf.py) in front of a real `bikestab serve`, attacked through the proxy:

  1. 1,000 connections trickling header bytes one a second, 1,000 idle connections and 40
     uploads that stall after their headers: meanwhile POST /api/v1/band is answered within 1 s
     with the benchmark band of Meijaard et al. 2007 (1e-12); none of the attack reaches bikestab; nginx cuts every
     attacking connection by its header and body timeouts (10 s);
  2. a flood from one client address is refused with 429 problem documents beyond the rate and
     burst, while another address is answered;
  3. a body one byte over core/limits.h kMaxInputBytes is refused by nginx (413), one of exactly
     that size is served; an 8 KB+ header and 32 KB+ of headers are refused (431).

Loopback is all of 127/8, so "clients" are source addresses 127.0.0.x. Both daemons start within
10 s (logs printed otherwise) and are stopped whatever happens: terminated in `finally`, and
killed by the kernel (PR_SET_PDEATHSIG) if this process dies first.

    /usr/bin/python3 proxy_test.py --bikestab BIN --nginx /usr/sbin/nginx \
        --conf docker/nginx/nginx.conf --limits core/limits.h --reference tests/data/meijaard2007.json
"""

import argparse
import ctypes
import http.client
import json
import os
import re
import resource
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import render_conf  # noqa: E402

# The benchmark band of Meijaard et al. 2007 to 40 digits (tests/data/meijaard2007.json, read in
# main), to the "published" tier of docs/notation.md.
REF = {}
PUBLISHED_TOL = 1e-12
BAND_BODY = b'{"bicycle": {"preset": "benchmark"}}'

START_DEADLINE = 10.0  # s, for both daemons
ANSWER_DEADLINE = 1.0  # s, for an answer while attacked (issue 12)
N_SLOW, N_IDLE, N_STALLED = 1000, 1000, 40
# From the shipped configuration (read below, so that the test follows it).
CONF = {}

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)
    return ok


# ---- Daemons ----

_libc = ctypes.CDLL(None, use_errno=True)
PR_SET_PDEATHSIG = 1


def _die_with_parent():
    _libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


def start(cmd, log_path):
    log = open(log_path, "wb")
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, preexec_fn=_die_with_parent)


def stop(proc, name):
    if proc is None or proc.poll() is not None:
        return
    proc.terminate()
    try:
        proc.wait(timeout=5)
    except subprocess.TimeoutExpired:
        print(f"{name} ignored SIGTERM for 5 s: killed", flush=True)
        proc.kill()
        proc.wait()


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def request(port, method, path, body=None, headers=None, source="127.0.0.1", timeout=5.0):
    """(status, headers, body, seconds) of one request on a fresh connection."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout, source_address=(source, 0))
    t0 = time.monotonic()
    try:
        hdrs = {"Content-Type": "application/json"} if body is not None else {}
        hdrs.update(headers or {})
        conn.request(method, path, body=body, headers=hdrs)
        r = conn.getresponse()
        data = r.read()
        return r.status, dict(r.getheaders()), data, time.monotonic() - t0
    finally:
        conn.close()


def wait_until_serving(port, name, proc, logs):
    deadline = time.monotonic() + START_DEADLINE
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            break
        try:
            if request(port, "GET", "/api/v1/health", timeout=1)[0] == 200:
                return True
        except OSError:
            time.sleep(0.05)
    print(f"{name} did not serve GET /api/v1/health on port {port} within {START_DEADLINE} s", flush=True)
    for path in logs:
        print(f"---- {path}", flush=True)
        with open(path, errors="replace") as f:
            print(f.read()[-4000:], flush=True)
    return False


def bikestab_requests(log_path):
    """The requests bikestab logged (one JSON line each), once its log has settled: a request's
    line is written after its answer, so wait until no new line comes for 0.3 s (at most 3 s)."""

    def read():
        out = []
        with open(log_path, errors="replace") as f:
            for line in f:
                try:
                    j = json.loads(line)
                except ValueError:
                    continue
                if isinstance(j, dict) and "method" in j and "path" in j:
                    out.append(j)
        return out

    deadline, last = time.monotonic() + 3, read()
    while time.monotonic() < deadline:
        time.sleep(0.3)
        now = read()
        if len(now) == len(last):
            break
        last = now
    return last


# ---- Checks of answers ----


def check_band(status, body, seconds, what, reference):
    ok = check(status == 200, f"{what}: 200 (got {status})")
    if not ok:
        return
    check(seconds < ANSWER_DEADLINE, f"{what}: answered in {seconds:.3f} s < {ANSWER_DEADLINE} s")
    check(body == reference, f"{what}: the same bytes as bikestab's own answer")
    j = json.loads(body)
    check(abs(j["weave_speed"] - REF["weave"]) < PUBLISHED_TOL and abs(j["capsize_speed"] - REF["capsize"]) < PUBLISHED_TOL,
          f"{what}: weave {j['weave_speed']}, capsize {j['capsize_speed']} m/s within {PUBLISHED_TOL} of Meijaard et al. 2007")


def check_problem(status, headers, body, want_status, want_type, what):
    check(status == want_status, f"{what}: {want_status} (got {status})")
    ctype = headers.get("Content-Type", "")
    try:
        j = json.loads(body)
    except ValueError:
        j = {}
    check(ctype.startswith("application/problem+json") and j.get("type") == want_type and j.get("status") == want_status,
          f"{what}: a problem document {want_type} (got {ctype}: {body[:120]!r})")


# ---- Attacks ----


def open_connections(port, n, source):
    socks = []
    for _ in range(n):
        s = socket.socket()
        s.bind((source, 0))
        s.settimeout(5)
        s.connect(("127.0.0.1", port))
        s.setblocking(False)
        socks.append(s)
    return socks


def still_open(s):
    """True while the peer has neither closed nor reset the connection."""
    try:
        return s.recv(1, socket.MSG_PEEK) != b"" and True
    except BlockingIOError:
        return True
    except OSError:
        return False


def answered(s):
    try:
        return s.recv(4096, socket.MSG_PEEK)
    except (BlockingIOError, OSError):
        return b""


class Trickler(threading.Thread):
    """Sends each socket the next byte of a request header once a second, never finishing it."""

    HEADER = b"GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: " + b"a" * 4000

    def __init__(self, socks):
        super().__init__(daemon=True)
        self.socks, self.sent, self.stopping = socks, 0, threading.Event()

    def run(self):
        while not self.stopping.is_set() and self.sent < len(self.HEADER):
            byte = self.HEADER[self.sent:self.sent + 1]
            for s in self.socks:
                try:
                    s.send(byte)
                except OSError:
                    pass  # closed by nginx: counted by the test
            self.sent += 1
            self.stopping.wait(1.0)


def attack_slow_and_idle(proxy, direct, blog, reference):
    print(f"-- {N_SLOW} slow, {N_IDLE} idle and {N_STALLED} stalled-upload connections", flush=True)
    before = len(bikestab_requests(blog))
    t_open = time.monotonic()
    slow = open_connections(proxy, N_SLOW, "127.0.0.10")
    idle = open_connections(proxy, N_IDLE, "127.0.0.11")
    trickler = Trickler(slow)
    trickler.start()
    # Uploads from one address that send their headers and stall: per-client concurrency limit.
    stalled = open_connections(proxy, N_STALLED, "127.0.0.12")
    for s in stalled:
        s.setblocking(True)
        s.sendall(b"POST /api/v1/band HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                  b"Content-Length: 100\r\n\r\n{")
        s.setblocking(False)
    opened = time.monotonic() - t_open
    print(f"   opened in {opened:.2f} s", flush=True)
    time.sleep(3)  # a few bytes trickled; nginx holds every connection

    probes = 0
    for i in range(5):
        status, _, body, seconds = request(proxy, "POST", "/api/v1/band", BAND_BODY)
        probes += 1
        check_band(status, body, seconds, f"band through nginx while attacked, #{i + 1}", reference)
        time.sleep(0.2)
    status, _, _, seconds = request(proxy, "GET", "/api/v1/health")
    probes += 1
    check(status == 200 and seconds < ANSWER_DEADLINE, f"health through nginx while attacked: {status} in {seconds:.3f} s")

    check(sum(map(still_open, slow)) == N_SLOW, f"nginx holds all {N_SLOW} slow connections (the attack is real)")
    check(sum(map(still_open, idle)) == N_IDLE, f"nginx holds all {N_IDLE} idle connections")
    limit = CONF["limit_conn"]
    refused = [s for s in stalled if answered(s).startswith(b"HTTP/1.1 429")]
    check(len(refused) == N_STALLED - limit,
          f"{N_STALLED} stalled uploads from one address: {N_STALLED - limit} refused with 429 by limit_conn {limit} "
          f"(got {len(refused)})")
    for s in refused:  # answered: done with (nginx would keep them for keepalive_timeout)
        s.close()
    stalled = [s for s in stalled if s not in refused]
    seen = bikestab_requests(blog)[before:]
    check(len(seen) == probes, f"bikestab saw only the {probes} probes (got {len(seen)} requests: "
          f"{[(r['method'], r['path'], r['status']) for r in seen]})")

    # nginx cuts them: headers within client_header_timeout, a stalled body client_body_timeout.
    cutoff = max(CONF["client_header_timeout"], CONF["client_body_timeout"]) + 3
    while time.monotonic() - t_open < cutoff + opened:
        if not any(map(still_open, slow + idle + stalled)):
            break
        time.sleep(0.25)
    elapsed = time.monotonic() - t_open
    open_left = sum(map(still_open, slow + idle + stalled))
    check(open_left == 0, f"nginx closed every attacking connection within {elapsed:.1f} s "
          f"(timeouts {CONF['client_header_timeout']} s; {open_left} still open)")
    trickler.stopping.set()
    trickler.join()
    for s in slow + idle + stalled:
        s.close()
    check(len(bikestab_requests(blog)) - before == probes, "bikestab never saw a slow, idle or stalled request")


def flood(proxy, reference):
    rate, burst = CONF["rate"], CONF["burst"]
    print(f"-- a flood from 127.0.0.2 (nginx: {rate} r/s, burst {burst})", flush=True)
    codes, problems = [], []
    stop_flood = threading.Event()

    def run():
        conn = http.client.HTTPConnection("127.0.0.1", proxy, timeout=5, source_address=("127.0.0.2", 0))
        while not stop_flood.is_set() and len(codes) < 400:
            conn.request("GET", "/api/v1/health")
            r = conn.getresponse()
            body = r.read()
            codes.append(r.status)
            if r.status == 429 and not problems:
                problems.append((r.status, dict(r.getheaders()), body))
            if r.getheader("Connection", "").lower() == "close":
                conn.close()
        conn.close()

    t0 = time.monotonic()
    flooder = threading.Thread(target=run, daemon=True)
    flooder.start()
    time.sleep(0.2)
    other = []
    for _ in range(5):  # another client, meanwhile
        other.append(request(proxy, "POST", "/api/v1/band", BAND_BODY, source="127.0.0.3"))
        time.sleep(0.05)
    flooder.join(timeout=30)
    stop_flood.set()
    elapsed = time.monotonic() - t0
    n200, n429 = codes.count(200), codes.count(429)
    print(f"   {len(codes)} requests in {elapsed:.2f} s: {n200} answered, {n429} refused", flush=True)
    check(n200 + n429 == len(codes), "the flood gets only 200 or 429")
    allowed = burst + 1 + rate * elapsed
    check(burst <= n200 <= allowed + 1, f"the flood is served its burst and rate: {burst} <= {n200} <= {allowed:.0f}")
    check(n429 >= len(codes) - allowed - 1 and n429 > 0, f"the rest of the flood is refused ({n429} x 429)")
    if problems:
        status, headers, body = problems[0]
        check_problem(status, headers, body, 429, "/problems/too-many-requests", "a refused request")
        check(headers.get("Retry-After") == "1", "a refused request says Retry-After: 1")
    for i, (status, _, body, seconds) in enumerate(other):
        check_band(status, body, seconds, f"band from another client during the flood, #{i + 1}", reference)


def oversized(proxy, blog, limits_h):
    print("-- oversized bodies and headers", flush=True)
    text = open(limits_h).read()
    m = re.search(r"kMaxInputBytes\s*=\s*([0-9 *']+);", text)
    max_bytes = eval(m.group(1).replace("'", ""))  # e.g. "256 * 1024"  # noqa: S307 (a constant expression)
    check(CONF["client_max_body_size"] == max_bytes,
          f"client_max_body_size {CONF['client_max_body_size']} = core/limits.h kMaxInputBytes {max_bytes}")
    before = len(bikestab_requests(blog))
    exact = BAND_BODY[:-1] + b" " * (max_bytes - len(BAND_BODY)) + b"}"
    status, _, body, _ = request(proxy, "POST", "/api/v1/band", exact, source="127.0.0.5")
    check(status == 200 and len(exact) == max_bytes, f"a {len(exact)}-byte body passes nginx and is answered ({status})")
    status, headers, body, _ = request(proxy, "POST", "/api/v1/band", exact + b" ", source="127.0.0.5")
    check_problem(status, headers, body, 413, "/problems/payload-too-large", f"a {len(exact) + 1}-byte body")
    status, headers, body, _ = request(proxy, "GET", "/api/v1/health", headers={"X-Big": "a" * 9000},
                                       source="127.0.0.5")
    check_problem(status, headers, body, 431, "/problems/header-too-large", "a 9,000-byte header")
    many = {f"X-H{i}": "b" * 1000 for i in range(40)}
    status, headers, body, _ = request(proxy, "GET", "/api/v1/health", headers=many, source="127.0.0.5")
    check_problem(status, headers, body, 431, "/problems/header-too-large", "40 headers of 1,000 bytes")
    reached = [r for r in bikestab_requests(blog)[before:]]
    check(len(reached) == 1, f"bikestab saw only the request within limits (got {len(reached)})")


# ---- Latency through the proxy (docs/BENCHMARKS.md; not a test) ----


def bench(proxy, direct, n):
    """Median and 90th percentile of n requests over one keep-alive connection each way,
    interleaved and paced at 10 a second (under the shipped rate limit of 20 a second)."""
    import statistics

    conns = {name: http.client.HTTPConnection("127.0.0.1", port, timeout=5, source_address=("127.0.0.20", 0))
             for name, port in (("direct", direct), ("nginx", proxy))}
    rows = []
    for method, path, body in (("GET", "/api/v1/health", None), ("POST", "/api/v1/band", BAND_BODY)):
        times = {"direct": [], "nginx": []}
        for _ in range(n):
            for name, conn in conns.items():
                t0 = time.perf_counter()
                conn.request(method, path, body=body, headers={"Content-Type": "application/json"} if body else {})
                r = conn.getresponse()
                r.read()
                times[name].append(time.perf_counter() - t0)
                if r.status != 200:
                    raise SystemExit(f"{name} {path}: {r.status}")
            time.sleep(0.1)
        med = {k: statistics.median(v) * 1e3 for k, v in times.items()}
        p90 = {k: statistics.quantiles(v, n=10)[-1] * 1e3 for k, v in times.items()}
        rows.append((f"{method} {path}", med, p90))
    print(f"| request ({n} each way) | direct median / p90 (ms) | through nginx median / p90 (ms) | ratio of medians |")
    print("|---|---|---|---|")
    for what, med, p90 in rows:
        print(f"| {what} | {med['direct']:.3f} / {p90['direct']:.3f} | {med['nginx']:.3f} / {p90['nginx']:.3f} | "
              f"{med['nginx'] / med['direct']:.2f} |")


# ---- The configuration's numbers ----


def read_conf(text):
    def one(pattern):
        m = re.search(pattern, text, re.M)
        if not m:
            raise SystemExit(f"the shipped configuration has no line matching {pattern!r}")
        return m.group(1)

    def seconds(name):
        return int(one(rf"^\s*{name}\s+(\d+)s;"))

    CONF["client_header_timeout"] = seconds("client_header_timeout")
    CONF["client_body_timeout"] = seconds("client_body_timeout")
    CONF["rate"] = int(one(r"^\s*limit_req_zone .* rate=(\d+)r/s;"))
    CONF["burst"] = int(one(r"^\s*limit_req zone=\S+ burst=(\d+)"))
    CONF["limit_conn"] = int(one(r"^\s*limit_conn bikestab_conn (\d+);"))
    CONF["client_max_body_size"] = int(one(r"^\s*client_max_body_size (\d+)k;")) * 1024


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--bikestab", required=True)
    p.add_argument("--nginx", required=True)
    p.add_argument("--conf", required=True)
    p.add_argument("--limits", required=True)
    p.add_argument("--reference", required=True, help="tests/data/meijaard2007.json")
    p.add_argument("--bench", type=int, default=0, metavar="N",
                   help="instead of the attacks, time N requests direct and through nginx")
    a = p.parse_args()
    speeds = json.load(open(a.reference))["critical_speeds"]
    REF["weave"] = float(speeds["weave_speed"]["digits40"])
    REF["capsize"] = float(speeds["capsize_speed"]["digits40"])

    # Descriptors for 2,000+ sockets here; nginx raises its own (worker_rlimit_nofile).
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    want = N_SLOW + N_IDLE + N_STALLED + 200
    if hard != resource.RLIM_INFINITY and hard < want:
        print(f"ulimit -Hn is {hard}; this test needs {want} descriptors", flush=True)
        return 1
    resource.setrlimit(resource.RLIMIT_NOFILE, (max(soft, want), hard))

    shipped = open(a.conf).read()
    read_conf(shipped)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    bikestab = nginx = None
    with tempfile.TemporaryDirectory(prefix="bikestab-proxy-") as tmp:
        try:
            bport, pport = free_port(), free_port()
            blog, nlog = f"{tmp}/bikestab.log", f"{tmp}/nginx.out"
            bikestab = start([a.bikestab, "serve", "--host", "127.0.0.1", "--port", str(bport), "--db",
                              f"{tmp}/bikestab.db", "--threads", "8"], blog)
            conf = f"{tmp}/nginx/nginx.conf"
            args = render_conf.parse_args([a.conf, conf, "--dir", f"{tmp}/nginx", "--listen",
                                           f"127.0.0.1:{pport}", "--upstream", f"127.0.0.1:{bport}"])
            os.makedirs(args.dir)
            with open(conf, "w") as f:
                f.write(render_conf.render(shipped, args))
            nginx = start([a.nginx, "-p", args.dir, "-c", conf, "-e", f"{args.dir}/error.log", "-g", "daemon off;"],
                          nlog)
            logs = [blog, nlog, f"{args.dir}/error.log"]
            if not (wait_until_serving(bport, "bikestab", bikestab, logs)
                    and wait_until_serving(pport, "nginx", nginx, logs)):
                return 1
            status, _, reference, _ = request(bport, "POST", "/api/v1/band", BAND_BODY)
            check(status == 200, f"bikestab answers the band directly ({status})")

            if a.bench:
                bench(pport, bport, a.bench)
                return 0
            attack_slow_and_idle(pport, bport, blog, reference)
            flood(pport, reference)
            oversized(pport, blog, a.limits)
            check(bikestab.poll() is None and nginx.poll() is None, "both daemons still run")
            if failures:
                print(f"---- {args.dir}/error.log (last lines)", flush=True)
                print(open(f"{args.dir}/error.log", errors="replace").read()[-3000:], flush=True)
        finally:
            stop(nginx, "nginx")
            stop(bikestab, "bikestab")
    print(f"{len(failures)} failure(s)" if failures else "all passed", flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
