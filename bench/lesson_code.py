#!/usr/bin/env python3
"""Runs every ```python block of lessons/*.md the way a student following the course would.

    bench/lesson_code.sh                      # with the cuts below: a few minutes
    LESSON_CODE_FULL=1 bench/lesson_code.sh   # nothing cut: the lessons' own step counts
    bench/lesson_code.sh --list               # only parse, validate and list the blocks

Marks. Every ```python fence's info string must be `python <kind> [file=NAME.py] [wrong=TEXT]`,
words separated by single spaces; an unmarked or malformed one is refused (file:line, exit 2)
before anything runs. Kinds:
  run        a program the student runs as is; starts a new program.
  continues  continues the current program of the same lesson (its last `run` block and the
             `continues` blocks after it): the `run` block and its `continues` blocks are joined,
             in order, into ONE program, run once.
  sketch     pseudo-code: only compiled (compile()), not run.
  ros2       needs ROS 2 (rclpy, message types): only compiled, not run.
  file=NAME.py   (with `run`) the lesson tells the student to save the program as NAME.py: the
                 program (the block plus its `continues` blocks) is written as NAME.py and run
                 as `python NAME.py`; later programs can `from NAME import ...`.
  wrong=TEXT     (with `run` or `continues`) the program is wrong on purpose: it must exit
                 non-zero with TEXT in its stderr (with every block's TEXT, if several have one).

How it runs. The lessons in file-name order, their blocks in order, in ONE working directory for
the whole course (a fresh temp dir, printed; LESSON_CODE_DIR=path uses that one), so what one
lesson saves (models, robo.py, obstaculos.py) is there for the next. A program without `file=` is
written there as lessonNN_lLINE.py (NN the lesson's number, LINE its `run` fence's line) and run
as `python lessonNN_lLINE.py`. Each program is its own process (this interpreter, i.e. the
venv's python), with a timeout (LESSON_CODE_TIMEOUT seconds, default 600 cut / 7200 full), and
only these environment settings added: MPLBACKEND=Agg, SDL_VIDEODRIVER=dummy (no display),
OMP_NUM_THREADS=1 and MKL_NUM_THREADS=1 (PyTorch on one thread). Its stdout and stderr are kept
in the logs directory (printed). A `run`/`continues` program must exit 0; a `wrong=` one must
fail with its TEXT; `sketch`/`ros2` blocks must compile.

Cuts (unless LESSON_CODE_FULL=1). Only step and episode counts change, and only in the code that
runs, i.e. in the program files written (a file= file such as robo.py is the cut program too);
the compiled-only blocks are checked as written. Each integer literal N below becomes
max(1, N // 10) (LESSON_CODE_CUT=K divides by K instead), written with `_` groups like the
lessons:
  total_timesteps=N            training steps (every learn call)
  N // n_envs                  the checkpoint spacing of lesson 6 (save_freq=max(N // n_envs, 1))
  ppo_model_N_steps            the checkpoint lesson 6 loads, which the cut spacing still writes
  range(N), N >= 1000          fixed-length loops (lesson 2 watches 1000 steps at 50 fps)
  episodios=N                  evaluation episodes of the lessons' own functions
  n_eval_episodes=N            evaluation episodes of evaluate_policy
The table is printed at the start, and every substitution made is printed with its block.

Downloads. Lesson 7 loads a model downloaded from the playground,
reforco-job-1-ObstacleAvoid-v0.safetensors. Before the first program that names it, if it is not
in the working directory yet, it is made there: with `reforco train --env ObstacleAvoid-v0
--preset tuned --timesteps 2048 --seed 0 --out FILE` (the file the playground's download serves)
when a reforco binary is at $REFORCO or target/release/reforco; otherwise with a stand-in, the
state dict of SB3's PPO("MlpPolicy", DesvioDeObstaculos()) written with safetensors' save_file.
Which one was used is printed.

Output: one line per block (file:line, kind, outcome: ok / failed as expected with TEXT /
compiled only / FAILED + the tail of stderr, with the program's lines mapped back to the
lessons), then a one-line summary with the counts per kind and the failures. Exit status 1 if
any block failed its expectation.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LESSONS = ROOT / "lessons"
KINDS = ("run", "continues", "sketch", "ros2")
MARK = re.compile(
    r"python (?P<kind>[a-z0-9]+)(?: file=(?P<file>[^ ]*))?(?: wrong=(?P<wrong>[^ ]*))?"
)
FILE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\.py")
FENCE = re.compile(r"^(?P<indent> {0,3})(?P<fence>`{3,}|~{3,})(?P<info>.*)$")
TAIL_LINES = 15


def shown(path: Path) -> str:
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


# --- parsing ----------------------------------------------------------------------------------


@dataclass
class Block:
    path: Path
    line: int  # 1-based line of the opening fence
    info: str
    code: str
    kind: str = ""
    file: str | None = None
    wrong: str | None = None

    @property
    def where(self) -> str:
        return f"{shown(self.path)}:{self.line}"


def fenced_blocks(path: Path) -> list[tuple[int, str, str]]:
    """(line, info string, content) of every fenced code block, CommonMark-style fences."""
    out = []
    lines = path.read_text(encoding="utf-8").splitlines()
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m or (m["fence"][0] == "`" and "`" in m["info"]):
            i += 1
            continue
        start, indent, fence, info = i, len(m["indent"]), m["fence"], m["info"].strip()
        body = []
        i += 1
        while i < len(lines):
            close = re.match(r"^ {0,3}(`{3,}|~{3,})\s*$", lines[i])
            if close and close[1][0] == fence[0] and len(close[1]) >= len(fence):
                break
            line = lines[i]
            body.append(line[min(indent, len(line) - len(line.lstrip(" "))):])
            i += 1
        out.append((start + 1, info, "\n".join(body) + "\n"))
        i += 1
    return out


def python_blocks(paths: list[Path]) -> tuple[list[Block], list[str]]:
    blocks, errors = [], []
    for path in paths:
        for line, info, code in fenced_blocks(path):
            if info.split(" ", 1)[0] != "python":
                continue
            b = Block(path, line, info, code)
            m = MARK.fullmatch(info)
            if info == "python":
                errors.append(f"{b.where}: unmarked python block (mark it `python <kind> ...`)")
                continue
            if not m or m["kind"] not in KINDS:
                errors.append(
                    f"{b.where}: bad mark {info!r}: expected `python <kind> [file=NAME.py] "
                    f"[wrong=TEXT]`, kind one of {', '.join(KINDS)}, single spaces"
                )
                continue
            b.kind, b.file, b.wrong = m["kind"], m["file"], m["wrong"]
            if b.file is not None and (b.kind != "run" or not FILE_NAME.fullmatch(b.file)):
                errors.append(f"{b.where}: file= needs kind run and a NAME.py, got {info!r}")
                continue
            if b.wrong is not None and (b.kind not in ("run", "continues") or not b.wrong):
                errors.append(f"{b.where}: wrong= needs kind run or continues and a TEXT, got {info!r}")
                continue
            blocks.append(b)
    return blocks, errors


# --- cuts -------------------------------------------------------------------------------------


def _int(s: str) -> int:
    return int(s.replace("_", ""))


@dataclass
class Cut:
    what: str
    pattern: re.Pattern
    minimum: int = 0  # only literals >= minimum are cut
    used: int = 0

    def apply(self, code: str, factor: int, log: list[str]) -> str:
        def repl(m: re.Match) -> str:
            n = _int(m["n"])
            if n < self.minimum:
                return m[0]
            new = max(1, n // factor)
            new_s = f"{new:_}" if "_" in m["n"] else str(new)
            out = m[0][: m.start("n") - m.start()] + new_s + m[0][m.end("n") - m.start():]
            self.used += 1
            log.append(f"{m[0]} -> {out}")
            return out

        return self.pattern.sub(repl, code)


def cuts() -> list[Cut]:
    num = r"(?P<n>\d[\d_]*)(?![\d_.])"
    return [
        Cut("total_timesteps=N", re.compile(r"total_timesteps=" + num)),
        Cut("N // n_envs", re.compile(r"(?<![\w.])" + num + r" // n_envs")),
        Cut("ppo_model_N_steps", re.compile(r"ppo_model_(?P<n>\d+)_steps")),
        Cut("range(N), N >= 1000", re.compile(r"range\(" + num + r"\)"), minimum=1000),
        Cut("episodios=N", re.compile(r"\bepisodios=" + num)),
        Cut("n_eval_episodes=N", re.compile(r"\bn_eval_episodes=" + num)),
    ]


# --- running ----------------------------------------------------------------------------------


@dataclass
class Program:
    blocks: list[Block]
    name: str = ""
    code: str = ""
    line_map: list[tuple[int, Block, int]] = field(default_factory=list)  # (first line, block, offset)
    cut_log: dict[int, list[str]] = field(default_factory=dict)  # id(block) -> substitutions

    @property
    def wrong(self) -> list[str]:
        return [b.wrong for b in self.blocks if b.wrong]

    def build(self, table: list[Cut], factor: int) -> None:
        head = self.blocks[0]
        self.name = head.file or f"lesson{head.path.name[:2]}_l{head.line}.py"
        parts, line = [], 1
        for b in self.blocks:
            log: list[str] = []
            code = b.code
            if factor > 1:
                for cut in table:
                    code = cut.apply(code, factor, log)
            self.cut_log[id(b)] = log
            self.line_map.append((line, b, line - 1))
            parts.append(code)
            line += code.count("\n") + 1  # blocks are joined by one blank line
        self.code = "\n".join(parts)

    def lesson_line(self, n: int) -> str:
        """Where line n of the program comes from, as lessons/x.md:LINE."""
        for first, b, offset in reversed(self.line_map):
            if n >= first:
                return f"{shown(b.path)}:{b.line + n - offset}"
        return "?"


STAND_IN = """\
from safetensors.torch import save_file
from stable_baselines3 import PPO

from obstaculos import DesvioDeObstaculos

sd = PPO("MlpPolicy", DesvioDeObstaculos()).policy.state_dict()
save_file({k: v.contiguous() for k, v in sd.items()}, NAME)
"""


def reforco_binary() -> str | None:
    b = os.environ.get("REFORCO") or str(ROOT / "target" / "release" / "reforco")
    return b if os.access(b, os.X_OK) else None


def make_download(name: str, work: Path, env: dict[str, str], timeout: float) -> tuple[bool, str]:
    """The playground download `name` in `work`: (made, how)."""
    binary = reforco_binary()
    if binary:
        cmd = [binary, "train", "--env", "ObstacleAvoid-v0", "--preset", "tuned", "--timesteps",
               "2048", "--seed", "0", "--log-interval", "0", "--out", name]
        how = " ".join(cmd)
    else:
        cmd = [sys.executable, "-c", STAND_IN.replace("NAME", repr(name))]
        how = "stand-in: SB3's PPO('MlpPolicy', DesvioDeObstaculos()).policy.state_dict(), save_file"
    res = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True, timeout=timeout)
    if res.returncode != 0 or not (work / name).exists():
        return False, how + "\n" + tail(res.stderr)
    return True, how


DOWNLOADS = ("reforco-job-1-ObstacleAvoid-v0.safetensors",)


def map_traceback(text: str, prog: Program) -> str:
    pat = re.compile(r'(File "[^"]*' + re.escape(prog.name) + r'", line )(\d+)')
    return pat.sub(lambda m: f"{m[0]} [{prog.lesson_line(int(m[2]))}]", text)


def child_env() -> dict[str, str]:
    env = dict(os.environ)
    env.update(MPLBACKEND="Agg", SDL_VIDEODRIVER="dummy", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    return env


def tail(text: str, n: int = TAIL_LINES) -> str:
    lines = text.rstrip().splitlines()[-n:]
    return "\n".join("        | " + l for l in lines) if lines else "        | (empty stderr)"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--list", action="store_true", help="only parse, validate and list the blocks")
    ap.add_argument("lessons", nargs="*", help="lesson files (default: all of lessons/*.md)")
    args = ap.parse_args()

    paths = sorted(Path(p).resolve() for p in args.lessons) if args.lessons else sorted(LESSONS.glob("*.md"))
    blocks, errors = python_blocks(paths)

    # Group into programs, in document order.
    items: list[Program | Block] = []
    current: dict[Path, Program] = {}
    for b in blocks:
        if b.kind == "run":
            current[b.path] = Program([b])
            items.append(current[b.path])
        elif b.kind == "continues":
            if b.path not in current:
                errors.append(f"{b.where}: `continues` with no `run` block before it in this lesson")
                continue
            current[b.path].blocks.append(b)
        else:
            items.append(b)
    names: dict[str, str] = {}
    for it in items:
        if isinstance(it, Program) and it.blocks[0].file:
            f = it.blocks[0].file
            if f in names:
                print(f"note: {it.blocks[0].where} saves {f} again (first at {names[f]})")
            names.setdefault(f, it.blocks[0].where)
    if errors:
        for e in errors:
            print("error:", e)
        print(f"refused: {len(errors)} python block(s) without a valid mark")
        return 2

    if args.list:
        for b in blocks:
            print(f"{b.where}  {b.info}")
        return 0

    full = os.environ.get("LESSON_CODE_FULL", "") not in ("", "0")
    factor = 1 if full else int(os.environ.get("LESSON_CODE_CUT", "10"))
    timeout = float(os.environ.get("LESSON_CODE_TIMEOUT", 7200 if factor == 1 else 600))
    table = cuts()

    if os.environ.get("LESSON_CODE_DIR"):
        work = Path(os.environ["LESSON_CODE_DIR"]).resolve()
        work.mkdir(parents=True, exist_ok=True)
        logs = work.parent / (work.name + "-logs")
    else:
        base = Path(tempfile.mkdtemp(prefix="lesson-code-"))
        work, logs = base / "work", base / "logs"
        work.mkdir()
    logs.mkdir(parents=True, exist_ok=True)

    import importlib.metadata as md

    def version(*dists: str) -> str:
        for d in dists:
            try:
                return md.version(d)
            except md.PackageNotFoundError:
                pass
        return "missing"

    print(f"python {sys.version.split()[0]} ({sys.executable})")
    print("packages: " + ", ".join(f"{p[0]} {version(*p)}" for p in
                                   (("stable-baselines3",), ("gymnasium",), ("torch",), ("numpy",),
                                    ("matplotlib",), ("pygame-ce", "pygame"), ("safetensors",),
                                    ("tensorboard",))))
    print(f"reforco binary (for the playground download): {reforco_binary() or 'none, stand-in'}")
    print(f"working directory: {work}")
    print(f"logs: {logs}")
    print(f"timeout per program: {timeout:.0f} s")
    if factor == 1:
        print("cuts: none (LESSON_CODE_FULL)")
    else:
        print(f"cuts: each integer N below becomes max(1, N // {factor}) (LESSON_CODE_FULL=1: none)")
        for c in table:
            print(f"    {c.what}")
    print()

    env = child_env()
    failures: list[str] = []
    counts = {k: 0 for k in KINDS}
    n_programs = 0
    started = time.monotonic()

    for it in items:
        if isinstance(it, Block):
            counts[it.kind] += 1
            try:
                compile(it.code, it.where, "exec")
                print(f"{it.where:<56} {it.kind:<9} compiled only")
            except SyntaxError as e:
                at = f"{shown(it.path)}:{it.line + (e.lineno or 0)}"
                print(f"{it.where:<56} {it.kind:<9} FAILED: does not compile: {e.msg} ({at})")
                failures.append(it.where)
            continue

        prog = it
        n_programs += 1
        prog.build(table, factor)
        for name in DOWNLOADS:
            if name in prog.code and not (work / name).exists():
                made, how = make_download(name, work, env, timeout)
                print(f"download {name}: {'made with ' if made else 'FAILED: '}{how}")
        (work / prog.name).write_text(prog.code, encoding="utf-8")
        t0 = time.monotonic()
        try:
            res = subprocess.run([sys.executable, prog.name], cwd=work, env=env, capture_output=True,
                                 text=True, timeout=timeout)
            rc, out, err, timed_out = res.returncode, res.stdout, res.stderr, False
        except subprocess.TimeoutExpired as e:
            rc, timed_out = None, True
            out = e.stdout.decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
            err = e.stderr.decode(errors="replace") if isinstance(e.stderr, bytes) else (e.stderr or "")
        secs = time.monotonic() - t0
        stem = Path(prog.name).stem
        (logs / f"{prog.blocks[0].path.name[:2]}_{stem}.out").write_text(out, encoding="utf-8")
        (logs / f"{prog.blocks[0].path.name[:2]}_{stem}.err").write_text(err, encoding="utf-8")

        wrong = prog.wrong
        if timed_out:
            ok, outcome = False, f"FAILED: timeout after {timeout:.0f} s"
        elif wrong:
            missing = [t for t in wrong if t not in err]
            if rc == 0:
                ok, outcome = False, f"FAILED: exited 0, expected to fail with {' '.join(wrong)}"
            elif missing:
                ok, outcome = False, f"FAILED: exit {rc}, but {' '.join(missing)} not in stderr"
            else:
                ok, outcome = True, f"failed as expected with {' '.join(wrong)}"
        elif rc == 0:
            ok, outcome = True, "ok"
        else:
            ok, outcome = False, f"FAILED: exit {rc}"

        print(f"--- python {prog.name}  ({len(prog.blocks)} block{'s' if len(prog.blocks) > 1 else ''}, {secs:.1f} s)")
        for b in prog.blocks:
            counts[b.kind] += 1
            mark = b.info[len("python "):]
            print(f"{b.where:<56} {mark:<9} {outcome}")
            for s in prog.cut_log[id(b)]:
                print(f"        cut: {s}")
        if not ok:
            failures.extend(b.where for b in prog.blocks)
            print(tail(map_traceback(err, prog)))

    unused = [c.what for c in table if factor > 1 and c.used == 0 and not args.lessons]
    if unused:
        print(f"note: cuts never applied (stale table?): {', '.join(unused)}")
    total = time.monotonic() - started
    kinds = ", ".join(f"{k} {counts[k]}" for k in KINDS)
    status = f"{len(failures)} failed ({', '.join(failures)})" if failures else "0 failed"
    print()
    print(f"summary: {sum(counts.values())} blocks ({kinds}) in {n_programs} programs; {status}; "
          f"{'uncut' if factor == 1 else f'cut /{factor}'}; {total:.0f} s")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
