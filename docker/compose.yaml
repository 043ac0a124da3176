# The production stack: nginx (docker/nginx/) in front of bikestab (docker/Dockerfile).
#   mkdir -p docker/secrets && head -c 32 /dev/urandom | base64 > docker/secrets/bikestab_token
#   BIKESTAB_PUBLIC_HOST=bikestab.example.org docker compose -f docker/compose.yaml up --build -d
# docs/DEPLOY.md: the token, the public name, TLS, and why each proxy limit is what it is.
name: bikestab

services:
  bikestab:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    # Only nginx reaches it: no published port, listening on the compose network.
    expose:
      - "8080"
    command:
      - bikestab
      - serve
      - --host
      - 0.0.0.0
      - --port
      - "8080"
      - --db
      - /var/lib/bikestab/bikestab.db
      - --web
      - /usr/share/bikestab/web
      - --token-file
      - /run/secrets/bikestab_token
      # The name clients use (nginx passes the client's Host on); the loopback names, which the
      # image's HEALTHCHECK uses, are always allowed.
      - --allow-host
      - ${BIKESTAB_PUBLIC_HOST:-localhost}
    secrets:
      - bikestab_token
    volumes:
      - bikestab-data:/var/lib/bikestab
    networks:
      - backend
    restart: unless-stopped

  nginx:
    build:
      context: ..
      dockerfile: docker/nginx/Dockerfile
    ports:
      - "8080:8080"
      # TLS (docs/DEPLOY.md): publish 443 and mount the certificate, then uncomment the TLS
      # lines of docker/nginx/nginx.conf.
      # - "443:443"
    # volumes:
    #   - ./tls:/etc/nginx/tls:ro
    ulimits:
      nofile: 20000  # worker_rlimit_nofile
    depends_on:
      bikestab:
        condition: service_healthy
    networks:
      - backend
    restart: unless-stopped

networks:
  backend:

volumes:
  bikestab-data:

secrets:
  bikestab_token:
    file: ./secrets/bikestab_token  # not in git (.gitignore); docs/DEPLOY.md says how to make it
