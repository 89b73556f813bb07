"""swarm_runtime.security without a network: the ACL's shape and the files it writes."""

from __future__ import annotations

import json
import stat

import pytest

from swarm_msgs import Keys
from swarm_runtime.bus import BusConfig, zenoh_config
from swarm_runtime.security import acl_config, generate_secrets, main, robot_identity

RUN = "unit"


def allowed(acl: dict, ident: str, flow: str, message: str) -> set[str]:
    """Key expressions ``ident`` is allowed ``message`` on in ``flow`` (union of its policies)."""
    subjects = {s["id"] for s in acl["subjects"] if ident in s.get("usernames", []) or ident in s.get("cert_common_names", [])}
    rules = {r["id"]: r for r in acl["rules"]}
    out: set[str] = set()
    for pol in acl["policies"]:
        if subjects & set(pol["subjects"]):
            for rid in pol["rules"]:
                r = rules[rid]
                assert r["permission"] == "allow"  # default deny, allow-only rules: no precedence puzzles
                if flow in r["flows"] and message in r["messages"]:
                    out |= set(r["key_exprs"])
    return out


@pytest.mark.parametrize("tls", [False, True])
def test_robot_rules_cover_only_its_own_keys(tls):
    k = Keys(RUN)
    acl = acl_config(RUN, range(4), tls=tls)
    assert acl["enabled"] is True and acl["default_permission"] == "deny"
    ids = [r["id"] for r in acl["rules"]]
    assert len(ids) == len(set(ids))
    for rid in range(4):
        me = robot_identity(rid)
        assert allowed(acl, me, "ingress", "put") == {k.cmd(rid), k.obs(rid)}
        assert allowed(acl, me, "ingress", "liveliness_token") == {k.alive("agent", rid)}
        assert allowed(acl, me, "egress", "put") == {k.sense(rid), k.task(rid), k.clock(), f"{k.prefix}/ctl/**"}
        assert allowed(acl, me, "ingress", "query") == {k.register()}
        for msg in ("delete", "declare_queryable", "declare_liveliness_subscriber", "liveliness_query"):
            assert allowed(acl, me, "ingress", msg) == set(), msg
        everything = set().union(*(allowed(acl, me, f, m) for f in ("ingress", "egress")
                                   for m in ("put", "declare_subscriber", "query", "reply")))
        assert not any("truth" in key for key in everything)
        other = (rid + 1) % 4
        assert not any(f"/robot/{other}/" in key for key in everything)
    # the coordinator never sees truth; the launcher sees only progress and result
    coord = set().union(*(allowed(acl, "coordinator", f, m) for f in ("ingress", "egress")
                          for m in ("put", "declare_subscriber", "query", "reply")))
    assert coord and not any("truth" in key for key in coord)
    assert allowed(acl, "launcher", "egress", "put") == {k.truth("progress"), k.truth("result")}
    assert allowed(acl, "world", "egress", "put") == {f"{k.prefix}/**"}


def test_generated_files_are_private_and_zenoh_accepts_them(tmp_path):
    sec = generate_secrets(tmp_path / "s", RUN, [0, 1, 2], tls=False)
    assert stat.S_IMODE(sec.root.stat().st_mode) == 0o700
    users = (sec.root / "users.txt").read_text().splitlines()
    names = [u.split(":", 1)[0] for u in users]
    assert names == ["router", "world", "coordinator", "launcher", "robot-0", "robot-1", "robot-2"]
    assert len({u.split(":", 1)[1] for u in users}) == len(users)  # every password differs
    for ident, path in sec.configs.items():
        assert stat.S_IMODE(path.stat().st_mode) == 0o600
        cfg = json.loads(path.read_text())
        assert cfg["transport"]["auth"]["usrpwd"]["user"] == ident
        assert ("access_control" in cfg) == (ident == "router")
        zenoh_config(BusConfig(mode="router" if ident == "router" else "client", config_file=str(path)))
    # a second run gets new passwords
    again = generate_secrets(tmp_path / "t", RUN, [0, 1, 2])
    assert (again.root / "users.txt").read_text() != (sec.root / "users.txt").read_text()
    assert sec.endpoint("10.9.8.7", 7447) == "tcp/10.9.8.7:7447"


def test_certificates_chain_to_the_run_ca(tmp_path):
    from cryptography import x509
    from cryptography.x509.oid import NameOID

    sec = generate_secrets(tmp_path / "s", RUN, [0, 1], tls=True, hosts=["127.0.0.1", "192.0.2.1", "router"])
    ca = x509.load_pem_x509_certificate((sec.root / "ca.pem").read_bytes())
    assert ca.extensions.get_extension_for_class(x509.BasicConstraints).value.ca
    for ident in ("router", "world", "robot-1"):
        cert = x509.load_pem_x509_certificate((sec.root / f"{ident}.pem").read_bytes())
        cert.verify_directly_issued_by(ca)  # raises if not signed by the run CA
        assert cert.subject.get_attributes_for_oid(NameOID.COMMON_NAME)[0].value == ident
        assert stat.S_IMODE((sec.root / f"{ident}.key").stat().st_mode) == 0o600
    router = x509.load_pem_x509_certificate((sec.root / "router.pem").read_bytes())
    san = router.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
    assert {str(a) for a in san.get_values_for_type(x509.IPAddress)} == {"127.0.0.1", "192.0.2.1"}
    assert "router" in san.get_values_for_type(x509.DNSName)
    cfg = json.loads(sec.config_for("robot-1").read_text())
    assert cfg["transport"]["link"]["tls"]["enable_mtls"] is True
    assert sec.endpoint("192.0.2.1", 7447) == "tls/192.0.2.1:7447"
    # with TLS the ACL binds each identity to its certificate too
    acl = json.loads(sec.config_for("router").read_text())["access_control"]
    subj = {s["id"]: s for s in acl["subjects"]}
    assert subj["robot-1"] == {"id": "robot-1", "usernames": ["robot-1"], "cert_common_names": ["robot-1"]}
    assert subj["router"] == {"id": "router", "cert_common_names": ["router"]}


def test_cli_writes_a_folder_and_rejects_bad_input(tmp_path, capsys):
    assert main([str(tmp_path / "x"), "--run", "demo", "--robots", "2"]) == 0
    assert (tmp_path / "x" / "robot-1.json").exists()
    assert main([str(tmp_path / "y"), "--run", "bad/run", "--robots", "2"]) == 2
    assert "--run" in capsys.readouterr().err
    with pytest.raises(ValueError, match="nobody"):
        from swarm_runtime.security import RunSecrets

        RunSecrets(root=tmp_path).config_for("nobody")
