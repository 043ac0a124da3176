"""Fixtures of the Python module's tests: the built CLI, a real `bikestab serve` on loopback."""

import json
import os
import pathlib
import subprocess
import time
import urllib.error
import urllib.request

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("BIKESTAB_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BINARY = os.environ.get("BIKESTAB_BINARY", str(SOURCE_DIR / "build/release/bin/bikestab"))


def cli_json(*args):
    """`bikestab ARGS --json`, parsed (the CLI prints shortest round-trip digits: exact doubles)."""
    out = subprocess.run([BINARY, *args, "--json"], check=True, capture_output=True, text=True, timeout=60)
    return json.loads(out.stdout)


class Api:
    def __init__(self, url):
        self.url = url

    def post(self, route, body):
        """(status, parsed body) of POST /api/v1/<route> with `body` (a dict, or text sent as is)."""
        data = body.encode() if isinstance(body, str) else json.dumps(body).encode()
        req = urllib.request.Request(self.url + "/api/v1/" + route, data=data,
                                     headers={"content-type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=10) as r:
                return r.status, json.loads(r.read())
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read())


@pytest.fixture(scope="session")
def api(tmp_path_factory):
    """A real server on a free loopback port, started within 10 s and always stopped."""
    tmp = tmp_path_factory.mktemp("serve")
    log = open(tmp / "log", "w+")
    proc = subprocess.Popen([BINARY, "serve", "--host", "127.0.0.1", "--port", "0", "--db", str(tmp / "db.sqlite"),
                             "--threads", "2"], stdout=log, stderr=subprocess.STDOUT)
    try:
        url = None
        deadline = time.monotonic() + 10
        while url is None and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
            log.seek(0)
            for line in log:
                if '"listening"' in line:
                    url = json.loads(line)["url"]
        assert url, "bikestab serve did not start within 10 s"
        yield Api(url)
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()
