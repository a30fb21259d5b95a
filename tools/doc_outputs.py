#!/usr/bin/env python3
"""Runs every command whose output README.md and docs/*.md show, and compares the text.

A shown output is a fenced block right after a marker line

    <!-- output of: plumb calibrate ../shared/data/imu_tk/xsens_acc.mat ... -->

The command runs from the repository's root through the shell, `plumb` standing for the
binary given with --plumb. Its stdout (add `2>&1` to the command for stderr) is compared
with the block after both are normalised: the version after "plumb " becomes VERSION and the
repository's absolute path is dropped. A line of the block that is only `...` stands for any
number of lines (an output shown in part). Commands that read ../shared/data are reported as
skipped when that folder is missing, and fail under CI=true.

    doc_outputs.py --plumb build/plumb check     # exit 1 and a diff for every block that drifted
    doc_outputs.py --plumb build/plumb update    # rewrite the blocks from what the commands print
    doc_outputs.py --plumb build/plumb self-test # a hand-edited figure must make check fail
"""

import argparse
import difflib
import os
import re
import shutil
import subprocess
import sys
import tempfile

MARKER = re.compile(r"^<!-- output of: (.*) -->\s*$")
VERSION = re.compile(r"\bplumb \d+\.\d+\.\d+")


class Block:
    """One shown output: its marker's command and the block's lines in its file."""

    def __init__(self, path, marker_line, command, first, last, lines):
        self.path, self.marker_line, self.command = path, marker_line, command
        self.first, self.last, self.lines = first, last, lines  # first/last: fence lines


def blocks_of(path):
    with open(path, encoding="utf-8") as f:
        text = f.read().split("\n")
    out = []
    i = 0
    while i < len(text):
        m = MARKER.match(text[i])
        if not m:
            i += 1
            continue
        j = i + 1
        if j >= len(text) or not text[j].startswith("```"):
            raise SystemExit(f"{path}:{i + 1}: an output marker must be followed by a fenced block")
        k = j + 1
        while k < len(text) and not text[k].startswith("```"):
            k += 1
        if k >= len(text):
            raise SystemExit(f"{path}:{j + 1}: the block after the output marker does not end")
        out.append(Block(path, i + 1, m.group(1), j, k, text[j + 1:k]))
        i = k + 1
    return out


def docs(root):
    files = [os.path.join(root, "README.md")]
    d = os.path.join(root, "docs")
    files += sorted(os.path.join(d, f) for f in os.listdir(d) if f.endswith(".md"))
    return files


def printed(lines, root):
    """The lines as the block shows them: the repository's path dropped, no trailing blanks."""
    out = [line.replace(root + os.sep, "").rstrip() for line in lines]
    while out and out[-1] == "":
        out.pop()
    return out


def normalise(lines):
    return [VERSION.sub("plumb VERSION", line) for line in lines]


def run(block, root, plumb):
    cmd = re.sub(r"(^|[;&|]\s*)(\./build/)?plumb\b", lambda m: m.group(1) + plumb, block.command)
    r = subprocess.run(["bash", "-c", cmd], cwd=root, capture_output=True, text=True,
                       timeout=600)
    return r.stdout.split("\n")


def matches(shown, actual):
    """True when `actual` equals `shown`, a `...` line of shown standing for any lines."""
    if not shown:
        return not actual
    if shown[0] == "...":
        return any(matches(shown[1:], actual[k:]) for k in range(len(actual) + 1))
    return bool(actual) and shown[0] == actual[0] and matches(shown[1:], actual[1:])


def updated(shown, actual):
    """The block rewritten from `actual`, keeping its `...` lines: as many lines before and
    after each as the block showed."""
    if "..." not in shown:
        return actual
    k = shown.index("...")
    tail = len(shown) - k - 1
    return actual[:k] + ["..."] + (actual[len(actual) - tail:] if tail else [])


def needs_shared(block):
    return "../shared/data" in block.command


def check(root, plumb, files, write=False):
    shared = os.path.isdir(os.path.join(root, "..", "shared", "data"))
    failed = skipped = passed = 0
    for path in files:
        blocks = blocks_of(path)
        if not blocks:
            continue
        with open(path, encoding="utf-8") as f:
            text = f.read().split("\n")
        for b in reversed(blocks):  # rewrites keep the earlier blocks' line numbers
            where = f"{os.path.relpath(path, root)}:{b.marker_line}"
            if needs_shared(b) and not shared:
                if os.environ.get("CI") == "true":
                    print(f"{where}: ../shared/data is missing (CI=true: a failure)")
                    failed += 1
                else:
                    print(f"{where}: skipped: ../shared/data is missing")
                    skipped += 1
                continue
            actual = printed(run(b, root, plumb), root)
            shown = [line.rstrip() for line in b.lines]
            if matches(normalise(shown), normalise(actual)):
                passed += 1
                continue
            if write:
                text[b.first + 1:b.last] = updated(shown, actual)
                print(f"{where}: rewritten")
                passed += 1
                continue
            failed += 1
            print(f"{where}: the output shown differs from what `{b.command}` prints:")
            sys.stdout.writelines(line + "\n" for line in difflib.unified_diff(
                shown, actual, "shown", "printed", lineterm=""))
        if write:
            with open(path, "w", encoding="utf-8") as f:
                f.write("\n".join(text))
    print(f"{passed} passed, {failed} failed" + (f", {skipped} skipped" if skipped else ""))
    return failed == 0


def self_test(root, plumb):
    """Copies the first shown output that needs no shared data, edits a digit of it, and
    requires check to fail on the copy and pass on the original."""
    for path in docs(root):
        for b in blocks_of(path):
            if needs_shared(b) or not any(c.isdigit() for line in b.lines for c in line):
                continue
            with tempfile.TemporaryDirectory() as tmp:
                shutil.copytree(os.path.join(root, "examples"), os.path.join(tmp, "examples"))
                os.mkdir(os.path.join(tmp, "docs"))
                with open(path, encoding="utf-8") as f:
                    text = f.read().split("\n")
                section = text[b.marker_line - 1:b.last + 1]
                with open(os.path.join(tmp, "README.md"), "w", encoding="utf-8") as f:
                    f.write("\n".join(section) + "\n")
                if not check(tmp, plumb, [os.path.join(tmp, "README.md")]):
                    print("self-test: the unedited block did not pass")
                    return False
                for n, line in enumerate(section[2:-1], start=2):
                    d = None if VERSION.search(line) else re.search(r"\d", line)
                    if d:
                        digit = str((int(d.group()) + 1) % 10)
                        section[n] = line[:d.start()] + digit + line[d.end():]
                        break
                with open(os.path.join(tmp, "README.md"), "w", encoding="utf-8") as f:
                    f.write("\n".join(section) + "\n")
                if check(tmp, plumb, [os.path.join(tmp, "README.md")]):
                    print("self-test: a figure edited by hand was not caught")
                    return False
                print("self-test: an edited figure fails the check, the shown output passes")
                return True
    print("self-test: no shown output without shared data to edit")
    return False


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--plumb", required=True, help="the plumb binary")
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("what", choices=["check", "update", "self-test"])
    a = ap.parse_args()
    plumb, root = os.path.abspath(a.plumb), os.path.abspath(a.root)
    if a.what == "self-test":
        ok = self_test(root, plumb)
    else:
        ok = check(root, plumb, docs(root), write=a.what == "update")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
