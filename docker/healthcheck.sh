#!/usr/bin/env bash
# Healthy when the deployment on 127.0.0.1:${PORT:-8080} answers /v1/health with "ready": true (docs/http.md).
# Bash only (no curl in the image); at most 2 s.
exec 3<>"/dev/tcp/127.0.0.1/${PORT:-8080}" || exit 1
printf 'GET /v1/health HTTP/1.0\r\nHost: localhost\r\n\r\n' >&3
timeout 2 grep -q '"ready":true' <&3
