"""The include graph keeps the layering of docs/architecture.md: core (features, gvf, learn, io, eval)
-> pipeline -> robot (critterbot/) -> apps, with no include back up."""

import pathlib
import re
from typing import Iterator

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](nexting/[^">]+)[">]', re.MULTILINE)

# The layer of each folder below nexting/; a header may include its own layer and those below it.
CORE = {"core", "features", "gvf", "learn", "io", "eval", "config.hpp"}
# distributed/ shards a pipeline over MPI ranks: the pipeline's layer.
LAYERS = {"core": 0, "pipeline": 1, "distributed": 1, "critterbot": 2, "apps": 3}


def layer_of_include(path: str) -> int:
    part = path.split("/")[1]
    if part in CORE:
        return LAYERS["core"]
    if part == "nexting.hpp":  # the umbrella header: everything of the library proper
        return LAYERS["pipeline"]
    return LAYERS[part]


def sources(repo: pathlib.Path) -> Iterator[tuple[pathlib.Path, int]]:
    for header in (repo / "include" / "nexting").rglob("*.hpp"):
        part = header.relative_to(repo / "include" / "nexting").parts[0]
        yield header, LAYERS["core"] if part in CORE else LAYERS[part] if part in LAYERS else LAYERS["pipeline"]
    for header in (repo / "critterbot" / "include").rglob("*.hpp"):
        yield header, LAYERS["critterbot"]
    for source in (repo / "apps").rglob("*.[ch]pp"):
        yield source, LAYERS["apps"]


def test_no_header_includes_a_layer_above_its_own(repo: pathlib.Path) -> None:
    checked, upward = 0, []
    for path, layer in sources(repo):
        for included in INCLUDE.findall(path.read_text()):
            checked += 1
            if layer_of_include(included) > layer:
                upward.append(f"{path.relative_to(repo)} includes {included}")
    assert checked > 50
    assert not upward, "includes that reach up a layer:\n" + "\n".join(upward)


def test_the_core_does_not_know_the_pipeline(repo: pathlib.Path) -> None:
    # The umbrella header may gather the pipeline; no core header includes it or the robot's.
    for path, layer in sources(repo):
        if layer == LAYERS["core"] and path.name != "nexting.hpp":
            text = path.read_text()
            assert "nexting/pipeline/" not in text and "nexting/critterbot/" not in text, path
