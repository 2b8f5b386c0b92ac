"""Keeping strangers out: the access token, the security headers and the loopback rule of ``spacenav serve``.

- :class:`BearerToken`: with a token set, every ``/api`` request needs ``Authorization: Bearer <token>``
  (401 JSON otherwise); the page, its assets and the API docs load without it (the UI asks for the
  token and sends it with every request).
- :class:`SecurityHeaders`: a strict Content-Security-Policy on every answer (the page may run only
  its own files and the one inline import map, by its hash), a looser one for the ``/docs`` and
  ``/redoc`` pages (their inline scripts by hash, inline styles), and ``nosniff``, no framing, no
  referrer everywhere. No CORS header is ever sent: other origins cannot read the API.
- :func:`check_exposure`: a server bound to an address other than loopback needs a token.
"""

from __future__ import annotations

import base64
import hashlib
import hmac
import ipaddress
import re
from collections.abc import Iterable

from starlette.datastructures import Headers, MutableHeaders
from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from ..errors import SpaceNavError

#: The environment variable ``spacenav serve`` reads the token from (``--token`` wins).
TOKEN_ENV = "SPACENAV_TOKEN"
#: Paths of the API docs pages (fastapi-offline's Swagger UI and ReDoc; their assets get the page policy).
DOCS_PAGES = ("/docs", "/redoc")

_INLINE_SCRIPT = re.compile(r"<script\b(?P<attrs>[^>]*)>(?P<body>.*?)</script>", re.DOTALL | re.IGNORECASE)
_COMMON_HEADERS = {
    "X-Content-Type-Options": "nosniff",
    "X-Frame-Options": "DENY",
    "Referrer-Policy": "no-referrer",
}


def is_loopback(host: str) -> bool:
    """Whether ``host`` (an address or ``localhost``) can only be reached from this machine."""
    if host.strip().lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:  # a host name: it may resolve to anything
        return False


def check_exposure(host: str, token: str | None) -> None:
    """Refuse (SpaceNavError naming ``--host``) to serve on a non-loopback address without a token,
    and refuse an empty or blank token."""
    if token is not None and (not token or token != token.strip() or any(c.isspace() for c in token)):
        raise SpaceNavError("the token must be a non-empty string without spaces", field="--token", has_value=False)
    if token is None and not is_loopback(host):
        raise SpaceNavError(f"serving beyond this machine needs an access token: give --token or set {TOKEN_ENV}",
                            field="--host", value=host)


def inline_script_hashes(html: str) -> list[str]:
    """The CSP sources (``'sha256-…'``) of the inline ``<script>`` elements of a page (those without
    ``src``), so that a policy allows exactly them."""
    return ["'sha256-" + base64.b64encode(hashlib.sha256(m["body"].encode()).digest()).decode() + "'"
            for m in _INLINE_SCRIPT.finditer(html) if "src=" not in m["attrs"].lower()]


def page_policy(script_hashes: Iterable[str] = ()) -> str:
    """The Content-Security-Policy of the UI and of every API answer: only this server's own files;
    ``script_hashes``: the page's inline scripts allowed (its import map); ``data:`` images (the
    favicon, canvas exports)."""
    scripts = " ".join(("'self'", *script_hashes))
    return (f"default-src 'self'; script-src {scripts}; style-src 'self'; img-src 'self' data:; "
            "connect-src 'self'; object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'")


def docs_policy(script_hashes: Iterable[str] = ()) -> str:
    """The policy of the /docs and /redoc pages: their inline scripts by hash, and inline styles
    (Swagger UI and ReDoc set them at run time); ReDoc's search runs in a blob: worker."""
    scripts = " ".join(("'self'", *script_hashes))
    return (f"default-src 'self'; script-src {scripts}; style-src 'self' 'unsafe-inline'; img-src 'self' data:; "
            "connect-src 'self'; worker-src 'self' blob:; object-src 'none'; base-uri 'none'; "
            "form-action 'self'; frame-ancestors 'none'")


class SecurityHeaders:
    """ASGI middleware: the security headers on every HTTP answer; ``page_csp`` everywhere but the
    API docs, whose HTML answers are read to allow their inline scripts by hash (:func:`docs_policy`)."""

    def __init__(self, app: ASGIApp, page_csp: str) -> None:
        self.app = app
        self.page_csp = page_csp

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        if scope["path"].startswith(DOCS_PAGES):
            await self._docs_page(scope, receive, send)
            return

        async def with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = MutableHeaders(scope=message)
                headers.update(_COMMON_HEADERS)
                headers["Content-Security-Policy"] = self.page_csp
            await send(message)

        await self.app(scope, receive, with_headers)

    async def _docs_page(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Buffer the (small) docs page, then send it with the hashes of its inline scripts allowed."""
        start: Message | None = None
        body = bytearray()

        async def collect(message: Message) -> None:
            nonlocal start
            if message["type"] == "http.response.start":
                start = message
                return
            if message["type"] == "http.response.body":
                body.extend(message.get("body", b""))
                if not message.get("more_body", False):
                    assert start is not None
                    headers = MutableHeaders(scope=start)
                    headers.update(_COMMON_HEADERS)
                    html = body.decode("utf-8", errors="replace")
                    headers["Content-Security-Policy"] = docs_policy(inline_script_hashes(html))
                    await send(start)
                    await send({"type": "http.response.body", "body": bytes(body)})
                return
            await send(message)

        await self.app(scope, receive, collect)


class BearerToken:
    """ASGI middleware: every ``/api`` request must carry ``Authorization: Bearer <token>`` (compared
    in constant time); 401 JSON with ``WWW-Authenticate: Bearer`` otherwise."""

    def __init__(self, app: ASGIApp, token: str) -> None:
        self.app = app
        self.expected = f"Bearer {token}".encode()

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http" and (scope["path"] == "/api" or scope["path"].startswith("/api/")):
            given = Headers(scope=scope).get("authorization", "").encode()
            if not hmac.compare_digest(given, self.expected):
                reason = "wrong access token" if given else "this server needs its access token"
                answer = JSONResponse({"detail": f"{reason}: send the header 'Authorization: Bearer <token>'"},
                                      status_code=401, headers={"WWW-Authenticate": "Bearer"})
                await answer(scope, receive, send)
                return
        await self.app(scope, receive, send)
