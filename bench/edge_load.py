#!/usr/bin/python3
"""Band requests against a running `bikestab serve`, alone and while 64 connections trickle
header bytes (one a second each) and 64 sockets sit idle: the median and 99th percentile of
the request time in each phase, and their ratio (docs/BENCHMARKS.md).

    bench/edge_load.py PORT [REQUESTS]
"""
import http.client
import socket
import statistics
import sys
import threading
import time

port = int(sys.argv[1])
n = int(sys.argv[2]) if len(sys.argv) > 2 else 500
body = '{"bicycle": {"preset": "benchmark"}}'


def phase():
    c = http.client.HTTPConnection("127.0.0.1", port)
    times = []
    for _ in range(n):
        t = time.perf_counter()
        c.request("POST", "/api/v1/band", body, {"Content-Type": "application/json"})
        r = c.getresponse()
        r.read()
        assert r.status == 200, r.status
        times.append(time.perf_counter() - t)
    c.close()
    times.sort()
    return statistics.median(times), times[int(0.99 * len(times))]


alone = phase()
slow = [socket.create_connection(("127.0.0.1", port)) for _ in range(64)]
idle = [socket.create_connection(("127.0.0.1", port)) for _ in range(64)]
stop = False


def trickle():
    head = b"GET /api/v1/health HTTP/1.1\r\nHost: x\r\nX-Slow: aaaa"
    k = 0
    while not stop and k < len(head):
        for s in slow:
            try:
                s.send(head[k:k + 1])
            except OSError:
                pass
        k += 1
        time.sleep(1)


t = threading.Thread(target=trickle)
t.start()
time.sleep(1.5)
attacked = phase()
stop = True
t.join()
print(f"alone:    median {alone[0] * 1e3:.3f} ms, p99 {alone[1] * 1e3:.3f} ms")
print(f"attacked: median {attacked[0] * 1e3:.3f} ms, p99 {attacked[1] * 1e3:.3f} ms")
print(f"ratio attacked/alone: median {attacked[0] / alone[0]:.2f}, p99 {attacked[1] / alone[1]:.2f}")
