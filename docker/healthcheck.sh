#!/usr/bin/env bash
# Healthy when the deployment on 127.0.0.1:${PORT:-8080} answers /v1/health with "ready": true (docs/http.md).
# Bash only (no curl in the image); at most 2 s. With AUTH_HEALTH=1 health needs a token: the first one with
# the read scope of HEALTH_TOKEN_FILE (default: AUTH_TOKENS, the server's own token file).
auth=""
if [ "${AUTH_HEALTH:-}" = 1 ]; then
  token=$(awk '!/^[[:space:]]*#/ && $3 ~ /(^|,)read(,|$)/ {print $1; exit}' "${HEALTH_TOKEN_FILE:-${AUTH_TOKENS:-}}" 2>/dev/null)
  auth="Authorization: Bearer $token\r\n"
fi
exec 3<>"/dev/tcp/127.0.0.1/${PORT:-8080}" || exit 1
printf "GET /v1/health HTTP/1.0\r\nHost: localhost\r\n$auth\r\n" >&3
timeout 2 grep -q '"ready":true' <&3
