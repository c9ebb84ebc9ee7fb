//! `check_env`: the equivalent of SB3's and Gymnasium's env checkers, for our [`Env`] trait.
//!
//! It runs a fixed list of small checks against an env and returns a [`CheckReport`] whose
//! findings are written in Portuguese for a student: what is wrong, why it matters, how to fix it.
//!
//! What is checked, in order (each check has a stable code, used in [`Finding::check`] and in
//! [`CheckReport::passed`]):
//! - the spaces are well formed ([`Space::problems`]) and, for a `Box` action space, bounded,
//!   symmetric and normalised to `[-1, 1]` (a warning otherwise, as in SB3);
//! - `step` before any `reset` returns an error rather than panicking;
//! - `reset` writes a whole observation, finite and inside the observation space;
//! - a few hundred `step`s with actions sampled from a seeded RNG, across episodes, give whole,
//!   finite observations inside the space and finite rewards;
//! - the same seed gives the same start and, with the same actions, the same trajectory;
//! - actions outside the action space are refused with an [`EnvError`].
//!
//! Every call into the env is wrapped in [`std::panic::catch_unwind`], so a panicking env is
//! reported, not propagated. Every loop is bounded. The checker cannot interrupt an env that never
//! returns from `step`. It expects a freshly built env (to test `step` before `reset`) and leaves
//! it reset with the checker's seed.

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

use serde::Serialize;

use super::{Env, EnvError, Info, Transition};
use crate::rl::rng::seeded;
use crate::rl::script::{Location, ScriptError};
use crate::rl::space::{Action, OwnedAction, Space};

/// Seed for the env resets and for sampling actions.
const SEED: u64 = 42;
/// Steps with sampled actions, across as many episodes as they take.
const ROLLOUT_STEPS: usize = 300;
/// Longest trajectory compared by the determinism check.
const DETERMINISM_STEPS: usize = 100;
/// A quiet NaN with a payload that no arithmetic produces. Observation buffers are filled with it
/// before each call: a position still holding it afterwards was not written by the env.
const SENTINEL_BITS: u32 = 0x7fc5_a5a5;
/// How many indices or values a message lists before eliding the rest.
const LIST_MAX: usize = 8;

/// One problem found by [`check_env`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Finding {
    /// Stable code of the check, e.g. `"reset_determinism"`.
    pub check: &'static str,
    /// For a student, in Portuguese: what is wrong, why it matters, how to fix it.
    pub message: String,
    /// Where in a script env's code the problem was raised, when it was.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub location: Option<Location>,
}

/// The outcome of [`check_env`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckReport {
    pub env_id: String,
    /// Problems that break training or hide bugs; fix these first.
    pub errors: Vec<Finding>,
    /// Things that work but are likely to hurt learning.
    pub warnings: Vec<Finding>,
    /// Codes of the checks that ran and found nothing, in the order they ran.
    pub passed: Vec<String>,
}

impl CheckReport {
    /// Whether no check found an error (warnings allowed).
    pub fn is_ok(&self) -> bool {
        self.errors.is_empty()
    }

    /// A human report in Portuguese: one `✅` line per passed check, then the `⚠️` warnings and
    /// the `❌` errors with their explanations, then a one-line verdict.
    pub fn to_text(&self) -> String {
        let mut out = format!("Verificação do ambiente {} (check_env)\n", self.env_id);
        for code in &self.passed {
            out.push_str(&format!("✅ {code} — {}\n", describe(code)));
        }
        for (mark, findings) in [("⚠️", &self.warnings), ("❌", &self.errors)] {
            for f in findings {
                out.push_str(&format!("{mark} {} — {}\n", f.check, describe(f.check)));
                out.push_str(&format!("   {}\n", f.message));
            }
        }
        let checks = plural(self.passed.len(), "verificação passou", "verificações passaram");
        let warnings = plural(self.warnings.len(), "aviso", "avisos");
        if self.is_ok() {
            out.push_str(&format!(
                "Resultado: ✅ nenhum erro ({checks}, {warnings}). O ambiente pode ser usado \
                 para treinar."
            ));
        } else {
            let errors = plural(self.errors.len(), "erro", "erros");
            out.push_str(&format!(
                "Resultado: ❌ {errors} e {warnings} ({checks}). Corrija os erros antes de treinar."
            ));
        }
        out
    }
}

fn plural(n: usize, one: &str, many: &str) -> String {
    if n == 1 {
        format!("1 {one}")
    } else {
        format!("{n} {many}")
    }
}

/// A one-line description of each check, for [`CheckReport::to_text`].
fn describe(code: &str) -> &'static str {
    match code {
        "observation_space" => "o espaço de observações é bem formado",
        "action_space" => "o espaço de ações é bem formado e dá para sortear ações dele",
        "observation_space_bounds" => "os limites do espaço de observações fazem sentido",
        "action_space_bounds" => "o espaço de ações contínuo é limitado, simétrico e em [-1, 1]",
        "step_before_reset" => "step() antes de reset() devolve um erro, sem derrubar o programa",
        "reset" => "reset() funciona",
        "reset_obs_length" => "reset() preenche a observação inteira, do tamanho declarado",
        "reset_obs_finite" => "a observação de reset() não tem NaN nem infinito",
        "reset_obs_in_space" => "a observação de reset() está dentro do espaço de observações",
        "step_valid_actions" => "step() aceita ações sorteadas do espaço de ações, por vários episódios",
        "step_obs_length" => "step() preenche a observação inteira, do tamanho declarado",
        "step_obs_finite" => "as observações de step() não têm NaN nem infinito",
        "step_obs_in_space" => "as observações de step() estão dentro do espaço de observações",
        "step_reward_finite" => "as recompensas são números finitos",
        "reset_determinism" => "reset() com a mesma semente repete o estado inicial",
        "step_determinism" => "mesma semente e mesmas ações repetem a trajetória",
        "invalid_action_discrete" => "uma ação Discrete fora de 0..n é recusada",
        "invalid_action_kind" => "uma ação do tipo errado (Discrete/Box) é recusada",
        "invalid_action_box_bounds" => "uma ação Box fora dos limites é recusada ou recortada para os limites",
        "invalid_action_box_length" => "uma ação Box de tamanho errado é recusada",
        "invalid_action_nan" => "uma ação Box com NaN é recusada",
        _ => "verificação",
    }
}

/// Checks `env` against the `Env` contract and returns what it found; never panics because of the
/// env. Pass a freshly built env: the first check calls `step` before any `reset`. The env is left
/// reset with the checker's seed (unless its `reset` is what failed).
pub fn check_env(env: &mut dyn Env) -> CheckReport {
    let mut c = Checker::new(env.id());
    let obs_space = env.observation_space().clone();
    let act_space = env.action_space().clone();

    let obs_ok = check_observation_space(&mut c, &obs_space);
    let act_ok = check_action_space(&mut c, &act_space);
    if !(obs_ok && act_ok) {
        return c.finish();
    }
    check_observation_space_bounds(&mut c, &obs_space);
    check_action_space_bounds(&mut c, &act_space);
    let Some(actions) = sample_actions(&mut c, &act_space) else {
        return c.finish();
    };

    check_step_before_reset(&mut c, env, &actions[0]);
    if !check_reset(&mut c, env, &obs_space) {
        return c.finish();
    }
    let steps_ok = check_rollout(&mut c, env, &obs_space, &actions);
    check_determinism(&mut c, env, &actions, steps_ok);
    if steps_ok {
        check_invalid_actions(&mut c, env, &act_space, &actions[0]);
    }

    let mut buf = vec![0.0; obs_space.flat_dim()];
    match reset_into(env, Some(SEED), &mut buf) {
        Outcome::Done(_) => {}
        Outcome::Failed(e) => c.error(
            "reset",
            format!(
                "O último reset(seed = Some({SEED})), feito para deixar o ambiente pronto, \
                 devolveu Err: «{e}», embora o mesmo reset tenha funcionado antes. reset() com uma \
                 semente precisa funcionar sempre, em qualquer estado do ambiente."
            ),
        ),
        Outcome::Panicked(msg) => c.error(
            "reset",
            format!(
                "O último reset(seed = Some({SEED})), feito para deixar o ambiente pronto, entrou \
                 em pânico: «{msg}», embora o mesmo reset tenha funcionado antes. {PANIC_WHY}"
            ),
        ),
    }
    c.finish()
}

/// Accumulates findings; a check passes when it ran and produced none.
struct Checker {
    report: CheckReport,
    ran: Vec<&'static str>,
}

impl Checker {
    fn new(env_id: &str) -> Self {
        Self {
            report: CheckReport {
                env_id: env_id.to_string(),
                errors: Vec::new(),
                warnings: Vec::new(),
                passed: Vec::new(),
            },
            ran: Vec::new(),
        }
    }

    fn ran(&mut self, check: &'static str) {
        if !self.ran.contains(&check) {
            self.ran.push(check);
        }
    }

    fn has_finding(&self, check: &str) -> bool {
        self.report
            .errors
            .iter()
            .chain(&self.report.warnings)
            .any(|f| f.check == check)
    }

    /// Records an error; only the first finding of each check is kept (the first occurrence is
    /// the one worth explaining).
    fn error(&mut self, check: &'static str, message: String) {
        self.ran(check);
        if !self.has_finding(check) {
            let location = ScriptError::location_in(&message);
            self.report.errors.push(Finding {
                check,
                message,
                location,
            });
        }
    }

    fn warn(&mut self, check: &'static str, message: String) {
        self.ran(check);
        if !self.has_finding(check) {
            let location = ScriptError::location_in(&message);
            self.report.warnings.push(Finding {
                check,
                message,
                location,
            });
        }
    }

    fn finish(mut self) -> CheckReport {
        let passed: Vec<String> = self
            .ran
            .iter()
            .filter(|code| !self.has_finding(code))
            .map(|code| code.to_string())
            .collect();
        self.report.passed = passed;
        self.report
    }
}

// ---------------------------------------------------------------------------------------------
// Calling the env without letting it panic through us.

enum Outcome<T> {
    Done(T),
    Failed(EnvError),
    Panicked(String),
}

fn guarded<T>(f: impl FnOnce() -> Result<T, EnvError>) -> Outcome<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Outcome::Done(v),
        Ok(Err(e)) => Outcome::Failed(e),
        Err(payload) => Outcome::Panicked(panic_text(payload.as_ref())),
    }
}

fn panic_text(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(panic sem mensagem)".into()
    }
}

fn sentinel() -> f32 {
    f32::from_bits(SENTINEL_BITS)
}

fn reset_into(env: &mut dyn Env, seed: Option<u64>, buf: &mut [f32]) -> Outcome<Info> {
    buf.fill(sentinel());
    guarded(|| env.reset_into(seed, None, buf))
}

fn step_into(env: &mut dyn Env, action: Action<'_>, buf: &mut [f32]) -> Outcome<Transition> {
    buf.fill(sentinel());
    guarded(|| env.step_into(action, buf))
}

const PANIC_WHY: &str = "Um panic dentro do ambiente derruba quem o chamou: no treino, o job \
    inteiro para. Para situações esperadas (ação inválida, step antes de reset, opção errada), \
    devolva um Err(EnvError::...); para as inesperadas, corrija a causa (um unwrap() em None, um \
    índice fora do vetor, uma divisão inteira por zero...).";

/// [`PANIC_WHY`], plus a hint when the panic message looks like a size mismatch.
fn panic_advice(msg: &str, obs_len: usize) -> String {
    let lower = msg.to_lowercase();
    if lower.contains("index out of bounds") || lower.contains("slice") || lower.contains("length") {
        format!(
            "{PANIC_WHY} A mensagem fala de índice ou tamanho: confira se a observação que o \
             ambiente escreve tem os {obs_len} números do observation_space, e se ele lê a ação \
             com o tamanho do action_space."
        )
    } else {
        PANIC_WHY.to_string()
    }
}

// ---------------------------------------------------------------------------------------------
// Formatting for messages.

fn num(v: f32) -> String {
    float_text(v as f64, format!("{v}"), format!("{v:e}"))
}

fn num64(v: f64) -> String {
    float_text(v, format!("{v}"), format!("{v:e}"))
}

/// `plain` and `exp` are the value in its own type's shortest decimal and scientific forms.
fn float_text(v: f64, plain: String, exp: String) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "+inf" } else { "-inf" }.into()
    } else if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-4) {
        exp
    } else {
        plain
    }
}

fn list<T>(items: &[T], show: impl Fn(&T) -> String) -> String {
    let mut parts: Vec<String> = items.iter().take(LIST_MAX).map(show).collect();
    if items.len() > LIST_MAX {
        parts.push(format!("… (+{})", items.len() - LIST_MAX));
    }
    format!("[{}]", parts.join(", "))
}

fn nums(values: &[f32]) -> String {
    list(values, |v| num(*v))
}

fn action_text(action: Action<'_>) -> String {
    match action {
        Action::Discrete(a) => format!("Action::Discrete({a})"),
        Action::Box(v) => format!("Action::Box({})", nums(v)),
    }
}

fn space_text(space: &Space) -> String {
    match space {
        Space::Discrete { n } => format!("Discrete({n})"),
        Space::Box { low, high, shape } => {
            format!("Box(forma {shape:?}, low = {}, high = {})", nums(low), nums(high))
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Spaces.

/// A malformed space stops the checks that would call the env; `what` says why it matters.
fn check_space(c: &mut Checker, code: &'static str, space: &Space, what: &str) -> bool {
    c.ran(code);
    let problems = space.problems();
    if problems.is_empty() {
        return true;
    }
    c.error(
        code,
        format!(
            "O {code} ({}) está mal formado: {} {what} Corrija a definição do espaço; as \
             verificações que chamam reset() e step() foram puladas até lá.",
            space_text(space),
            problems.join(" ")
        ),
    );
    false
}

fn check_observation_space(c: &mut Checker, space: &Space) -> bool {
    let why = "Sem um espaço de observações válido não dá para saber o que o agente vai receber (nem montar a rede).";
    check_space(c, "observation_space", space, why)
}

fn check_action_space(c: &mut Checker, space: &Space) -> bool {
    check_space(
        c,
        "action_space",
        space,
        "Sem um espaço de ações válido o agente não tem o que escolher.",
    )
}

/// Observation boxes may be unbounded (Gymnasium allows it, and CartPole's velocities are); a
/// component with `low == high` is worth a warning, since it can carry no information.
fn check_observation_space_bounds(c: &mut Checker, space: &Space) {
    const CODE: &str = "observation_space_bounds";
    let Space::Box { low, high, .. } = space else {
        return;
    };
    c.ran(CODE);
    let constant: Vec<usize> = (0..low.len()).filter(|&i| low[i] == high[i]).collect();
    if let Some(&i) = constant.first() {
        c.warn(
            CODE,
            format!(
                "No observation_space, low = high nos índices {} (por exemplo obs[{i}] só pode \
                 valer {}). Um número da observação que é sempre o mesmo não informa nada ao \
                 agente, e costuma ser um limite digitado errado. Se é de propósito, tudo bem; \
                 senão, corrija low/high. (Limites infinitos, por outro lado, são permitidos.)",
                list(&constant, |i| i.to_string()),
                num(low[i])
            ),
        );
    }
}

/// SB3's advice for continuous actions: finite, symmetric bounds, ideally `[-1, 1]`.
fn check_action_space_bounds(c: &mut Checker, space: &Space) {
    const CODE: &str = "action_space_bounds";
    let Space::Box { low, high, .. } = space else {
        return;
    };
    c.ran(CODE);
    let unbounded: Vec<usize> = (0..low.len())
        .filter(|&i| !low[i].is_finite() || !high[i].is_finite())
        .collect();
    if !unbounded.is_empty() {
        c.warn(
            CODE,
            format!(
                "O action_space é um Box sem limite nos índices {} (low = {}, high = {}). O PPO \
                 escolhe ações contínuas sorteando de uma gaussiana, que não tem limite: com um \
                 espaço infinito nada impede ações enormes (o recorte, clip, que o SB3 faz antes \
                 do step não tem o que recortar), e quase nenhuma física aceita qualquer valor. \
                 Como corrigir: declare limites finitos, de preferência [-1, 1], e converta para a \
                 escala física dentro do step.",
                list(&unbounded, |i| i.to_string()),
                nums(low),
                nums(high)
            ),
        );
        return;
    }
    let normalised = low.iter().all(|&l| l == -1.0) && high.iter().all(|&h| h == 1.0);
    if normalised {
        return;
    }
    let asymmetric = (0..low.len()).find(|&i| low[i].abs() != high[i].abs());
    let asym_text = match asymmetric {
        Some(i) => format!(
            " e nem são simétricos (no índice {i}, low = {} e high = {})",
            num(low[i]),
            num(high[i])
        ),
        None => String::new(),
    };
    c.warn(
        CODE,
        format!(
            "O action_space é um Box com low = {} e high = {}: os limites não são \
             [-1, 1]{asym_text}. Por que importa: o PPO sorteia cada ação de uma gaussiana cuja \
             média sai da rede (perto de 0 no início) e cujo desvio padrão começa em 1, então as \
             primeiras ações ficam em torno de 0 ± 1. Com limites como [0, 100], quase todas \
             caem na borda de baixo e são recortadas, e a rede precisa aprender a empurrar a \
             média para longe; com limites minúsculos, quase toda ação é recortada para uma das \
             bordas. Como corrigir (recomendação do SB3): declare o espaço como Box em [-1, 1] \
             e converta dentro do step: a_real = low + (a + 1) · (high − low) / 2.",
            nums(low),
            nums(high)
        ),
    );
}

/// Actions for the rollout and the determinism check, from a seeded RNG. Sampling is guarded
/// too: a space the env declares is the env's code, and a student's may still break the sampler.
fn sample_actions(c: &mut Checker, space: &Space) -> Option<Vec<OwnedAction>> {
    let sampled = catch_unwind(AssertUnwindSafe(|| {
        let mut rng = seeded(SEED);
        (0..ROLLOUT_STEPS).map(|_| space.sample(&mut rng)).collect::<Vec<_>>()
    }));
    match sampled {
        Ok(actions) => Some(actions),
        Err(payload) => {
            c.error(
                "action_space",
                format!(
                    "Não consegui sortear ações do action_space ({}): Space::sample entrou em \
                     pânico com «{}». Confira se os limites low/high do espaço são números \
                     finitos e com low <= high. As verificações que chamam step() foram puladas.",
                    space_text(space),
                    panic_text(payload.as_ref())
                ),
            );
            None
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Observations.

/// What is wrong with one observation buffer, ignoring positions the env did not write when
/// judging finiteness and bounds (those are reported as a length problem).
struct ObsIssues {
    unwritten: Vec<usize>,
    non_finite: Option<(usize, f32)>,
    /// Description of the first value outside the space, naming the index, value and bounds.
    outside: Option<String>,
}

fn inspect_obs(space: &Space, obs: &[f32]) -> ObsIssues {
    let unwritten: Vec<usize> = (0..obs.len()).filter(|&i| obs[i].to_bits() == SENTINEL_BITS).collect();
    let written = |i: &usize| obs[*i].to_bits() != SENTINEL_BITS;
    let non_finite = (0..obs.len())
        .filter(written)
        .find(|&i| !obs[i].is_finite())
        .map(|i| (i, obs[i]));
    let outside = match space {
        Space::Box { low, high, .. } => {
            let bad: Vec<usize> = (0..obs.len().min(low.len()))
                .filter(written)
                .filter(|&i| !obs[i].is_nan() && (obs[i] < low[i] || obs[i] > high[i]))
                .collect();
            bad.first().map(|&i| {
                let more = match bad.len() - 1 {
                    0 => String::new(),
                    1 => " (e mais 1 índice fora)".into(),
                    m => format!(" (e mais {m} índices fora)"),
                };
                format!(
                    "obs[{i}] = {} está fora dos limites declarados no observation_space, \
                     [{}, {}]{more}",
                    num(obs[i]),
                    num(low[i]),
                    num(high[i])
                )
            })
        }
        Space::Discrete { n } => obs
            .first()
            .copied()
            .filter(|v| written(&0) && !v.is_nan())
            .and_then(|v| {
                let ok = v.fract() == 0.0 && v >= 0.0 && v < *n as f32;
                (!ok).then(|| {
                    format!(
                        "obs[0] = {} não é um inteiro de 0 a {} (o observation_space é \
                         Discrete({n}))",
                        num(v),
                        n.saturating_sub(1)
                    )
                })
            }),
    };
    ObsIssues {
        unwritten,
        non_finite,
        outside,
    }
}

/// The check codes for observations from `reset` or from `step`.
struct ObsCodes {
    call: &'static str,
    length: &'static str,
    finite: &'static str,
    in_space: &'static str,
}

const RESET_OBS: ObsCodes = ObsCodes {
    call: "reset",
    length: "reset_obs_length",
    finite: "reset_obs_finite",
    in_space: "reset_obs_in_space",
};

const STEP_OBS: ObsCodes = ObsCodes {
    call: "step",
    length: "step_obs_length",
    finite: "step_obs_finite",
    in_space: "step_obs_in_space",
};

/// Records the problems of one observation; `when` says where it came from ("No passo 12, ..."),
/// and `source`, for a script env, the line of the code that made it.
fn report_obs(c: &mut Checker, codes: &ObsCodes, space: &Space, obs: &[f32], when: &str, source: Option<Location>) {
    let at = source.map_or(String::new(), |l| {
        format!(
            " No seu código, a observação sai da linha {}, coluna {}.",
            l.line, l.column
        )
    });
    for code in [codes.length, codes.finite, codes.in_space] {
        c.ran(code);
    }
    let issues = inspect_obs(space, obs);
    let call = codes.call;
    let n = obs.len();
    if !issues.unwritten.is_empty() {
        c.error(
            codes.length,
            format!(
                "{when}, {call}() deixou sem valor {} dos {n} números da observação (índices {}). \
                 O observation_space ({}) declara {n} números, mas o ambiente escreveu menos — a \
                 observação que ele monta é menor que a declarada. Por que importa: a rede do \
                 agente tem {n} entradas; as que o ambiente não preenche ficam com zero ou com o \
                 valor de outro passo, e o agente aprende com números que não significam nada. \
                 Como corrigir: faça a observação ter exatamente o tamanho declarado (confira o \
                 shape do Box e o código que escreve em obs).",
                issues.unwritten.len(),
                list(&issues.unwritten, |i| i.to_string()),
                space_text(space)
            ),
        );
    }
    if let Some((i, v)) = issues.non_finite {
        c.error(
            codes.finite,
            format!(
                "{when}, {call}() devolveu obs[{i}] = {}. Uma observação NaN ou infinita se \
                 espalha pela rede: um único NaN na entrada deixa a saída NaN, a perda vira NaN e \
                 o treino para de aprender sem nenhum erro visível. Causas comuns: divisão por \
                 zero, raiz ou logaritmo de número negativo, um estado que explodiu (velocidade \
                 crescendo sem limite). Como corrigir: ache a conta que produz esse valor e \
                 proteja-a (por exemplo, max(d, 1e-6) no denominador) ou termine o episódio quando \
                 o estado sair da região válida.{at}",
                num(v)
            ),
        );
    }
    if let Some(outside) = issues.outside {
        c.error(
            codes.in_space,
            format!(
                "{when}, {call}() devolveu uma observação fora do espaço: {outside}. Por que \
                 importa: o observation_space é uma promessa ao agente; normalizações, wrappers e \
                 quem lê a documentação do ambiente contam com ela, e o SB3 e o Gymnasium tratam \
                 isso como erro. Como corrigir: se o valor é legítimo, alargue os limites (um eixo \
                 sem limite pode usar f32::INFINITY; num script, np.inf); se não é, limite-o com \
                 clamp (num script, np.clip) ou termine o episódio antes de ele sair.{at}"
            ),
        );
    }
}

// ---------------------------------------------------------------------------------------------
// reset, step.

fn check_step_before_reset(c: &mut Checker, env: &mut dyn Env, action: &OwnedAction) {
    const CODE: &str = "step_before_reset";
    c.ran(CODE);
    let mut buf = vec![0.0; env.observation_space().flat_dim()];
    match step_into(env, action.as_action(), &mut buf) {
        Outcome::Failed(_) => {}
        Outcome::Panicked(msg) => c.error(
            CODE,
            format!(
                "step() chamado antes de qualquer reset() entrou em pânico: «{msg}». Chamar step \
                 antes de reset é um erro de quem usa o ambiente, mas o ambiente deve dizer isso \
                 com clareza em vez de derrubar o programa. Como corrigir: guarde o estado como \
                 Option, e no step devolva Err(EnvError::NotReset(..)) enquanto ele for None (como \
                 o CartPole faz) em vez de usar unwrap()."
            ),
        ),
        Outcome::Done(_) => c.warn(
            CODE,
            "step() chamado antes de reset() foi aceito. Se você já tinha chamado reset() antes \
             de check_env, ignore este aviso (passe um ambiente recém-criado para testar este \
             ponto). Senão, o ambiente simula a partir de um estado inicial que nenhuma semente \
             sorteou, e um reset esquecido passa despercebido. Como corrigir: devolva \
             Err(EnvError::NotReset(..)) enquanto reset() não tiver sido chamado."
                .into(),
        ),
    }
}

/// `reset(Some(SEED))`; false when the env cannot be reset, which ends the checks.
fn check_reset(c: &mut Checker, env: &mut dyn Env, space: &Space) -> bool {
    const CODE: &str = "reset";
    c.ran(CODE);
    let n = space.flat_dim();
    let mut buf = vec![0.0; n];
    let skipped = "Sem reset não há episódio: as verificações seguintes foram puladas.";
    match reset_into(env, Some(SEED), &mut buf) {
        Outcome::Done(_) => {}
        Outcome::Failed(e) => {
            c.error(
                CODE,
                format!(
                    "reset(seed = Some({SEED}), options = None) devolveu Err: «{e}». reset sem \
                     opções precisa sempre funcionar. {skipped}"
                ),
            );
            return false;
        }
        Outcome::Panicked(msg) => {
            c.error(
                CODE,
                format!(
                    "reset(seed = Some({SEED}), options = None) entrou em pânico: «{msg}». {} \
                     {skipped}",
                    panic_advice(&msg, n)
                ),
            );
            return false;
        }
    }
    report_obs(
        c,
        &RESET_OBS,
        space,
        &buf,
        &format!("Com seed = Some({SEED})"),
        env.observation_source("reset"),
    );

    // The owned form is a default method an env may override; its length must agree too.
    if let Outcome::Done((obs, _)) = guarded(|| env.reset(Some(SEED), None)) {
        if obs.len() != n {
            c.error(
                RESET_OBS.length,
                format!(
                    "reset() devolveu uma observação de {} números, mas o observation_space ({}) \
                     declara {n}. A rede do agente é montada com o tamanho declarado; uma \
                     observação de outro tamanho quebra o treino (ou é cortada sem aviso). Como \
                     corrigir: faça o tamanho da observação e o do espaço baterem.",
                    obs.len(),
                    space_text(space)
                ),
            );
        }
    }
    true
}

/// Steps with the sampled actions across episodes. Returns whether `step` works with valid
/// actions (no `Err`, no panic), which the later checks need.
fn check_rollout(c: &mut Checker, env: &mut dyn Env, space: &Space, actions: &[OwnedAction]) -> bool {
    const CODE: &str = "step_valid_actions";
    const REWARD: &str = "step_reward_finite";
    for code in [CODE, STEP_OBS.length, STEP_OBS.finite, STEP_OBS.in_space, REWARD] {
        c.ran(code);
    }
    let n = space.flat_dim();
    let mut buf = vec![0.0; n];
    let skipped = "Como step() não funciona com ações válidas, as verificações de determinismo \
                   dos passos e de ações inválidas foram puladas.";
    if !matches!(reset_into(env, Some(SEED), &mut buf), Outcome::Done(_)) {
        // It worked a moment ago in `check_reset`.
        c.error(
            "reset",
            format!(
                "reset(seed = Some({SEED})) funcionou uma vez e falhou na seguinte. reset() com \
                 semente precisa funcionar sempre. {skipped}"
            ),
        );
        return false;
    }
    let (mut episode, mut ep_step) = (1usize, 0usize);
    for (k, action) in actions.iter().enumerate().take(ROLLOUT_STEPS) {
        ep_step += 1;
        let when = format!(
            "No passo {} do teste (episódio {episode}, passo {ep_step} do episódio)",
            k + 1
        );
        let action = action.as_action();
        let t = match step_into(env, action, &mut buf) {
            Outcome::Done(t) => t,
            Outcome::Failed(EnvError::Script(e)) => {
                c.error(
                    CODE,
                    format!(
                        "{when}, o seu código falhou no step({}): {}. {skipped}",
                        action_text(action),
                        e.without_snippet().trim_end_matches('.')
                    ),
                );
                return false;
            }
            Outcome::Failed(e) => {
                c.error(
                    CODE,
                    format!(
                        "{when}, step({}) devolveu Err: «{e}». A ação foi sorteada do próprio \
                         action_space ({}), então é válida e deveria ser aceita. Confira se o \
                         espaço declarado é o mesmo que o step espera. {skipped}",
                        action_text(action),
                        space_text(env.action_space())
                    ),
                );
                return false;
            }
            Outcome::Panicked(msg) => {
                c.error(
                    CODE,
                    format!(
                        "{when}, step({}) entrou em pânico: «{msg}». {} {skipped}",
                        action_text(action),
                        panic_advice(&msg, n)
                    ),
                );
                return false;
            }
        };
        report_obs(c, &STEP_OBS, space, &buf, &when, env.observation_source("step"));
        if !t.reward.is_finite() {
            c.error(
                REWARD,
                format!(
                    "{when}, a recompensa foi {}. Uma recompensa NaN ou infinita contamina os \
                     retornos e as vantagens: os gradientes viram NaN, a rede vira NaN e o treino \
                     morre sem aviso. Causas comuns: divisão por zero (por exemplo, por uma \
                     distância que chegou a 0), logaritmo de 0, ou uma penalidade \
                     -f64::INFINITY por colisão. Como corrigir: use recompensas finitas (uma \
                     penalidade grande mas finita, como -100) e proteja as contas.",
                    num64(t.reward)
                ),
            );
        }
        if t.terminated || t.truncated {
            episode += 1;
            ep_step = 0;
            match reset_into(env, None, &mut buf) {
                Outcome::Done(_) => {}
                Outcome::Failed(e) => {
                    c.error(
                        "reset",
                        format!(
                            "{when}, o episódio acabou e reset(seed = None) devolveu Err: «{e}». \
                             Sem semente, reset deve continuar a sequência aleatória do próprio \
                             ambiente; os ambientes vetorizados o chamam assim a cada fim de \
                             episódio."
                        ),
                    );
                    return true;
                }
                Outcome::Panicked(msg) => {
                    c.error(
                        "reset",
                        format!(
                            "{when}, o episódio acabou e reset(seed = None) entrou em pânico: \
                             «{msg}». {}",
                            panic_advice(&msg, n)
                        ),
                    );
                    return true;
                }
            }
            report_obs(
                c,
                &RESET_OBS,
                space,
                &buf,
                &format!("{when}, no reset seguinte"),
                env.observation_source("reset"),
            );
        }
    }

    // The owned `step` is a default method an env may override; its length must agree too.
    if matches!(reset_into(env, Some(SEED), &mut buf), Outcome::Done(_)) {
        if let Outcome::Done(s) = guarded(|| env.step(actions[0].as_action())) {
            if s.obs.len() != n {
                c.error(
                    STEP_OBS.length,
                    format!(
                        "step() devolveu uma observação de {} números, mas o observation_space \
                         ({}) declara {n}. A rede do agente é montada com o tamanho declarado; \
                         uma observação de outro tamanho quebra o treino. Como corrigir: faça o \
                         tamanho da observação e o do espaço baterem.",
                        s.obs.len(),
                        space_text(space)
                    ),
                );
            }
        }
    }
    true
}

// ---------------------------------------------------------------------------------------------
// Determinism.

struct Record {
    obs: Vec<f32>,
    reward: f64,
    terminated: bool,
    truncated: bool,
}

struct Trajectory {
    start: Vec<f32>,
    steps: Vec<Record>,
    /// Why the trajectory stopped early because of a failure, if it did.
    failure: Option<String>,
}

/// `reset(Some(SEED))` then the actions until the episode ends or `max_steps`.
fn trajectory(env: &mut dyn Env, actions: &[OwnedAction], max_steps: usize) -> Result<Trajectory, String> {
    let mut buf = vec![0.0; env.observation_space().flat_dim()];
    match reset_into(env, Some(SEED), &mut buf) {
        Outcome::Done(_) => {}
        Outcome::Failed(e) => return Err(format!("devolveu Err: «{e}»")),
        Outcome::Panicked(msg) => return Err(format!("entrou em pânico: «{msg}»")),
    }
    let mut traj = Trajectory {
        start: buf.clone(),
        steps: Vec::new(),
        failure: None,
    };
    for action in actions.iter().take(max_steps) {
        match step_into(env, action.as_action(), &mut buf) {
            Outcome::Done(t) => {
                traj.steps.push(Record {
                    obs: buf.clone(),
                    reward: t.reward,
                    terminated: t.terminated,
                    truncated: t.truncated,
                });
                if t.terminated || t.truncated {
                    break;
                }
            }
            Outcome::Failed(e) => {
                traj.failure = Some(format!("step devolveu Err: «{e}»"));
                break;
            }
            Outcome::Panicked(msg) => {
                traj.failure = Some(format!("step entrou em pânico: «{msg}»"));
                break;
            }
        }
    }
    Ok(traj)
}

/// First index where two observations differ bit for bit (so equal NaNs compare equal).
fn first_difference(a: &[f32], b: &[f32]) -> Option<usize> {
    if a.len() != b.len() {
        return Some(a.len().min(b.len()));
    }
    (0..a.len()).find(|&i| a[i].to_bits() != b[i].to_bits())
}

fn value_at(obs: &[f32], i: usize) -> String {
    obs.get(i).map_or_else(|| "(nada)".into(), |v| num(*v))
}

const SEED_FIX: &str = "Como corrigir: guarde um gerador no ambiente (rng: EnvRng), recrie-o no \
    reset quando vier uma semente (if let Some(s) = seed { self.rng = seeded(s); }) e faça todo \
    sorteio, no reset e no step, com self.rng — nunca com rand::rng(), rand::random() ou um \
    gerador criado com from_entropy() que o reset não recria.";

const SEED_WHY: &str = "Por que importa: sem isso não dá para repetir um experimento, comparar \
    dois algoritmos nas mesmas condições, nem reproduzir um episódio ruim para depurá-lo.";

/// Two runs from `reset(Some(SEED))` with the same actions must agree. Different seeds giving the
/// same start is legal (constant starts) and is not checked.
fn check_determinism(c: &mut Checker, env: &mut dyn Env, actions: &[OwnedAction], steps_ok: bool) {
    const RESET: &str = "reset_determinism";
    const STEP: &str = "step_determinism";
    c.ran(RESET);
    let max_steps = if steps_ok { DETERMINISM_STEPS } else { 0 };
    let (a, b) = match (trajectory(env, actions, max_steps), trajectory(env, actions, max_steps)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            c.error(
                RESET,
                format!(
                    "reset(seed = Some({SEED})) funcionou antes mas agora {e}. reset() com \
                     semente precisa funcionar sempre, em qualquer estado do ambiente."
                ),
            );
            return;
        }
    };

    if let Some(i) = first_difference(&a.start, &b.start) {
        let step_note = if steps_ok {
            " (Com inícios diferentes não dá para comparar os passos, então step_determinism \
             não foi verificado.)"
        } else {
            ""
        };
        c.error(
            RESET,
            format!(
                "reset(seed = Some({SEED})) chamado duas vezes deu observações iniciais \
                 diferentes: obs[{i}] = {} na 1ª vez e {} na 2ª. Isso quer dizer que o estado \
                 inicial vem de um gerador aleatório que a semente do reset não controla (ou de \
                 algo que sobrou do episódio anterior). É exatamente o erro do ambiente do robô \
                 original do curso, que sorteava a posição inicial com o gerador global do numpy \
                 (np.random.uniform) em vez de self.np_random, que o reset(seed=...) semeia. \
                 {SEED_WHY} {SEED_FIX}{step_note}",
                value_at(&a.start, i),
                value_at(&b.start, i)
            ),
        );
        return;
    }
    if !steps_ok {
        return;
    }

    c.ran(STEP);
    let divergence = (0..a.steps.len().max(b.steps.len())).find_map(|k| {
        let (ra, rb) = match (a.steps.get(k), b.steps.get(k)) {
            (Some(ra), Some(rb)) => (ra, rb),
            (Some(_), None) => {
                return Some(format!(
                    "no passo {}, a 1ª execução continuou e a 2ª parou ({})",
                    k + 1,
                    b.failure.as_deref().unwrap_or("o episódio acabou")
                ))
            }
            (None, _) => {
                return Some(format!(
                    "no passo {}, a 2ª execução continuou e a 1ª parou ({})",
                    k + 1,
                    a.failure.as_deref().unwrap_or("o episódio acabou")
                ))
            }
        };
        if let Some(i) = first_difference(&ra.obs, &rb.obs) {
            Some(format!(
                "no passo {}, obs[{i}] = {} na 1ª execução e {} na 2ª",
                k + 1,
                value_at(&ra.obs, i),
                value_at(&rb.obs, i)
            ))
        } else if ra.reward.to_bits() != rb.reward.to_bits() {
            Some(format!(
                "no passo {}, a recompensa foi {} na 1ª execução e {} na 2ª",
                k + 1,
                num64(ra.reward),
                num64(rb.reward)
            ))
        } else if (ra.terminated, ra.truncated) != (rb.terminated, rb.truncated) {
            Some(format!(
                "no passo {}, (terminated, truncated) foi {:?} na 1ª execução e {:?} na 2ª",
                k + 1,
                (ra.terminated, ra.truncated),
                (rb.terminated, rb.truncated)
            ))
        } else {
            None
        }
    });
    if let Some(what) = divergence {
        c.error(
            STEP,
            format!(
                "Com a mesma semente (reset(seed = Some({SEED}))) e as mesmas ações, duas \
                 execuções começaram iguais mas divergiram: {what}. Então o step sorteia algo \
                 (ruído de sensor, vento, deslizamento, um obstáculo novo...) de um gerador que a \
                 semente do reset não controla — como o ambiente do robô original do curso, que \
                 usava o gerador global do numpy (np.random) em vez de self.np_random — ou \
                 depende de algo de fora, como o relógio ou a ordem de iteração de um HashMap. \
                 {SEED_WHY} {SEED_FIX}"
            ),
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Invalid actions.

enum Verdict {
    /// Accepting it hides a bug.
    Error,
    /// Accepting it is tolerable (SB3 clips Box actions before `step`).
    Warning,
}

/// Resets, steps with `action` (outside the space) and reports what the env did: `Err` passes, a
/// panic is an error, acceptance is reported with `verdict` and the explanation `accepted` (plus a
/// note when the next observation or reward came out non-finite). With `clipped`, an env that
/// behaves exactly as if it had been given that in-bounds action instead (it clips, as SB3 does)
/// also passes.
fn try_invalid(
    c: &mut Checker,
    env: &mut dyn Env,
    code: &'static str,
    action: Action<'_>,
    clipped: Option<Action<'_>>,
    verdict: Verdict,
    accepted: &str,
) {
    c.ran(code);
    let n = env.observation_space().flat_dim();
    let mut buf = vec![0.0; n];
    match reset_into(env, Some(SEED), &mut buf) {
        Outcome::Done(_) => {}
        Outcome::Failed(e) => {
            c.error(
                code,
                format!("Não deu para testar: reset(seed = Some({SEED})) devolveu Err: «{e}»."),
            );
            return;
        }
        Outcome::Panicked(msg) => {
            c.error(
                code,
                format!("Não deu para testar: reset(seed = Some({SEED})) entrou em pânico: «{msg}»."),
            );
            return;
        }
    }
    let shown = action_text(action);
    match step_into(env, action, &mut buf) {
        Outcome::Failed(_) => {}
        Outcome::Panicked(msg) => c.error(
            code,
            format!(
                "step({shown}), com uma ação fora do action_space ({}), entrou em pânico: «{msg}». \
                 Uma ação inválida deve virar Err(EnvError::InvalidAction {{ .. }}), que explica o \
                 problema a quem chamou, e não derrubar o programa. {}",
                space_text(env.action_space()),
                PANIC_WHY
            ),
        ),
        Outcome::Done(t) => {
            if let Some(clipped) = clipped {
                let mut same = vec![0.0; n];
                let reset_ok = matches!(reset_into(env, Some(SEED), &mut same), Outcome::Done(_));
                if let (true, Outcome::Done(tc)) = (reset_ok, step_into(env, clipped, &mut same)) {
                    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    if bits(&same) == bits(&buf) && tc.reward.to_bits() == t.reward.to_bits() {
                        return;
                    }
                }
            }
            let broken = buf.iter().any(|v| !v.is_finite()) || !t.reward.is_finite();
            let consequence = if broken {
                " E de fato a observação ou a recompensa seguinte já saiu com NaN ou infinito."
            } else {
                ""
            };
            let message = format!(
                "step({shown}) foi aceito, mas essa ação está fora do action_space ({}). \
                 {accepted}{consequence}",
                space_text(env.action_space())
            );
            match verdict {
                Verdict::Error => c.error(code, message),
                Verdict::Warning => c.warn(code, message),
            }
        }
    }
}

const REFUSE_HOW: &str = "Como corrigir: no começo do step, recuse o que não pertence ao espaço \
    — em Rust, if !self.action_space.contains(action) { return Err(EnvError::InvalidAction { .. }); } \
    ou um match cujo último braço, _ => ..., devolve esse erro; num script do editor, \
    if action not in range(n): fail(\"ação inválida\").";

fn check_invalid_actions(c: &mut Checker, env: &mut dyn Env, space: &Space, valid: &OwnedAction) {
    match space {
        Space::Discrete { n } => {
            let n = *n;
            try_invalid(
                c,
                env,
                "invalid_action_discrete",
                Action::Discrete(n),
                None,
                Verdict::Error,
                &format!(
                    "Só valem as ações de 0 a {}. Por que importa: se o agente tiver um n errado \
                     (ou um bug de indexação) e mandar {n}, o ambiente faz alguma coisa em \
                     silêncio — por exemplo, tratar {n} como se fosse {} — e o bug nunca aparece; \
                     o agente só aprende pior. {REFUSE_HOW}",
                    n - 1,
                    n - 1
                ),
            );
            try_invalid(
                c,
                env,
                "invalid_action_kind",
                Action::Box(&[0.0]),
                None,
                Verdict::Error,
                &format!(
                    "O espaço é Discrete, mas o ambiente aceitou uma ação contínua (Box). Por que \
                     importa: um agente configurado para o tipo errado de ação treinaria sem \
                     nenhum aviso, com ações sem sentido. {REFUSE_HOW}"
                ),
            );
        }
        Space::Box { low, high, .. } => {
            let OwnedAction::Box(valid) = valid else {
                return;
            };
            let dim = valid.len();
            try_invalid(
                c,
                env,
                "invalid_action_kind",
                Action::Discrete(0),
                None,
                Verdict::Error,
                &format!(
                    "O espaço é um Box (ações contínuas), mas o ambiente aceitou uma ação \
                     Discrete. Por que importa: um agente configurado para o tipo errado de ação \
                     treinaria sem nenhum aviso, com ações sem sentido. {REFUSE_HOW}"
                ),
            );

            if let Some((i, v)) = beyond_bounds(low, high) {
                let mut action = valid.clone();
                action[i] = v;
                let mut in_bounds = valid.clone();
                in_bounds[i] = v.clamp(low[i], high[i]);
                try_invalid(
                    c,
                    env,
                    "invalid_action_box_bounds",
                    Action::Box(&action),
                    Some(Action::Box(&in_bounds)),
                    Verdict::Warning,
                    &format!(
                        "O valor a[{i}] = {} está fora de [{}, {}]. Isso não quebra o treino com o \
                         PPO do SB3, que recorta (clip) as ações de Box para os limites antes de \
                         chamar step, mas quem usar o ambiente diretamente (um script seu, outro \
                         algoritmo, um controlador manual) passa valores fora dos limites sem \
                         aviso, e a física pode fazer coisas impossíveis (o ambiente não se \
                         comportou como se tivesse recortado a ação). Recomendado: recusar ações \
                         fora do espaço (em Rust, Err(EnvError::InvalidAction {{ .. }}); num \
                         script do editor, fail(\"ação fora do espaço\")) ou, se você prefere \
                         tolerá-las, recortar de propósito dentro do step (clamp; num script, \
                         action = np.clip(action, -1, 1)) e documentar isso.",
                        num(v),
                        num(low[i]),
                        num(high[i])
                    ),
                );
            }

            let length_msg = format!(
                "O action_space tem {} por ação. Por que importa: com menos números, \
                 o ambiente lê posições que não existem ou ignora parte da ação; com mais, ignora \
                 o excesso; nos dois casos um erro de configuração do agente passa em silêncio. \
                 Como corrigir: no começo do step confira a.len() == {dim} (self.action_space.\
                 contains(action) já confere) e devolva Err(EnvError::InvalidAction {{ .. }}).",
                plural(dim, "número", "números")
            );
            let shorter = valid[..dim - 1].to_vec();
            let mut longer = valid.clone();
            longer.push(valid[0]);
            for action in [shorter, longer] {
                try_invalid(
                    c,
                    env,
                    "invalid_action_box_length",
                    Action::Box(&action),
                    None,
                    Verdict::Error,
                    &length_msg,
                );
            }

            let mut nan = valid.clone();
            nan[0] = f32::NAN;
            try_invalid(
                c,
                env,
                "invalid_action_nan",
                Action::Box(&nan),
                None,
                Verdict::Warning,
                "A ação tinha a[0] = NaN. Por que importa: NaN não está em intervalo nenhum, e o \
                 recorte (clip) que o SB3 faz não o conserta; se a rede do agente divergir, o NaN \
                 entra no estado do ambiente e tudo vira NaN sem aviso. Recomendado: recusar \
                 ações não finitas (em Rust, Err(EnvError::InvalidAction { .. }), e contains() já \
                 recusa NaN; num script do editor, if a != a: fail(\"ação NaN\")).",
            );
        }
    }
}

/// An index with a finite bound and a finite value just beyond it, if the box has one.
fn beyond_bounds(low: &[f32], high: &[f32]) -> Option<(usize, f32)> {
    (0..low.len()).find_map(|i| {
        let above = high[i] + 1f32.max(high[i].abs());
        let below = low[i] - 1f32.max(low[i].abs());
        if high[i].is_finite() && above.is_finite() && above > high[i] {
            Some((i, above))
        } else if low[i].is_finite() && below.is_finite() && below < low[i] {
            Some((i, below))
        } else {
            None
        }
    })
}

#[cfg(test)]
mod tests {
    use rand::Rng;
    use serde_json::Value;

    use super::*;
    use crate::rl::env::{make, CartPole};
    use crate::rl::rng::{from_entropy, EnvRng};

    /// What a [`Toy`] gets wrong.
    #[derive(Clone, Copy, PartialEq)]
    enum Bug {
        None,
        /// Declares 3 numbers, writes 2.
        ShortObs,
        /// obs[1] leaves its [-1, 1] bound after the first step.
        ObsOutside,
        NanReward,
        /// The start comes from an RNG that `reset(seed)` does not re-seed.
        UnseededStart,
        /// `step` adds noise from the thread RNG.
        UnseededStep,
        PanicInStep,
        /// Takes any action: Discrete `a >= 1` pushes right; Box values and lengths unchecked.
        AcceptsAnything,
        /// `unwrap()`s the state in `step`.
        PanicBeforeReset,
    }

    /// A 1-D walker: x starts in (-0.1, 0.1), moves by 0.1 per step, terminates at |x| >= 0.5,
    /// truncates at 30 steps. Observation `[x, -x, 0.5]` in `[-1, 1]^3`.
    struct Toy {
        bug: Bug,
        x: Option<f32>,
        t: u32,
        rng: EnvRng,
        obs_space: Space,
        act_space: Space,
    }

    impl Toy {
        fn discrete(bug: Bug) -> Self {
            Self::with_actions(bug, Space::Discrete { n: 2 })
        }

        fn continuous(bug: Bug, low: f32, high: f32) -> Self {
            Self::with_actions(bug, Space::uniform_box(low, high, 1))
        }

        fn with_actions(bug: Bug, act_space: Space) -> Self {
            Self {
                bug,
                x: None,
                t: 0,
                rng: from_entropy(),
                obs_space: Space::uniform_box(-1.0, 1.0, 3),
                act_space,
            }
        }

        fn write(&self, obs: &mut [f32]) {
            let x = self.x.unwrap_or(0.0);
            let mut values = vec![x, -x, 0.5];
            if self.bug == Bug::ObsOutside && self.t > 0 {
                values[1] = 1.5;
            }
            if self.bug == Bug::ShortObs {
                values.pop();
            }
            for (o, v) in obs.iter_mut().zip(values) {
                *o = v;
            }
        }
    }

    impl Env for Toy {
        fn id(&self) -> &str {
            "Toy-v0"
        }
        fn observation_space(&self) -> &Space {
            &self.obs_space
        }
        fn action_space(&self) -> &Space {
            &self.act_space
        }

        fn reset_into(
            &mut self,
            seed: Option<u64>,
            _options: Option<&Value>,
            obs: &mut [f32],
        ) -> Result<Info, EnvError> {
            if let (Some(s), false) = (seed, self.bug == Bug::UnseededStart) {
                self.rng = seeded(s);
            }
            self.x = Some(self.rng.random_range(-0.1..0.1));
            self.t = 0;
            self.write(obs);
            Ok(Info::default())
        }

        fn step_into(&mut self, action: Action<'_>, obs: &mut [f32]) -> Result<Transition, EnvError> {
            if self.bug == Bug::PanicInStep {
                panic!("boom no step");
            }
            let lax = self.bug == Bug::AcceptsAnything;
            if !lax && !self.act_space.contains(action) {
                return Err(super::super::invalid_action(self.id(), action, &self.act_space));
            }
            let push = match action {
                Action::Discrete(a) => {
                    if a >= 1 {
                        1.0
                    } else {
                        -1.0
                    }
                }
                Action::Box(v) => {
                    let a = v.first().copied().unwrap_or(0.0);
                    if lax {
                        a
                    } else {
                        a.clamp(-1.0, 1.0)
                    }
                }
            };
            let x = if self.bug == Bug::PanicBeforeReset {
                self.x.unwrap()
            } else {
                self.x.ok_or_else(|| EnvError::NotReset(self.id().into()))?
            };
            let noise = if self.bug == Bug::UnseededStep {
                rand::rng().random_range(-0.01..0.01)
            } else {
                0.0
            };
            let x = x + 0.1 * push + noise;
            self.x = Some(x);
            self.t += 1;
            self.write(obs);
            let reward = if self.bug == Bug::NanReward && self.t == 3 {
                f64::NAN
            } else {
                1.0
            };
            Ok(Transition {
                reward,
                terminated: x.abs() >= 0.5,
                truncated: self.t >= 30,
                info: Info::default(),
            })
        }
    }

    fn codes(findings: &[Finding]) -> Vec<&'static str> {
        findings.iter().map(|f| f.check).collect()
    }

    fn message<'a>(findings: &'a [Finding], check: &str) -> &'a str {
        &findings
            .iter()
            .find(|f| f.check == check)
            .unwrap_or_else(|| panic!("no finding {check} in {findings:?}"))
            .message
    }

    #[test]
    fn cartpole_passes_and_is_left_reset() {
        let mut env = make("CartPole-v1", &Default::default()).unwrap();
        let report = check_env(&mut env);
        assert!(report.is_ok(), "{}", report.to_text());
        assert!(report.warnings.is_empty(), "{}", report.to_text());
        for code in [
            "observation_space",
            "action_space",
            "observation_space_bounds",
            "step_before_reset",
            "reset",
            "reset_obs_length",
            "reset_obs_finite",
            "reset_obs_in_space",
            "step_valid_actions",
            "step_obs_length",
            "step_obs_finite",
            "step_obs_in_space",
            "step_reward_finite",
            "reset_determinism",
            "step_determinism",
            "invalid_action_discrete",
            "invalid_action_kind",
        ] {
            assert!(report.passed.iter().any(|p| p == code), "{code} did not pass");
        }
        assert!(env.step(Action::Discrete(0)).is_ok(), "env not left reset");
        let text = report.to_text();
        assert!(text.contains("✅ reset_determinism"));
        assert!(text.contains("nenhum erro"));
    }

    #[test]
    fn a_correct_toy_passes_both_kinds() {
        for mut env in [Toy::discrete(Bug::None), Toy::continuous(Bug::None, -1.0, 1.0)] {
            let report = check_env(&mut env);
            assert!(report.is_ok() && report.warnings.is_empty(), "{}", report.to_text());
        }
        let report = check_env(&mut Toy::continuous(Bug::None, -1.0, 1.0));
        for code in [
            "invalid_action_box_bounds",
            "invalid_action_box_length",
            "invalid_action_nan",
        ] {
            assert!(report.passed.iter().any(|p| p == code), "{code} did not pass");
        }
    }

    #[test]
    fn short_observation_is_an_error() {
        let report = check_env(&mut Toy::discrete(Bug::ShortObs));
        assert!(!report.is_ok());
        let errors = codes(&report.errors);
        assert!(errors.contains(&"reset_obs_length"), "{errors:?}");
        assert!(errors.contains(&"step_obs_length"), "{errors:?}");
        assert!(message(&report.errors, "reset_obs_length").contains("índices [2]"));
        // The unwritten slot is not also reported as a NaN.
        assert!(!errors.contains(&"reset_obs_finite"), "{errors:?}");
    }

    /// An env that overrides the owned `reset`/`step` with a vector of the wrong length.
    struct LongOwned(CartPole);

    impl Env for LongOwned {
        fn id(&self) -> &str {
            "LongOwned-v0"
        }
        fn observation_space(&self) -> &Space {
            self.0.observation_space()
        }
        fn action_space(&self) -> &Space {
            self.0.action_space()
        }
        fn reset_into(
            &mut self,
            seed: Option<u64>,
            options: Option<&Value>,
            obs: &mut [f32],
        ) -> Result<Info, EnvError> {
            self.0.reset_into(seed, options, obs)
        }
        fn step_into(&mut self, action: Action<'_>, obs: &mut [f32]) -> Result<Transition, EnvError> {
            self.0.step_into(action, obs)
        }
        fn reset(&mut self, seed: Option<u64>, options: Option<&Value>) -> Result<(Vec<f32>, Info), EnvError> {
            let mut obs = vec![0.0; 5];
            let info = self.0.reset_into(seed, options, &mut obs[..4])?;
            Ok((obs, info))
        }
    }

    #[test]
    fn overridden_reset_of_the_wrong_length_is_an_error() {
        let report = check_env(&mut LongOwned(CartPole::new()));
        assert_eq!(codes(&report.errors), vec!["reset_obs_length"], "{}", report.to_text());
        assert!(message(&report.errors, "reset_obs_length").contains("5 números"));
    }

    #[test]
    fn observation_outside_the_box_names_the_index() {
        let report = check_env(&mut Toy::discrete(Bug::ObsOutside));
        let msg = message(&report.errors, "step_obs_in_space");
        assert!(msg.contains("obs[1] = 1.5"), "{msg}");
        assert!(msg.contains("[-1, 1]"), "{msg}");
        assert!(report.passed.iter().any(|p| p == "reset_obs_in_space"));
    }

    #[test]
    fn nan_reward_is_an_error() {
        let report = check_env(&mut Toy::discrete(Bug::NanReward));
        assert_eq!(
            codes(&report.errors),
            vec!["step_reward_finite"],
            "{}",
            report.to_text()
        );
        assert!(message(&report.errors, "step_reward_finite").contains("NaN"));
    }

    #[test]
    fn unseeded_start_is_the_determinism_error() {
        let report = check_env(&mut Toy::discrete(Bug::UnseededStart));
        assert_eq!(codes(&report.errors), vec!["reset_determinism"], "{}", report.to_text());
        let msg = message(&report.errors, "reset_determinism");
        assert!(
            msg.contains("np.random") && msg.contains("self.rng = seeded(s)"),
            "{msg}"
        );
        // Constant starts are legal: a passing env is never flagged for them (see CartPole with
        // `low == high` options, and the correct toy above).
    }

    #[test]
    fn unseeded_step_noise_is_the_step_determinism_error() {
        let report = check_env(&mut Toy::discrete(Bug::UnseededStep));
        assert_eq!(codes(&report.errors), vec!["step_determinism"], "{}", report.to_text());
        assert!(message(&report.errors, "step_determinism").contains("no passo 1"));
    }

    #[test]
    fn panic_in_step_is_reported_not_propagated() {
        let report = check_env(&mut Toy::discrete(Bug::PanicInStep));
        let errors = codes(&report.errors);
        assert!(errors.contains(&"step_valid_actions"), "{errors:?}");
        assert!(errors.contains(&"step_before_reset"), "{errors:?}");
        assert!(message(&report.errors, "step_valid_actions").contains("boom no step"));
        // Checks needing a working step were skipped, not failed again.
        assert!(!errors.contains(&"invalid_action_discrete"), "{errors:?}");
        assert!(report.passed.iter().any(|p| p == "reset_determinism"));
    }

    #[test]
    fn panic_before_reset_is_an_error_but_the_rest_passes() {
        let report = check_env(&mut Toy::discrete(Bug::PanicBeforeReset));
        assert_eq!(codes(&report.errors), vec!["step_before_reset"], "{}", report.to_text());
    }

    #[test]
    fn discrete_env_accepting_out_of_range_actions_is_an_error() {
        let report = check_env(&mut Toy::discrete(Bug::AcceptsAnything));
        let errors = codes(&report.errors);
        assert!(errors.contains(&"invalid_action_discrete"), "{errors:?}");
        assert!(errors.contains(&"invalid_action_kind"), "{errors:?}");
        assert!(message(&report.errors, "invalid_action_discrete").contains("Action::Discrete(2)"));
    }

    #[test]
    fn lax_box_env_warns_on_bounds_and_nan_and_errs_on_length() {
        let report = check_env(&mut Toy::continuous(Bug::AcceptsAnything, -1.0, 1.0));
        let errors = codes(&report.errors);
        let warnings = codes(&report.warnings);
        assert!(errors.contains(&"invalid_action_box_length"), "{errors:?}");
        assert!(errors.contains(&"invalid_action_kind"), "{errors:?}");
        assert!(warnings.contains(&"invalid_action_box_bounds"), "{warnings:?}");
        assert!(warnings.contains(&"invalid_action_nan"), "{warnings:?}");
        assert!(!warnings.contains(&"action_space_bounds"), "{warnings:?}");
    }

    #[test]
    fn an_env_that_clips_like_sb3_passes_the_bounds_check() {
        let report = check_env(&mut make("ReachGoal-v1", &Default::default()).unwrap());
        assert!(
            report.passed.iter().any(|p| p == "invalid_action_box_bounds"),
            "{}",
            report.to_text()
        );
        assert!(report.warnings.is_empty(), "{}", report.to_text());
    }

    #[test]
    fn unnormalised_and_unbounded_action_boxes_warn() {
        let report = check_env(&mut Toy::continuous(Bug::None, 0.0, 10.0));
        assert!(report.is_ok(), "{}", report.to_text());
        let msg = message(&report.warnings, "action_space_bounds");
        assert!(msg.contains("gaussiana") && msg.contains("simétricos"), "{msg}");

        let report = check_env(&mut Toy::continuous(Bug::None, f32::NEG_INFINITY, f32::INFINITY));
        assert!(message(&report.warnings, "action_space_bounds").contains("sem limite"));
        // No finite bound to step beyond: that check does not run.
        assert!(!report.passed.iter().any(|p| p == "invalid_action_box_bounds"));
    }

    #[test]
    fn malformed_spaces_are_reported_without_calling_the_env() {
        let mut env = Toy::with_actions(Bug::PanicInStep, Space::Discrete { n: 0 });
        let report = check_env(&mut env);
        assert_eq!(codes(&report.errors), vec!["action_space"]);
        assert_eq!(report.passed, vec!["observation_space".to_string()]);

        // As wide as a Box gets: sampled in f64, so it must not trip the sampler.
        let huge = Space::uniform_box(-f32::MAX, f32::MAX, 1);
        let report = check_env(&mut Toy::with_actions(Bug::None, huge));
        assert!(!codes(&report.errors).contains(&"action_space"), "{}", report.to_text());
    }

    #[test]
    fn report_serialises_and_renders() {
        let report = check_env(&mut Toy::discrete(Bug::NanReward));
        let json = serde_json::to_value(&report).unwrap();
        assert_eq!(json["errors"][0]["check"], "step_reward_finite");
        let text = report.to_text();
        assert!(text.contains("❌ step_reward_finite"), "{text}");
        assert!(text.contains("Resultado: ❌ 1 erro"), "{text}");
    }
}
