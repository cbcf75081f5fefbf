"""A development certificate authority and per-service certificates, for trying mTLS on one
machine (``shopfloor certs init DIR``). Each certificate's common name is the identity the
router's access control matches (``cert_common_names``). Not for production: keep a real
CA's keys off the machines the services run on."""

from __future__ import annotations

import datetime as dt
import ipaddress
import os
from pathlib import Path

#: The identities of a deployment besides the plant's operators: the router, the services,
#: and a human console that may approve.
SERVICE_IDENTITIES = ("router", "twin", "observer", "recorder", "manager", "summarizer", "console")


def _write_key(path: Path, key) -> None:
    from cryptography.hazmat.primitives import serialization

    data = key.private_bytes(
        serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8, serialization.NoEncryption()
    )
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "wb") as f:
        f.write(data)


def _ca(out: Path, days: int):
    """The development CA in ``out`` (``ca.pem`` / ``ca.key``), made if missing."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import NameOID

    out.mkdir(parents=True, exist_ok=True)
    now = dt.datetime.now(dt.UTC)
    ca_pem, ca_key_path = out / "ca.pem", out / "ca.key"
    if ca_pem.exists() and ca_key_path.exists():
        loaded = serialization.load_pem_private_key(ca_key_path.read_bytes(), None)
        if not isinstance(loaded, ec.EllipticCurvePrivateKey):
            raise ValueError(f"{ca_key_path}: not the EC key `shopfloor certs init` writes")
        return x509.load_pem_x509_certificate(ca_pem.read_bytes()), loaded
    ca_key = ec.generate_private_key(ec.SECP256R1())
    name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "shopfloor development CA")])
    ca = (
        x509.CertificateBuilder()
        .subject_name(name)
        .issuer_name(name)
        .public_key(ca_key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - dt.timedelta(minutes=5))
        .not_valid_after(now + dt.timedelta(days=days))
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .add_extension(x509.KeyUsage(True, False, False, False, False, True, True, False, False), critical=True)
        .sign(ca_key, hashes.SHA256())
    )
    _write_key(ca_key_path, ca_key)
    ca_pem.write_bytes(ca.public_bytes(serialization.Encoding.PEM))
    return ca, ca_key


def _sans(hosts: tuple[str, ...]) -> list:
    from cryptography import x509

    sans: list[x509.GeneralName] = []
    for h in hosts:
        try:
            sans.append(x509.IPAddress(ipaddress.ip_address(h)))
        except ValueError:
            sans.append(x509.DNSName(h))
    return sans


def _leaf(ca, ca_key, name: str, public_key, sans: list, days: int, usage=None):
    """A certificate for ``name`` (CN) signed by the development CA, for server and client use."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes
    from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

    now = dt.datetime.now(dt.UTC)
    builder = (
        x509.CertificateBuilder()
        .subject_name(x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, name)]))
        .issuer_name(ca.subject)
        .public_key(public_key)
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - dt.timedelta(minutes=5))
        .not_valid_after(now + dt.timedelta(days=days))
        .add_extension(x509.SubjectAlternativeName(sans), critical=False)
        .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
        .add_extension(
            x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH, ExtendedKeyUsageOID.CLIENT_AUTH]), critical=False
        )
    )
    if usage is not None:
        builder = builder.add_extension(usage, critical=True)
    return builder.sign(ca_key, hashes.SHA256())


def init_ca(
    out: Path, names: list[str], days: int = 365, hosts: tuple[str, ...] = ("localhost", "127.0.0.1")
) -> dict[str, Path]:
    """Write ``ca.pem`` / ``ca.key`` and ``<name>.pem`` / ``<name>.key`` for every name (CN =
    name; subject alternative names ``hosts``, so any of them may listen). Keeps an existing
    CA. Returns name → certificate path."""
    from cryptography.hazmat.primitives import serialization
    from cryptography.hazmat.primitives.asymmetric import ec

    ca, ca_key = _ca(out, days)
    sans = _sans(hosts)
    made = {}
    for n in names:
        key = ec.generate_private_key(ec.SECP256R1())
        cert = _leaf(ca, ca_key, n, key.public_key(), sans, days)
        _write_key(out / f"{n}.key", key)
        (out / f"{n}.pem").write_bytes(cert.public_bytes(serialization.Encoding.PEM))
        made[n] = out / f"{n}.pem"
    return made


#: Where ``init_opcua`` writes (under the CA's folder).
OPCUA_DIR = "opcua"


def opcua_uri(name: str) -> str:
    """The application URI of an OPC UA application certificate ``init_opcua`` issues."""
    return f"urn:shopfloor:{name}"


def init_opcua(
    out: Path, names: list[str], days: int = 365, hosts: tuple[str, ...] = ("localhost", "127.0.0.1")
) -> dict[str, tuple[Path, Path]]:
    """OPC UA application instance certificates from the same development CA as the bus (made
    if missing): RSA 2048 (Basic256Sha256 needs RSA; the bus's certificates are EC), the
    application URI :func:`opcua_uri` and ``hosts`` as subject alternative names, for server and
    client use. Writes ``opcua/<name>.der`` and its key ``opcua/<name>.pem`` (mode 0600); a server
    given ``--opcua-trusted`` a folder holding ``ca.pem`` accepts every client the CA issued.
    Returns name → (certificate, key)."""
    from cryptography import x509
    from cryptography.hazmat.primitives import serialization
    from cryptography.hazmat.primitives.asymmetric import rsa

    ca, ca_key = _ca(out, days)
    folder = out / OPCUA_DIR
    folder.mkdir(parents=True, exist_ok=True)
    made = {}
    for n in names:
        key = rsa.generate_private_key(public_exponent=65537, key_size=2048)
        sans = [x509.UniformResourceIdentifier(opcua_uri(n)), *_sans(hosts)]
        # OPC UA application certificates sign and encrypt with their key
        usage = x509.KeyUsage(True, True, True, True, False, False, False, False, False)
        cert = _leaf(ca, ca_key, n, key.public_key(), sans, days, usage)
        cert_path, key_path = folder / f"{n}.der", folder / f"{n}.pem"
        _write_key(key_path, key)
        cert_path.write_bytes(cert.public_bytes(serialization.Encoding.DER))
        made[n] = (cert_path, key_path)
    return made
