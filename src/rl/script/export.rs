//! "Baixar como Python": a whole-env script ([`ScriptKind::Env`](super::ScriptKind::Env)) as a
//! Gymnasium env file the student runs on their machine ([`to_gymnasium`]).
//!
//! A script is Starlark, i.e. already Python apart from what the sandbox provides: the class, the
//! imports, `super()` and `fail`. The export puts those back, line by line, over a small Python
//! tokenizer (strings, comments, brackets and line continuations are respected; nothing is
//! re-formatted):
//!
//! - every top-level `def NAME(self, ...)` becomes a method of `class <Name>(gym.Env)`, in the
//!   script's order, with the comments right above it; nested `def`s go along with their body;
//! - a call `NAME(self, ...)` / `NAME(self)` of one of those functions, anywhere, becomes
//!   `self.NAME(...)`;
//! - `__init__` (written if the script has none) first calls `super().__init__()` and then sets
//!   `self.action_space` / `self.observation_space` from the top-level assignments of those
//!   names, moved there (the script's own `self.… =` in `__init__` come after them and win, as
//!   in the sandbox); other reads of those names in the methods become `self.…`;
//! - `reset` first calls `super().reset(seed=seed)`, so that `self.np_random` is Gymnasium's
//!   seeded generator;
//! - `reset` and `step` get a decorator that does what the sandbox's host does with what they
//!   return: the observation in `observation_space`'s dtype (the script computes in float64), the
//!   reward a `float`, `terminated` and `truncated` Python `bool`s (NumPy comparisons give
//!   `np.bool_`, which SB3's `check_env` refuses);
//! - every other top-level statement (constants, functions without `self`, comments) stays at
//!   module level, in order, above the class;
//! - the file ends with `gym.register(...)` and an `if __name__ == "__main__":` block that runs
//!   Gymnasium's and SB3's `check_env` and a short PPO training.
//!
//! Known limits: a top-level `action_space` / `observation_space` read by module-level code (not
//! by a method) is no longer defined there; a function passed around by name (`f = _get_obs`) is
//! not rewritten; a module-level definition of one of the file's own helpers (`_as_obs`,
//! `_gym_reset`, `_gym_step`) replaces it.

use std::collections::BTreeSet;

use super::{Program, ScriptError, ScriptKind, ScriptSource};

/// Steps of the PPO training the exported file's `__main__` block runs (one rollout of SB3's
/// default `n_steps`).
pub const PPO_STEPS: u32 = 2048;

/// The names whose top-level assignment moves into `__init__`.
const SPACES: [&str; 2] = ["action_space", "observation_space"];

/// A Python file with the whole-env script `source` as `class <class_name>(gym.Env)`, registered
/// as `env_id` without its namespace (`meu/RoboAlcancaObjetivo-v3` → `RoboAlcancaObjetivo-v3`)
/// with a `TimeLimit` of `max_episode_steps`. `class_name` must be a Python identifier (see
/// [`class_name_for`]).
pub fn to_gymnasium(class_name: &str, env_id: &str, source: &str, max_episode_steps: u32) -> String {
    let source = source.replace("\r\n", "\n");
    let gym_id = gym_id(env_id);
    let script = Script::parse(&source);
    let mut out = String::new();
    prelude(&mut out, class_name, env_id, &gym_id);
    script.emit(&mut out, class_name);
    epilogue(&mut out, class_name, &gym_id, max_episode_steps);
    out
}

/// The exported file of `script`, which must be a whole env that compiles (its
/// `max_episode_steps` is the one registered), and the file's name (`<class name>.py`).
pub fn export(script: &ScriptSource) -> Result<(String, String), ScriptError> {
    if script.kind != ScriptKind::Env {
        return Err(ScriptError::new(
            "not_exportable",
            "só um ambiente inteiro (com reset e step) vira um arquivo do Gymnasium; uma observação e uma recompensa \
             sobre o robô do curso dependem do ReachGoal ou do ObstacleAvoid do Reforço",
        ));
    }
    let program = Program::compile(script)?;
    let class = class_name_for(&script.env_id);
    let file = to_gymnasium(&class, &script.env_id, &script.source, program.max_episode_steps());
    Ok((file, format!("{class}.py")))
}

/// The id a script's env is registered with in the exported file: `env_id` without its
/// namespace.
pub fn gym_id(env_id: &str) -> String {
    env_id.rsplit('/').next().unwrap_or(env_id).to_string()
}

/// A class name for `env_id`: its name without namespace and version, reduced to a Python
/// identifier (`meu/RoboAlcancaObjetivo-v3` → `RoboAlcancaObjetivo`, `meu/robo-2d-v1` →
/// `Robo2d`).
pub fn class_name_for(env_id: &str) -> String {
    let id = gym_id(env_id);
    let name = match id.rfind("-v") {
        Some(i) if i > 0 && id[i + 2..].chars().all(|c| c.is_ascii_digit()) && id.len() > i + 2 => &id[..i],
        _ => &id[..],
    };
    let mut out = String::new();
    let mut upper = true;
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            if upper {
                out.extend(c.to_uppercase());
            } else {
                out.push(c);
            }
            upper = false;
        } else {
            upper = true;
        }
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert_str(0, "Ambiente");
    }
    out
}

/// `s` as a Python string literal.
fn py_str(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if c.is_control() => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// `s` fit for a comment line.
fn one_line(s: &str) -> String {
    s.chars().map(|c| if c.is_control() { ' ' } else { c }).collect()
}

fn prelude(out: &mut String, class_name: &str, env_id: &str, gym_id: &str) {
    let env_id = one_line(env_id);
    let gym_id_lit = py_str(gym_id);
    out.push_str(&format!(
        r#"# {env_id}, do Reforço, como um ambiente do Gymnasium.
#
# É o seu script dentro de uma classe, como no módulo: cada função que recebe self virou um
# método da classe {class_name}(gym.Env), e cada chamada _f(self, ...) virou
# self._f(...). O __init__ chama super().__init__() e o reset chama super().reset(seed=seed),
# que semeia self.np_random (no Reforço, quem fazia isso era o playground). O resto é o seu
# código, com os seus comentários.
#
# Para rodar na sua máquina (Python 3.10 ou mais novo):
#     pip install gymnasium stable-baselines3
#     python arquivo.py
# (arquivo.py é o nome com que você salvou este arquivo). O bloco if __name__ == "__main__": no
# fim verifica o ambiente com o check_env do Gymnasium e com o do Stable-Baselines3 e treina um
# PPO por {PPO_STEPS} passos. Em outro programa, depois de um import arquivo, o ambiente está
# registrado: env = gym.make({gym_id_lit}).

import functools

import gymnasium as gym
from gymnasium import spaces
import numpy as np


def fail(message):
    """O fail("mensagem") do Reforço: interrompe com um erro."""
    raise ValueError(message)


# No Reforço o playground convertia o que reset e step devolvem; aqui fazem isso os decoradores
# @_gym_reset e @_gym_step, postos nos dois métodos. A observação vai para o dtype do
# observation_space (o NumPy calcula em float64, e o check_env do SB3 recusa float64 num espaço
# float32); a recompensa vira float e terminated/truncated viram bool do Python (uma comparação
# com números do NumPy dá np.bool_, que o check_env do SB3 também recusa).
def _as_obs(env, obs):
    return np.array(obs, dtype=env.observation_space.dtype)


def _gym_reset(reset):
    @functools.wraps(reset)
    def wrapper(self, *args, **kwargs):
        obs, info = reset(self, *args, **kwargs)
        return _as_obs(self, obs), info

    return wrapper


def _gym_step(step):
    @functools.wraps(step)
    def wrapper(self, action):
        obs, reward, terminated, truncated, info = step(self, action)
        return _as_obs(self, obs), float(reward), bool(terminated), bool(truncated), info

    return wrapper
"#
    ));
}

fn epilogue(out: &mut String, class_name: &str, gym_id: &str, max_episode_steps: u32) {
    let id = py_str(gym_id);
    out.push_str(&format!(
        r#"

# gym.make({id}) cria o ambiente com o limite de {max_episode_steps} passos por episódio (TimeLimit).
gym.register(id={id}, entry_point={class_name}, max_episode_steps={max_episode_steps})


if __name__ == "__main__":  # só com `python arquivo.py`, não num `import arquivo`
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    check_env({class_name}())
    print("check_env do Gymnasium: ok")
    sb3_check_env({class_name}())
    print("check_env do Stable-Baselines3: ok")

    model = PPO("MlpPolicy", gym.make({id}), verbose=0)
    model.learn(total_timesteps={PPO_STEPS})
    print("PPO: {PPO_STEPS} passos de treino, ok")
"#
    ));
}

// ---------------------------------------------------------------------------------------------
// Tokenizer

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Name,
    Str,
    Number,
    Op,
    /// The end of a logical line.
    Newline,
}

#[derive(Clone, Copy, Debug)]
struct Token {
    kind: Kind,
    /// Byte range in the source.
    start: usize,
    end: usize,
    /// Physical lines (0-based) of the first and the last byte.
    line: usize,
    end_line: usize,
}

const OPS3: [&str; 5] = ["**=", "//=", ">>=", "<<=", "..."];
const OPS2: [&str; 19] = [
    "==", "!=", "<=", ">=", "+=", "-=", "*=", "/=", "%=", "&=", "|=", "^=", "@=", "->", "**", "//", "<<", ">>", ":=",
];

fn is_string_prefix(s: &str) -> bool {
    matches!(
        s.to_ascii_lowercase().as_str(),
        "r" | "u" | "b" | "f" | "br" | "rb" | "fr" | "rf"
    )
}

/// The tokens of `src` (no comments), and for each physical line the token of the string it
/// starts inside, if any.
fn tokenize(src: &str) -> (Vec<Token>, Vec<Option<usize>>) {
    let b = src.as_bytes();
    let line_count = src.split('\n').count();
    let mut in_string = vec![None; line_count];
    let mut tokens: Vec<Token> = Vec::new();
    let (mut i, mut line, mut depth) = (0usize, 0usize, 0usize);
    let mut continued = false;
    let mut pending = false; // the current logical line has tokens
    while i < b.len() {
        let c = b[i];
        match c {
            b'\n' => {
                if depth == 0 && !continued && pending {
                    tokens.push(Token {
                        kind: Kind::Newline,
                        start: i,
                        end: i + 1,
                        line,
                        end_line: line,
                    });
                    pending = false;
                }
                continued = false;
                line += 1;
                i += 1;
            }
            b' ' | b'\t' | b'\r' | b'\x0c' => i += 1,
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'\\' if b.get(i + 1) == Some(&b'\n') => {
                continued = true;
                i += 1;
            }
            b'\'' | b'"' => {
                let (end, end_line) = lex_string(b, i, line, tokens.len(), &mut in_string);
                tokens.push(Token {
                    kind: Kind::Str,
                    start: i,
                    end,
                    line,
                    end_line,
                });
                line = end_line;
                i = end;
                pending = true;
            }
            _ if c.is_ascii_digit() || (c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) => {
                let start = i;
                let hex = c == b'0' && matches!(b.get(i + 1), Some(b'x' | b'X'));
                while i < b.len() {
                    let d = b[i];
                    let exponent_sign = (d == b'+' || d == b'-') && !hex && matches!(b[i - 1], b'e' | b'E');
                    if !(d.is_ascii_alphanumeric() || d == b'_' || d == b'.' || exponent_sign) {
                        break;
                    }
                    i += 1;
                }
                tokens.push(Token {
                    kind: Kind::Number,
                    start,
                    end: i,
                    line,
                    end_line: line,
                });
                pending = true;
            }
            _ => {
                let ch = src[i..].chars().next().unwrap_or('\u{fffd}');
                if ch.is_alphabetic() || ch == '_' {
                    let start = i;
                    let mut j = i;
                    for (k, d) in src[i..].char_indices() {
                        if d.is_alphanumeric() || d == '_' {
                            j = i + k + d.len_utf8();
                        } else {
                            break;
                        }
                    }
                    if matches!(b.get(j), Some(b'\'' | b'"')) && is_string_prefix(&src[start..j]) {
                        let (end, end_line) = lex_string(b, j, line, tokens.len(), &mut in_string);
                        tokens.push(Token {
                            kind: Kind::Str,
                            start,
                            end,
                            line,
                            end_line,
                        });
                        line = end_line;
                        i = end;
                    } else {
                        tokens.push(Token {
                            kind: Kind::Name,
                            start,
                            end: j,
                            line,
                            end_line: line,
                        });
                        i = j;
                    }
                } else {
                    let rest = &src[i..];
                    let len = OPS3
                        .iter()
                        .chain(OPS2.iter())
                        .find(|op| rest.starts_with(**op))
                        .map_or(ch.len_utf8(), |op| op.len());
                    match c {
                        b'(' | b'[' | b'{' => depth += 1,
                        b')' | b']' | b'}' => depth = depth.saturating_sub(1),
                        _ => {}
                    }
                    tokens.push(Token {
                        kind: Kind::Op,
                        start: i,
                        end: i + len,
                        line,
                        end_line: line,
                    });
                    i += len;
                }
                pending = true;
            }
        }
    }
    if pending {
        tokens.push(Token {
            kind: Kind::Newline,
            start: b.len(),
            end: b.len(),
            line,
            end_line: line,
        });
    }
    (tokens, in_string)
}

/// Lexes the string literal whose (first) quote is at `quote`;
/// returns its end and last line, marking the lines that start inside it as token `index`'s.
fn lex_string(
    b: &[u8],
    quote: usize,
    mut line: usize,
    index: usize,
    in_string: &mut [Option<usize>],
) -> (usize, usize) {
    let q = b[quote];
    let triple = b.get(quote + 1) == Some(&q) && b.get(quote + 2) == Some(&q);
    let mut i = quote + if triple { 3 } else { 1 };
    let mut newline = |line: &mut usize| {
        *line += 1;
        if let Some(slot) = in_string.get_mut(*line) {
            *slot = Some(index);
        }
    };
    while i < b.len() {
        match b[i] {
            b'\\' => {
                if b.get(i + 1) == Some(&b'\n') {
                    newline(&mut line);
                }
                i += 2;
            }
            b'\n' if !triple => break,
            b'\n' => {
                newline(&mut line);
                i += 1;
            }
            c if c == q => {
                if !triple {
                    return (i + 1, line);
                }
                if b.get(i + 1) == Some(&q) && b.get(i + 2) == Some(&q) {
                    return (i + 3, line);
                }
                i += 1;
            }
            _ => i += 1,
        }
    }
    (i.min(b.len()), line)
}

// ---------------------------------------------------------------------------------------------
// Structure

/// A logical line: tokens `first..end` (without its newline), over physical lines
/// `first_line..=last_line`.
#[derive(Clone, Copy, Debug)]
struct Logical {
    first: usize,
    end: usize,
    first_line: usize,
    last_line: usize,
    indent: usize,
}

#[derive(Clone, Debug, PartialEq)]
enum ItemKind {
    /// `def NAME(self, ...)`: a method.
    Method(String),
    /// `action_space = ...` / `observation_space = ...`: moves into `__init__`.
    Space,
    /// Anything else: stays at module level.
    Module,
}

/// A top-level statement with its body: logical lines `first..=last`.
#[derive(Clone, Debug)]
struct Item {
    kind: ItemKind,
    first: usize,
    last: usize,
    first_line: usize,
    last_line: usize,
    /// Comment lines right above it (no blank line between), and indented comment lines right
    /// after it: they go where it goes.
    head: Vec<usize>,
    tail: Vec<usize>,
}

/// What a line of the module-level part is.
#[derive(Clone, Copy, Debug)]
enum Piece {
    /// A line outside any statement (blank, or a comment not attached to one).
    Line(usize),
    Item(usize),
}

struct Script<'a> {
    src: &'a str,
    tokens: Vec<Token>,
    logical: Vec<Logical>,
    items: Vec<Item>,
    /// Module-level order: loose lines and statements that are neither methods nor spaces.
    module: Vec<Piece>,
    /// Byte range of each physical line (without its `\n`).
    spans: Vec<(usize, usize)>,
    /// Rewrites `(from, to, with)`, sorted; none spans a line break.
    edits: Vec<(usize, usize, String)>,
    /// The source's lines with the rewrites applied.
    lines: Vec<String>,
    /// Lines that start inside a string that is not a statement of its own: emitted unchanged,
    /// never re-indented (that would change the string).
    verbatim: Vec<bool>,
}

impl<'a> Script<'a> {
    fn parse(src: &'a str) -> Script<'a> {
        let (tokens, in_string) = tokenize(src);
        let line_starts: Vec<usize> = std::iter::once(0)
            .chain(src.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        let col = |t: &Token| t.start - line_starts[t.line];

        let mut logical = Vec::new();
        let mut token_logical = vec![0usize; tokens.len()];
        let mut first = 0;
        for (i, t) in tokens.iter().enumerate() {
            token_logical[i] = logical.len();
            if t.kind == Kind::Newline {
                if i > first {
                    logical.push(Logical {
                        first,
                        end: i,
                        first_line: tokens[first].line,
                        last_line: t.line.max(tokens[i - 1].end_line),
                        indent: col(&tokens[first]),
                    });
                }
                first = i + 1;
            }
        }
        let verbatim = in_string
            .iter()
            .map(|s| s.is_some_and(|t| logical[token_logical[t]].first != t))
            .collect();

        // Top-level statements: a logical line at column 0 and the indented ones after it.
        let mut items: Vec<Item> = Vec::new();
        for (k, l) in logical.iter().enumerate() {
            match items.last_mut() {
                Some(item) if l.indent > 0 => {
                    item.last = k;
                    item.last_line = l.last_line;
                }
                _ => items.push(Item {
                    kind: ItemKind::Module,
                    first: k,
                    last: k,
                    first_line: l.first_line,
                    last_line: l.last_line,
                    head: Vec::new(),
                    tail: Vec::new(),
                }),
            }
        }
        let text = |t: &Token| &src[t.start..t.end];
        for item in &mut items {
            let l = logical[item.first];
            let ts = &tokens[l.first..l.end];
            let is = |i: usize, kind: Kind, s: &str| ts.get(i).is_some_and(|t| t.kind == kind && text(t) == s);
            item.kind = if is(0, Kind::Name, "def")
                && ts.get(1).is_some_and(|t| t.kind == Kind::Name)
                && is(2, Kind::Op, "(")
                && is(3, Kind::Name, "self")
                && (is(4, Kind::Op, ",") || is(4, Kind::Op, ")") || is(4, Kind::Op, ":"))
            {
                ItemKind::Method(text(&ts[1]).to_string())
            } else if item.first == item.last
                && ts.len() > 2
                && ts[0].kind == Kind::Name
                && SPACES.contains(&text(&ts[0]))
                && is(1, Kind::Op, "=")
            {
                ItemKind::Space
            } else {
                ItemKind::Module
            };
        }

        // Lines between statements: attach comments to the statement they belong to.
        let lines_src: Vec<&str> = src.split('\n').collect();
        let is_comment = |n: usize| lines_src[n].trim_start().starts_with('#');
        let mut module = Vec::new();
        let mut prev_end = 0usize; // first line after the previous statement
        for k in 0..=items.len() {
            let next_start = items.get(k).map_or(lines_src.len(), |it| it.first_line);
            let mut a = prev_end;
            if k > 0 {
                while a < next_start && is_comment(a) && lines_src[a].starts_with([' ', '\t']) {
                    items[k - 1].tail.push(a);
                    a += 1;
                }
            }
            let mut z = next_start;
            if k < items.len() {
                while z > a && is_comment(z - 1) {
                    z -= 1;
                }
                items[k].head = (z..next_start).collect();
            }
            module.extend((a..z).map(Piece::Line));
            if let Some(it) = items.get(k) {
                if it.kind == ItemKind::Module {
                    module.push(Piece::Item(k));
                }
                prev_end = it.last_line + 1;
            }
        }

        let spans = line_starts
            .iter()
            .enumerate()
            .map(|(n, &start)| (start, line_starts.get(n + 1).map_or(src.len(), |s| s - 1)))
            .collect();
        let mut script = Script {
            src,
            tokens,
            logical,
            items,
            module,
            spans,
            edits: Vec::new(),
            lines: Vec::new(),
            verbatim,
        };
        script.edits = script.rewrites();
        script.lines = script.spans.iter().map(|&(a, b)| script.edited(a, b)).collect();
        script
    }

    fn text(&self, t: usize) -> &str {
        let t = &self.tokens[t];
        &self.src[t.start..t.end]
    }

    fn is(&self, t: usize, kind: Kind, s: &str) -> bool {
        self.tokens.get(t).is_some_and(|x| x.kind == kind) && self.text(t) == s
    }

    fn methods(&self) -> BTreeSet<&str> {
        self.items
            .iter()
            .filter_map(|it| match &it.kind {
                ItemKind::Method(name) => Some(name.as_str()),
                _ => None,
            })
            .collect()
    }

    /// `NAME(self, …)` → `self.NAME(…)`, and the moved spaces' names → `self.NAME`. No edit
    /// spans a line break, so line numbers stay.
    fn rewrites(&self) -> Vec<(usize, usize, String)> {
        let methods = self.methods();
        let moved: BTreeSet<&str> = self
            .items
            .iter()
            .filter(|it| it.kind == ItemKind::Space)
            .map(|it| self.text(self.logical[it.first].first))
            .collect();
        let mut edits: Vec<(usize, usize, String)> = Vec::new();
        let n = self.tokens.len();
        let tok = |i: usize| self.tokens[i];
        let prev_is = |i: usize, s: &str| i > 0 && self.text(i - 1) == s && tok(i - 1).kind != Kind::Str;
        for i in 0..n {
            let t = tok(i);
            if t.kind != Kind::Name || !methods.contains(self.text(i)) || prev_is(i, ".") || prev_is(i, "def") {
                continue;
            }
            if !(self.is(i + 1, Kind::Op, "(") && self.is(i + 2, Kind::Name, "self")) {
                continue;
            }
            let (open, this) = (tok(i + 1), tok(i + 2));
            if self.is(i + 3, Kind::Op, ")") {
                let close = tok(i + 3);
                edits.push((t.start, t.start, "self.".into()));
                if open.line == close.line {
                    edits.push((open.end, close.start, String::new()));
                } else {
                    edits.push((this.start, this.end, String::new()));
                }
            } else if self.is(i + 3, Kind::Op, ",") {
                let comma = tok(i + 3);
                edits.push((t.start, t.start, "self.".into()));
                if this.line == comma.line {
                    let from = if open.line == this.line { open.end } else { this.start };
                    let to = match self.tokens.get(i + 4) {
                        Some(next) if next.line == comma.line && next.kind != Kind::Newline => next.start,
                        _ => comma.end,
                    };
                    edits.push((from, to, String::new()));
                } else {
                    edits.push((this.start, this.end, String::new()));
                    edits.push((comma.start, comma.end, String::new()));
                }
            }
        }
        for it in &self.items {
            let l = self.logical[it.first];
            // In a method, not the names of its parameters: from the header's `:` on.
            let from = match it.kind {
                ItemKind::Method(_) => self.header_colon(&l).map_or(l.end, |c| c + 1),
                ItemKind::Space => l.first,
                ItemKind::Module => continue,
            };
            let last = self.logical[it.last].end;
            for i in from..last {
                let t = tok(i);
                if t.kind != Kind::Name || !moved.contains(self.text(i)) || prev_is(i, ".") {
                    continue;
                }
                if (it.kind == ItemKind::Space && i == l.first) || !self.is(i + 1, Kind::Op, "=") {
                    edits.push((t.start, t.start, "self.".into()));
                }
            }
        }
        edits.sort_by_key(|e| (e.0, e.1));
        edits
    }

    /// Source bytes `a..b` with the edits that start in them applied.
    fn edited(&self, a: usize, b: usize) -> String {
        let mut out = String::new();
        let mut at = a;
        for (from, to, with) in self.edits.iter().filter(|e| e.0 >= a && e.0 < b) {
            debug_assert!(*from >= at && *to <= b, "overlapping edits, or one across a line");
            out.push_str(&self.src[at..*from]);
            out.push_str(with);
            at = *to;
        }
        out.push_str(&self.src[at..b]);
        out
    }

    // -----------------------------------------------------------------------------------------
    // Output

    /// Line `n` indented by `by` spaces (unless it is blank or inside a string).
    fn line(&self, out: &mut String, n: usize, by: usize) {
        let line = &self.lines[n];
        if self.verbatim[n] {
            out.push_str(line);
        } else if !line.trim().is_empty() {
            out.push_str(&" ".repeat(by));
            out.push_str(line.trim_end());
        }
        out.push('\n');
    }

    fn lines(&self, out: &mut String, lines: impl IntoIterator<Item = usize>, by: usize) {
        for n in lines {
            self.line(out, n, by);
        }
    }

    fn emit(&self, out: &mut String, class_name: &str) {
        // Module level, blank runs at most two lines long.
        let mut module = String::new();
        for piece in &self.module {
            match *piece {
                Piece::Line(n) => self.line(&mut module, n, 0),
                Piece::Item(k) => {
                    let it = &self.items[k];
                    self.lines(&mut module, it.head.iter().copied(), 0);
                    self.lines(&mut module, it.first_line..=it.last_line, 0);
                    self.lines(&mut module, it.tail.iter().copied(), 0);
                }
            }
        }
        let module = module.trim_matches('\n');
        if !module.is_empty() {
            out.push_str("\n\n");
            let mut blanks = 0;
            for line in module.split('\n') {
                blanks = if line.is_empty() { blanks + 1 } else { 0 };
                if blanks <= 2 {
                    out.push_str(line);
                    out.push('\n');
                }
            }
        }

        out.push_str(&format!("\n\nclass {class_name}(gym.Env):\n"));
        let methods: Vec<&Item> = self
            .items
            .iter()
            .filter(|it| matches!(it.kind, ItemKind::Method(_)))
            .collect();
        let spaces: Vec<&Item> = self.items.iter().filter(|it| it.kind == ItemKind::Space).collect();
        let has_init = methods.iter().any(|it| it.kind == ItemKind::Method("__init__".into()));
        let mut first = true;
        if !has_init {
            out.push_str("    def __init__(self):\n        super().__init__()\n");
            self.moved_spaces(out, &spaces, 8);
            first = false;
        }
        for it in methods {
            if !first {
                out.push('\n');
            }
            first = false;
            self.method(out, it, &spaces);
        }
    }

    /// The top-level space assignments, as statements of `__init__`'s body at `indent`.
    fn moved_spaces(&self, out: &mut String, spaces: &[&Item], indent: usize) {
        for it in spaces {
            self.lines(out, it.head.iter().copied(), indent);
            self.lines(out, it.first_line..=it.last_line, indent);
            self.lines(out, it.tail.iter().copied(), indent);
        }
    }

    fn method(&self, out: &mut String, it: &Item, spaces: &[&Item]) {
        let ItemKind::Method(name) = &it.kind else { return };
        self.lines(out, it.head.iter().copied(), 4);
        match name.as_str() {
            "reset" => out.push_str("    @_gym_reset\n"),
            "step" => out.push_str("    @_gym_step\n"),
            _ => {}
        }
        let header = self.logical[it.first];
        let insert: Option<String> = match name.as_str() {
            "__init__" => Some("super().__init__()".into()),
            "reset" => Some(format!(
                "super().reset(seed={})  # semeia self.np_random",
                self.seed_of(&header)
            )),
            _ => None,
        };
        let Some(insert) = insert else {
            self.lines(out, it.first_line..=it.last_line, 4);
            self.lines(out, it.tail.iter().copied(), 4);
            return;
        };
        let moved = if name == "__init__" { spaces } else { &[][..] };

        // A body on the header's line is split off.
        let colon = self.header_colon(&header);
        let Some(colon) = colon else {
            // Not a def we understand: leave it as it is.
            self.lines(out, it.first_line..=it.last_line, 4);
            self.lines(out, it.tail.iter().copied(), 4);
            return;
        };
        if colon + 1 < header.end {
            // `def reset(self, seed=None, options=None): return ...`: the body goes on a line
            // of its own, after the insert.
            let last = self.tokens[colon].line;
            let (start, end) = self.spans[last];
            let at = self.tokens[colon].end;
            self.lines(out, header.first_line..last, 4);
            out.push_str("    ");
            out.push_str(self.edited(start, at).trim_end());
            out.push('\n');
            out.push_str(&format!("        {insert}\n"));
            self.moved_spaces(out, moved, 8);
            out.push_str("        ");
            out.push_str(self.edited(at, end).trim());
            out.push('\n');
            self.lines(out, last + 1..=it.last_line, 4);
            self.lines(out, it.tail.iter().copied(), 4);
            return;
        }

        // The body's indentation, and its docstring (the insert goes after it).
        let body = (it.first + 1..=it.last).map(|k| self.logical[k]);
        let indent = body.clone().next().map_or(4, |l| l.indent) + 4;
        let mut after = header.last_line;
        if let Some(doc) = body.clone().next() {
            if (doc.first..doc.end).all(|i| self.tokens[i].kind == Kind::Str) {
                after = doc.last_line;
            }
        }
        self.lines(out, it.first_line..=after, 4);
        out.push_str(&format!("{}{insert}\n", " ".repeat(indent)));
        self.moved_spaces(out, moved, indent);
        if !moved.is_empty() && after < it.last_line {
            out.push('\n');
        }
        self.lines(out, after + 1..=it.last_line, 4);
        self.lines(out, it.tail.iter().copied(), 4);
    }

    /// The `:` that ends a `def`'s header: the first one at bracket depth 0.
    fn header_colon(&self, header: &Logical) -> Option<usize> {
        let mut depth = 0usize;
        for i in header.first..header.end {
            match self.text(i) {
                "(" | "[" | "{" => depth += 1,
                ")" | "]" | "}" => depth = depth.saturating_sub(1),
                ":" if depth == 0 && self.tokens[i].kind == Kind::Op => return Some(i),
                _ => {}
            }
        }
        None
    }

    /// What `reset`'s header calls the seed: `seed`, or `kwargs.get("seed")` for a
    /// `**kwargs`-only signature.
    fn seed_of(&self, header: &Logical) -> String {
        let names: Vec<usize> = (header.first..header.end).collect();
        if names.iter().any(|&i| self.is(i, Kind::Name, "seed")) {
            return "seed".into();
        }
        for &i in &names {
            if self.is(i, Kind::Op, "**") && self.tokens.get(i + 1).is_some_and(|t| t.kind == Kind::Name) {
                return format!("{}.get(\"seed\")", self.text(i + 1));
            }
        }
        "seed".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROBO: &str = include_str!("../../../lessons/scripts/robo_alcanca_objetivo.py");
    const TEMPLATE: &str = include_str!("../../../lessons/scripts/meu_ambiente.py");

    /// The lines of `text` from the one equal to `from` on, as many as `expected` has.
    fn assert_lines(text: &str, expected: &[&str]) {
        let lines: Vec<&str> = text.lines().collect();
        let at = lines
            .iter()
            .position(|l| *l == expected[0])
            .unwrap_or_else(|| panic!("no line {:?} in:\n{text}", expected[0]));
        assert_eq!(
            &lines[at..(at + expected.len()).min(lines.len())],
            expected,
            "in:\n{text}"
        );
    }

    fn count(text: &str, what: &str) -> usize {
        text.matches(what).count()
    }

    #[test]
    fn the_robot_script_becomes_a_gymnasium_class() {
        let py = to_gymnasium("RoboAlcancaObjetivo", "meu/RoboAlcancaObjetivo-v3", ROBO, 200);
        for import in [
            "import gymnasium as gym",
            "from gymnasium import spaces",
            "import numpy as np",
        ] {
            assert!(py.lines().any(|l| l == import), "{import}");
        }
        assert_lines(
            &py,
            &[
                "def fail(message):",
                "    \"\"\"O fail(\"mensagem\") do Reforço: interrompe com um erro.\"\"\"",
                "    raise ValueError(message)",
            ],
        );
        assert_eq!(count(&py, "\nclass RoboAlcancaObjetivo(gym.Env):\n"), 1);
        assert_lines(
            &py,
            &[
                "    def __init__(self):",
                "        super().__init__()",
                "        # Ações: [vel_linear, vel_angular]",
                "        self.action_space = spaces.Box(",
                "            low=np.array([-1.0, -1.0]),",
            ],
        );
        assert_lines(
            &py,
            &[
                "    @_gym_reset",
                "    def reset(self, seed=None, options=None):",
                "        super().reset(seed=seed)  # semeia self.np_random",
                "        # Posição inicial aleatória",
                "        self.pos = self.np_random.uniform(-2, 2, size=2)",
            ],
        );
        assert_lines(
            &py,
            &[
                "    def _get_obs(self):",
                "        \"\"\"Retorna observação atual\"\"\"",
                "        return np.array([",
            ],
        );
        assert_lines(
            &py,
            &[
                "    @_gym_step",
                "    def step(self, action):",
                "        # Extrai ações",
            ],
        );
        assert!(py.contains("        return self._get_obs(), {}\n"));
        assert!(py.contains("        return self._get_obs(), reward, terminated, truncated, {\"is_success\""));
        assert_eq!(count(&py, "_get_obs(self)"), 1); // its def
        assert_eq!(count(&py, "self._get_obs()"), 2);
        assert!(py.contains(
            "\ngym.register(id=\"RoboAlcancaObjetivo-v3\", entry_point=RoboAlcancaObjetivo, max_episode_steps=200)\n"
        ));
        assert!(py.contains("\nif __name__ == \"__main__\":"));
        assert!(py.contains("    check_env(RoboAlcancaObjetivo())\n"));
        assert!(py.contains("    sb3_check_env(RoboAlcancaObjetivo())\n"));
        assert!(py.contains("PPO(\"MlpPolicy\", gym.make(\"RoboAlcancaObjetivo-v3\")"));
        assert!(py.contains("model.learn(total_timesteps=2048)"));
        // The script's header comment stays, at module level, above the class.
        let header = py.find("# RoboAlcancaObjetivo, o ambiente da Parte 3.2").unwrap();
        assert!(header < py.find("\nclass ").unwrap());
        // Every line of the class is indented; no tab, no trailing space.
        let class = &py[py.find("\nclass ").unwrap() + 1..py.find("\ngym.register").unwrap()];
        for line in class.lines().skip(1) {
            assert!(
                line.is_empty() || line.starts_with("    ") || line.starts_with('#'),
                "{line:?}"
            );
        }
        assert!(py.lines().all(|l| l.trim_end() == l && !l.contains('\t')));
    }

    #[test]
    fn the_template_calls_its_helpers_as_methods() {
        let py = to_gymnasium("MeuAmbiente", "meu/MeuAmbiente-v0", TEMPLATE, 1000);
        assert!(py.contains("\nclass MeuAmbiente(gym.Env):\n"));
        assert!(py.contains("        reward = self._calcular_recompensa()\n"));
        assert!(py.contains("        terminated = self._check_terminado()\n"));
        assert_lines(
            &py,
            &[
                "    @_gym_reset",
                "    def reset(self, seed=None, options=None):",
                "        \"\"\"Reseta ambiente para estado inicial; devolve (observação, info).\"\"\"",
                "        super().reset(seed=seed)  # semeia self.np_random",
            ],
        );
        assert_lines(
            &py,
            &[
                "    def __init__(self):",
                "        super().__init__()",
                "        # Define espaço de ações",
            ],
        );
        assert_lines(
            &py,
            &[
                "    def _check_terminado(self):",
                "        \"\"\"Verifica se episódio terminou\"\"\"",
            ],
        );
        assert!(py.contains("gym.register(id=\"MeuAmbiente-v0\", entry_point=MeuAmbiente, max_episode_steps=1000)"));
    }

    #[test]
    fn top_level_spaces_move_into_a_new_init_and_module_code_stays_above_the_class() {
        let src = "\
# constants
LIMIT = 2.0
max_episode_steps = 50

# the actions
action_space = spaces.Discrete(
    3,
)
observation_space = spaces.Box(low=-LIMIT, high=LIMIT,
                               shape=(2,))

def clip(x):
    def inner(y):
        return y
    return inner(max(-LIMIT, min(LIMIT, x)))

def reset(self, seed=None, options=None): return _obs(self, observation_space.shape[0]), {}

def _obs(self, k):
    n = action_space.n + observation_space.shape[0]
    return np.array([clip(k), n])

def step(self, action):
    text = \"_obs(self, 1) stays\"
    x = _obs(self, _obs(self, 1)[0])
    return _obs(self,
                action), 0.0, False, False, {}
";
        let py = to_gymnasium("Teste", "meu/Teste-v1", src, 50);
        let class = py.find("\nclass Teste(gym.Env):\n").expect("class");
        for module_level in [
            "LIMIT = 2.0\n",
            "max_episode_steps = 50\n",
            "\ndef clip(x):\n    def inner(y):\n        return y\n",
        ] {
            let at = py
                .find(module_level)
                .unwrap_or_else(|| panic!("{module_level:?} in\n{py}"));
            assert!(at < class, "{module_level:?}");
        }
        assert!(!py.contains("\naction_space"), "{py}");
        assert_lines(
            &py,
            &[
                "class Teste(gym.Env):",
                "    def __init__(self):",
                "        super().__init__()",
                "        # the actions",
                "        self.action_space = spaces.Discrete(",
                "            3,",
                "        )",
                "        self.observation_space = spaces.Box(low=-LIMIT, high=LIMIT,",
                "                                       shape=(2,))",
                "",
                "    @_gym_reset",
                "    def reset(self, seed=None, options=None):",
                "        super().reset(seed=seed)  # semeia self.np_random",
                "        return self._obs(self.observation_space.shape[0]), {}",
                "",
                "    def _obs(self, k):",
                "        n = self.action_space.n + self.observation_space.shape[0]",
                "        return np.array([clip(k), n])",
            ],
        );
        assert!(py.contains("        text = \"_obs(self, 1) stays\"\n        x = self._obs(self._obs(1)[0])\n"));
        assert!(
            py.contains("        return self._obs(\n                    action), 0.0, False, False, {}\n"),
            "{py}"
        );
        assert!(py.contains("max_episode_steps=50)"));
    }

    #[test]
    fn strings_keep_their_text_and_only_top_level_self_functions_become_methods() {
        let src = "\
def __init__(self):
    \"\"\"Docstring
    on two lines.\"\"\"
    self.msg = '''first
second _get(self)'''
    self.x = obj._get(self)  # _get(self) in a comment

def _get(self):
    def _nested(self):
        return 1
    return _nested(self) + 1

def reset(self, seed=None, options=None):
    return np.zeros(1), {}

def step(self, action):
    return np.zeros(1), float(_get(self)), False, False, {}
";
        let py = to_gymnasium("T", "T-v0", src.replace('\n', "\r\n").as_str(), 10);
        assert_lines(
            &py,
            &[
                "    def __init__(self):",
                "        \"\"\"Docstring",
                "        on two lines.\"\"\"",
                "        super().__init__()",
                "        self.msg = '''first",
                "second _get(self)'''",
                "        self.x = obj._get(self)  # _get(self) in a comment",
            ],
        );
        assert_lines(
            &py,
            &[
                "    def _get(self):",
                "        def _nested(self):",
                "            return 1",
                "        return _nested(self) + 1",
            ],
        );
        assert!(py.contains("float(self._get())"));
        assert_eq!(count(&py, "    def "), 4 + 3, "{py}"); // 4 methods, a nested def, 2 wrappers
        assert!(!py.contains('\r'));
        assert!(py.contains("gym.register(id=\"T-v0\", entry_point=T, max_episode_steps=10)"));
    }

    #[test]
    fn class_names_and_ids() {
        assert_eq!(class_name_for("meu/RoboAlcancaObjetivo-v3"), "RoboAlcancaObjetivo");
        assert_eq!(class_name_for("meu/robo-2d-v1"), "Robo2d");
        assert_eq!(class_name_for("meu/3d-v0"), "Ambiente3d");
        assert_eq!(class_name_for("MeuAmbiente"), "MeuAmbiente");
        assert_eq!(gym_id("meu/RoboAlcancaObjetivo-v3"), "RoboAlcancaObjetivo-v3");
        assert_eq!(py_str("a\"b\\c\n"), "\"a\\\"b\\\\c\\n\"");
    }
}
