#!/usr/bin/env python3
"""Fails when a layer of flinq includes a layer above it (docs/architecture.md).

    python3 tests/packaging/check_layers.py [ROOT]

Reads every #include of include/flinq/<layer>/, src/<layer>/, apps/ and python/src/ under
ROOT (default: the repository). A layer may include its own headers and those of the
layers below it in LOWER; a header under include/ only headers under include/ (it is
installed); any other quoted include must name a file of the including layer's folder.
Each violation is printed as PATH:LINE: what; the exit code is 1 if there is any.
"""

import pathlib
import re
import sys

# Each layer and the layers directly below it, as the libraries link (CMakeLists.txt); a
# layer may include these and, transitively, what they may include.
LOWER = {
    "core": [],
    "models": ["core"],
    "costs": ["core"],
    "lq": ["costs"],
    "solver": ["models", "costs", "lq"],
    "flat": ["solver"],
    "scenarios": ["flat"],
    "io": ["core"],
    "experiments": ["scenarios", "io"],
    "mpc": ["experiments"],
    "report": ["io"],
    "python": ["mpc"],
    "apps": ["mpc", "report"],
}
SOURCE_SUFFIXES = {".hpp", ".cpp", ".h", ".cc"}
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def allowed(layer):
    """The layer itself and every layer below it."""
    reach, todo = set(), [layer]
    while todo:
        current = todo.pop()
        if current not in reach:
            reach.add(current)
            todo.extend(LOWER[current])
    return reach


def in_folder(path, folder):
    """True if path is a file inside folder (a private header of the same layer)."""
    return path.is_file() and folder.resolve() in path.resolve().parents


def layer_folders(root):
    """(layer, folder, is_public_header_folder) for every folder that holds a layer."""
    for parent, public in ((root / "include" / "flinq", True), (root / "src", False)):
        if parent.is_dir():
            for folder in sorted(p for p in parent.iterdir() if p.is_dir()):
                yield folder.name, folder, public
    for layer, folder in (("apps", root / "apps"), ("python", root / "python" / "src")):
        if folder.is_dir():
            yield layer, folder, False


def violations(root):
    for layer, folder, public in layer_folders(root):
        if layer not in LOWER:
            yield f"{folder.relative_to(root)}: '{layer}' is no layer of LOWER in {__file__}"
            continue
        may = allowed(layer)
        for path in sorted(p for p in folder.rglob("*") if p.suffix in SOURCE_SUFFIXES):
            where = path.relative_to(root)
            for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                match = INCLUDE.match(line)
                if not match:
                    continue
                bracket, name = match.groups()
                parts = name.split("/")
                if parts[0] == "flinq" and len(parts) > 2:
                    if parts[1] not in may:
                        yield (f"{where}:{number}: {layer} includes {name}, not a layer below it "
                               f"({layer} may include {', '.join(sorted(may))})")
                elif bracket == '"' and public:
                    yield f"{where}:{number}: installed header includes {name}, not under include/"
                elif bracket == '"' and not in_folder(path.parent / name, folder):
                    yield f"{where}:{number}: {name} is not a file of {folder.relative_to(root)}"


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parents[2])
    found = list(violations(root.resolve()))
    for violation in found:
        print(violation)
    print(f"{len(found)} violation(s) of the layers' dependency direction under {root}")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
