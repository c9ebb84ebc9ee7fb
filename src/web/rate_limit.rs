//! Rate limits on what costs the server most or invites guessing: joining a class (and signing in
//! with a resume code) per client address, joining a class as a whole (made-up students from many
//! addresses), and per student creating jobs, evaluating and grading.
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
    /// Creating a job, an experiment or a comparison; per student.
    CreateJob,
    /// Evaluating a model; per student.
    Evaluate,
    /// Grading: the checklist, the certificate, the instructor's grades; per student (or the instructor).
    Grade,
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
    pub create_job: Rate,
    pub evaluate: Rate,
    pub grade: Rate,
}

impl Default for RateLimitSettings {
    fn default() -> Self {
        RateLimitSettings {
            join: Rate::per_minute(60),
            join_class: Rate {
                burst: 60,
                per: Duration::from_secs(600),
            },
            create_job: Rate::per_minute(30),
            evaluate: Rate::per_minute(30),
            grade: Rate::per_minute(60),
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
    create_job: DefaultKeyedRateLimiter<String>,
    evaluate: DefaultKeyedRateLimiter<String>,
    grade: DefaultKeyedRateLimiter<String>,
}

impl RateLimits {
    pub fn new(settings: &RateLimitSettings) -> RateLimits {
        RateLimits {
            join: DefaultKeyedRateLimiter::keyed(settings.join.quota()),
            join_class: DefaultKeyedRateLimiter::keyed(settings.join_class.quota()),
            create_job: DefaultKeyedRateLimiter::keyed(settings.create_job.quota()),
            evaluate: DefaultKeyedRateLimiter::keyed(settings.evaluate.quota()),
            grade: DefaultKeyedRateLimiter::keyed(settings.grade.quota()),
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

    /// One `action` by `who` (a student's `owner`, or [`INSTRUCTOR`]), or 429.
    pub fn check(&self, action: Action, who: &str) -> Result<(), ApiError> {
        let limiter = match action {
            Action::Join | Action::JoinClass => {
                unreachable!("joining is limited per address and per class: use RateLimits::join and join_class")
            }
            Action::CreateJob => &self.create_job,
            Action::Evaluate => &self.evaluate,
            Action::Grade => &self.grade,
        };
        check(limiter, &who.to_string(), action)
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
        Action::CreateJob => "treinos novos",
        Action::Evaluate => "avaliações",
        Action::Grade => "consultas de notas",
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
