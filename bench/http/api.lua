-- wrk scenarios for the bikestab HTTP API (scripts/bench_http.sh runs each in turn):
--   wrk -t2 -c8 -d10s --latency -s bench/http/api.lua http://127.0.0.1:PORT -- <scenario>
-- health        GET  /api/v1/health                        (the baseline: no engine work)
-- eigenvalues   POST /api/v1/eigenvalues, benchmark at 5 m/s (computed every time; the
--               server keeps the design's mode structure, modes.h)
-- eigenvalues-random  the same for a random design per request (mode structure computed too)
-- band-hit      POST /api/v1/band, the benchmark           (the same design every time)
-- band-miss     POST /api/v1/band, a random design per request (never seen before)
-- done() prints one machine-readable RESULT line; errors include every status >= 400.

local threads = {}
local counter = 0

function setup(thread)
  counter = counter + 1
  thread:set("id", counter)
  table.insert(threads, thread)
end

local scenario, fixed
local json_headers = { ["Content-Type"] = "application/json" }

function init(args)
  scenario = args[1] or "health"
  math.randomseed(os.time() * 1000 + (id or 0))
  if scenario == "health" then
    fixed = wrk.format("GET", "/api/v1/health")
  elseif scenario == "eigenvalues" then
    fixed = wrk.format("POST", "/api/v1/eigenvalues", json_headers,
      '{"bicycle": {"preset": "benchmark"}, "speed": 5.0, "model": "closed-form"}')
  elseif scenario == "band-hit" then
    fixed = wrk.format("POST", "/api/v1/band", json_headers, '{"bicycle": {"preset": "benchmark"}}')
  elseif scenario ~= "band-miss" and scenario ~= "eigenvalues-random" then
    error("unknown scenario " .. scenario)
  end
end

-- A realisable design that no earlier request asked for: four parameters drawn at random
-- (17 significant digits, so two requests never share a cache key).
local function random_bicycle()
  return string.format(
    '{"preset": "benchmark", "overrides": {"c": %.17g, "w": %.17g, "xB": %.17g, "mB": %.17g}}',
    0.02 + 0.12 * math.random(), 0.9 + 0.3 * math.random(), 0.2 + 0.3 * math.random(), 60 + 40 * math.random())
end

function request()
  if fixed then return fixed end
  if scenario == "eigenvalues-random" then
    return wrk.format("POST", "/api/v1/eigenvalues", json_headers,
      '{"bicycle": ' .. random_bicycle() .. ', "speed": 5.0}')
  end
  return wrk.format("POST", "/api/v1/band", json_headers, '{"bicycle": ' .. random_bicycle() .. '}')
end

function done(summary, latency, requests)
  local e = summary.errors
  local errors = e.connect + e.read + e.write + e.status + e.timeout
  io.write(string.format("RESULT requests=%d seconds=%.3f rps=%.1f p50_ms=%.3f p99_ms=%.3f max_ms=%.3f errors=%d\n",
    summary.requests, summary.duration / 1e6, summary.requests / (summary.duration / 1e6),
    latency:percentile(50) / 1000, latency:percentile(99) / 1000, latency.max / 1000, errors))
end
