"""Regenerates the type stubs of nexting._nexting (python/nexting/_nexting/*.pyi) from the built module.

    pip install pybind11-stubgen && PYTHONPATH=build/python-site python3 scripts/python_stubs.py

pybind11-stubgen writes what the bindings declare; parameters that take any array-like come out as
typing.Any, and are rewritten here as numpy.typing.ArrayLike. python/tests/test_stubs.py checks that the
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
        text = text.replace("numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]", "numpy.typing.NDArray[typing.Any]")
        text = text.replace("numpy.typing.ArrayLike = None", "numpy.typing.ArrayLike | None = None")
        text = re.sub(r"(def make_bank\(.*\)) -> typing\.Any:", r"\1 -> LearnerBankFloat32 | LearnerBankFloat64:", text)
        (target / stub.name).write_text(text)
        print("wrote", target / stub.name)
shutil.rmtree(target / "__pycache__", ignore_errors=True)
