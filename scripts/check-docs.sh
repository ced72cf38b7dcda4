#!/usr/bin/env bash
# Checks that the documentation names only what exists, and speaks in the
# present tense. Run from the repository root: bash scripts/check-docs.sh
#
# For README.md and docs/**/*.md:
#   - every relative link target exists, and a `file.md#section` anchor names
#     a heading of that file (GitHub's anchor rules);
#   - every backticked repository path (`common/core/src/policy.rs`,
#     `scripts/soak.py`, `deploy/...`) exists;
#   - every `crossing_xxx::module` path names a module file that exists
#     (`module.rs` or `module/mod.rs` in the crate's src/; first segment only);
#   - a backticked `cargo ... -p NAME --test T` names a workspace package and
#     an existing test target.
# For README.md, docs/ (except docs/experiments/, the dated history) and
# every *.rs file: none of the narration phrases "this round", "last round",
# "previous commit", "(was ".
# Exits non-zero with the list of what is stale.
set -euo pipefail

cd "$(dirname "$0")/.."

python3 - <<'PY'
import os
import re
import sys
import subprocess

ROOT = os.getcwd()
CRATES = {
    "crossing_core": "common/core/src",
    "crossing_wire": "common/wire/src",
    "crossing_data": "common/data/src",
    "crossing_record": "common/record/src",
    "sim_bridge": "sim-bridge/src",
    "crossing_vision": "common/vision/src",
    "crossing_net": "common/net/src",
    "crossing_ros2": "common/ros2/src",
    "crossing_proc": "common/proc/src",
    "crossing_deploy": "common/deploy/src",
    "crossing_camera": "common/camera/src",
    "wheelchair": "wheelchair/src",
    "drone": "drone/src",
}
# Top-level folders whose backticked paths are checked.
PATH_ROOTS = (
    "common/", "wheelchair/", "drone/", "sim-bridge/", "tests/", "fuzz/",
    "scripts/", "deploy/", "docs/", "tools/", "vendor/", ".ci/",
)
NARRATION = ["this round", "last round", "previous commit", "(was "]

problems = []


def md_files():
    out = ["README.md"]
    for d, _, files in os.walk("docs"):
        out += [os.path.join(d, f) for f in sorted(files) if f.endswith(".md")]
    return out


def strip_code_blocks(text):
    """The text with fenced code blocks blanked (line numbers kept)."""
    lines, fenced = [], False
    for line in text.split("\n"):
        if line.lstrip().startswith("```"):
            fenced = not fenced
            lines.append("")
        else:
            lines.append("" if fenced else line)
    return lines


def anchors(path):
    """GitHub's anchors of the headings of a markdown file."""
    seen, out = {}, set()
    for line in strip_code_blocks(open(path, encoding="utf-8").read()):
        m = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        title = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", m.group(1))
        slug = title.strip().lower()
        slug = re.sub(r"[^\w\- ]", "", slug)
        slug = slug.replace(" ", "-")
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        out.add(slug if n == 0 else f"{slug}-{n}")
    return out


def module_exists(crate_dir, module):
    return os.path.isfile(os.path.join(crate_dir, module + ".rs")) or os.path.isfile(
        os.path.join(crate_dir, module, "mod.rs")
    )


def check_markdown(path):
    lines = strip_code_blocks(open(path, encoding="utf-8").read())
    base = os.path.dirname(path)
    for no, line in enumerate(lines, 1):
        where = f"{path}:{no}"
        # Links [text](target), not images of remote sites.
        for target in re.findall(r"\]\(([^)\s]+)\)", line):
            if re.match(r"^[a-z][a-z0-9+.-]*:", target):
                continue  # http:, https:, mailto:
            file_part, _, anchor = target.partition("#")
            dest = os.path.normpath(os.path.join(base, file_part)) if file_part else path
            if not os.path.exists(dest):
                problems.append(f"{where}: link target does not exist: {target}")
                continue
            if anchor and dest.endswith(".md") and anchor not in anchors(dest):
                problems.append(f"{where}: no heading for anchor: {target}")
        for code in re.findall(r"`([^`]+)`", line):
            check_code_span(where, base, code)


def workspace_packages():
    names = set()
    for d, dirs, files in os.walk("."):
        dirs[:] = [x for x in dirs if x not in ("target", "vendor", ".git")]
        if "Cargo.toml" in files:
            text = open(os.path.join(d, "Cargo.toml"), encoding="utf-8").read()
            m = re.search(r'^\[package\][^\[]*?^name\s*=\s*"([^"]+)"', text, re.M | re.S)
            if m:
                names.add(m.group(1))
    return names


def test_targets():
    names = set()
    for d, dirs, files in os.walk("."):
        dirs[:] = [x for x in dirs if x not in ("target", "vendor", ".git")]
        if os.path.basename(d) == "tests":
            names |= {f[:-3] for f in files if f.endswith(".rs")}
    return names


PACKAGES = workspace_packages()
TESTS = test_targets()


def check_command(where, code):
    """`cargo ... -p NAME` names a package, `--test NAME` a test target."""
    if not code.startswith("cargo "):
        return
    for pkg in re.findall(r"(?:-p|--package)\s+([A-Za-z0-9_-]+)", code):
        if pkg not in PACKAGES:
            problems.append(f"{where}: no workspace package {pkg}: {code}")
    for t in re.findall(r"--test\s+([A-Za-z0-9_]+)", code):
        if t not in TESTS:
            problems.append(f"{where}: no test target {t}: {code}")


def check_code_span(where, base, code):
    check_command(where, code)
    for word in re.split(r"[\s,;()]+", code):
        word = word.strip("'\"")
        m = re.match(r"^(crossing_[a-z0-9]+|wheelchair|drone|common)::([a-z_][a-z0-9_]*)", word)
        if m and m.group(1) not in CRATES:
            problems.append(f"{where}: no crate {m.group(1)} (in {word})")
            continue
        if m:
            crate_dir = CRATES[m.group(1)]
            if not module_exists(crate_dir, m.group(2)):
                problems.append(
                    f"{where}: module {m.group(1)}::{m.group(2)} not found "
                    f"({crate_dir}/{m.group(2)}.rs or {m.group(2)}/mod.rs)"
                )
            continue
        if not word.startswith(PATH_ROOTS):
            continue
        if any(c in word for c in "<>*{}|$") or "..." in word:
            continue  # a pattern or placeholder, not a path
        path = word.rstrip(".:")
        if "/" not in path or path.endswith("/"):
            if not os.path.exists(path.rstrip("/")):
                problems.append(f"{where}: path does not exist: {word}")
            continue
        if not os.path.exists(path):
            problems.append(f"{where}: path does not exist: {word}")


def check_narration():
    files = [f for f in md_files() if not f.startswith("docs/experiments/")]
    tracked = subprocess.run(
        ["git", "ls-files", "*.rs"], capture_output=True, text=True, check=False
    ).stdout.split()
    files += [f for f in tracked if not f.startswith("vendor/") and os.path.isfile(f)]
    for f in files:
        with open(f, encoding="utf-8", errors="replace") as fh:
            for no, line in enumerate(fh, 1):
                low = line.lower()
                for phrase in NARRATION:
                    if phrase in low:
                        problems.append(f"{f}:{no}: narration \"{phrase}\": {line.strip()[:100]}")


for f in md_files():
    check_markdown(f)
check_narration()

if problems:
    print(f"check-docs: {len(problems)} stale reference(s) or narration(s):")
    for p in problems:
        print("  " + p)
    sys.exit(1)
print(f"check-docs: {len(md_files())} markdown files and the Rust sources are consistent")
PY
