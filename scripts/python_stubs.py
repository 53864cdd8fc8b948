"""Regenerates the type stubs of nexting._nexting (python/nexting/_nexting/*.pyi) from the built module.

    pip install pybind11-stubgen && PYTHONPATH=build/python-site python3 scripts/python_stubs.py

pybind11-stubgen writes what the bindings declare; parameters that take any array-like come out as
typing.Any, and are rewritten here as numpy.typing.ArrayLike. An integer parameter takes anything with
__index__ (pybind11's caster does, so numpy integers too), and a list of them a numpy integer array as
well; run_with_td_errors returns nexting.RunResult. python/tests/test_stubs.py checks that the
committed stubs still name everything the module has.
"""

import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

ARRAY_PARAMETERS = ("phi", "phi_next", "phis", "x", "observations", "cumulants", "gammas", "raw", "unit",
                    "returns", "predictions", "ranges", "rows", "row", "values", "times", "line_numbers",
                    "record", "group_of", "discount_of")
# Single indices, taken as any object and checked in C++ (so that 2**70 is a ValueError naming it).
INDEX_PARAMETERS = ("group", "gvf")

INTEGER_ARRAY = "numpy.typing.NDArray[numpy.integer[typing.Any]]"
INTEGERS = f"collections.abc.Sequence[typing.SupportsIndex] | {INTEGER_ARRAY}"


def widen_integer_parameters(line):
    """The parameters of one def line: int -> SupportsIndex, and lists of ints may be integer arrays."""
    match = re.match(r"(\s*def \w+\()(.*)(\) -> .*)$", line)
    if not match:
        return line
    parameters = re.sub(r": int\b", ": typing.SupportsIndex", match.group(2))
    parameters = parameters.replace(
        'collections.abc.Sequence[typing.Annotated[collections.abc.Sequence[int], "FixedSize(2)"]]',
        f"collections.abc.Sequence[{INTEGERS}] | {INTEGER_ARRAY}")
    parameters = parameters.replace("collections.abc.Sequence[int]", INTEGERS)
    return match.group(1) + parameters + match.group(3)


target = pathlib.Path(__file__).resolve().parents[1] / "python" / "nexting" / "_nexting"
with tempfile.TemporaryDirectory() as out:
    subprocess.run([sys.executable, "-m", "pybind11_stubgen", "nexting._nexting", "-o", out,
                    "--numpy-array-use-type-var"], check=True)
    generated = pathlib.Path(out) / "nexting" / "_nexting"
    target.mkdir(exist_ok=True)
    for stub in generated.glob("*.pyi"):
        text = stub.read_text()
        for name in ARRAY_PARAMETERS:
            text = re.sub(rf"\b{name}: typing\.Any", f"{name}: numpy.typing.ArrayLike", text)
        for name in INDEX_PARAMETERS:
            text = re.sub(rf"\b{name}: typing\.Any = None", f"{name}: typing.SupportsIndex | None = None", text)
            text = re.sub(rf"\b{name}: typing\.Any", f"{name}: typing.SupportsIndex", text)
        # restore_state takes any bytes-like object (the bindings' bytes_of)
        text = re.sub(r"\bstate: typing\.Any", "state: bytes | bytearray | memoryview", text)
        text = text.replace("numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]", "numpy.typing.NDArray[typing.Any]")
        text = text.replace("numpy.typing.ArrayLike = None", "numpy.typing.ArrayLike | None = None")
        text = "\n".join(widen_integer_parameters(line) for line in text.split("\n"))
        text = re.sub(r"(def run_with_td_errors\(.*\)) -> tuple:", r"\1 -> nexting._run_result.RunResult:", text)
        if "nexting._run_result.RunResult" in text:
            text = text.replace("import numpy\n", "import nexting._run_result\nimport numpy\n", 1)
        text = re.sub(r"(def make_bank\(.*\)) -> typing\.Any:", r"\1 -> LearnerBankFloat32 | LearnerBankFloat64:", text)
        (target / stub.name).write_text(text)
        print("wrote", target / stub.name)
shutil.rmtree(target / "__pycache__", ignore_errors=True)
