"""Which MLflow store a ``vip-sweep`` command works on: ``--store DIR`` / ``$VIP_STORE``
(SQLite ``DIR/mlflow.db``), ``--tracking-uri`` / ``$MLFLOW_TRACKING_URI``; and the check
that a read-only command's store exists (it must not create one)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import click

from sweep import tracking


def store_path(store) -> Path:
    return Path(store or os.environ.get("VIP_STORE") or ".").resolve()


def tracking_uri_of(uri, store) -> str:
    return (
        uri
        or os.environ.get("MLFLOW_TRACKING_URI")
        or tracking.default_tracking_uri(store_path(store))
    )


def local_store_path(uri: str) -> Path | None:
    """The file or directory a local tracking URI names (None for a server or a database)."""
    if uri.startswith("sqlite:"):
        rest = uri[len("sqlite:") :].split("?", 1)[0]
        if not rest.startswith("///") or rest == "///:memory:" or rest == "//":
            return None
        return Path(rest[3:]).resolve()  # sqlite:///rel.db or sqlite:////abs.db
    if uri.startswith("file:"):
        return Path(uri[len("file:") :].removeprefix("//")).resolve()
    if "://" not in uri:
        return Path(uri).resolve()
    return None


def existing_store(tracking_uri, store) -> str:
    """The tracking URI of a store that must exist already; exit 2 without creating it if
    not. For the read-only commands (status, compare, report, ui): MLflow would create an
    empty SQLite file on first contact. A server URI is not checked here (the client says
    so if it is unreachable)."""
    uri = tracking_uri_of(tracking_uri, store)
    path = local_store_path(uri)
    if path is not None and not path.exists():
        where = "no such directory" if not path.parent.exists() else "no such file"
        click.echo(
            f"vip-sweep: no MLflow store at {path} ({where}); run `vip-sweep run` first, "
            "or pass --store DIR / --tracking-uri URI of an existing store",
            err=True,
        )
        sys.exit(2)
    return uri


uri_option = click.option(
    "--tracking-uri",
    default=None,
    help="MLflow tracking URI (default: $MLFLOW_TRACKING_URI, else sqlite in --store).",
)
store_option = click.option(
    "--store",
    default=None,
    help="Directory of the default store: mlflow.db, mlruns/, outputs/ (default: $VIP_STORE or .).",
)


def store_for_reading(store, tracking_uri) -> Path | None:
    """The store directory for a read-only command that reads files beside the database
    (report, figure6, slim, relocate); exits 2 through :func:`existing_store` if the store
    does not exist. ``None`` when the store is a server given by URI."""
    existing_store(tracking_uri, store)
    if tracking_uri or os.environ.get("MLFLOW_TRACKING_URI"):
        return None if store is None else store_path(store)
    return store_path(store)
