"""The web side: one page, its static files, a websocket of frames and commands (Starlette + uvicorn).

Security: the server binds 127.0.0.1 unless told otherwise; Host headers must name this server (no
DNS rebinding); a websocket from a page of another origin is refused; every message is validated by
`protocol.parse`; a command reaches the simulation only as `Simulation.command(...)` arguments.
"""

from __future__ import annotations

import asyncio
import json
import socket
import threading
from importlib import resources
from pathlib import Path
from urllib.parse import urlsplit

from starlette.applications import Starlette
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocket, WebSocketDisconnect

from ..errors import UserError
from . import protocol
from .sources import Source

STATIC = Path(str(resources.files("oodsim.viewer") / "static"))
REPLY_TIMEOUT_S = 5.0
LOOPBACK_NAMES = ("127.0.0.1", "localhost", "::1", "[::1]")


def _csp(host: str) -> str:
    return ("default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
            f"connect-src 'self' ws://{host} wss://{host}; object-src 'none'; base-uri 'none'; frame-ancestors 'none'")


def _same_origin(ws: WebSocket) -> bool:
    """A browser's websocket must come from our own page (Origin host:port = Host); tools send no Origin."""
    origin = ws.headers.get("origin")
    if origin is None:
        return True
    parts = urlsplit(origin)
    return parts.netloc != "" and parts.netloc.lower() == ws.headers.get("host", "").lower()


# how a websocket reports a browser that has gone (closed, killed, reset): not a fault
GONE = (WebSocketDisconnect, ConnectionError, RuntimeError)


async def _close(ws: WebSocket) -> None:
    try:
        await ws.close(code=1011)
    except Exception:  # already closed or half-gone: nothing more to do for it
        pass


def create_app(source: Source, allowed_hosts=None) -> Starlette:
    """The Starlette app serving `source` (which the caller starts and stops)."""
    hub = source.hub

    async def index(request):
        resp = FileResponse(STATIC / "index.html", media_type="text/html")
        resp.headers["Content-Security-Policy"] = _csp(request.headers.get("host", "127.0.0.1"))
        resp.headers["X-Content-Type-Options"] = "nosniff"
        resp.headers["Cache-Control"] = "no-store"
        return resp

    async def api_world(request):
        return JSONResponse(hub.world)

    async def api_frame(request):
        return JSONResponse(hub.frame or {})

    async def favicon(request):
        return Response(status_code=204)

    async def sender(ws: WebSocket, client) -> None:
        try:
            while True:
                await client.wake.wait()
                client.wake.clear()
                msg = hub.take(client)
                if msg is not None:
                    await ws.send_text(json.dumps(msg, separators=(",", ":")))
        except GONE:  # the browser went away mid-frame: the receiving side unregisters it
            pass
        except Exception as exc:  # a fault of this client's connection: logged, the others go on
            source.faults.record("websocket client", exc, source.sim_time)
            await _close(ws)

    async def reply(ws: WebSocket, msg: dict) -> None:
        try:
            await ws.send_text(json.dumps(msg, separators=(",", ":")))
        except GONE:
            pass

    async def ws_endpoint(ws: WebSocket):
        if not _same_origin(ws):
            await ws.close(code=1008)
            return
        await ws.accept()
        await ws.send_text(json.dumps(hub.world))
        client = hub.register(asyncio.get_running_loop())
        task = asyncio.create_task(sender(ws, client))
        try:
            while True:
                msg = await ws.receive()
                if msg["type"] == "websocket.disconnect":
                    break
                text = msg.get("text")
                raw = text if text is not None else msg.get("bytes")
                try:
                    cmd = protocol.parse(raw)
                except UserError as exc:  # malformed: counted, answered, dropped
                    source.rejected += 1
                    await reply(ws, {"type": "error", "error": str(exc)})
                    continue
                try:
                    result = await asyncio.wait_for(asyncio.wrap_future(source.submit(cmd)), REPLY_TIMEOUT_S)
                    await reply(ws, {"type": "ack", "cmd": cmd["cmd"], **result})
                except UserError as exc:
                    await reply(ws, {"type": "error", "cmd": cmd["cmd"], "error": str(exc)})
                except asyncio.TimeoutError:
                    await reply(ws, {"type": "error", "cmd": cmd["cmd"], "error": "the simulation did not answer in time"})
        except GONE:
            pass
        except Exception as exc:  # a fault of this client's connection: logged, the others go on
            source.faults.record("websocket client", exc, source.sim_time)
            await _close(ws)
        finally:
            task.cancel()
            hub.unregister(client)  # the simulation goes on without this browser

    routes = [
        Route("/", index),
        Route("/favicon.ico", favicon),
        Route("/api/world", api_world),
        Route("/api/frame", api_frame),
        WebSocketRoute("/ws", ws_endpoint),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    middleware = [Middleware(TrustedHostMiddleware, allowed_hosts=list(allowed_hosts or ["*"]))]
    return Starlette(routes=routes, middleware=middleware)


def allowed_hosts_for(host: str) -> list[str]:
    """Host headers to accept: loopback names, plus the bound address; anything when bound to all."""
    if host in ("0.0.0.0", "::", ""):
        return ["*"]
    return sorted({*LOOPBACK_NAMES, host})


def bind(host: str, port: int) -> socket.socket:
    """A listening TCP socket (port 0 picks a free one); a clear UserError when it is taken."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        raise UserError(f"--host {host} --port {port}: cannot listen there ({exc.strerror or exc})") from None
    sock.listen(64)
    sock.setblocking(False)
    return sock


class ViewerServer:
    """uvicorn serving create_app(source) on a socket, in this thread (`run`) or a background one (`start`)."""

    def __init__(self, source: Source, host: str = "127.0.0.1", port: int = 8000, log_level: str = "warning"):
        import uvicorn

        self.source = source
        self.sock = bind(host, port)
        self.host, self.port = self.sock.getsockname()[:2]
        app = create_app(source, allowed_hosts_for(host))
        self.server = uvicorn.Server(uvicorn.Config(app, log_level=log_level, ws="websockets-sansio",
                                                    lifespan="off", ws_max_size=protocol.MAX_MESSAGE_BYTES * 4))
        self._thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/"

    def run(self) -> None:
        """Serve until Ctrl-C (blocking)."""
        self.server.run(sockets=[self.sock])

    def start(self) -> "ViewerServer":
        self._thread = threading.Thread(target=self.run, name="oodsim-viewer-http", daemon=True)
        self._thread.start()
        import time

        for _ in range(200):
            if self.server.started:
                break
            time.sleep(0.025)
        return self

    def stop(self) -> None:
        self.server.should_exit = True
        if self._thread is not None:
            self._thread.join(5.0)
        self.sock.close()
