"""Writes the type stubs of every learner's classes from C++'s one list of learners.

    PYTHONPATH=build/python/site python3 scripts/learner_stubs.py

Each learner of nexting/learn/learners.hpp has four classes in nexting._nexting (its bank and its
pipeline, in float32 and float64) and one factory, _make_pipeline_<name>. Their members are those of
TD(lambda)'s classes, or of GTD(lambda)'s for a learner with a second weight vector, so their stubs are
written from those, with the learner's names and description; python_stubs.py (pybind11-stubgen) writes
the rest. python/tests/test_stubs.py checks that the stubs name everything the module has.
"""

import pathlib
import re

from nexting import _nexting

STUB = pathlib.Path(__file__).resolve().parents[1] / "python" / "nexting" / "_nexting" / "__init__.pyi"


def blocks(text: str) -> list[str]:
    """The stub's top-level blocks: each class or def with its body, and what comes before the first."""
    starts = [m.start() for m in re.finditer(r"^(?:class|def) ", text, re.MULTILINE)]
    bounds = [0] + starts + [len(text)]
    return [text[a:b] for a, b in zip(bounds, bounds[1:]) if a != b]


def name_of(block: str) -> str:
    match = re.match(r"(?:class|def) (\w+)", block)
    return match.group(1) if match else ""


def main() -> None:
    learners = _nexting._learners()
    parts = blocks(STUB.read_text())
    order = [name_of(b) or f"#{k}" for k, b in enumerate(parts)]
    by_name = dict(zip(order, parts))
    template = {False: next(entry for entry in learners if not entry[4]),
                True: next(entry for entry in learners if entry[4])}
    last: dict[str, int] = {}  # where the blocks of each kind end so far, for a new one to follow
    for name, bank, pipeline, description, takes_beta in learners:
        model_name, model_bank, model_pipeline, model_description, _ = template[takes_beta]
        for kind, ours, model in (("bank", bank + "Float32", model_bank + "Float32"),
                                  ("bank", bank + "Float64", model_bank + "Float64"),
                                  ("pipeline", f"_Pipeline{pipeline}Float32", f"_Pipeline{model_pipeline}Float32"),
                                  ("pipeline", f"_Pipeline{pipeline}Float64", f"_Pipeline{model_pipeline}Float64"),
                                  ("factory", f"_make_pipeline_{name}", f"_make_pipeline_{model_name}")):
            if ours not in by_name:
                text = by_name[model].replace(model, ours, 1)
                text = text.replace(model_description, description)
                by_name[ours] = text.replace(f"learner='{model_name}'", f"learner='{name}'")
                if kind == "factory":  # pybind11-stubgen writes the functions by name
                    order.insert(next((k for k, n in enumerate(order) if n.startswith("_make_pipeline_") and n > ours),
                                      order.index(model) + 1), ours)
                else:
                    order.insert(last[kind] + 1, ours)
            last[kind] = order.index(ours)
    STUB.write_text("".join(by_name[n] for n in order))
    print(f"the stubs of {len(learners)} learners are in {STUB}")


if __name__ == "__main__":
    main()
