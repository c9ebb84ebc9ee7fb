//! The checklist's rules: each item's status from what the student did, as the server recorded
//! it. Nothing here reads a number the browser sent: scores come from the grader's own
//! evaluations on held-out seeds ([`store::HeldoutEvaluation`]), from evaluations the server ran,
//! and from quiz attempts it graded. [`grade`] is a pure function of the [`Evidence`], so it runs
//! on every read and new evidence counts at once; an instructor's override has the last word.

use serde::Serialize;
use serde_json::Value;

use super::checklist::{self as c, Item, ITEMS};
use super::scripts::env_id;
use crate::rl::ppo::{preset, Preset};
use crate::rl::script::ScriptKind;
use crate::store::{self, JobStatus};

/// An item's status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    NaoIniciado,
    EmAndamento,
    Concluido,
    Revisar,
}

impl Status {
    pub const ALL: [Status; 4] = [
        Status::NaoIniciado,
        Status::EmAndamento,
        Status::Concluido,
        Status::Revisar,
    ];

    /// As stored and sent (`nao_iniciado`…).
    pub fn as_str(self) -> &'static str {
        match self {
            Status::NaoIniciado => "nao_iniciado",
            Status::EmAndamento => "em_andamento",
            Status::Concluido => "concluido",
            Status::Revisar => "revisar",
        }
    }

    /// For people.
    pub fn label(self) -> &'static str {
        match self {
            Status::NaoIniciado => "não iniciado",
            Status::EmAndamento => "em andamento",
            Status::Concluido => "concluído",
            Status::Revisar => "revisar",
        }
    }

    pub fn parse(s: &str) -> Option<Status> {
        Status::ALL.into_iter().find(|st| st.as_str() == s)
    }
}

/// Everything of one student's that a rule may use, read from the store.
#[derive(Clone, Debug, Default)]
pub struct Evidence {
    pub jobs: Vec<store::Job>,
    pub heldout: Vec<store::HeldoutEvaluation>,
    pub uploads: Vec<store::Upload>,
    /// The evaluations the student asked for (not the automatic final ones).
    pub evaluations: Vec<store::Evaluation>,
    /// `(evaluation id, trajectories opened)`, counted by the server from the evaluation itself.
    pub trajectory_views: Vec<(i64, u32)>,
    pub quiz_attempts: Vec<store::QuizAttempt>,
    pub experiments: Vec<store::Experiment>,
    /// Newest first.
    pub reports: Vec<store::Report>,
    pub overrides: Vec<store::Override>,
    /// Each experiment run's mean `rollout/ep_rew_mean` over its updates (the area under its curve).
    pub curve_means: Vec<(store::JobId, f64)>,
    /// Every version of the student's scripts, with what `check_env` said of it.
    pub scripts: Vec<store::ScriptVersion>,
}

/// A piece of evidence an item used, with where to see it.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct EvidenceRef {
    /// `job`, `evaluation`, `upload`, `quiz_attempt`, `experiment`, `report`, `heldout` or `script`
    /// (a version of a student's script).
    pub kind: &'static str,
    pub id: i64,
    pub label: String,
    /// A page that shows it, when there is one.
    pub href: Option<String>,
}

/// One item's grade.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct ItemGrade {
    pub item: &'static str,
    pub title: &'static str,
    pub status: Status,
    /// `status` for people.
    pub status_label: &'static str,
    pub rule: &'static str,
    pub evidence: Vec<EvidenceRef>,
    /// What is still missing, when not done.
    pub missing: Option<String>,
    /// Where to do it.
    pub href: String,
    /// The numbers the rule compared (e.g. `heldout_mean_reward`), for the instructor.
    #[schema(value_type = Object)]
    pub scores: serde_json::Map<String, Value>,
    /// The instructor's override, when one decides the status.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub override_comment: Option<String>,
    /// What the rules alone say, when an override changed it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rules_status: Option<Status>,
}

struct Outcome {
    status: Status,
    evidence: Vec<EvidenceRef>,
    missing: Option<String>,
    scores: serde_json::Map<String, Value>,
}

impl Outcome {
    fn new(status: Status) -> Outcome {
        Outcome {
            status,
            evidence: Vec::new(),
            missing: None,
            scores: serde_json::Map::new(),
        }
    }
    fn missing(mut self, why: impl Into<String>) -> Outcome {
        self.missing = Some(why.into());
        self
    }
    fn score(mut self, key: &str, value: impl Into<Value>) -> Outcome {
        self.scores.insert(key.to_string(), value.into());
        self
    }
    fn with(mut self, evidence: impl IntoIterator<Item = EvidenceRef>) -> Outcome {
        self.evidence.extend(evidence);
        self
    }
}

fn job_ref(job: &store::Job) -> EvidenceRef {
    EvidenceRef {
        kind: "job",
        id: job.id,
        label: format!("treino {} ({})", job.id, job.env_id),
        href: Some(format!("/jobs/{}", job.id)),
    }
}

fn heldout_ref(h: &store::HeldoutEvaluation) -> EvidenceRef {
    let what = match (h.job_id, h.upload_id) {
        (Some(job), _) => format!("do treino {job}"),
        (None, Some(upload)) => format!("do .zip enviado {upload}"),
        _ => String::new(),
    };
    let score = match h.success_rate() {
        Some(s) if h.env_id != "CartPole-v1" => format!("sucesso {:.0} %", s * 100.0),
        _ => format!("média {:.1}", h.mean_reward().unwrap_or(f64::NAN)),
    };
    EvidenceRef {
        kind: "heldout",
        id: h.id,
        label: format!(
            "avaliação do servidor {what} em {} episódios novos: {score}",
            h.n_episodes
        ),
        href: h.job_id.map(|j| format!("/jobs/{j}")),
    }
}

fn finished(job: &store::Job) -> bool {
    job.status == JobStatus::Finished
}

fn quiz_rule(id: &str, ev: &Evidence) -> Outcome {
    let quiz = c::QUIZ_OF.iter().find(|(item, _)| *item == id).map_or("", |(_, q)| *q);
    let attempts: Vec<&store::QuizAttempt> = ev
        .quiz_attempts
        .iter()
        .filter(|a| a.quiz == quiz && a.submitted_ms.is_some())
        .collect();
    let refs = |a: &&store::QuizAttempt| EvidenceRef {
        kind: "quiz_attempt",
        id: a.id,
        label: format!("tentativa {}: {} de {}", a.id, a.correct.unwrap_or(0), a.total),
        href: None,
    };
    let best = attempts.iter().max_by_key(|a| a.correct.unwrap_or(0));
    match attempts.iter().find(|a| a.passed == Some(true)) {
        Some(passed) => Outcome::new(Status::Concluido)
            .with([refs(passed)])
            .score("correct", passed.correct.unwrap_or(0))
            .score("total", passed.total)
            .score("attempts", attempts.len()),
        None if attempts.is_empty() => Outcome::new(Status::NaoIniciado).missing("responda ao quiz"),
        None => {
            let best = best.expect("attempts is not empty");
            Outcome::new(Status::EmAndamento)
                .with([refs(best)])
                .score("attempts", attempts.len())
                .missing(format!(
                    "a melhor tentativa acertou {} de {}: tente de novo (as perguntas mudam)",
                    best.correct.unwrap_or(0),
                    best.total
                ))
        }
    }
}

fn sb3_rule(ev: &Evidence) -> Outcome {
    match ev.uploads.first() {
        None => Outcome::new(Status::NaoIniciado)
            .missing("envie o .zip do seu model.save() na lição 2, seção \"Instalando o SB3 na sua máquina\""),
        Some(u) => {
            let checked = ev.heldout.iter().find(|h| h.upload_id == Some(u.id));
            let mut out = Outcome::new(if checked.is_some() {
                Status::Concluido
            } else {
                Status::EmAndamento
            })
            .with([EvidenceRef {
                kind: "upload",
                id: u.id,
                label: format!(
                    "{} (SB3 {}, {})",
                    u.file_name,
                    u.sb3_version.as_deref().unwrap_or("?"),
                    u.env_id
                ),
                href: None,
            }]);
            if let Some(h) = checked {
                out = out.with([heldout_ref(h)]);
            } else {
                out = out.missing("o servidor ainda está avaliando o modelo enviado");
            }
            out
        }
    }
}

/// The held-out evaluations of `env_id` models, best first by `key`.
fn best_heldout<'a>(
    ev: &'a Evidence,
    env_id: &str,
    key: impl Fn(&store::HeldoutEvaluation) -> f64,
) -> Vec<&'a store::HeldoutEvaluation> {
    let mut found: Vec<&store::HeldoutEvaluation> = ev.heldout.iter().filter(|h| h.env_id == env_id).collect();
    found.sort_by(|a, b| key(b).total_cmp(&key(a)));
    found
}

fn awaiting(ev: &Evidence, env_id: &str) -> bool {
    ev.jobs
        .iter()
        .any(|j| j.env_id == env_id && finished(j) && !ev.heldout.iter().any(|h| h.job_id == Some(j.id)))
}

fn cartpole_rule(ev: &Evidence) -> Outcome {
    let mean = |h: &store::HeldoutEvaluation| h.mean_reward().unwrap_or(f64::NEG_INFINITY);
    let best = best_heldout(ev, "CartPole-v1", mean);
    let passing = best
        .iter()
        .find(|h| mean(h) >= c::CARTPOLE_SOLVED && h.n_episodes >= c::CARTPOLE_EPISODES);
    if let Some(h) = passing {
        return Outcome::new(Status::Concluido)
            .with([heldout_ref(h)])
            .score("heldout_mean_reward", mean(h));
    }
    let tried = ev.jobs.iter().any(|j| j.env_id == "CartPole-v1") || !best.is_empty();
    if !tried {
        return Outcome::new(Status::NaoIniciado).missing("treine o CartPole-v1 num playground da lição 2");
    }
    let mut out = Outcome::new(Status::EmAndamento);
    if let Some(h) = best.first() {
        out = out.with([heldout_ref(h)]).score("heldout_mean_reward", mean(h));
    }
    if awaiting(ev, "CartPole-v1") {
        return out.missing("o servidor está avaliando o seu treino em episódios novos");
    }
    match best.first() {
        Some(h) => out.missing(format!(
            "o melhor modelo fez média {:.1} em {} episódios novos; precisa de {:.0} (treine mais passos, ou use o \
             preset ajustado)",
            mean(h),
            h.n_episodes,
            c::CARTPOLE_SOLVED
        )),
        None => out.missing("termine um treino do CartPole-v1"),
    }
}

/// A whole env of the student's, checked, trained and better than random on held-out episodes.
fn custom_env_rule(ev: &Evidence) -> Outcome {
    let whole: Vec<&store::ScriptVersion> = ev
        .scripts
        .iter()
        .filter(|v| v.kind == ScriptKind::Env.as_str())
        .collect();
    let checked: Vec<&&store::ScriptVersion> = whole.iter().filter(|v| v.check_ok == Some(true)).collect();
    let version_ref = |v: &store::ScriptVersion| EvidenceRef {
        kind: "script",
        id: v.id,
        label: format!("{} versão {}: passou no check_env", v.name, v.version),
        href: Some(c::item(c::CUSTOM_ENV).expect("an item").href()),
    };
    let mean = |h: &store::HeldoutEvaluation| h.mean_reward().unwrap_or(f64::NEG_INFINITY);
    let random = |h: &store::HeldoutEvaluation| h.baseline_number("mean_reward").unwrap_or(f64::INFINITY);
    // Every held-out evaluation of a model of a checked version, best margin over random first.
    let mut evaluated: Vec<(&store::ScriptVersion, &store::HeldoutEvaluation)> = checked
        .iter()
        .flat_map(|v| {
            let id = env_id(&v.name, v.version);
            ev.heldout.iter().filter(move |h| h.env_id == id).map(move |h| (**v, h))
        })
        .collect();
    evaluated.sort_by(|(_, a), (_, b)| (mean(b) - random(b)).total_cmp(&(mean(a) - random(a))));
    let scored = |out: Outcome, v: &store::ScriptVersion, h: &store::HeldoutEvaluation| {
        out.with([version_ref(v), heldout_ref(h)])
            .score("heldout_mean_reward", mean(h))
            .score("random_mean_reward", random(h))
    };
    match evaluated.first() {
        Some(&(v, h)) if mean(h) > random(h) => return scored(Outcome::new(Status::Concluido), v, h),
        Some(&(v, h)) => {
            return scored(Outcome::new(Status::EmAndamento), v, h).missing(format!(
                "o seu melhor modelo de {} fez média {:.2} em {} episódios novos, e o robô aleatório {:.2} nos \
                 mesmos: treine mais passos, ou mude a recompensa para que o PPO aprenda",
                env_id(&v.name, v.version),
                mean(h),
                h.n_episodes,
                random(h)
            ))
        }
        None => {}
    }
    let Some(last) = checked.last() else {
        return match whole.last() {
            None => Outcome::new(Status::NaoIniciado)
                .missing("escreva um ambiente inteiro no editor da lição 3 (comece pelo modelo da Parte 3.1)"),
            Some(v) => Outcome::new(Status::EmAndamento).missing(format!(
                "nenhuma versão do seu ambiente passou no check_env ainda: clique em Verificar na versão {} de {} e \
                 corrija o que ele apontar",
                v.version, v.name
            )),
        };
    };
    let ids: Vec<String> = checked.iter().map(|v| env_id(&v.name, v.version)).collect();
    let out = Outcome::new(Status::EmAndamento).with([version_ref(last)]);
    if ids.iter().any(|id| awaiting(ev, id)) {
        out.missing("o servidor está avaliando o seu treino em episódios novos, ao lado do robô aleatório")
    } else {
        out.missing(format!(
            "treine o PPO até o fim numa versão verificada do seu ambiente (por exemplo {})",
            env_id(&last.name, last.version)
        ))
    }
}

fn reach_goal_rule(ev: &Evidence) -> Outcome {
    let success = |h: &store::HeldoutEvaluation| h.success_rate().unwrap_or(0.0);
    let v0 = ev.jobs.iter().find(|j| j.env_id == "ReachGoal-v0" && finished(j));
    let best = best_heldout(ev, "ReachGoal-v1", success);
    let v1 = best.iter().find(|h| success(h) >= c::REACH_SUCCESS);
    let tried = ev.jobs.iter().any(|j| j.env_id.starts_with("ReachGoal"));
    let mut out = Outcome::new(match (v0, v1) {
        (Some(_), Some(_)) => Status::Concluido,
        _ if tried => Status::EmAndamento,
        _ => Status::NaoIniciado,
    });
    out = out.with(v0.map(job_ref));
    if let Some(h) = v1.or(best.first()) {
        out = out.with([heldout_ref(h)]).score("heldout_success_rate", success(h));
    }
    let mut missing = Vec::new();
    if v0.is_none() {
        missing.push("termine um treino do ReachGoal-v0 (ele não aprende: é o que a lição mostra)".to_string());
    }
    if v1.is_none() {
        missing.push(match (awaiting(ev, "ReachGoal-v1"), best.first()) {
            (true, _) => "o servidor está avaliando o seu ReachGoal-v1 em episódios novos".to_string(),
            (false, Some(h)) => format!(
                "o melhor ReachGoal-v1 chegou em {:.0} % de {} episódios novos; precisa de {:.0} %",
                success(h) * 100.0,
                h.n_episodes,
                c::REACH_SUCCESS * 100.0
            ),
            (false, None) => "termine um treino do ReachGoal-v1".to_string(),
        });
    }
    if !missing.is_empty() {
        out = out.missing(missing.join("; "));
    }
    out
}

fn evaluate_rule(ev: &Evidence) -> Outcome {
    let good = ev
        .evaluations
        .iter()
        .find(|e| e.n_eval_episodes >= c::EVAL_MIN_EPISODES && e.baseline.is_some());
    match good {
        Some(e) => Outcome::new(Status::Concluido)
            .with([EvidenceRef {
                kind: "evaluation",
                id: e.id,
                label: format!(
                    "avaliação {} do treino {}: {} episódios, ao lado do aleatório",
                    e.id, e.job_id, e.n_eval_episodes
                ),
                href: Some(format!("/jobs/{}", e.job_id)),
            }])
            .score("n_eval_episodes", e.n_eval_episodes),
        None if ev.evaluations.is_empty() => {
            Outcome::new(Status::NaoIniciado).missing("avalie um modelo seu no widget de avaliação da lição 4")
        }
        None => Outcome::new(Status::EmAndamento).missing(format!(
            "avalie com pelo menos {} episódios (a sua avaliação teve menos)",
            c::EVAL_MIN_EPISODES
        )),
    }
}

fn trajectories_rule(ev: &Evidence) -> Outcome {
    let best = ev.trajectory_views.iter().max_by_key(|(_, n)| *n);
    match best {
        Some(&(id, n)) if n >= c::MIN_TRAJECTORIES => Outcome::new(Status::Concluido)
            .with([EvidenceRef {
                kind: "evaluation",
                id,
                label: format!("{n} trajetórias da avaliação {id} abertas na página"),
                href: None,
            }])
            .score("trajectories", n),
        Some(&(_, n)) => Outcome::new(Status::EmAndamento).missing(format!(
            "você abriu {n} trajetórias; abra as de uma avaliação com pelo menos {} episódios gravados",
            c::MIN_TRAJECTORIES
        )),
        None => Outcome::new(Status::NaoIniciado)
            .missing("abra as trajetórias de uma avaliação sua no widget de avaliação da lição 4"),
    }
}

/// The preset's value of `parameter` (SB3's name), as JSON.
fn preset_value(x: &store::Experiment) -> Option<Value> {
    let p: Preset = x.preset.parse().ok()?;
    serde_json::to_value(preset(p, &x.env_id))
        .ok()?
        .get(&x.parameter)
        .cloned()
}

fn same_number(a: &Value, b: &Value) -> bool {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => (x - y).abs() <= 1e-12 * x.abs().max(y.abs()).max(1.0),
        _ => a == b,
    }
}

fn tuning_rule(ev: &Evidence) -> Outcome {
    let mean_of = |job: i64| {
        ev.heldout
            .iter()
            .find(|h| h.job_id == Some(job))
            .and_then(store::HeldoutEvaluation::mean_reward)
    };
    let curve_of = |job: i64| ev.curve_means.iter().find(|(j, _)| *j == job).map(|(_, m)| *m);
    // Better on held-out episodes; or, both at the same score (CartPole's 500 is a ceiling several values
    // reach), sooner: a larger area under the training curve, what the experiment's chart compares.
    let beats = |variant: i64, base: i64| -> Option<bool> {
        let (v, b) = (mean_of(variant)?, mean_of(base)?);
        Some(v > b + 1e-9 || ((v - b).abs() <= 1e-9 && curve_of(variant)? > curve_of(base)?))
    };
    let finished_job = |id: Option<i64>| id.and_then(|id| ev.jobs.iter().find(|j| j.id == id && finished(j)));
    let mut closest: Option<Outcome> = None;
    for x in &ev.experiments {
        let runs: Vec<(&store::ExperimentRun, &store::Job)> = x
            .runs
            .iter()
            .filter_map(|r| finished_job(r.job_id).map(|j| (r, j)))
            .collect();
        let reference = preset_value(x);
        let base = runs
            .iter()
            .find(|(r, _)| reference.as_ref().is_some_and(|v| same_number(v, &r.value)));
        let exp_ref = EvidenceRef {
            kind: "experiment",
            id: x.id,
            label: format!(
                "experimento {} ({}, {} treinos terminados)",
                x.id,
                x.parameter,
                runs.len()
            ),
            href: x.widget.as_ref().map(|w| {
                let (lesson, key) = w.split_once('/').unwrap_or((w, ""));
                format!("/lessons/{lesson}#widget-{key}")
            }),
        };
        let mut out = Outcome::new(Status::EmAndamento).with([exp_ref]);
        if runs.len() < c::MIN_EXPERIMENT_RUNS {
            out = out.missing(format!(
                "o experimento {} tem {} treinos terminados; precisa de {}",
                x.id,
                runs.len(),
                c::MIN_EXPERIMENT_RUNS
            ));
        } else if let Some((_, base_job)) = base {
            let base_mean = mean_of(base_job.id);
            let others: Vec<_> = runs.iter().filter(|(_, j)| j.id != base_job.id).collect();
            let evaluated = base_mean.is_some() && others.iter().all(|(_, j)| mean_of(j.id).is_some());
            let winner = others.iter().find(|(_, j)| beats(j.id, base_job.id) == Some(true));
            match (base_mean, winner) {
                (Some(b), Some((r, j))) => {
                    return out
                        .with([job_ref(base_job), job_ref(j)])
                        .score("parameter", x.parameter.clone())
                        .score("preset_value", reference.unwrap_or(Value::Null))
                        .score("preset_heldout_mean_reward", b)
                        .score("preset_curve_mean", curve_of(base_job.id).unwrap_or(f64::NAN))
                        .score("best_value", r.value.clone())
                        .score("best_heldout_mean_reward", mean_of(j.id).unwrap_or(f64::NAN))
                        .score("best_curve_mean", curve_of(j.id).unwrap_or(f64::NAN))
                        .into_done();
                }
                (Some(b), None) if evaluated => {
                    let best = others
                        .iter()
                        .filter_map(|(_, j)| mean_of(j.id))
                        .fold(f64::NEG_INFINITY, f64::max);
                    out = out.missing(format!(
                        "no experimento {}, o valor do preset fez {b:.1} em episódios novos e o melhor outro valor \
                         {best:.1}, sem aprender mais cedo: nenhum venceu o preset; tente outros valores",
                        x.id
                    ));
                }
                _ => {
                    out = out.missing("o servidor está avaliando os treinos do experimento em episódios novos");
                }
            }
        } else {
            out = out.missing(format!(
                "o experimento {} não tem o valor do preset de {} entre os terminados; use um que o tenha \
                 (learning_rate, n_envs ou clip_range da lição 6)",
                x.id, x.parameter
            ));
        }
        if closest.is_none() {
            closest = Some(out);
        }
    }
    closest
        .unwrap_or_else(|| Outcome::new(Status::NaoIniciado).missing("rode um dos experimentos da lição 6 até o fim"))
}

impl Outcome {
    fn into_done(mut self) -> Outcome {
        self.status = Status::Concluido;
        self.missing = None;
        self
    }
}

fn mini_project_rule(ev: &Evidence) -> Outcome {
    let beats = |h: &store::HeldoutEvaluation| match (
        h.success_rate(),
        h.baseline_number("success_rate"),
        h.collision_rate(),
        h.baseline_number("collision_rate"),
    ) {
        // Never colliding is as few collisions as there can be, even where reactive did not either.
        (Some(s), Some(bs), Some(col), Some(bcol)) => s > bs && (col < bcol || col == 0.0),
        _ => false,
    };
    let success = |h: &store::HeldoutEvaluation| h.success_rate().unwrap_or(0.0);
    let best = best_heldout(ev, "ObstacleAvoid-v0", success);
    let model = best.iter().find(|h| beats(h));
    let report = ev.reports.first();
    let tried = ev.jobs.iter().any(|j| j.env_id == "ObstacleAvoid-v0") || report.is_some();
    let mut out = Outcome::new(Status::NaoIniciado);
    if let Some(h) = model.or(best.first()) {
        out = out
            .with([heldout_ref(h)])
            .score("heldout_success_rate", success(h))
            .score("heldout_collision_rate", h.collision_rate().unwrap_or(f64::NAN))
            .score(
                "reactive_success_rate",
                h.baseline_number("success_rate").unwrap_or(f64::NAN),
            )
            .score(
                "reactive_collision_rate",
                h.baseline_number("collision_rate").unwrap_or(f64::NAN),
            );
    }
    if let Some(r) = report {
        out = out.with([EvidenceRef {
            kind: "report",
            id: r.id,
            label: format!(
                "relatório {} ({})",
                r.id,
                r.verdict.as_deref().unwrap_or("aguardando o instrutor")
            ),
            href: None,
        }]);
    }
    let verdict = report.and_then(|r| r.verdict.as_deref());
    let mut missing = Vec::new();
    if model.is_none() {
        missing.push(match (awaiting(ev, "ObstacleAvoid-v0"), best.first()) {
            (true, _) => "o servidor está avaliando o seu ObstacleAvoid-v0 em episódios novos".to_string(),
            (false, Some(h)) => format!(
                "o melhor modelo chegou em {:.0} % e bateu em {:.0} % dos episódios novos; o reativo, {:.0} % e \
                 {:.0} %: é preciso chegar mais e bater menos",
                success(h) * 100.0,
                h.collision_rate().unwrap_or(f64::NAN) * 100.0,
                h.baseline_number("success_rate").unwrap_or(f64::NAN) * 100.0,
                h.baseline_number("collision_rate").unwrap_or(f64::NAN) * 100.0
            ),
            (false, None) => "termine um treino do ObstacleAvoid-v0 (o de 200 mil passos da lição 7)".to_string(),
        });
    }
    match verdict {
        Some("aprovado") => {}
        Some(_) => missing.push("o instrutor pediu para revisar o relatório: veja o comentário".to_string()),
        None if report.is_some() => missing.push("o relatório espera a nota do instrutor".to_string()),
        None => missing.push("escreva e envie o relatório da seção 9 da lição 7".to_string()),
    }
    out.status = if missing.is_empty() {
        Status::Concluido
    } else if verdict == Some("revisar") {
        Status::Revisar
    } else if tried {
        Status::EmAndamento
    } else {
        Status::NaoIniciado
    };
    if !missing.is_empty() {
        out = out.missing(missing.join("; "));
    }
    out
}

fn rule(item: &Item, ev: &Evidence) -> Outcome {
    match item.id {
        c::CONCEPTS | c::CURVES | c::ROS2 => quiz_rule(item.id, ev),
        c::SB3 => sb3_rule(ev),
        c::CARTPOLE => cartpole_rule(ev),
        c::CUSTOM_ENV => custom_env_rule(ev),
        c::REACH_GOAL => reach_goal_rule(ev),
        c::EVALUATE => evaluate_rule(ev),
        c::TRAJECTORIES => trajectories_rule(ev),
        c::TUNING => tuning_rule(ev),
        c::MINI_PROJECT => mini_project_rule(ev),
        other => unreachable!("item {other} has no rule"),
    }
}

/// Every item's grade, in the module's order.
pub fn grade(ev: &Evidence) -> Vec<ItemGrade> {
    ITEMS
        .iter()
        .map(|item| {
            let o = rule(item, ev);
            let ov = ev.overrides.iter().find(|o| o.item == item.id);
            let overridden = ov.and_then(|o| Status::parse(&o.status));
            let status = overridden.unwrap_or(o.status);
            ItemGrade {
                item: item.id,
                title: item.title,
                status,
                status_label: status.label(),
                rule: item.rule,
                evidence: o.evidence,
                missing: if status == Status::Concluido {
                    None
                } else {
                    ov.map(|o| format!("o instrutor: {}", o.comment)).or(o.missing)
                },
                href: item.href(),
                scores: o.scores,
                override_comment: ov.map(|o| o.comment.clone()),
                rules_status: overridden.filter(|s| *s != o.status).map(|_| o.status),
            }
        })
        .collect()
}

/// Whether every item is done: what a certificate needs.
pub fn all_done(grades: &[ItemGrade]) -> bool {
    grades.iter().all(|g| g.status == Status::Concluido)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(id: i64, env: &str, status: JobStatus) -> store::Job {
        store::Job {
            id,
            owner: "1".into(),
            env_id: env.into(),
            preset: Some("course".into()),
            hyperparameters: Default::default(),
            total_timesteps: 1000,
            seed: 0,
            n_envs: 1,
            status,
            error: None,
            created_ms: 0,
            started_ms: None,
            finished_ms: None,
            num_timesteps: 1000,
            final_evaluation_id: None,
            widget: None,
            evaluation: None,
            stop_reason: None,
        }
    }

    fn heldout(
        id: i64,
        job: Option<i64>,
        env: &str,
        result: Value,
        baseline: Option<Value>,
    ) -> store::HeldoutEvaluation {
        store::HeldoutEvaluation {
            id,
            owner: "1".into(),
            job_id: job,
            upload_id: None,
            env_id: env.into(),
            n_episodes: if env == "CartPole-v1" { 20 } else { 50 },
            result,
            baseline,
            created_ms: 0,
        }
    }

    fn status(ev: &Evidence, item: &str) -> (Status, Option<String>) {
        let g = grade(ev).into_iter().find(|g| g.item == item).unwrap();
        (g.status, g.missing)
    }

    #[test]
    fn nothing_done_is_eleven_items_not_started() {
        let g = grade(&Evidence::default());
        assert_eq!(g.len(), 11);
        assert!(g.iter().all(|g| g.status == Status::NaoIniciado && g.missing.is_some()));
        assert!(!all_done(&g));
    }

    #[test]
    fn cartpole_needs_475_on_held_out_episodes_not_the_training_curve() {
        let mut ev = Evidence {
            jobs: vec![job(1, "CartPole-v1", JobStatus::Finished)],
            ..Default::default()
        };
        let (s, missing) = status(&ev, c::CARTPOLE);
        assert_eq!(s, Status::EmAndamento);
        assert!(missing.unwrap().contains("avaliando"));
        ev.heldout.push(heldout(
            1,
            Some(1),
            "CartPole-v1",
            serde_json::json!({"mean_reward": 474.9}),
            None,
        ));
        let (s, missing) = status(&ev, c::CARTPOLE);
        assert_eq!(s, Status::EmAndamento);
        assert!(missing.unwrap().contains("474.9"));
        ev.heldout[0].result = serde_json::json!({"mean_reward": 475.0});
        assert_eq!(status(&ev, c::CARTPOLE).0, Status::Concluido);
    }

    #[test]
    fn the_mini_project_needs_a_model_that_beats_reactive_and_an_approved_report() {
        let beat = heldout(
            1,
            Some(1),
            "ObstacleAvoid-v0",
            serde_json::json!({"success_rate": 0.8, "collision_rate": 0.1}),
            Some(serde_json::json!({"success_rate": 0.6, "collision_rate": 0.3})),
        );
        let mut ev = Evidence {
            jobs: vec![job(1, "ObstacleAvoid-v0", JobStatus::Finished)],
            heldout: vec![beat],
            ..Default::default()
        };
        assert_eq!(status(&ev, c::MINI_PROJECT).0, Status::EmAndamento);
        let report = |verdict: Option<&str>| store::Report {
            id: 1,
            owner: "1".into(),
            body: "relatório".into(),
            submitted_ms: 0,
            verdict: verdict.map(String::from),
            comment: None,
            graded_ms: None,
        };
        ev.reports = vec![report(Some("revisar"))];
        assert_eq!(status(&ev, c::MINI_PROJECT).0, Status::Revisar);
        ev.reports = vec![report(Some("aprovado"))];
        assert_eq!(status(&ev, c::MINI_PROJECT).0, Status::Concluido);
        // More successes but as many collisions as reactive: not better.
        ev.heldout[0].result = serde_json::json!({"success_rate": 0.9, "collision_rate": 0.3});
        assert_eq!(status(&ev, c::MINI_PROJECT).0, Status::EmAndamento);
        // No collision at all, on episodes where reactive did not collide either: better.
        ev.heldout[0].result = serde_json::json!({"success_rate": 0.9, "collision_rate": 0.0});
        ev.heldout[0].baseline = Some(serde_json::json!({"success_rate": 0.6, "collision_rate": 0.0}));
        assert_eq!(status(&ev, c::MINI_PROJECT).0, Status::Concluido);
    }

    #[test]
    fn a_custom_env_needs_a_checked_whole_env_whose_model_beats_random() {
        let version = |id: i64, kind: &str, check_ok: Option<bool>| store::ScriptVersion {
            id,
            script_id: 1,
            owner: "1".into(),
            name: "Robo".into(),
            version: id as u32,
            kind: kind.into(),
            source: String::new(),
            created_ms: 0,
            check_ok,
            check_report: None,
        };
        let mut ev = Evidence {
            scripts: vec![version(1, "reach_goal", Some(true))],
            ..Default::default()
        };
        // A reward over the robot is not a whole env.
        assert_eq!(status(&ev, c::CUSTOM_ENV).0, Status::NaoIniciado);
        ev.scripts.push(version(2, "env", Some(false)));
        let (s, missing) = status(&ev, c::CUSTOM_ENV);
        assert_eq!(s, Status::EmAndamento);
        assert!(missing.unwrap().contains("check_env"));
        // A model of the unchecked version does not count.
        ev.jobs.push(job(7, "meu/Robo-v2", JobStatus::Finished));
        let scores = |mean: f64, random: f64| {
            (
                serde_json::json!({"mean_reward": mean}),
                Some(serde_json::json!({"mean_reward": random})),
            )
        };
        let (r, b) = scores(50.0, -10.0);
        ev.heldout.push(heldout(1, Some(7), "meu/Robo-v2", r, b));
        assert_eq!(status(&ev, c::CUSTOM_ENV).0, Status::EmAndamento);
        ev.scripts.push(version(3, "env", Some(true)));
        ev.jobs.push(job(8, "meu/Robo-v3", JobStatus::Finished));
        let (s, missing) = status(&ev, c::CUSTOM_ENV);
        assert_eq!(s, Status::EmAndamento);
        assert!(missing.unwrap().contains("avaliando"));
        let (r, b) = scores(-12.0, -10.0);
        ev.heldout.push(heldout(2, Some(8), "meu/Robo-v3", r, b));
        let (s, missing) = status(&ev, c::CUSTOM_ENV);
        assert_eq!(s, Status::EmAndamento);
        assert!(missing.unwrap().contains("-12.00"));
        let (r, b) = scores(-9.5, -10.0);
        ev.heldout[1].result = r;
        ev.heldout[1].baseline = b;
        let g = grade(&ev).into_iter().find(|g| g.item == c::CUSTOM_ENV).unwrap();
        assert_eq!(g.status, Status::Concluido);
        assert_eq!(g.scores["heldout_mean_reward"], -9.5);
    }

    #[test]
    fn an_override_decides_and_keeps_what_the_rules_say() {
        let ev = Evidence {
            overrides: vec![store::Override {
                owner: "1".into(),
                item: c::CUSTOM_ENV.into(),
                status: "concluido".into(),
                comment: "fez o ambiente no laboratório".into(),
                created_ms: 0,
            }],
            ..Default::default()
        };
        let g = grade(&ev).into_iter().find(|g| g.item == c::CUSTOM_ENV).unwrap();
        assert_eq!(g.status, Status::Concluido);
        assert_eq!(g.rules_status, Some(Status::NaoIniciado));
        assert_eq!(g.override_comment.as_deref(), Some("fez o ambiente no laboratório"));
    }
}
