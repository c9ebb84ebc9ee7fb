//! Rate limits on what costs the server most or invites guessing: joining a class (and signing in
//! with a resume code) and the instructor's sign-in per client address, joining one class as a
//! whole (made-up students from many addresses), and per student creating jobs, evaluating, grading,
//! uploading models, submitting reports, saving scripts and starting quiz attempts (per quiz: a
//! window of tries, so that the quiz is learnt, not brute-forced).
//! Each is a token bucket (`governor`'s GCRA): a burst at once, then a steady rate; past it the
//! request is answered `429 rate_limited` with `Retry-After`, and nothing else happens.
//!
//! The bursts are sized for a real class: 30 students behind one school address join within a
//! minute; a student's lesson page starts a comparison (3 runs) or an experiment (up to 4) in one
//! request, and grading pages poll a few times a minute.

use std::hash::Hash;
use std::net::IpAddr;
use std::num::NonZeroU32;
use std::time::Duration;

use axum::http::StatusCode;
use governor::clock::{Clock, DefaultClock};
use governor::{DefaultKeyedRateLimiter, Quota};

use super::error::ApiError;

/// What is limited.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Joining a class, or signing in with a resume code; per client address.
    Join,
    /// Joining one class, from all addresses together.
    JoinClass,
    /// Signing in as the instructor (guessing their token); per client address.
    InstructorSignIn,
    /// Creating a job, an experiment or a comparison; per student.
    CreateJob,
    /// Evaluating a model; per student.
    Evaluate,
    /// Grading: the checklist, the certificate, the instructor's grades; per student (or the instructor).
    Grade,
    /// Uploading an SB3 model (kept whole, and evaluated); per student.
    Upload,
    /// Submitting the mini-project's report; per student.
    Report,
    /// Saving a script version; per student.
    SaveScript,
    /// Starting a quiz attempt; per student and quiz.
    QuizAttempt,
}

/// One limit: `burst` at once, and one more every `per / burst`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rate {
    pub burst: u32,
    pub per: Duration,
}

impl Rate {
    const fn per_minute(burst: u32) -> Rate {
        Rate {
            burst,
            per: Duration::from_secs(60),
        }
    }

    const fn per_hour(burst: u32) -> Rate {
        Rate {
            burst,
            per: Duration::from_secs(3600),
        }
    }

    fn quota(self) -> Quota {
        let burst = NonZeroU32::new(self.burst.max(1)).expect("at least 1");
        Quota::with_period(self.per / burst.get())
            .unwrap_or_else(|| Quota::per_second(burst))
            .allow_burst(burst)
    }
}

/// The limits of one server. All configurable (tests that need more set more).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RateLimitSettings {
    pub join: Rate,
    /// Joins of one class: two real classes at once fit the burst; a flood of made-up students
    /// then gets one more every `per / burst`.
    pub join_class: Rate,
    pub instructor_sign_in: Rate,
    pub create_job: Rate,
    pub evaluate: Rate,
    pub grade: Rate,
    pub upload: Rate,
    pub report: Rate,
    pub save_script: Rate,
    pub quiz_attempt: Rate,
}

impl Default for RateLimitSettings {
    fn default() -> Self {
        RateLimitSettings {
            join: Rate::per_minute(60),
            join_class: Rate {
                burst: 60,
                per: Duration::from_secs(600),
            },
            // One instructor, who types their token a few times at most.
            instructor_sign_in: Rate::per_minute(10),
            create_job: Rate::per_minute(30),
            evaluate: Rate::per_minute(30),
            grade: Rate::per_minute(60),
            // A student uploads the model of Part 2 once or twice, fixing a mistake or two.
            upload: Rate::per_minute(10),
            // A report is written, read again and fixed: a few submissions in an hour.
            report: Rate::per_hour(10),
            // The editor saves on each check and each train, a few a minute while working.
            save_script: Rate::per_minute(30),
            // Five tries of a quiz at once, then one more every 12 minutes: time to reread the lesson.
            quiz_attempt: Rate::per_hour(5),
        }
    }
}

/// The key of the instructor's requests.
pub const INSTRUCTOR: &str = "instrutor";

/// Keys kept before the ones whose buckets are full again are forgotten.
const FORGET_AFTER: usize = 10_000;

pub struct RateLimits {
    join: DefaultKeyedRateLimiter<IpAddr>,
    join_class: DefaultKeyedRateLimiter<i64>,
    instructor_sign_in: DefaultKeyedRateLimiter<IpAddr>,
    create_job: DefaultKeyedRateLimiter<String>,
    evaluate: DefaultKeyedRateLimiter<String>,
    grade: DefaultKeyedRateLimiter<String>,
    upload: DefaultKeyedRateLimiter<String>,
    report: DefaultKeyedRateLimiter<String>,
    save_script: DefaultKeyedRateLimiter<String>,
    quiz_attempt: DefaultKeyedRateLimiter<String>,
}

impl RateLimits {
    pub fn new(settings: &RateLimitSettings) -> RateLimits {
        RateLimits {
            join: DefaultKeyedRateLimiter::keyed(settings.join.quota()),
            join_class: DefaultKeyedRateLimiter::keyed(settings.join_class.quota()),
            instructor_sign_in: DefaultKeyedRateLimiter::keyed(settings.instructor_sign_in.quota()),
            create_job: DefaultKeyedRateLimiter::keyed(settings.create_job.quota()),
            evaluate: DefaultKeyedRateLimiter::keyed(settings.evaluate.quota()),
            grade: DefaultKeyedRateLimiter::keyed(settings.grade.quota()),
            upload: DefaultKeyedRateLimiter::keyed(settings.upload.quota()),
            report: DefaultKeyedRateLimiter::keyed(settings.report.quota()),
            save_script: DefaultKeyedRateLimiter::keyed(settings.save_script.quota()),
            quiz_attempt: DefaultKeyedRateLimiter::keyed(settings.quiz_attempt.quota()),
        }
    }

    /// One join (or resume) from `ip`, or 429.
    pub fn join(&self, ip: IpAddr) -> Result<(), ApiError> {
        check(&self.join, &ip, Action::Join)
    }

    /// One join of class `class` (from anywhere), or 429.
    pub fn join_class(&self, class: i64) -> Result<(), ApiError> {
        check(&self.join_class, &class, Action::JoinClass)
    }

    /// One instructor sign-in attempt from `ip`, or 429.
    pub fn instructor_sign_in(&self, ip: IpAddr) -> Result<(), ApiError> {
        check(&self.instructor_sign_in, &ip, Action::InstructorSignIn)
    }

    /// One `action` by `who` (a student's `owner`, or [`INSTRUCTOR`]), or 429.
    pub fn check(&self, action: Action, who: &str) -> Result<(), ApiError> {
        let limiter = match action {
            Action::Join | Action::JoinClass | Action::InstructorSignIn => {
                unreachable!("joins and sign-ins are limited per address or class: use RateLimits::join, ::join_class or ::instructor_sign_in")
            }
            Action::CreateJob => &self.create_job,
            Action::Evaluate => &self.evaluate,
            Action::Grade => &self.grade,
            Action::Upload => &self.upload,
            Action::Report => &self.report,
            Action::SaveScript => &self.save_script,
            Action::QuizAttempt => unreachable!("quiz attempts are limited per quiz: use RateLimits::quiz_attempt"),
        };
        check(limiter, &who.to_string(), action)
    }

    /// One attempt of quiz `quiz` by `owner`, or 429.
    pub fn quiz_attempt(&self, owner: &str, quiz: &str) -> Result<(), ApiError> {
        check(&self.quiz_attempt, &format!("{owner}\n{quiz}"), Action::QuizAttempt)
    }
}

fn check<K: Hash + Eq + Clone>(limiter: &DefaultKeyedRateLimiter<K>, key: &K, action: Action) -> Result<(), ApiError> {
    if limiter.len() > FORGET_AFTER {
        limiter.retain_recent();
    }
    let Err(not_until) = limiter.check_key(key) else {
        return Ok(());
    };
    let wait = not_until.wait_time_from(DefaultClock::default().now());
    let seconds = wait.as_secs() + u64::from(wait.subsec_nanos() > 0);
    let what = match action {
        Action::Join => "entradas numa turma a partir deste endereço",
        Action::JoinClass => "entradas nesta turma",
        Action::InstructorSignIn => "tentativas de entrar como instrutor a partir deste endereço",
        Action::CreateJob => "treinos novos",
        Action::Evaluate => "avaliações",
        Action::Grade => "consultas de notas",
        Action::Upload => "modelos enviados",
        Action::Report => "relatórios enviados",
        Action::SaveScript => "versões de código salvas",
        Action::QuizAttempt => "tentativas deste quiz (releia a lição antes de tentar de novo)",
    };
    Err(ApiError::new(
        StatusCode::TOO_MANY_REQUESTS,
        "rate_limited",
        format!("{what} demais em pouco tempo; tente de novo em {seconds} s"),
    )
    .with_retry_after(Duration::from_secs(seconds.max(1))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_burst_passes_then_429_with_retry_after_and_others_are_not_affected() {
        let limits = RateLimits::new(&RateLimitSettings {
            create_job: Rate::per_minute(3),
            ..Default::default()
        });
        for _ in 0..3 {
            limits.check(Action::CreateJob, "ana").unwrap();
        }
        let e = limits.check(Action::CreateJob, "ana").unwrap_err();
        assert_eq!((e.status.as_u16(), e.code), (429, "rate_limited"));
        // One more every 20 s.
        let retry = e.retry_after.unwrap().as_secs();
        assert!((1..=20).contains(&retry), "{retry}");
        assert!(e.message.contains(&format!("{retry} s")), "{}", e.message);
        limits
            .check(Action::CreateJob, "bia")
            .expect("another student has their own bucket");
        limits
            .check(Action::Evaluate, "ana")
            .expect("and evaluating has its own");
    }
}
