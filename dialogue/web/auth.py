"""The page's own login: a page token (`--web-token` / env POLINAV_WEB_TOKEN), separate from the
robot token, which every page, API and proxy request must carry.

The page controls a robot that moves among people, so on a non-loopback address it must never be
driven by a stranger. A browser opens the page once as `/?token=T`; that answer sets an HttpOnly,
SameSite=Strict cookie (an HMAC of T, not T itself) and redirects to `/`, so the token leaves the
address bar and cross-site pages cannot ride on the cookie. Scripts send `Authorization: Bearer T`.
Every comparison is `hmac.compare_digest`.
"""
from __future__ import annotations

import hashlib
import hmac

from flask import Flask, Response, jsonify, redirect, request

COOKIE = "polinav_web"
MIN_LENGTH = 12
#: how to make a good token (quoted in the command line's refusals)
HOW_TO_MAKE = "python -c 'import secrets; print(secrets.token_urlsafe())'"


def token_problem(web_token: str | None, robot_token: str | None) -> str | None:
    """Why `web_token` cannot guard the page (None when it can)."""
    if not web_token:
        return "no page token"
    if len(web_token) < MIN_LENGTH or any(c.isspace() for c in web_token):
        return f"the page token must be at least {MIN_LENGTH} characters without spaces"
    if robot_token and hmac.compare_digest(web_token.encode(), robot_token.encode()):
        return "the page token must differ from the robot token (the browser must never hold the robot token)"
    return None


def cookie_value(web_token: str) -> str:
    """What the cookie holds: derived from the token, so the cookie store never holds the token."""
    return hmac.new(web_token.encode(), b"polinav-web-session", hashlib.sha256).hexdigest()


def _unauthorized() -> Response:
    response = jsonify({"error": {"code": "unauthorized", "field": None, "message":
                        "This page needs its token: open it once as /?token=<page token> "
                        "(or send 'Authorization: Bearer <page token>')."}})
    response.status_code = 401
    response.headers["WWW-Authenticate"] = 'Bearer realm="polinav-web"'
    return response


def _same(given: str, expected: str) -> bool:
    return hmac.compare_digest(given.encode("utf-8", "replace"), expected.encode())


def require_page_token(app: Flask, web_token: str) -> None:
    """Gate every request of `app` on the page token (header, cookie, or `?token=` on the page)."""
    expected_header = f"Bearer {web_token}"
    expected_cookie = cookie_value(web_token)

    @app.before_request
    def _check_page_token():
        if _same(request.headers.get("Authorization", ""), expected_header):
            return None
        if _same(request.cookies.get(COOKIE, ""), expected_cookie):
            return None
        offered = request.args.get("token")
        if offered is not None and request.method == "GET" and request.path == "/" and _same(offered, web_token):
            response = redirect("/", code=303)
            response.set_cookie(COOKIE, expected_cookie, httponly=True, samesite="Strict", path="/",
                                secure=request.is_secure)
            response.headers["Cache-Control"] = "no-store"
            response.headers["Referrer-Policy"] = "no-referrer"
            return response
        return _unauthorized()
