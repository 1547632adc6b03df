#!/usr/bin/env python3
"""Runs every shell block of the manual, so the manual cannot rot.

The convention (docs/index.md, "How the manual is tested"):

- A fenced block marked ```sh holds commands a reader can type; this script
  runs each one. A block marked ```text, ```lua, ```json, ```cpp ... is
  shown, not run (a synopsis with placeholders such as PROTOCOL.lua is
  ```text); a ```json block must parse as JSON. A fence marked ```bash, ```console, ```shell or with no language
  at all is an error: it would be a command nobody runs.
- An HTML comment on the line just before the fence changes what is
  expected:  <!-- doc-test: skip REASON -->  (not run; the reason is
  printed), <!-- doc-test: exit N -->  (the block must end with status N),
  <!-- doc-test: timeout S -->  (seconds, instead of the default).
  Several settings may share one comment: <!-- doc-test: exit 4, timeout 200 -->.

Each block runs in a fresh folder that looks like the top of a checkout:
the source folders are symbolic links (tests_lab/ and materials/ are copies,
so a block may write into them, e.g. `demlab regress --update`), build/ is
the build folder of the binary (so `ctest --test-dir build` works), and it is first on PATH, so `demlab ...` and
`build/demlab ...` both work. The block runs under `bash -e -o pipefail`
(the first failing command ends it). A failure is reported as
FILE:LINE (the fence's line) with the end of the block's output. Relative
links ([text](page.md#anchor)) must lead to an existing file and heading.

usage: run_doc_blocks.py --binary build/demlab --source . [--work DIR] FILE.md ...
       [--expect-failures FILE:LINE,...]  (the self-test: exactly these blocks must fail)
"""
import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

RUN = "sh"
FORBIDDEN = {"bash", "console", "shell", "zsh", "shell-session", ""}
FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})\s*([\w+-]*)\s*$")
SETTING = re.compile(r"<!--\s*doc-test:\s*(.*?)\s*-->")
COPIED = {"tests_lab", "materials"}
DEFAULT_TIMEOUT = 120


class Block:
    def __init__(self, path, line, lang, indent, text, settings):
        self.path, self.line, self.lang, self.text = path, line, lang, text
        self.indent = indent
        self.skip = settings.get("skip")
        self.exit = int(settings.get("exit", 0))
        self.timeout = float(settings.get("timeout", DEFAULT_TIMEOUT))

    def where(self):
        return f"{self.path}:{self.line}"


def parse_settings(comment, where):
    out = {}
    comment, _, reason = comment.partition("skip")  # a skip reason is the rest of the comment, commas and all
    if _:
        if comment.strip().rstrip(",").strip():
            raise SystemExit(f"{where}: 'doc-test: skip' goes alone or last in its comment")
        if not reason.strip():
            raise SystemExit(f"{where}: 'doc-test: skip' needs a reason")
        return {"skip": reason.strip()}
    for part in comment.split(","):
        part = part.strip()
        key, _, value = part.partition(" ")
        if key not in ("exit", "timeout"):
            raise SystemExit(f"{where}: unknown doc-test setting '{part}' (known: skip REASON, exit N, timeout S)")
        out[key] = value.strip()
    return out


def blocks_of(path, shown):
    """The fenced blocks of one Markdown file, with the settings of the comment before each."""
    lines = open(path, encoding="utf-8").read().split("\n")
    found, errors = [], []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence, lang = m.group(1), m.group(2), m.group(3)
        start = i + 1  # 1-based line of the opening fence
        body = []
        i += 1
        while i < len(lines) and not re.fullmatch(re.escape(fence[0]) + "{%d,}" % len(fence), lines[i].strip()):
            body.append(lines[i][len(indent):] if lines[i].startswith(indent) else lines[i])
            i += 1
        i += 1  # the closing fence
        prev = start - 2
        while prev >= 0 and not lines[prev].strip():
            prev -= 1
        settings = {}
        if prev >= 0:
            s = SETTING.search(lines[prev])
            if s:
                settings = parse_settings(s.group(1), f"{shown}:{prev + 1}")
        if lang in FORBIDDEN:
            errors.append(f"{shown}:{start}: a fence marked '{lang or '(no language)'}': mark commands ```sh "
                          "(they are run) and everything else ```text, ```lua, ```json ... (docs/index.md)")
            continue
        if settings and lang != RUN:
            errors.append(f"{shown}:{start}: a doc-test comment before a ```{lang} block (only ```sh blocks run)")
        text = "\n".join(body) + "\n"
        if lang == "json":
            try:
                json.loads(text)
            except ValueError as e:
                errors.append(f"{shown}:{start}: the ```json block is not JSON: {e}")
        found.append(Block(shown, start, lang, indent, text, settings))
    return found, errors


LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
HEADING = re.compile(r"^#{1,6}\s+(.*?)\s*$")


def slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    h = re.sub(r"[^\w\- ]", "", heading.replace("`", "").lower())
    return h.replace(" ", "-")


def anchors_of(path):
    out, fenced = set(), False
    for line in open(path, encoding="utf-8"):
        if FENCE.match(line):
            fenced = not fenced
        m = None if fenced else HEADING.match(line)
        if m:
            out.add(slug(m.group(1)))
    return out


def link_errors(path, shown):
    """Relative links of a page that lead nowhere: a missing file, or an anchor no heading has."""
    errors, fenced = [], False
    for n, line in enumerate(open(path, encoding="utf-8"), 1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if fenced:
            continue
        for target in LINK.findall(line):
            if re.match(r"^[a-z]+:", target):
                continue  # http:, https:, mailto:
            file, _, anchor = target.partition("#")
            dest = os.path.normpath(os.path.join(os.path.dirname(path), file)) if file else path
            if not os.path.exists(dest):
                errors.append(f"{shown}:{n}: link to '{target}': no such file")
            elif anchor and dest.endswith(".md") and anchor not in anchors_of(dest):
                errors.append(f"{shown}:{n}: link to '{target}': no heading with that anchor")
    return errors


def make_tree(work, source, binary):
    """A folder that looks like the top of a checkout, for one block."""
    os.makedirs(work)
    for name in os.listdir(source):
        if name in (".git", "build") or name.startswith("build-") or name == "Testing":
            continue
        src = os.path.join(source, name)
        dst = os.path.join(work, name)
        if name in COPIED and os.path.isdir(src):
            shutil.copytree(src, dst, symlinks=True)
        else:
            os.symlink(src, dst)
    os.symlink(os.path.dirname(binary), os.path.join(work, "build"))  # the build folder itself: ctest works too


def run_block(block, root, source, binary, index):
    work = os.path.join(root, f"block{index:03d}")
    make_tree(work, source, binary)
    script = os.path.join(root, f"block{index:03d}.sh")
    with open(script, "w", encoding="utf-8") as f:
        f.write(block.text)
    env = dict(os.environ)
    env["PATH"] = os.path.join(work, "build") + os.pathsep + env.get("PATH", "")
    env.pop("DEMLAB_MATERIALS", None)
    env.pop("DEMLAB_LUA_PATH", None)
    t0 = time.monotonic()
    p = subprocess.Popen(["bash", "-e", "-o", "pipefail", script], cwd=work, env=env, stdin=subprocess.DEVNULL,
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        out, _ = p.communicate(timeout=block.timeout)
        code = p.returncode
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)  # the block's own process group: demlab and its children too
        out, _ = p.communicate()
        code = None
    out = out.decode("utf-8", "replace")
    seconds = time.monotonic() - t0
    shutil.rmtree(work, ignore_errors=True)
    return code, out, seconds


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", required=True, help="the built demlab")
    ap.add_argument("--source", required=True, help="the top of the checkout")
    ap.add_argument("--work", help="scratch folder (default: a temporary one, removed after)")
    ap.add_argument("--expect-failures", default=None,
                    help="FILE:LINE,... the blocks that must fail (the self-test of this script)")
    ap.add_argument("files", nargs="+")
    args = ap.parse_args()
    source = os.path.abspath(args.source)
    binary = os.path.abspath(args.binary)
    if not os.access(binary, os.X_OK):
        raise SystemExit(f"no demlab binary at {binary}")

    blocks, errors = [], []
    for f in args.files:
        shown = os.path.relpath(os.path.abspath(f), source)
        b, e = blocks_of(f, shown)
        blocks += b
        errors += e + link_errors(f, shown)
    root = tempfile.mkdtemp(prefix="demlab_docs_", dir=args.work)
    failed = []
    try:
        for k, b in enumerate(blocks):
            if b.lang != RUN:
                continue
            if b.skip:
                print(f"{b.where()}: skipped ({b.skip})", flush=True)
                continue
            code, out, seconds = run_block(b, root, source, binary, k)
            if code == b.exit:
                print(f"{b.where()}: ok ({seconds:.1f} s)", flush=True)
                continue
            why = f"timed out after {b.timeout:.0f} s" if code is None else f"exit {code}, expected {b.exit}"
            failed.append(b.where())
            tail = "\n".join(out.rstrip("\n").split("\n")[-40:])
            print(f"{b.where()}: FAILED ({why}, {seconds:.1f} s)\n--- the block:\n{b.text}--- its output (end):\n"
                  f"{tail}\n---", flush=True)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    for e in errors:
        print(e)
    if args.expect_failures is not None:
        want = sorted(w for w in args.expect_failures.split(",") if w)
        got = sorted(failed + [e.split(": ", 1)[0] for e in errors])
        if got == want:
            print(f"self-test: exactly the expected blocks failed: {', '.join(want)}")
            return 0
        print(f"self-test: expected {want} to fail, got {got}")
        return 1
    runnable = sum(1 for b in blocks if b.lang == RUN and not b.skip)
    print(f"{runnable} blocks run, {len(failed)} failed, {len(errors)} fence or link errors")
    return 1 if failed or errors else 0


if __name__ == "__main__":
    sys.exit(main())
