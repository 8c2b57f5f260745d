"""Reading LLM answers: time against length, for the shapes that used to be quadratic.

For each shape, an answer of L characters and one of 4L are read with
``lgts.llm.answer.read_answer``; the ratio of the two times is printed next to the
anchor 4.0, the ratio of a linear reader (a quadratic one gives about 16). Figures are
recorded in bench/README.md.

    .venv/bin/python bench/answers.py            # L = 45,000 (4L under the 200,000 cap)
    git show 03d70a6:lgts/llm/answer.py > /tmp/old_answer.py   # the reader before the fix
    .venv/bin/python bench/answers.py --size 20000 --baseline /tmp/old_answer.py
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from collections.abc import Callable

from lgts.llm.answer import read_answer

SHAPES = {
    # one line of atoms with junk between: every later atom was a fresh parse of the rest
    "unreadable line": lambda n: "At(A) x " * (n // 8),
    # one valid path on one line
    "long path": lambda n: "Sequence 1: " + "At(A) -> " * (n // 9) + "At(B)",
    # a valid path whose last token is wrong: the parse fails at the very end
    "late error": lambda n: "Sequence 1: " + "At(A) -> " * (n // 9) + ")",
    # many short lines, each a path
    "many paths": lambda n: "At(A) -> At(B)\n" * (n // 15),
}


def seconds(reader: Callable[[str], object], text: str, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        began = time.perf_counter()
        reader(text)
        best = min(best, time.perf_counter() - began)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=45_000, help="L, in characters")
    parser.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    parser.add_argument("--baseline", default=None, metavar="FILE",
                        help="also time read_answer of this answer.py (an older version)")
    args = parser.parse_args()
    readers = {"lgts": read_answer}
    if args.baseline:
        spec = importlib.util.spec_from_file_location("baseline_answer", args.baseline)
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module  # dataclasses look their module up
        spec.loader.exec_module(module)
        readers["baseline"] = module.read_answer
    print(f"{'reader':9} {'shape':16} {'L s':>8} {'4L s':>8} {'ratio':>6}  (linear: 4.0)")
    for label, reader in readers.items():
        reader("At(A) -> At(B)")  # build the parser outside the timings
        for name, make in SHAPES.items():
            small = seconds(reader, make(args.size), args.repeat)
            large = seconds(reader, make(4 * args.size), args.repeat)
            print(f"{label:9} {name:16} {small:8.3f} {large:8.3f} {large / small:6.1f}")


if __name__ == "__main__":
    main()
