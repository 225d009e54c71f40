# nginx, the gRPC load balancer of deploy/docker-compose.scale.yml: Debian's
# own nginx package on the same debian:bookworm base as the server image,
# built here instead of pulled (compose builds it: `up --build`).
#
#   docker build -t circumplex-nginx deploy/nginx
#   podman build -t circumplex-nginx deploy/nginx
#
# It behaves like the official nginx image where compose relies on it: at
# start, /etc/nginx/templates/*.template are rendered into /etc/nginx/conf.d/
# (here with only the CIRCUMPLEX_* environment variables substituted, so
# nginx's own $variables stay), and the logs go to the container's output.
# The repository's template is built in and compose mounts it over.

FROM debian:bookworm
# policy-rc.d: the package's postinst must not start nginx inside the build.
# Debian's stock site (port 80) goes; manuals and documentation other than
# the copyright notices are not unpacked.
RUN printf '#!/bin/sh\nexit 101\n' > /usr/sbin/policy-rc.d && chmod 755 /usr/sbin/policy-rc.d \
 && printf '%s\n' 'path-exclude=/usr/share/doc/*' 'path-include=/usr/share/doc/*/copyright' \
      'path-exclude=/usr/share/man/*' 'path-exclude=/usr/share/info/*' \
      > /etc/dpkg/dpkg.cfg.d/circumplex-nodoc \
 && apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends nginx gettext-base \
 && apt-get clean && rm -rf /var/lib/apt/lists/* \
 && rm -f /etc/nginx/sites-enabled/default \
 && ln -sf /dev/stdout /var/log/nginx/access.log && ln -sf /dev/stderr /var/log/nginx/error.log \
 && mkdir -p /etc/nginx/templates
COPY circumplex.conf.template /etc/nginx/templates/circumplex.conf.template
COPY render-templates /usr/local/bin/render-templates
EXPOSE 50051
# nginx's graceful stop: workers finish the requests they have, then exit.
STOPSIGNAL SIGQUIT
ENTRYPOINT ["/usr/local/bin/render-templates"]
CMD ["nginx", "-g", "daemon off;"]
