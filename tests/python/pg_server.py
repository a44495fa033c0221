"""A throw-away PostgreSQL server for tests: initdb in a temporary folder, pg_ctl start on a
free loopback port, stop and delete afterwards.

PostgreSQL refuses to run as root; as root the server runs as the Debian package's unprivileged
`postgres` user (runuser), in a folder that user owns. Its superuser is always named "kf"
(initdb -U), authenticated by trust on loopback only, with fsync off: nothing here must survive.
"""
from __future__ import annotations

import glob
import os
import pwd
import shutil
import socket
import subprocess
import tempfile
from pathlib import Path


class PostgresUnavailable(RuntimeError):
    pass


def _tool(name: str) -> str:
    found = shutil.which(name) or next(iter(sorted(glob.glob(
        f"/usr/lib/postgresql/*/bin/{name}"), reverse=True)), None)
    if not found:
        raise PostgresUnavailable(f"PostgreSQL's {name} not found (Debian package postgresql; "
                                  f"scripts/setup.sh installs it)")
    return found


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class PostgresServer:
    def __init__(self):
        self.initdb, self.pg_ctl = _tool("initdb"), _tool("pg_ctl")
        self.as_user = None
        if os.geteuid() == 0:
            try:
                self.as_user = pwd.getpwnam("postgres")
            except KeyError:
                raise PostgresUnavailable("running as root and there is no 'postgres' user to "
                                          "run the server as") from None
        self.root = Path(tempfile.mkdtemp(prefix="kf-pg-"))
        self.data, self.log = self.root / "data", self.root / "server.log"
        self.port = _free_port()

    @property
    def url(self) -> str:
        return f"postgresql://kf@127.0.0.1:{self.port}/postgres"

    def _run(self, *cmd: str) -> subprocess.CompletedProcess:
        if self.as_user is not None:
            cmd = ("runuser", "-u", self.as_user.pw_name, "--", *cmd)
        return subprocess.run(cmd, capture_output=True, text=True, timeout=120)

    def start(self) -> "PostgresServer":
        if self.as_user is not None:
            os.chmod(self.root, 0o755)
            os.chown(self.root, self.as_user.pw_uid, self.as_user.pw_gid)
        steps = [
            (self.initdb, "-D", str(self.data), "-U", "kf", "--auth=trust", "--no-sync",
             "-E", "UTF8", "--locale=C"),
            (self.pg_ctl, "-D", str(self.data), "-l", str(self.log), "-w", "-t", "60", "-o",
             f"-p {self.port} -k {self.root} -c listen_addresses=127.0.0.1 -c fsync=off "
             f"-c synchronous_commit=off -c full_page_writes=off", "start"),
        ]
        for cmd in steps:
            done = self._run(*cmd)
            if done.returncode != 0:
                log = self.log.read_text() if self.log.exists() else ""
                self.stop()
                raise PostgresUnavailable(f"{' '.join(cmd[:1])} failed: {done.stderr}{log}")
        return self

    def stop(self) -> None:
        if (self.data / "postmaster.pid").exists():
            self._run(self.pg_ctl, "-D", str(self.data), "-m", "immediate", "-w", "stop")
        shutil.rmtree(self.root, ignore_errors=True)
