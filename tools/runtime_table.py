#!/usr/bin/env python3
"""Writes the table of motion endings into docs/runtime.md from test_motion_endings' output.

Usage: tools/runtime_table.py BUILD_DIR
Runs BUILD_DIR/tests/sim/test_motion_endings on the plans its ctest fixture made (run
`ctest --test-dir BUILD_DIR -R motion_endings` first), takes its TABLE| lines, and replaces
the part of docs/runtime.md between the motion-endings markers. Exits non-zero if the test
fails, so a table is only ever written from a passing run."""
import pathlib
import subprocess
import sys

BEGIN = "<!-- motion-endings table: tools/runtime_table.py writes this part -->"
END = "<!-- end of motion-endings table -->"


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    top = pathlib.Path(__file__).resolve().parent.parent
    build = pathlib.Path(sys.argv[1]).resolve()
    plans = build / "tests/sim/motion_endings"
    command = [str(build / "tests/sim/test_motion_endings"), str(top / "examples/paper_task.toml"),
               str(plans / "paper/plan.rtd"), str(plans / "fast/plan.rtd"),
               str(top / "examples/paper_device.toml")]
    run = subprocess.run(command, capture_output=True, text=True)
    if run.returncode != 0:
        sys.stderr.write(run.stdout + run.stderr)
        print("runtime_table: test_motion_endings failed: no table written", file=sys.stderr)
        return 1
    head, rows = None, []
    for line in run.stdout.splitlines():
        if line.startswith("TABLE-HEAD|"):
            head = line.split("|")[1:]
        elif line.startswith("TABLE|"):
            rows.append(line.split("|")[1:])
    if head is None or not rows:
        print("runtime_table: no TABLE lines in the test's output", file=sys.stderr)
        return 1
    table = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    table += ["| " + " | ".join(row) + " |" for row in rows]
    doc = top / "docs/runtime.md"
    text = doc.read_text()
    if BEGIN not in text or END not in text:
        print(f"runtime_table: {doc}: markers not found", file=sys.stderr)
        return 1
    before, rest = text.split(BEGIN, 1)
    _, after = rest.split(END, 1)
    new = before + BEGIN + "\n" + "\n".join(table) + "\n" + END + after
    partial = doc.with_suffix(".md.partial")
    partial.write_text(new)
    partial.replace(doc)
    print(f"runtime_table: {len(rows)} rows into {doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
