# The reverse proxy of docker/compose.yaml: Debian 12's nginx with docker/nginx/nginx.conf
# (the file tests/proxy/ runs in front of a real bikestab). Build from the repository root:
#   docker build -f docker/nginx/Dockerfile -t bikestab-nginx .
FROM debian:12-slim
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends nginx \
 && rm -rf /var/lib/apt/lists/* \
 && rm -f /etc/nginx/sites-enabled/default
# (nginx -t needs the upstream name "bikestab" to resolve: it runs when the stack starts.)
COPY docker/nginx/nginx.conf /etc/nginx/nginx.conf
EXPOSE 8080
STOPSIGNAL SIGQUIT
CMD ["nginx", "-g", "daemon off;"]
