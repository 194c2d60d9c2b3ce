#!/usr/bin/env python3
"""clang-14 -Werror over the translation units that CI's clang build does not compile.

CI builds the libraries, the tests and the fuzz targets with clang-14 and -Werror (build-clang,
without OpenGL). The rest -- the renderer, the editor, semcage-vr, the scripted XR runtime, their
tests and the benchmarks -- is compiled by GCC only; this checks it with clang's front end too
(-fsyntax-only: every front-end warning, no code generated), from GCC's compile_commands.json.

    scripts/clang_syntax_check.py BUILD_DIR [CLANG_BUILD_DIR]
"""
import json
import os
import shlex
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor


def main():
    build = sys.argv[1]
    clang_build = sys.argv[2] if len(sys.argv) > 2 else None
    commands = json.load(open(os.path.join(build, "compile_commands.json")))
    done = set()
    if clang_build:
        done = {e["file"] for e in json.load(open(os.path.join(clang_build, "compile_commands.json")))}
    todo = [e for e in commands if e["file"] not in done and e["file"].endswith((".cpp", ".cc"))]

    def check(entry):
        argv = shlex.split(entry["command"])
        while argv and not argv[0].endswith(("c++", "g++", "clang++-14")):
            argv.pop(0)  # the compiler launcher (ccache)
        argv = argv[1:]
        if "-o" in argv:
            i = argv.index("-o")
            del argv[i:i + 2]
        run = subprocess.run(["clang++-14", *argv, "-fsyntax-only", "-Werror"], cwd=entry["directory"],
                             capture_output=True, text=True)
        return entry["file"], run.returncode, run.stderr

    failed = 0
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        for path, code, err in pool.map(check, todo):
            if code != 0:
                failed += 1
                sys.stderr.write(err)
    print(f"clang-14 -Werror -fsyntax-only: {len(todo) - failed} of {len(todo)} translation units clean")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
