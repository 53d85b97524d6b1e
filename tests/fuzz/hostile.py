"""Hostile strings shared by the fuzz tests: code that would run if evaluated, huge
exponents, deep nesting, NaN and inf spellings, unicode, control characters."""
from hypothesis import strategies as st

HOSTILE = [
    "__import__('os').system('touch PWNED')", "exec('1')", "eval('1')", "open('PWNED','w')",
    "(lambda: 1)()", "x.__class__.__bases__", "[c for c in ().__class__.__base__.__subclasses__()]",
    "globals()", "__builtins__", "import os", "x; import os", "x if 1 else 0", "{'a': 1}", "x[0]",
    "9**9**9**9", "2**99999999", "10**10**10", "1e999999**99999", "1e999999", "-1e999999", "1e-999999",
    "1e308*10", "exp(exp(1e300))", "exp(1e300)**exp(1e300)", "(" * 300 + "x" + ")" * 300, "-" * 3000 + "x", "+".join(["x"] * 5000), "sin(" * 120 + "x" + ")" * 120,
    "nan", "NaN", "inf", "-inf", "Infinity", "float('nan')", "float('inf')", "1/0", "sin(x, y)", "x < 1/0", "atan2(x)", "max()", "sqrt(-1)", "log(-1)", "0**-1", "zoo", "oo",
    "α + 1", "ｘ", "x\u200b", "x\x00", "\ufeffx", "x\r\ny", "𝔵", "١٢٣", "'", '"', "\\", "",
    "   ", "#", "x =", "==", "x <= <= 1", "1" * 5000, "0x10", "1_000", "1e", ".", "...",
]

hostile_text = st.one_of(st.sampled_from(HOSTILE), st.text(max_size=40),
                         st.text(alphabet=st.characters(codec="utf-8"), max_size=12))
