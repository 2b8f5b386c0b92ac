"""SpaceNav's web application (``spacenav serve``): REST API, background jobs, SQLite history, the UI.

    from spacenav.web import create_app, serve
    app = create_app("runs.sqlite")      # a FastAPI application
    serve(host="127.0.0.1", port=8000, db_path="runs.sqlite")

See ``docs/web-api.md``.
"""

from __future__ import annotations

from .app import MAX_REQUEST_BYTES, create_app, serve

__all__ = ["MAX_REQUEST_BYTES", "create_app", "serve"]
