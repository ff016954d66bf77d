# Access control for docker/compose.yaml (docs/deployment.md, "Access control"): the token file as a secret.
#   AUTH_TOKENS_FILE=/etc/roadmap/tokens.txt docker-compose -f docker/compose.yaml -f docker/compose.auth.yaml up --no-build
# The file is bind-mounted: edit it in place (not by rename) and `docker kill -s HUP` the server to reread it.
services:
  server:
    environment: {AUTH_TOKENS: /run/secrets/roadmap-tokens}
    secrets: [roadmap-tokens]

secrets:
  roadmap-tokens: {file: "${AUTH_TOKENS_FILE:?set AUTH_TOKENS_FILE to the token file}"}
