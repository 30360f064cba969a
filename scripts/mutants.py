#!/usr/bin/env python3
"""make test-mutants: each mutation of tests/mutants.txt applied alone to a scratch copy of the tree, its suites run.

A mutation is caught when one of its suites fails, and caught as documented when the test its entry names
(`expect:`) is among the failed ones. The run fails when a mutation survives, when one is caught only by other
tests than the one named, when a mutation's text is not found exactly once in its file (the list is stale), when a
mutant does not build, or when the unmutated copy does not pass the suites first (docs/reliability.md, "Mutations").
An entry with `pending:` (its test is not written yet) is listed as PENDING and not run.
Usage: scripts/mutants.py [--core] [--keep] [--list] [NAME...]   (--core: the entries marked `core: yes` only)
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

TOP = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIST = os.path.join(TOP, "tests", "mutants.txt")
JOBS = os.environ.get("DP_MUTANT_JOBS", "2")


class Mutation:
    def __init__(self, name, line):
        self.name, self.line = name, line
        self.why = self.file = self.expect = self.pending = ""
        self.suites, self.core, self.hunks = [], False, []  # hunks: [(old lines, new lines)]


def parse(path):
    """The list's entries; a malformed entry stops the run with FILE:LINE."""
    muts, m = [], None
    with open(path, encoding="utf-8") as f:
        for n, raw in enumerate(f, 1):
            line = raw.rstrip("\n")
            where = f"{path}:{n}"
            if not line.strip() or line.startswith("#"):
                continue
            if line.startswith("== "):
                m = Mutation(line[3:].strip(), n)
                muts.append(m)
                continue
            if m is None:
                sys.exit(f"mutants: {where}: text before the first '== NAME'")
            if line == "@@":  # ends a replacement that has no '+' lines (a deletion); the next '-' starts another
                if not m.hunks:
                    sys.exit(f"mutants: {where}: '@@' before any '-' line")
                m.hunks.append(([], []))
                continue
            if line[:2] in ("- ", "-\t") or line == "-":
                if not m.hunks or m.hunks[-1][1]:
                    m.hunks.append(([], []))
                m.hunks[-1][0].append(line[2:])
            elif line[:2] in ("+ ", "+\t") or line == "+":
                if not m.hunks:
                    sys.exit(f"mutants: {where}: '+' before any '-' line")
                m.hunks[-1][1].append(line[2:])
            else:
                key, sep, value = line.partition(":")
                value = value.strip()
                if not sep or key not in ("why", "file", "suites", "expect", "core", "pending"):
                    sys.exit(f"mutants: {where}: expected 'why:', 'file:', 'suites:', 'expect:', 'core:', 'pending:', "
                             "'- ' or '+ '")
                if key == "suites":
                    m.suites = value.split()
                elif key == "core":
                    m.core = value == "yes"
                else:
                    setattr(m, key, value)
    for m in muts:
        if not (m.file and m.suites and m.hunks and m.expect):
            sys.exit(f"mutants: {path}:{m.line}: {m.name}: needs file, suites, expect and at least one '-' line")
    return muts


def apply(text, hunks, name):
    """Each hunk's lines, compared without their indentation, found exactly once and replaced (indented as found)."""
    for old, new in filter(lambda h: h[0], hunks):
        lines = text.split("\n")
        want = [s.strip() for s in old]
        hits = [i for i in range(len(lines) - len(want) + 1)
                if [s.strip() for s in lines[i:i + len(want)]] == want]
        if len(hits) != 1:
            raise ValueError(f"{name}: '{old[0].strip()}' found {len(hits)} times (want exactly 1): the list is stale")
        i = hits[0]
        indent = re.match(r"\s*", lines[i]).group(0)
        lines[i:i + len(want)] = [indent + s.strip() if s.strip() else "" for s in new]
        text = "\n".join(lines)
    return text


# The scratch copy's make is a make of its own: not a sub-make of the one that started this script.
ENV = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL", "MAKEOVERRIDES")}


def run(cmd, cwd, log):
    with open(log, "w") as f:
        return subprocess.call(cmd, cwd=cwd, stdout=f, stderr=subprocess.STDOUT, shell=True, env=ENV)


def failed_tests(log):
    """The CUnit tests a log reports as failed ("  Test: NAME ..." then FAILED), or what else ended the suite."""
    names, current, tail = [], None, ""
    with open(log, errors="replace") as f:
        for line in f:
            t = re.match(r"\s+Test: (.*?) \.\.\.", line)
            if t:
                current = t.group(1)
            if "FAILED" in line and current and current not in names:
                names.append(current)
            tail = line.strip() or tail
    return names, tail


def suite_cmd(suite):
    """A CUnit suite (build/tests/NAME): how to run it, and what to build for it."""
    return f"DP_BIN=build/bin build/tests/{suite}", f"build/tests/{suite}"


def build_targets(suites):
    return " ".join(suite_cmd(s)[1] for s in suites)


def check_suites(scratch, suites, logdir, tag):
    """{suite: (rc, failed test names, last line)} for one copy of the tree."""
    res = {}
    for s in suites:
        log = os.path.join(logdir, f"{tag}.{s}.log")
        rc = run(suite_cmd(s)[0], scratch, log)
        names, tail = failed_tests(log)
        res[s] = (rc, names, tail, log)
    return res


def main(argv):
    core_only = "--core" in argv
    keep = "--keep" in argv
    names = [a for a in argv if not a.startswith("--")]
    muts = parse(LIST)
    if "--list" in argv:
        for m in muts:
            print(f"{m.name:24} {'core' if m.core else '    '} {m.why}")
        return 0
    known = {m.name for m in muts}
    for n in names:
        if n not in known:
            sys.exit(f"mutants: no mutation named {n} in {LIST}")
    sel = [m for m in muts if (not names or m.name in names) and (m.core or not core_only)]
    # A pending entry names a test that is not written yet: listed in the table, not run, not counted.
    pending = [m for m in sel if m.pending]
    sel = [m for m in sel if not m.pending]
    t_start = time.time()
    scratch = tempfile.mkdtemp(prefix="dp_mutants.")
    logdir = os.path.join(scratch, "logs")
    tree = os.path.join(scratch, "tree")
    os.makedirs(logdir)
    try:
        # The tree as it is in this checkout (tracked and new files, edits included), without build/.
        files = subprocess.check_output(["git", "ls-files", "-z", "-c", "-o", "--exclude-standard"],
                                        cwd=TOP).decode().split("\0")
        for rel in filter(None, files):
            src = os.path.join(TOP, rel)
            if not os.path.isfile(src) or rel.startswith("build/"):
                continue
            dst = os.path.join(tree, rel)
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            shutil.copy2(src, dst)
        suites = []
        for m in sel:
            suites += [s for s in m.suites if s not in suites]
        print(f"mutants: {len(sel)} mutations, suites {' '.join(suites)}; scratch copy {tree}", flush=True)
        # The unmutated copy first: every suite must pass, or a failure would prove nothing.
        log = os.path.join(logdir, "base.build.log")
        if run(f"make -j{JOBS} --no-print-directory all {build_targets(suites)}", tree, log) != 0:
            print(open(log).read()[-3000:])
            sys.exit("mutants: the unmutated copy does not build")
        for s, (rc, fl, tail, lg) in check_suites(tree, suites, logdir, "base").items():
            if rc != 0:
                print(open(lg, errors="replace").read()[-3000:])
                sys.exit(f"mutants: {s} fails on the unmutated copy ({', '.join(fl) or tail}): fix that first")
        print(f"mutants: the unmutated copy passes ({time.time() - t_start:.0f} s)", flush=True)

        rows, bad = [], 0
        for m in sel:
            t0 = time.time()
            path = os.path.join(tree, m.file)
            with open(path, encoding="utf-8") as f:
                orig = f.read()
            try:
                mutated = apply(orig, m.hunks, m.name)
            except ValueError as e:
                rows.append((m, "STALE", str(e), 0.0))
                bad += 1
                continue
            with open(path, "w", encoding="utf-8") as f:
                f.write(mutated)
            try:
                log = os.path.join(logdir, f"{m.name}.build.log")
                if run(f"make -j{JOBS} --no-print-directory all {build_targets(m.suites)}", tree, log) != 0:
                    rows.append((m, "NO BUILD", open(log).read()[-400:].strip().splitlines()[-1], time.time() - t0))
                    bad += 1
                    continue
                res = check_suites(tree, m.suites, logdir, m.name)
            finally:
                with open(path, "w", encoding="utf-8") as f:
                    f.write(orig)
            caught = []
            for s, (rc, fl, tail, lg) in res.items():
                if rc != 0:
                    caught += [f"{s}: {n}" for n in fl] or [f"{s}: exit {rc} ({tail[:60]})"]
            if not caught:
                verdict = "SURVIVED"
            elif any(m.expect == c or c.endswith(": " + m.expect) for c in caught):
                verdict = "caught"
            else:
                verdict = "OTHER"  # caught, but not by the test named for it
            bad += verdict != "caught"
            rows.append((m, verdict, "; ".join(caught) or "-", time.time() - t0))
            print(f"  {m.name:24} {verdict:8} {time.time() - t0:5.0f} s  {'; '.join(caught) or '-'}", flush=True)

        print("\n| mutation | what | verdict | caught by (suite: test) | other failures | s |\n|---|---|---|---|---|---|")
        for m, verdict, by, dt in rows:
            others = [c for c in by.split("; ") if c != m.expect and not c.endswith(": " + m.expect) and c != "-"]
            named = m.expect if verdict == "caught" else "-"
            print(f"| {m.name} | {m.why} | {verdict} | {named} | {len(others)} | {dt:.0f} |")
        for m in pending:
            print(f"| {m.name} | {m.why} | PENDING | {m.expect} ({m.pending}) | - | - |")
        total = time.time() - t_start
        print(f"\nmutants: {len(rows)} mutations, {sum(r[1] == 'caught' for r in rows)} caught by their named test, "
              f"{bad} not, {len(pending)} pending; {total:.0f} s")
        if bad:
            print(f"mutants: logs kept in {logdir}")
            keep = True
        return 1 if bad else 0
    finally:
        if not keep:
            shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
