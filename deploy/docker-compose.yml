# One corrugation server with its SQLite database on a named volume.
#
#   # make a submit token (keep TOKEN secret; only its salted hash goes in the config):
#   TOKEN=$(head -c 24 /dev/urandom | base64); SALT=$(head -c 8 /dev/urandom | od -An -tx1 | tr -d ' \n')
#   export CORRUGATION_TOKENS="submit:$SALT:$(printf '%s%s' "$SALT" "$TOKEN" | sha256sum | cut -d' ' -f1)"
#   docker compose -f deploy/docker-compose.yml up -d --build
#   curl -H "Authorization: Bearer $TOKEN" localhost:8080/v1/presets
services:
  corrugation:
    build:
      context: ..
      dockerfile: Dockerfile
    image: corrugation:latest
    ports:
      - "8080:8080"
    environment:
      CORRUGATION_TOKENS: ${CORRUGATION_TOKENS:?set CORRUGATION_TOKENS (see the comment at the top)}
      CORRUGATION_WORKERS: ${CORRUGATION_WORKERS:-2}
      CORRUGATION_SHUTDOWN_GRACE_SECS: "30"
    # A fresh named volume takes the owner of the image's /data (nonroot, 65532), so the
    # server can create its database there; a host bind mount must be writable by 65532.
    volumes:
      - corrugation-data:/data
    # Longer than the drain grace so running iterations can finish before SIGKILL.
    stop_grace_period: 40s
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "/usr/local/bin/corrugation", "healthcheck"]
      interval: 15s
      timeout: 5s
      retries: 3
      start_period: 10s
volumes:
  corrugation-data:
