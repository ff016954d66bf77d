"""HTTP/1.1 over raw loopback sockets, for the tests and the benchmarks (scripts/load_bench.py): requests written
byte by byte (nothing normalised by a client library), answers read until the server closes or the body is whole.
Needs no build: it reads no environment."""
import json
import re
import socket
import time


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(what, condition, timeout, every=0.05):
    """condition()'s first true value, polled until `timeout` seconds pass; AssertionError naming `what` after."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() >= deadline:
            raise AssertionError("timed out after %g s waiting for %s" % (timeout, what))
        time.sleep(every)


def parse_head(head):
    """(status, headers with lower-case names) of a response's head."""
    lines = head.decode("latin-1").split("\r\n")
    headers = {}
    for line in lines[1:]:
        k, _, v = line.partition(":")
        headers[k.strip().lower()] = v.strip()
    return int(lines[0].split()[1]), headers


def raw(port, data, timeout=30):
    """Sends raw bytes, returns (status, headers dict, body bytes); reads until the server closes."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        try:
            s.sendall(data)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the server may answer and close before reading a refused body
        chunks = []
        while True:
            try:
                b = s.recv(65536)
            except ConnectionResetError:
                break
            if not b:
                break
            chunks.append(b)
            head, sep, body = b"".join(chunks).partition(b"\r\n\r\n")
            if sep:
                m = re.search(rb"(?i)content-length:\s*(\d+)", head)
                if m and len(body) >= int(m.group(1)):
                    break
    head, _, body = b"".join(chunks).partition(b"\r\n\r\n")
    status, headers = parse_head(head)
    return status, headers, body


def request(port, method, path, body=None, content_type="application/json", extra_headers=None, timeout=30):
    """One request on its own connection; a dict or list body is sent as JSON. Returns (status, headers, body)."""
    if isinstance(body, (dict, list)):
        body = json.dumps(body).encode()
    body = body or b""
    head = "%s %s HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n" % (method, path)
    if method in ("POST", "PUT"):
        if content_type:
            head += "Content-Type: %s\r\n" % content_type
        head += "Content-Length: %d\r\n" % len(body)
    for k, v in (extra_headers or {}).items():
        head += "%s: %s\r\n" % (k, v)
    return raw(port, head.encode() + b"\r\n" + body, timeout)


def request_json(port, method, path, body=None, **kw):
    status, headers, data = request(port, method, path, body, **kw)
    return status, headers, json.loads(data) if data else None
