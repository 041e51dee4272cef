#!/usr/bin/env python3
"""Gathers the seed corpora of the fuzz targets (tests/fuzz/README.md) from this repository only:
the scenes in scenes/ and the OBJ, MTL, .rfl, texture-option and scene-file texts written in the
tests' string literals. Writes OUT/<target>/<name> (one file per seed, named by content hash).

  python3 tools/fuzz-corpus.py OUT
"""
import hashlib
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
MAX_SEED = 16 * 1024  # bytes; larger files are cut at a line end (libFuzzer prefers small seeds)
TEXTURE_KEYWORDS = ("map_", "bump", "disp", "decal", "refl", "norm")

LITERAL = re.compile(r'R"([^(\s]*)\((.*?)\)\1"|"((?:[^"\\\n]|\\.)*)"', re.S)
ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "0": "\0", "\\": "\\", '"': '"', "'": "'", "?": "?"}


def unescape(s):
    out, i = [], 0
    while i < len(s):
        c = s[i]
        if c != "\\" or i + 1 == len(s):
            out.append(c)
            i += 1
            continue
        n = s[i + 1]
        if n == "x":
            m = re.match(r"[0-9a-fA-F]{1,2}", s[i + 2:])
            out.append(chr(int(m.group(0), 16)) if m else "x")
            i += 2 + (len(m.group(0)) if m else 0)
        else:
            out.append(ESCAPES.get(n, n))
            i += 2
    return "".join(out)


def literals(path):
    """Adjacent C++ string literals concatenated, as the compiler does."""
    text = path.read_text(errors="replace")
    result, current, last_end = [], None, None
    for m in LITERAL.finditer(text):
        value = m.group(2) if m.group(2) is not None else unescape(m.group(3))
        if current is not None and text[last_end:m.start()].strip() == "":
            current += value
        else:
            if current is not None:
                result.append(current)
            current = value
        last_end = m.end()
    if current is not None:
        result.append(current)
    return result


def lines_of(text):
    return [l.strip() for l in text.splitlines()]


def kind(text):
    ls = lines_of(text)
    words = {l.split()[0] for l in ls if l.split()}
    if "newmtl" in words:
        return "mtl"
    if words & {"v", "f", "vt", "vn", "call", "mtllib", "usemtl", "l", "p", "g", "o"}:
        return "obj"
    if re.search(r"^\s*(obj\s*=|\[camera\]|\[render\]|\[\[light\]\]|\[output\])", text, re.M):
        return "scene_file"
    if ls and all(re.fullmatch(r"([-+0-9.eE]+\s+[-+0-9.eE]+|[#!].*|[nk]\s+\S+|)", l) for l in ls) \
            and any(re.fullmatch(r"[-+0-9.eE]+\s+[-+0-9.eE]+", l) for l in ls):
        return "rfl"
    return None


def cut(data):
    if len(data) <= MAX_SEED:
        return data
    end = data.rfind(b"\n", 0, MAX_SEED)
    return data[: end + 1 if end > 0 else MAX_SEED]


class Corpus:
    def __init__(self, out):
        self.out = pathlib.Path(out)
        self.count = {}

    def add(self, target, data):
        if isinstance(data, str):
            data = data.encode("utf-8", "surrogateescape")
        data = cut(data)
        if not data:
            return
        d = self.out / target
        d.mkdir(parents=True, exist_ok=True)
        f = d / hashlib.sha1(data).hexdigest()[:16]
        if not f.exists():
            f.write_bytes(data)
            self.count[target] = self.count.get(target, 0) + 1

    def texture_args(self, mtl_text):
        for l in lines_of(mtl_text):
            parts = l.split(None, 1)
            if len(parts) == 2 and parts[0].lower().startswith(TEXTURE_KEYWORDS):
                self.add("texture_options", parts[1])


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    c = Corpus(sys.argv[1])
    for scene in sorted((ROOT / "scenes").iterdir()):
        if not scene.is_dir():
            continue
        folder = []
        for f in sorted(scene.iterdir()):
            if f.suffix in (".obj", ".mtl", ".toml"):
                data = cut(f.read_bytes())
                target = {".obj": "obj", ".mtl": "mtl", ".toml": "scene_file"}[f.suffix]
                c.add(target, data)
                if f.suffix == ".mtl":
                    c.texture_args(data.decode(errors="replace"))
                name = "scene.toml" if f.suffix == ".toml" else f.name
                folder.append((name, data))
        # A whole folder (fuzz_support.h's `@@ NAME` files): the scene file renamed scene.toml.
        if folder:
            c.add("scene_folder", b"".join(b"@@ " + n.encode() + b"\n" + d for n, d in folder))
        # The OBJ through `call` (the main file calls the scene's OBJ with an argument).
        for name, data in folder:
            if name.endswith(".obj"):
                c.add("obj", b"call part.obj 1\n@@ part.obj\n# $1\n" + data)
                c.add("scene_folder", b"mtllib " + name.replace(".obj", ".mtl").encode() +
                      b"\ncall part.obj\n@@ part.obj\n" + data + b"".join(
                          b"@@ " + n.encode() + b"\n" + d for n, d in folder if n.endswith(".mtl")))
    for test in sorted((ROOT / "tests").rglob("*.cpp")):
        if "fuzz" in test.parts:
            continue
        for text in literals(test):
            k = kind(text)
            if k is None:
                continue
            c.add(k, text)
            if k == "mtl":
                c.texture_args(text)
                c.add("scene_folder", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\n"
                      "f 1 2 3\n@@ m.mtl\n" + text)
            elif k == "obj":
                c.add("scene_folder", text)
    for target in sorted(c.count):
        print(f"{target}: {c.count[target]} seeds")


if __name__ == "__main__":
    main()
