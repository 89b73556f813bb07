"""Per-run credentials, TLS certificates and the access-control list (``swarm run --secure``).

DESIGN §2 says who may know what; this module makes the Zenoh routers enforce it instead of
trusting the processes. With ``--secure`` the launcher calls :func:`generate_secrets`, which
writes into ``runs/<run>/secrets/`` (mode 0700):

* ``users.txt`` — the username/password dictionary the routers check
  (``transport/auth/usrpwd/dictionary_file``; one ``user:password`` a line). Every process
  has its own random password (from :mod:`secrets`, not the run seed: credentials must not be
  predictable from a published scenario);
* with TLS, a run CA (``ca.pem``) and one certificate per identity, signed by it (mTLS:
  ``transport/link/tls/enable_mtls``); the certificate's common name is the identity, and
  the routers' certificates carry the hosts' addresses as subject alternative names;
* one Zenoh config fragment per identity, ``<identity>.json``, holding that process's
  credentials and TLS files (and, for routers, the dictionary and the ACL). Processes get
  it with ``--zenoh-config FILE``, so no password ever shows on a command line.

The ACL (:func:`acl_config`) is **default deny**. Identities: ``router`` (other hosts'
routers: everything), ``world`` (everything of its run), ``coordinator`` (observations,
tasks, its own state and the control keys — never ``truth/**``), ``launcher`` (the
progress and result under ``truth/``), and ``robot-<k>``: may put only its own ``cmd`` and
``obs``, declare only its own liveliness token, subscribe to and receive only its own
``sense`` and ``task``, the ``clock`` and the ``ctl/**`` keys, and query the ``register``
queryable. A robot therefore cannot command another robot's body, forge another robot's
observation, or read ground truth: the router drops such messages.

Identity is bound to the username (and, with TLS, to the certificate's common name as well),
so in secure runs every agent is started with its ``--robot-id``; the register queryable then
only hands out that ID.
"""

from __future__ import annotations

import datetime
import ipaddress
import json
import os
import secrets as _secrets
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Sequence

from swarm_msgs import Keys

__all__ = [
    "SecretsError",
    "RunSecrets",
    "acl_config",
    "generate_secrets",
    "robot_identity",
    "ROLE_IDENTITIES",
]

ROLE_IDENTITIES = ("router", "world", "coordinator", "launcher")


class SecretsError(ValueError):
    """A secrets folder or identity that cannot be used (names the file or identity)."""


def robot_identity(robot_id: int) -> str:
    """Username and certificate common name of robot ``robot_id``.

    >>> robot_identity(7)
    'robot-7'
    """
    return f"robot-{int(robot_id)}"


# ------------------------------------------------------------------------------ ACL
def _rule(rid: str, flow: str, messages: Sequence[str], keys: Sequence[str]) -> dict[str, Any]:
    return {"id": rid, "permission": "allow", "flows": [flow], "messages": list(messages),
            "key_exprs": list(keys)}


def _subject(sid: str, user: str, tls: bool) -> dict[str, Any]:
    s: dict[str, Any] = {"id": sid, "usernames": [user]}
    if tls:
        s["cert_common_names"] = [user]
    return s


ALL_MESSAGES = ("put", "delete", "declare_subscriber", "query", "reply", "declare_queryable",
                "liveliness_token", "declare_liveliness_subscriber", "liveliness_query")


def acl_config(run: str, robot_ids: Iterable[int], *, tls: bool = False) -> dict[str, Any]:
    """The ``access_control`` section of the routers' config for one run (default deny).

    Flows are seen from the router: ``ingress`` is what a process sends, ``egress`` what the
    router forwards to it.

    >>> acl = acl_config("demo", [0, 1])
    >>> acl["default_permission"]
    'deny'
    >>> [r["key_exprs"] for r in acl["rules"] if r["id"] == "robot-1-put"]
    [['swarm/demo/robot/1/cmd', 'swarm/demo/robot/1/obs']]
    """
    k = Keys(run)
    p = k.prefix
    rules: list[dict[str, Any]] = []
    subjects: list[dict[str, Any]] = []
    policies: list[dict[str, Any]] = []

    def grant(ident: str, its_rules: list[dict[str, Any]]) -> None:
        rules.extend(its_rules)
        if ident == "router" and tls:
            # usrpwd is one-way (only the connecting side presents a user), so a router sees the
            # router it connected to without a username; with TLS both present certificates
            subjects.append({"id": ident, "cert_common_names": [ident]})
        else:
            subjects.append(_subject(ident, ident, tls))
        policies.append({"id": f"{ident}-policy", "rules": [r["id"] for r in its_rules], "subjects": [ident]})

    # other hosts' routers carry every process's traffic
    grant("router", [_rule("router-in", "ingress", ALL_MESSAGES, ["**"]),
                     _rule("router-out", "egress", ALL_MESSAGES, ["**"])])
    # the world knows everything of its run
    grant("world", [_rule("world-in", "ingress", ALL_MESSAGES, [f"{p}/**"]),
                    _rule("world-out", "egress", ALL_MESSAGES, [f"{p}/**"])])
    # the coordinator: what agents publish, its own outputs, control — never truth
    coord_in = [k.all_obs(), k.clock(), f"{p}/ctl/**", k.task("*"), k.coord_all()]
    grant("coordinator", [
        _rule("coordinator-pub", "ingress", ["put", "declare_subscriber", "declare_queryable", "reply"],
              [k.task("*"), k.coord_all(), f"{p}/ctl/**", k.all_obs(), k.clock()]),
        _rule("coordinator-token", "ingress", ["liveliness_token"], [k.alive("coordinator", "*")]),
        _rule("coordinator-recv", "egress", ["put", "query", "declare_subscriber"], coord_in),
    ])
    # the launcher: progress and result only
    grant("launcher", [
        _rule("launcher-sub", "ingress", ["declare_subscriber"], [k.truth("progress"), k.truth("result")]),
        _rule("launcher-recv", "egress", ["put"], [k.truth("progress"), k.truth("result")]),
    ])
    # robots: shared read-only keys, then each robot's own keys
    robot_users = [robot_identity(r) for r in robot_ids]
    if robot_users:
        shared = [
            _rule("robots-shared-sub", "ingress", ["declare_subscriber"], [k.clock(), f"{p}/ctl/**"]),
            _rule("robots-shared-recv", "egress", ["put"], [k.clock(), f"{p}/ctl/**"]),
            _rule("robots-register-ask", "ingress", ["query"], [k.register()]),
            _rule("robots-register-answer", "egress", ["reply", "declare_queryable"], [k.register()]),
            # the world's and coordinator's wildcard subscriptions: without them a robot's
            # publisher learns "no subscriber" and stops sending (write-side filtering)
            _rule("robots-matching", "egress", ["declare_subscriber"], [k.all_cmd(), k.all_obs()]),
        ]
        rules.extend(shared)
        subjects.append({"id": "robots", "usernames": robot_users,
                         **({"cert_common_names": robot_users} if tls else {})})
        policies.append({"id": "robots-policy", "rules": [r["id"] for r in shared], "subjects": ["robots"]})
        for rid in robot_ids:
            ident = robot_identity(rid)
            own_out = [k.cmd(rid), k.obs(rid)]
            own_in = [k.sense(rid), k.task(rid)]
            grant(ident, [
                _rule(f"{ident}-put", "ingress", ["put"], own_out),
                _rule(f"{ident}-token", "ingress", ["liveliness_token"], [k.alive("agent", rid)]),
                _rule(f"{ident}-sub", "ingress", ["declare_subscriber"], own_in),
                _rule(f"{ident}-recv", "egress", ["put"], own_in),
            ])
    return {"enabled": True, "default_permission": "deny", "rules": rules, "subjects": subjects,
            "policies": policies}


# ------------------------------------------------------------------------------ TLS
def _new_key() -> Any:
    from cryptography.hazmat.primitives.asymmetric import ec

    return ec.generate_private_key(ec.SECP256R1())


def _write_key(key: Any, path: Path) -> None:
    from cryptography.hazmat.primitives import serialization

    pem = key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                            serialization.NoEncryption())
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "wb") as f:
        f.write(pem)


def _write_cert(cert: Any, path: Path) -> None:
    from cryptography.hazmat.primitives import serialization

    path.write_bytes(cert.public_bytes(serialization.Encoding.PEM))


def _make_ca(run: str, days: int) -> tuple[Any, Any]:
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes
    from cryptography.x509.oid import NameOID

    key = _new_key()
    name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, f"swarm run {run} CA")])
    now = datetime.datetime.now(datetime.timezone.utc)
    cert = (x509.CertificateBuilder().subject_name(name).issuer_name(name).public_key(key.public_key())
            .serial_number(x509.random_serial_number()).not_valid_before(now - datetime.timedelta(minutes=5))
            .not_valid_after(now + datetime.timedelta(days=days))
            .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
            .add_extension(x509.KeyUsage(digital_signature=True, key_cert_sign=True, crl_sign=True,
                                         content_commitment=False, key_encipherment=False,
                                         data_encipherment=False, key_agreement=False,
                                         encipher_only=False, decipher_only=False), critical=True)
            .sign(key, hashes.SHA256()))
    return key, cert


def _make_leaf(ca_key: Any, ca_cert: Any, cn: str, hosts: Sequence[str], days: int) -> tuple[Any, Any]:
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes
    from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

    key = _new_key()
    now = datetime.datetime.now(datetime.timezone.utc)
    sans: list[x509.GeneralName] = [x509.DNSName(cn)]
    for h in hosts:
        try:
            sans.append(x509.IPAddress(ipaddress.ip_address(h)))
        except ValueError:
            sans.append(x509.DNSName(h))
    cert = (x509.CertificateBuilder()
            .subject_name(x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, cn)]))
            .issuer_name(ca_cert.subject).public_key(key.public_key())
            .serial_number(x509.random_serial_number()).not_valid_before(now - datetime.timedelta(minutes=5))
            .not_valid_after(now + datetime.timedelta(days=days))
            .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
            .add_extension(x509.SubjectAlternativeName(sans), critical=False)
            .add_extension(x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH,
                                                  ExtendedKeyUsageOID.CLIENT_AUTH]), critical=False)
            .sign(ca_key, hashes.SHA256()))
    return key, cert


# ------------------------------------------------------------------------------ the folder
@dataclass
class RunSecrets:
    """Where one run's secrets live and which Zenoh config file each identity uses.

    Attributes
    ----------
    root : Path
        The secrets folder (mode 0700).
    configs : dict
        identity → path of its Zenoh config fragment (``--zenoh-config``).
    tls : bool
        Whether links are TLS (endpoints ``tls/host:port``) with mutual authentication.
    """

    root: Path
    configs: dict[str, Path] = field(default_factory=dict)
    tls: bool = False

    def config_for(self, identity: str) -> Path:
        """The config fragment of ``identity`` (``world``, ``robot-3``, ...)."""
        try:
            return self.configs[identity]
        except KeyError:
            raise SecretsError(f"{self.root}: no credentials for identity {identity!r}") from None

    def endpoint(self, host: str, port: int) -> str:
        """The Zenoh endpoint of a router at ``host:port`` for this run's link protocol."""
        return f"{'tls' if self.tls else 'tcp'}/{host}:{int(port)}"


def _write_json(path: Path, data: dict[str, Any]) -> None:
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as f:
        json.dump(data, f, indent=1)


def generate_secrets(root: Path, run: str, robot_ids: Iterable[int], *, tls: bool = False,
                     hosts: Sequence[str] = ("127.0.0.1", "localhost"), days: int = 7) -> RunSecrets:
    """Write one run's credentials, certificates, ACL and per-identity config files.

    Parameters
    ----------
    root : Path
        Folder to create (mode 0700); existing files in it are overwritten.
    run : str
        Run id (the ACL's key prefix ``swarm/<run>``).
    robot_ids : iterable of int
        The robots of the run (one identity each).
    tls : bool
        Also make a run CA and one mTLS certificate per identity.
    hosts : sequence of str
        Addresses and names the routers are reached at: the SANs of the one router
        certificate that every host's router uses (routers of further hosts connect to the
        first one with the ``router`` credentials).
    days : int
        Certificate validity in days.

    Returns
    -------
    RunSecrets
    """
    robot_ids = [int(r) for r in robot_ids]
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    os.chmod(root, 0o700)
    idents = list(ROLE_IDENTITIES) + [robot_identity(r) for r in robot_ids]
    passwords = {i: _secrets.token_urlsafe(18) for i in idents}
    dictionary = root / "users.txt"
    fd = os.open(dictionary, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write("".join(f"{i}:{pw}\n" for i, pw in passwords.items()))
    tls_files: dict[str, tuple[Path, Path]] = {}
    ca_path = root / "ca.pem"
    if tls:
        ca_key, ca_cert = _make_ca(run, days)
        _write_cert(ca_cert, ca_path)
        for ident in idents:
            key, cert = _make_leaf(ca_key, ca_cert, ident, list(hosts) if ident == "router" else [], days)
            kp, cp = root / f"{ident}.key", root / f"{ident}.pem"
            _write_key(key, kp)
            _write_cert(cert, cp)
            tls_files[ident] = (kp, cp)
    acl = acl_config(run, robot_ids, tls=tls)
    out = RunSecrets(root=root, tls=tls)
    for ident in idents:
        cfg: dict[str, Any] = {"transport": {"auth": {"usrpwd": {"user": ident, "password": passwords[ident]}}}}
        if tls:
            kp, cp = tls_files[ident]
            link: dict[str, Any] = {"root_ca_certificate": str(ca_path), "enable_mtls": True,
                                    "connect_private_key": str(kp), "connect_certificate": str(cp)}
            if ident == "router":
                link.update(listen_private_key=str(kp), listen_certificate=str(cp))
            cfg["transport"]["link"] = {"tls": link}
        if ident == "router":
            cfg["transport"]["auth"]["usrpwd"]["dictionary_file"] = str(dictionary)
            cfg["access_control"] = acl
        path = root / f"{ident}.json"
        _write_json(path, cfg)
        out.configs[ident] = path
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m swarm_runtime.security OUT --run R --robots N [--tls] [--host ADDR ...]``.

    Writes a run's secrets for a multi-host or container run; copy the folder to every host
    (each process needs only its own ``<identity>.json`` and the files it names).
    """
    import argparse
    import sys

    from swarm_msgs.keys import valid_run_id

    p = argparse.ArgumentParser(prog="python -m swarm_runtime.security",
                                description="Generate a run's credentials, ACL and (with --tls) certificates.")
    p.add_argument("out", help="folder to write (mode 0700)")
    p.add_argument("--run", required=True, help="run id (the ACL's key prefix)")
    p.add_argument("--robots", type=int, required=True, help="number of robots (IDs 0..N-1)")
    p.add_argument("--tls", action="store_true", help="also a run CA and mTLS certificates (needed across hosts)")
    p.add_argument("--host", action="append", default=[], metavar="ADDR",
                   help="address or name the routers are reached at (repeatable; 127.0.0.1 and localhost always)")
    args = p.parse_args(argv)
    if not valid_run_id(args.run):
        print(f"security: --run {args.run!r}: use letters, digits, '_' and '-' only", file=sys.stderr)
        return 2
    if not 1 <= args.robots <= 10000:
        print(f"security: --robots {args.robots}: use 1..10000", file=sys.stderr)
        return 2
    sec = generate_secrets(Path(args.out), args.run, range(args.robots), tls=args.tls,
                           hosts=["127.0.0.1", "localhost", *args.host])
    print(f"wrote {len(sec.configs)} identities to {sec.root} ({'mTLS + ' if sec.tls else ''}usrpwd + ACL)")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
