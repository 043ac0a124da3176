# docker compose -f docker/compose.yaml up --build
services:
  bikestab:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - bikestab-data:/var/lib/bikestab
    restart: unless-stopped
volumes:
  bikestab-data:
