"""Every runnable block of README.md and docs/*.md runs, so the documentation cannot go stale.

A fenced block is runnable when the line before it is `<!-- runnable -->` (docs/architecture.md,
"Documentation whose commands are tested"). The blocks of one page run in order in one scratch
folder that holds `examples/`, `tests/` and `target/release/` (links to the repository's), a copy
of the packaged `fmu/` and `.venv` (the venv running this test), with `target/release` first on
PATH. A slow command runs on a small case through SUBSTITUTIONS; the page shows the real one.
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO, RELEASE

MARKER = "<!-- runnable -->"
PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]

# (pattern, replacement) applied in order to every line of a shell block.
REWRITES = [
    # The harness has built everything; inside the scratch folder there is no Cargo.toml.
    (re.compile(r"^cargo build --release\s*$"), ":"),
    (re.compile(r"\bcargo run --release( --)?"), "uvlm-fmu"),
]

# Per subcommand: the options a small case sets (a given value is replaced, a missing option is
# appended). Keeps every page's blocks within seconds on two cores.
SUBSTITUTIONS = {
    "simulate": {"--stop": "0.1"},
    "flutter": {
        "--chordwise": "2",
        "--spanwise": "4",
        "--wake-rows": "8",
        "--count": "2",
        "--tolerance": "1000",
        "--duration": "1.0",
    },
    "static": {"--chordwise": "2", "--spanwise": "4", "--wake-rows": "8"},
}

# The default case (`uvlm-fmu` without a subcommand).
DEFAULT_CASE = {"--stop": "0.1"}

SUBCOMMAND = re.compile(r"\buvlm-fmu\s+(\w+)")
DEFAULT_CASE_COMMAND = re.compile(r"\buvlm-fmu(\s+--|$)")


def runnable_blocks(page):
    """(line number, language, text) of every runnable fenced block of `page`."""
    lines = page.read_text().split("\n")
    blocks = []
    for i, line in enumerate(lines):
        if line.strip() != MARKER:
            continue
        fence = lines[i + 1].strip()
        assert fence.startswith("```"), f"{page.name}:{i + 1}: {MARKER} must precede a fence"
        language = fence[3:].strip()
        end = next(j for j in range(i + 2, len(lines)) if lines[j].strip() == "```")
        blocks.append((i + 2, language, "\n".join(lines[i + 2 : end])))
    return blocks


def set_option(command, option, value):
    """`command` with `option value`: the given value replaced, or the option appended."""
    pattern = re.compile(rf"(\s{re.escape(option)})(\s+|=)\S+")
    if pattern.search(command):
        return pattern.sub(rf"\g<1>\g<2>{value}", command)
    return f"{command} {option} {value}"


def substitute(line):
    """The command the test runs for one (continuation-joined) shell line."""
    code = line.partition(" #")[0].rstrip()
    for pattern, replacement in REWRITES:
        code = pattern.sub(replacement, code)
    match = SUBCOMMAND.search(code)
    options = SUBSTITUTIONS.get(match.group(1), {}) if match else {}
    if DEFAULT_CASE_COMMAND.search(code):
        options = DEFAULT_CASE
    for option, value in options.items():
        code = set_option(code, option, value)
    return code


def shell_script(block):
    """The block as bash: continuation lines joined, comments dropped, every line substituted."""
    joined = block.replace("\\\n", " ")
    commands = [substitute(line) for line in joined.split("\n")]
    return "set -euo pipefail\n" + "\n".join(c for c in commands if c and not c.startswith("#"))


def scratch_folder(tmp_path, fmu_dir):
    """A folder that looks like the repository to the documented commands."""
    for name in ["examples", "tests"]:
        (tmp_path / name).symlink_to(REPO / name)
    (tmp_path / "target").mkdir()
    (tmp_path / "target" / "release").symlink_to(RELEASE)
    (tmp_path / ".venv").symlink_to(Path(sys.prefix))
    shutil.copytree(fmu_dir, tmp_path / "fmu")
    env = dict(os.environ)
    env["PATH"] = f"{RELEASE}{os.pathsep}{Path(sys.executable).parent}{os.pathsep}{env['PATH']}"
    return env


def test_substitutions_keep_the_command_and_shrink_the_case():
    assert substitute("cargo run --release") == "uvlm-fmu --stop 0.1"
    assert substitute("cargo run --release -- package --out fmu") == "uvlm-fmu package --out fmu"
    assert (
        substitute("uvlm-fmu simulate a.ssd --stop 4 --out o   # note")
        == "uvlm-fmu simulate a.ssd --stop 0.1 --out o"
    )
    assert substitute("X=1 uvlm-fmu simulate a.ssd").endswith("a.ssd --stop 0.1")
    assert "--count 2" in substitute("uvlm-fmu flutter --case c.json --count 11")
    assert substitute("uvlm-fmu validate") == "uvlm-fmu validate"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_runnable_blocks_of_the_page_run(page, fmu_dir, tmp_path):
    blocks = runnable_blocks(page)
    env = scratch_folder(tmp_path, fmu_dir)
    for line, language, text in blocks:
        where = f"{page.relative_to(REPO)}:{line}"
        if language == "sh":
            script = shell_script(text)
            command = ["bash", "-c", script]
        elif language == "python":
            script = text
            command = [sys.executable, "-c", script]
        else:
            pytest.fail(f"{where}: a runnable block must be sh or python, not {language!r}")
        print(f"--- {where}\n{script}")
        run = subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True)
        assert run.returncode == 0, (
            f"{where}: the documented {language} block failed (exit {run.returncode})\n"
            f"ran:\n{script}\nstdout:\n{run.stdout[-3000:]}\nstderr:\n{run.stderr[-3000:]}"
        )
