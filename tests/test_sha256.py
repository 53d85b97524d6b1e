"""bifurc._sha256: the cache keys' SHA-256 without OpenSSL gives hashlib's digests."""
import subprocess
import sys

import hashlib

from bifurc._sha256 import sha256


def test_known_vectors():
    # FIPS 180-4 examples (NIST CSRC, SHA256.pdf): "abc" and the 448-bit message; and the empty string
    assert sha256(b"abc").hexdigest() == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    assert sha256(b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq").hexdigest() == \
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"
    assert sha256().hexdigest() == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"


def test_same_as_hashlib_incremental():
    # the model key hashes its parts one update at a time
    parts = [repr(("capsule", i, 1e-15 * i)).encode() * (i + 1) for i in range(40)]
    a, b = sha256(), hashlib.sha256()
    for p in parts:
        a.update(p)
        b.update(p)
    assert a.hexdigest() == b.hexdigest()
    assert a.digest() == b.digest()


def test_loading_a_model_does_not_load_openssl():
    code = ("import sys, bifurc; m = bifurc.load_model('capsule'); m.key; "
            "print('_hashlib' in sys.modules, 'hashlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]
