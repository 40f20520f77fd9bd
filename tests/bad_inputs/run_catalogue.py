#!/usr/bin/env python3
"""The bad-input catalogue (catalogue.toml): every case runs one tool on one bad input in a
sandbox of its own, and passes only if
  - the tool exits with exactly the status the case names,
  - what it printed contains the case's message fragment (`says`), and is short (a value is
    never echoed whole: at most MAX_OUTPUT bytes),
  - nothing was written or overwritten: every file in the sandbox has the bytes and the inode
    it had before, no file was added, and nothing appeared in / (the old `--out-dir ""`).

  run_catalogue.py --source DIR --tool NAME=PATH... [--only SUBSTRING]   run the cases
  run_catalogue.py --source DIR --write-doc docs/bad-inputs.md           write the doc
  run_catalogue.py --source DIR --check-doc docs/bad-inputs.md           the doc is current

Inputs are made from the examples and a plan the catalogue plans once (see make_inputs);
docs/bad-inputs.md is made from the catalogue alone, so it does not depend on a build.
"""
import argparse
import hashlib
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib

MAX_OUTPUT = 1500  # bytes of stdout + stderr a refusal may take
# What an unchecked output directory of "" or "/" would have put into the root directory.
ROOT_FILES = ["/plan.rtd", "/plan.csv", "/report.txt", "/report.json", "/simulation.csv",
              "/simulation.txt", "/simulation.json", "/device.bin", "/plan.bin",
              "/partitions.hex"]
# The inputs a case can name, and the file each starts from.
BASES = {
    "task": "examples/paper_task.toml",
    "device": "examples/paper_device.toml",
    "robot": "examples/dispense_cell.toml",
    "program": "examples/bead.ngc",
}
AREAS = [("task", "Task files (rig-plan, rig-simulate)"),
         ("device", "Device files (rig-play, rig-simulate, rig-image)"),
         ("plan", "Taught data (rig-td, rig-play, rig-image)"),
         ("cli", "Command lines and output files")]


def load(source):
    with open(os.path.join(source, "tests/bad_inputs/catalogue.toml"), "rb") as f:
        cases = tomllib.load(f)["case"]
    names = set()
    for case in cases:
        for key in ("area", "name", "given", "run", "status", "says"):
            if key not in case:
                sys.exit(f"catalogue: case {case.get('name', '?')}: no '{key}'")
        if case["area"] not in dict(AREAS):
            sys.exit(f"catalogue: case {case['name']}: unknown area {case['area']}")
        key = (case["area"], case["name"])
        if key in names:
            sys.exit(f"catalogue: case {case['area']}/{case['name']} given twice")
        names.add(key)
    return cases


def expand(text):
    """<repeat:X:N> is X repeated N times (a 10 MB string without 10 MB in the catalogue)."""
    return re.sub(r"<repeat:(.):(\d+)>", lambda m: m.group(1) * int(m.group(2)), text)


def edited(text, edits, name):
    for pattern, replacement in edits:
        new, count = re.subn(pattern, expand(replacement), text, flags=re.M)
        if count == 0:
            sys.exit(f"catalogue: case {name}: edit {pattern!r} matches nothing")
        text = new
    return text


def patched(data, patches, name):
    data = bytearray(data)
    for offset, hex_bytes in patches:
        new = bytes.fromhex(hex_bytes)
        if offset < 0:
            offset += len(data)
        if offset + len(new) > len(data):
            sys.exit(f"catalogue: case {name}: patch at {offset} beyond the file")
        data[offset:offset + len(new)] = new
    return bytes(data)


def make_inputs(case, source, good_plan, box):
    """Writes the case's input files into box; returns the placeholders for its command."""
    places = {"out": "out", "dir": "a_directory", "file": "a_file"}
    os.mkdir(os.path.join(box, "a_directory"))
    with open(os.path.join(box, "a_file"), "w") as f:
        f.write("a file, not a directory\n")
    for role, base in BASES.items():
        if f"{role}_text" in case:
            text = expand(case[f"{role}_text"])
        else:
            with open(os.path.join(source, base)) as f:
                text = f.read()
            text = edited(text, case.get(f"{role}_edit", []), case["name"])
        name = os.path.basename(base)
        with open(os.path.join(box, name), "w") as f:
            f.write(text)
        places[role] = name
    with open(good_plan, "rb") as f:
        plan = f.read()
    plan = patched(plan, case.get("plan_patch", []), case["name"])
    if "plan_truncate" in case:
        plan = plan[:case["plan_truncate"]]
    if "plan_append" in case:
        plan += bytes.fromhex(case["plan_append"])
    with open(os.path.join(box, "plan.rtd"), "wb") as f:
        f.write(plan)
    places["plan"] = "plan.rtd"
    # A second name for the plan, the same inode: an overwrite check by name misses it.
    os.link(os.path.join(box, "plan.rtd"), os.path.join(box, "plan_link.rtd"))
    places["plan_link"] = "plan_link.rtd"
    # A symbolic link to a device: an output named so must not replace the link with a file
    # (as a rename would: the old -o /dev/full, run as root, replaced the device node).
    os.symlink("/dev/null", os.path.join(box, "null_device"))
    places["null"] = "null_device"
    for name, text in case.get("extra", {}).items():
        path = os.path.join(box, name)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(expand(text))
    return places


def snapshot(box):
    """Every file under box: its bytes' digest and its inode."""
    files = {}
    for root, dirs, names in os.walk(box):
        for d in dirs:
            files[os.path.relpath(os.path.join(root, d), box) + "/"] = "directory"
        for n in names:
            path = os.path.join(root, n)
            with open(path, "rb") as f:
                digest = hashlib.sha256(f.read()).hexdigest()
            files[os.path.relpath(path, box)] = (digest, os.stat(path).st_ino)
    return files


def run_case(case, tools, source, good_plan):
    """'' if the case passes, else what went wrong."""
    box = tempfile.mkdtemp(prefix="bad_input_")
    try:
        places = make_inputs(case, source, good_plan, box)
        words = case["run"].split()
        if words[0] not in tools:
            return f"no tool {words[0]} given (--tool {words[0]}=PATH)"
        command = [tools[words[0]]] + [w.format(**places) if w != '""' else ""
                                       for w in words[1:]]
        before = snapshot(box)
        # A case may send standard output somewhere that cannot take it (/dev/full).
        stdout = open(case["stdout"], "w") if "stdout" in case else subprocess.PIPE
        try:
            done = subprocess.run(command, cwd=box, stdout=stdout, stderr=subprocess.PIPE,
                                  timeout=60)
        finally:
            if "stdout" in case:
                stdout.close()
        output = (done.stdout or b"") + done.stderr
        text = output.decode(errors="replace")
        problems = []
        if done.returncode != case["status"]:
            problems.append(f"exit status {done.returncode}, expected {case['status']}")
        if case["says"] not in text:
            problems.append(f"output lacks {case['says']!r}")
        if len(output) > MAX_OUTPUT:
            problems.append(f"{len(output)} bytes of output (at most {MAX_OUTPUT})")
        if "AddressSanitizer" in text or "runtime error:" in text:
            problems.append("a sanitizer report")
        after = snapshot(box)
        for path in sorted(set(before) | set(after)):
            if path not in after:
                problems.append(f"{path} was removed")
            elif path not in before:
                problems.append(f"{path} was written")
            elif before[path] != after[path]:
                problems.append(f"{path} was overwritten")
        for path in ROOT_FILES:
            if os.path.exists(path):
                problems.append(f"{path} exists")
        if problems:
            return "; ".join(problems) + "\n    " + "\n    ".join(text[:MAX_OUTPUT].splitlines())
        return ""
    finally:
        shutil.rmtree(box, ignore_errors=True)


def plan_once(tools, source, work):
    """The good plan the taught-data cases start from: the paper's task, planned."""
    out = os.path.join(work, "good")
    done = subprocess.run([tools["rig-plan"], os.path.join(source, BASES["task"]),
                           "--out-dir", out], stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE)
    if done.returncode != 0:
        sys.exit("cannot plan the good plan: " + done.stderr.decode(errors="replace"))
    return os.path.join(out, "plan.rtd")


def doc_text(cases):
    lines = ["# Bad inputs, and what rig says to each", "",
             "<!-- Written by tests/bad_inputs/run_catalogue.py --write-doc from",
             "     tests/bad_inputs/catalogue.toml; the test bad_inputs_doc fails when it is",
             "     not current. Edit the catalogue, not this file. -->", "",
             "Every row is a case of the test `bad_inputs` (`ctest -R bad_inputs`): the tool",
             "is run on the input in a sandbox, and the case passes only if it exits with the",
             "status shown, says what the last column quotes (part of its message; the whole",
             "message also names the file, and the line and column where there is one), and",
             "writes or overwrites nothing, anywhere. In the commands, `{task}` is",
             "`examples/paper_task.toml` and `{device}` `examples/paper_device.toml`, each with",
             "the change the first column describes; `{plan}` is the paper task's plan (damaged",
             "as described), `{plan_link}` a hard link to it; `{robot}` and `{program}` are",
             "`examples/dispense_cell.toml` and `examples/bead.ngc`; `{out}` is a directory",
             "not yet made, `{dir}` an empty directory, `{file}` a file, `{null}` a symbolic",
             "link to /dev/null.", "",
             "Exit statuses: rig-plan and rig-td 1 refused; rig-simulate, rig-play, rig-image,",
             "rig-fixture, rig-link and rig-drive-sim 2 refused (docs/runtime.md has",
             "rig-play's others, docs/serial-link.md rig-link's).", ""]
    for area, title in AREAS:
        rows = [c for c in cases if c["area"] == area]
        lines += [f"## {title}", "", f"{len(rows)} cases.", "",
                  "| given | run | exit | says |", "|---|---|---|---|"]
        for c in rows:
            says = c["says"].replace("|", "\\|")
            given = c["given"].replace("|", "\\|")
            run = c["run"].replace("|", "\\|")
            if "stdout" in c:
                run += f" > {c['stdout']}"
            lines.append(f"| {given} | `{run}` | {c['status']} | {says} |")
        lines.append("")
    lines.append(f"{len(cases)} cases in all.")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--source", required=True)
    parser.add_argument("--tool", action="append", default=[], help="NAME=PATH")
    parser.add_argument("--only", default="")
    parser.add_argument("--write-doc")
    parser.add_argument("--check-doc")
    args = parser.parse_args()
    cases = load(args.source)
    if args.write_doc:
        with open(args.write_doc, "w") as f:
            f.write(doc_text(cases))
        print(f"wrote {args.write_doc}: {len(cases)} cases")
        return 0
    if args.check_doc:
        with open(args.check_doc) as f:
            current = f.read()
        if current != doc_text(cases):
            print(f"{args.check_doc} is not what the catalogue gives: run "
                  f"tests/bad_inputs/run_catalogue.py --source . --write-doc {args.check_doc}")
            return 1
        print(f"{args.check_doc} is current ({len(cases)} cases)")
        return 0
    tools = dict(t.split("=", 1) for t in args.tool)
    for path in ROOT_FILES:
        if os.path.exists(path):
            sys.exit(f"{path} exists before the cases run: remove it first")
    work = tempfile.mkdtemp(prefix="bad_inputs_")
    try:
        good_plan = plan_once(tools, args.source, work)
        failures = 0
        started = time.monotonic()
        chosen = [c for c in cases if args.only in c["name"]]
        for case in chosen:
            problem = run_case(case, tools, args.source, good_plan)
            label = f"{case['area']}/{case['name']}"
            if problem:
                failures += 1
                print(f"FAIL {label}: {problem}")
            else:
                print(f"ok   {label}")
        print(f"{len(chosen) - failures} passed, {failures} failed, of {len(chosen)} cases "
              f"({time.monotonic() - started:.1f} s)")
        return 1 if failures else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
