//! [`Program`]: a script parsed, checked for the functions its kind needs, evaluated once at the
//! top level and frozen; what its calls' errors say. Its functions are called in a
//! [`super::session::Session`].

use std::collections::HashMap;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use starlark::environment::{Globals, Module};
use starlark::eval::Evaluator;
use starlark::syntax::ast::{AstExpr, AstStmt, ExprP, StmtP};
use starlark::syntax::{AstModule, Dialect};
use starlark::values::OwnedFrozenValue;
use starlark::ErrorKind;

use super::error::{Location, ScriptError};
use super::lang::{self, Host, Printer};
use super::owned::Owned;
use super::session::Stopped;
use super::{Limits, ScriptKind, ScriptSource, DEFAULT_MAX_EPISODE_STEPS, MAX_SOURCE_BYTES};
use crate::rl::env::EnvError;
use crate::rl::space::Space;

/// The file name errors and tracebacks show.
const FILE_NAME: &str = "ambiente.py";

/// Where a top-level `def` is, its `return` statements and its outermost `for` loop.
#[derive(Clone, Debug)]
struct Def {
    at: Location,
    returns: Vec<Location>,
    first_loop: Option<Location>,
}

/// A compiled script. `Send + Sync`: the vectorised envs of a job share one.
pub struct Program {
    source: ScriptSource,
    functions: HashMap<String, OwnedFrozenValue>,
    defs: HashMap<String, Def>,
    /// Top-level `observation_space`, `action_space` (whole envs may set them in `__init__`).
    observation_space: Option<Space>,
    action_space: Option<Space>,
    max_episode_steps: u32,
}

impl std::fmt::Debug for Program {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Program").field("env_id", &self.source.env_id).finish()
    }
}

fn globals() -> &'static Globals {
    static GLOBALS: OnceLock<Globals> = OnceLock::new();
    GLOBALS.get_or_init(lang::globals)
}

/// What each kind must define, and may.
fn required(kind: ScriptKind) -> &'static [&'static str] {
    match kind {
        ScriptKind::Env => &["reset", "step"],
        ScriptKind::ReachGoal | ScriptKind::ObstacleAvoid => &["observation", "reward"],
    }
}

fn hint_for(line: &str) -> Option<&'static str> {
    let t = line.trim_start();
    if t.starts_with("import ") || t.starts_with("from ") {
        Some("aqui não há import: np, spaces e self.np_random já estão disponíveis")
    } else if t.starts_with("class ") {
        Some(
            "a linguagem não tem classes: escreva cada método como uma função de primeiro nível que \
             recebe self (def reset(self, seed=None, options=None): ...)",
        )
    } else if line.contains("**") {
        Some("não há o operador **: use x * x ou np.power(x, 2)")
    } else if t.starts_with("while ") {
        Some("não há while: use for i in range(n) com um limite")
    } else if t.starts_with("try:") || t.starts_with("raise ") {
        Some("não há try/raise: para recusar algo, chame fail(\"mensagem\")")
    } else {
        None
    }
}

/// How messages name the module's top level.
const TOP_LEVEL: &str = "o código de primeiro nível";

impl Program {
    /// Parses, checks and evaluates `source`; the error points at the line to fix.
    pub fn compile(source: &ScriptSource) -> Result<Program, ScriptError> {
        if super::in_process_forbidden() {
            return Err(ScriptError::new(
                "internal",
                "erro interno: o código de um aluno só roda num processo à parte, não no servidor",
            ));
        }
        super::set_current_call("(módulo)");
        let text = &source.source;
        if text.len() > MAX_SOURCE_BYTES {
            return Err(ScriptError::new(
                "syntax",
                format!("o código tem {} bytes; o limite é {MAX_SOURCE_BYTES}", text.len()),
            ));
        }
        let mut ast = AstModule::parse(FILE_NAME, text.clone(), &Dialect::Extended)
            .map_err(|e| Self::error_of(text, e, "syntax", None, None))?;
        let defs = collect_defs(&ast);
        let operators = lang::OPERATORS
            .iter()
            .map(|(op, f)| (op.to_string(), f.to_string()))
            .collect();
        ast.replace_binary_operators(&operators);

        let limits = Limits::default();
        let host = Host::new(crate::rl::rng::seeded(0));
        let module = Module::with_temp_heap(|module| {
            let printer = Printer(&host);
            let mut eval = Evaluator::new(&module);
            let deadline = Instant::now() + Duration::from_secs_f64(limits.call_seconds);
            set_limits(&mut eval, &limits, deadline);
            eval.set_print_handler(&printer);
            eval.eval_module(ast, globals())
                .map_err(|e| Self::error_of(text, e, "exception", Some((TOP_LEVEL, deadline, &limits)), None))?;
            drop(eval);
            module
                .freeze()
                .map_err(|e| ScriptError::new("state", format!("o módulo não pôde ser congelado: {e:?}")))
        })?;

        let mut functions = HashMap::new();
        for name in ["__init__", "reset", "step", "observation", "reward", "terminated"] {
            // `get_any_visibility`: names with a leading underscore are private to the module.
            if let Ok((f, _)) = module.get_any_visibility(name) {
                functions.insert(name.to_string(), f);
            }
        }
        for name in required(source.kind) {
            if !functions.contains_key(*name) {
                return Err(ScriptError::new("missing", missing_message(source.kind, name)));
            }
        }
        let space = |name: &str| -> Result<Option<Space>, ScriptError> {
            match module.get_option(name) {
                Ok(Some(v)) => lang::space_of(v.value()).map(Some).ok_or_else(|| {
                    ScriptError::new(
                        "missing",
                        format!("{name} precisa ser spaces.Box(...) ou spaces.Discrete(n)"),
                    )
                }),
                _ => Ok(None),
            }
        };
        let observation_space = space("observation_space")?;
        let action_space = space("action_space")?;
        if source.kind != ScriptKind::Env {
            if observation_space.is_none() {
                return Err(ScriptError::new(
                    "missing",
                    "defina observation_space = spaces.Box(...) com o tamanho do que observation(state) devolve",
                ));
            }
            if action_space.is_some() {
                return Err(ScriptError::new(
                    "state",
                    "a ação é a do robô (Box(-1, 1, (2,))): apague action_space deste código",
                ));
            }
        }
        let max_episode_steps = match module.get_option("max_episode_steps") {
            Ok(Some(v)) => match v.value().unpack_i32() {
                Some(n) if n >= 1 => n as u32,
                _ => {
                    return Err(ScriptError::new(
                        "state",
                        "max_episode_steps precisa ser um inteiro maior que zero",
                    ))
                }
            },
            _ => match source.kind.base_env() {
                Some(id) => crate::rl::env::spec(id)
                    .map(|s| s.max_episode_steps)
                    .unwrap_or(DEFAULT_MAX_EPISODE_STEPS),
                None => DEFAULT_MAX_EPISODE_STEPS,
            },
        };
        Ok(Program {
            source: source.clone(),
            functions,
            defs,
            observation_space,
            action_space,
            max_episode_steps,
        })
    }

    pub fn source(&self) -> &ScriptSource {
        &self.source
    }
    pub fn kind(&self) -> ScriptKind {
        self.source.kind
    }
    pub fn env_id(&self) -> &str {
        &self.source.env_id
    }
    pub fn max_episode_steps(&self) -> u32 {
        self.max_episode_steps
    }
    pub fn top_level_spaces(&self) -> (Option<&Space>, Option<&Space>) {
        (self.observation_space.as_ref(), self.action_space.as_ref())
    }
    pub fn defines(&self, function: &str) -> bool {
        self.functions.contains_key(function)
    }

    /// Where to point an error about what `function` returned: its only `return`, else its
    /// `def` line.
    pub fn return_location(&self, function: &str) -> Option<Location> {
        self.defs.get(function).map(|d| match d.returns.as_slice() {
            [only] => *only,
            _ => d.at,
        })
    }

    /// An error about `function`'s result, pointed at its `return`.
    pub fn result_error(&self, function: &str, message: impl Into<String>) -> ScriptError {
        let mut message = format!("{function}(): {}", message.into());
        // With several returns the def is blamed, and the student told which lines to look at.
        if let Some(d) = self.defs.get(function).filter(|d| d.returns.len() > 1) {
            let lines: Vec<String> = d.returns.iter().map(|l| l.line.to_string()).collect();
            message.push_str(&format!(" (veja os return das linhas {})", lines.join(", ")));
        }
        ScriptError::new("result", message).at(&self.source.source, self.return_location(function))
    }

    /// Writes the observation `function` returned into `out`: numbers, as many as the space has,
    /// all finite.
    pub fn observation(&self, function: &str, value: &Owned, out: &mut [f32]) -> Result<(), EnvError> {
        let fail = |m: String| EnvError::Script(self.result_error(function, m));
        let values = value
            .as_numbers()
            .ok_or_else(|| fail("a observação precisa ser um np.array (ou lista) de números".into()))?;
        if values.len() != out.len() {
            return Err(fail(format!(
                "a observação tem {} números, mas observation_space tem {}",
                values.len(),
                out.len()
            )));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(fail(format!("a observação tem {} na posição {i}", values[i])));
        }
        for (o, v) in out.iter_mut().zip(values.iter()) {
            *o = *v as f32;
        }
        Ok(())
    }

    /// The reward `function` returned: a finite number.
    pub fn reward(&self, function: &str, value: &Owned) -> Result<f64, EnvError> {
        let fail = |m: String| EnvError::Script(self.result_error(function, m));
        let r = value
            .as_number()
            .ok_or_else(|| fail("a recompensa precisa ser um número".into()))?;
        if r.is_finite() {
            Ok(r)
        } else {
            Err(fail(format!("a recompensa é {r}; precisa ser um número finito")))
        }
    }

    /// The compiled functions the host calls, by name.
    pub(super) fn functions(&self) -> impl Iterator<Item = (&str, &OwnedFrozenValue)> {
        self.functions.iter().map(|(k, f)| (k.as_str(), f))
    }

    /// The error of calling `function` where the script does not define it.
    pub(super) fn missing(&self, function: &str) -> ScriptError {
        ScriptError::new("missing", missing_message(self.kind(), function))
    }

    /// A failed call as the student reads it, pointed at its line; budget errors carry no
    /// position, so they blame the function's loop, else its `def`.
    pub(super) fn call_error(&self, f: CallFailure) -> ScriptError {
        let source = &self.source.source;
        let fallback = self.defs.get(f.function).map(|d| d.first_loop.unwrap_or(d.at));
        Self::error_of(
            source,
            f.error,
            "exception",
            Some((f.function, f.deadline, f.limits)),
            f.stopped,
        )
        .located_or(source, fallback)
    }

    /// The error of a call after which the env's heap holds more than its limit.
    pub(super) fn memory_error(&self, function: &str, limits: &Limits) -> ScriptError {
        let fallback = self.defs.get(function).map(|d| d.first_loop.unwrap_or(d.at));
        ScriptError::new("memory", memory_message(function, limits.heap_bytes))
            .located_or(&self.source.source, fallback)
    }

    fn error_of(
        source: &str,
        e: starlark::Error,
        default_code: &str,
        call: Option<(&str, Instant, &Limits)>,
        stopped: Option<Stopped>,
    ) -> ScriptError {
        let detail = e.without_diagnostic().to_string();
        let location = e
            .span()
            .map(|s| s.resolve_span().begin)
            .or_else(|| {
                e.call_stack()
                    .frames
                    .iter()
                    .rev()
                    .find_map(|f| f.location.as_ref().map(|l| l.resolve_span().begin))
            })
            .map(|p| Location {
                line: p.line as u32 + 1,
                column: p.column as u32 + 1,
            });
        let function = call.map(|c| c.0).unwrap_or(TOP_LEVEL);
        let (code, message) = match e.kind() {
            ErrorKind::Parser(_) => {
                let line = location
                    .and_then(|l| source.lines().nth(l.line as usize - 1))
                    .unwrap_or("");
                let mut m = "erro de sintaxe".to_string();
                if let Some(h) = hint_for(line) {
                    m = format!("{m}: {h}");
                }
                ("syntax", m)
            }
            ErrorKind::StackOverflow(_) => {
                let depth = call.map(|c| c.2.call_depth).unwrap_or(Limits::default().call_depth);
                (
                    "recursion",
                    format!("chamadas aninhadas demais (mais de {depth}) em {function}: uma recursão sem fim?"),
                )
            }
            ErrorKind::Fail(err) => ("exception", format!("{function} chamou fail: {err}")),
            _ if stopped == Some(Stopped::Ticks) || detail.contains("ticks has been exceeded") => {
                let ticks = call.map(|c| c.2.ticks).unwrap_or(Limits::default().ticks);
                (
                    "ticks",
                    format!(
                        "{function} passou de {ticks} passos (chamadas de função e voltas de laço) numa \
                         só chamada: um laço grande demais ou sem fim?"
                    ),
                )
            }
            _ if detail.contains("Heap memory limit") => (
                "memory",
                memory_message(function, call.map_or(Limits::default().heap_bytes, |c| c.2.heap_bytes)),
            ),
            _ if detail.contains("Evaluation cancelled") => {
                let secs = call.map_or(Limits::default().call_seconds, |c| c.2.seconds_of(c.0));
                let late = call.is_some_and(|c| Instant::now() >= c.1);
                (
                    "time",
                    if late {
                        format!("{function} demorou mais de {secs} s numa só chamada")
                    } else {
                        format!("{function} foi interrompida")
                    },
                )
            }
            _ if detail.contains("isso criaria") => ("sequence", format!("em {function}: {}", first_line(&detail))),
            _ => (
                default_code,
                format!("erro em {function}: {}", in_portuguese(first_line(&detail))),
            ),
        };
        ScriptError::new(code, message).at(source, location).with_detail(detail)
    }
}

fn memory_message(function: &str, heap_bytes: usize) -> String {
    format!(
        "{function} passou de {} MiB de memória (o que self guarda somado ao que a chamada cria): uma lista \
         ou texto enorme?",
        heap_bytes >> 20
    )
}

/// A call that failed, and what it ran under.
pub(super) struct CallFailure<'a> {
    pub function: &'a str,
    pub deadline: Instant,
    pub limits: &'a Limits,
    /// Whether the session's own check stopped it, and why.
    pub stopped: Option<Stopped>,
    pub error: starlark::Error,
}

fn first_line(s: &str) -> &str {
    s.lines().next().unwrap_or(s)
}

/// Starlark's commonest messages, in the student's words; any other stays as Starlark wrote it.
fn in_portuguese(message: &str) -> String {
    // Starlark quotes names between backticks: `a`, `b`, ...
    let quoted: Vec<&str> = message.split('`').skip(1).step_by(2).collect();
    let guess = |i: usize| {
        quoted
            .get(i)
            .map(|g| format!(" Você quis dizer `{g}`?"))
            .unwrap_or_default()
    };
    if message.starts_with("Object of type") && message.contains("has no attribute") && quoted.len() >= 2 {
        let what = if quoted[0] == "struct" { "o estado" } else { quoted[0] };
        format!("{what} não tem o atributo `{}`.{}", quoted[1], guess(2))
    } else if message.starts_with("Variable") && message.contains("not found") && !quoted.is_empty() {
        format!("o nome `{}` não foi definido.{}", quoted[0], guess(1))
    } else if message.starts_with("Operation") && message.contains("not supported for types") && quoted.len() >= 3 {
        format!(
            "a operação `{}` não vale entre {} e {}.",
            quoted[0], quoted[1], quoted[2]
        )
    } else {
        message.to_string()
    }
}

fn missing_message(kind: ScriptKind, name: &str) -> String {
    let signature = match name {
        "reset" => "def reset(self, seed=None, options=None): ... return obs, {}",
        "step" => "def step(self, action): ... return obs, reward, terminated, truncated, {}",
        "observation" => "def observation(state): ... return np.array([...])",
        "reward" => "def reward(state, action, next_state): ... return r",
        _ => name,
    };
    let what = match kind {
        ScriptKind::Env => "um ambiente completo",
        ScriptKind::ReachGoal | ScriptKind::ObstacleAvoid => "a observação e a recompensa do robô",
    };
    format!("falta a função {name}; para {what}, defina: {signature}")
}

fn set_limits(eval: &mut Evaluator, limits: &Limits, deadline: Instant) {
    // Each setter fails only when called twice on one evaluator or with 0.
    let _ = eval.set_max_tick_count(limits.ticks);
    let _ = eval.set_max_heap_size(limits.heap_bytes);
    let _ = eval.set_max_callstack_size(limits.call_depth);
    eval.set_check_cancelled(Box::new(move || Instant::now() >= deadline));
}

/// The top-level `def`s, where their `return`s are and where they first loop.
fn collect_defs(ast: &AstModule) -> HashMap<String, Def> {
    let loc = |span| {
        let p = ast.file_span(span).resolve_span().begin;
        Location {
            line: p.line as u32 + 1,
            column: p.column as u32 + 1,
        }
    };
    fn has_comprehension(e: &AstExpr) -> bool {
        let mut found = matches!(e.node, ExprP::ListComprehension(..) | ExprP::DictComprehension(..));
        e.visit_expr(|inner| found |= has_comprehension(inner));
        found
    }
    fn walk(stmt: &AstStmt, returns: &mut Vec<starlark::codemap::Span>, loops: &mut Vec<starlark::codemap::Span>) {
        // A comprehension loops too: a simple statement that holds one is where ticks run out.
        let compound = matches!(
            stmt.node,
            StmtP::If(..) | StmtP::IfElse(..) | StmtP::For(_) | StmtP::Def(_) | StmtP::Statements(_)
        );
        if !compound {
            let mut found = false;
            stmt.visit_expr(|e| found |= has_comprehension(e));
            if found {
                loops.push(stmt.span);
            }
        }
        match &stmt.node {
            StmtP::Return(_) => returns.push(stmt.span),
            StmtP::Def(_) => {}
            StmtP::For(_) => {
                loops.push(stmt.span);
                stmt.visit_stmt(|s| walk(s, returns, loops));
            }
            _ => stmt.visit_stmt(|s| walk(s, returns, loops)),
        }
    }
    let mut defs = HashMap::new();
    let mut visit = |stmt: &AstStmt| {
        if let StmtP::Def(d) = &stmt.node {
            let (mut returns, mut loops) = (Vec::new(), Vec::new());
            walk(&d.body, &mut returns, &mut loops);
            defs.insert(
                d.name.ident.clone(),
                Def {
                    at: loc(stmt.span),
                    returns: returns.into_iter().map(loc).collect(),
                    first_loop: loops.first().copied().map(loc),
                },
            );
        }
    };
    match &ast.statement().node {
        StmtP::Statements(stmts) => stmts.iter().for_each(&mut visit),
        _ => visit(ast.statement()),
    }
    defs
}
