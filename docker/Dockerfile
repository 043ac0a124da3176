# bikestab service image. Build from the repository root:
#   docker build -f docker/Dockerfile -t bikestab .
# The build stage runs the same commands as a developer machine (scripts/deps.sh, then the
# CMake build through scripts/build.sh), so what CI tests is what the image runs.
#
# The server listens on 0.0.0.0 inside the container, beyond loopback, so it needs a bearer
# token for its write routes (docs/SECURITY.md) and refuses to start without one. It reads it
# from /run/secrets/bikestab_token: a compose secret (docker/compose.yaml), or
#   openssl rand -hex 32 > token
#   docker run -v "$PWD/token:/run/secrets/bikestab_token:ro" -p 127.0.0.1:8080:8080 bikestab
# Reads stay public; put TLS in front (the compose file's proxy) before exposing it.

FROM debian:12 AS build
WORKDIR /src
COPY . .
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends sudo ca-certificates >/dev/null \
 && scripts/deps.sh \
 && scripts/build.sh release -DBIKESTAB_BUILD_TESTS=OFF -DBIKESTAB_BUILD_BENCHMARKS=OFF

FROM debian:12-slim
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends libcpp-httplib0.11 libnlopt-cxx0 libsqlite3-0 curl ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --create-home --uid 10001 bikestab \
 && mkdir -p /var/lib/bikestab && chown bikestab /var/lib/bikestab
COPY --from=build /src/build/release/bin/bikestab /usr/local/bin/bikestab
COPY --from=build /src/build/release/web /usr/share/bikestab/web
USER bikestab
VOLUME ["/var/lib/bikestab"]
EXPOSE 8080
HEALTHCHECK --interval=30s --timeout=3s --start-period=5s \
  CMD curl -fsS http://127.0.0.1:8080/api/v1/health || exit 1
CMD ["bikestab", "serve", "--host", "0.0.0.0", "--port", "8080", \
     "--db", "/var/lib/bikestab/bikestab.db", "--web", "/usr/share/bikestab/web", \
     "--token-file", "/run/secrets/bikestab_token"]
