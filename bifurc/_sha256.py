"""SHA-256 for bifurc's cache keys, without loading OpenSSL.

``hashlib`` loads OpenSSL's libcrypto (``_hashlib``) when imported: 3-5 ms of CPU at every start of
a process whose only hashing is a few cache keys of a few hundred bytes (the model's key, the
model-file metadata, a compiled integrator's file name). CPython's built-in SHA-256 module gives the
same digests (SHA-256 is one function, FIPS 180-4) and loads in ~0.2 ms. It is ``_sha256`` in
CPython 3.11 and ``_sha2`` from 3.12; a Python built without either falls back to ``hashlib``.
"""
from __future__ import annotations

try:
    from _sha256 import sha256  # CPython <= 3.11
except ImportError:  # pragma: no cover - depends on the interpreter
    try:
        from _sha2 import sha256  # CPython >= 3.12
    except ImportError:
        from hashlib import sha256

__all__ = ["sha256"]
