"""`python -m dialogue.web --server URL [--host 127.0.0.1] [--port 8000]`: the operator's page.

Loads the dialogue models (as `python -m dialogue` does), then serves the page with waitress
and prints its address. The robot token comes from `--token` or env POLINAV_TOKEN and is only
used here, by the proxy. The page has no login of its own: it listens on loopback unless
`--public` is given.
"""
from __future__ import annotations

import argparse
import ipaddress
import os
import signal
import socket
import sys

DEFAULT_SERVER = "http://127.0.0.1:5000/api/v1"


def _loopback(host: str) -> bool:
    """Every address `host` resolves to is a loopback one (a name that does not resolve is not)."""
    try:
        infos = socket.getaddrinfo(host, None)
    except (socket.gaierror, UnicodeError):
        return False
    return bool(infos) and all(ipaddress.ip_address(info[4][0].split("%")[0]).is_loopback for info in infos)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m dialogue.web", description=__doc__.split("\n")[0])
    p.add_argument("--server", default=DEFAULT_SERVER, help=f"robot API base URL (default {DEFAULT_SERVER})")
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=8000)
    p.add_argument("--token", default=None, help="robot API token (default: env POLINAV_TOKEN)")
    p.add_argument("--seed", type=int, default=0, help="seed of the response variants")
    p.add_argument("--log", default=None, help="interaction log of the chat (JSON lines; one file per visitor)")
    p.add_argument("--no-chat", action="store_true", help="operator page only (no dialogue models loaded)")
    p.add_argument("--public", action="store_true", help="allow a non-loopback --host (the page has no login)")
    p.add_argument("--threads", type=int, default=8)
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    if not 0 < args.port < 65536:
        print(f"polinav web: --port must be 1..65535, got {args.port}", file=sys.stderr)
        return 2
    if not _loopback(args.host) and not args.public:
        print(f"polinav web: refusing to listen on {args.host}: the page controls the robot and has no login; "
              "use 127.0.0.1 (or --public if the network is yours)", file=sys.stderr)
        return 2
    if not args.server.startswith(("http://", "https://")):
        print(f"polinav web: --server must be an http(s) URL like {DEFAULT_SERVER}, got {args.server!r}",
              file=sys.stderr)
        return 2
    with socket.socket(socket.AF_INET6 if ":" in args.host else socket.AF_INET) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((args.host, args.port))
        except OSError as exc:
            print(f"polinav web: cannot listen on {args.host}:{args.port}: {exc.strerror or exc}", file=sys.stderr)
            return 2
    token = args.token or os.environ.get("POLINAV_TOKEN") or None

    from dialogue.web.app import create_web_app
    from dialogue.web.chat import ChatHub
    hub = None
    if not args.no_chat:
        print("Loading the dialogue models ...", file=sys.stderr, flush=True)
        hub = ChatHub(args.server, token, seed=args.seed, log=args.log)
        if not hub.start():
            print(f"polinav web: {hub.error}; the page runs without the chat", file=sys.stderr, flush=True)
    app = create_web_app(args.server, token, hub)

    from waitress import create_server
    server = create_server(app, host=args.host, port=args.port, threads=args.threads, ident="polinav-web")

    def _terminate(signum, _frame):
        server.close()
        raise SystemExit(0)

    signal.signal(signal.SIGTERM, _terminate)
    host = f"[{args.host}]" if ":" in args.host else args.host
    print(f"polinav web page on http://{host}:{args.port}/ (robot server {args.server})", flush=True)
    try:
        server.run()
    except (KeyboardInterrupt, SystemExit):
        pass
    finally:
        if hub is not None:
            hub.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
