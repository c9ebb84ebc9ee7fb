//! The HTTP routes, one module per resource.

pub mod artifacts;
pub mod certificates;
pub mod checklist;
pub mod envs;
pub mod evaluations;
pub mod experiments;
pub mod health;
pub mod instructor;
pub mod jobs;
pub mod pages;
pub mod progress;
pub mod scripts;
pub mod sessions;
pub mod stream;
pub mod students;
pub mod uploads;
pub mod workers;

use serde::Deserialize;

/// A page of the caller's records (experiments, evaluations, comparisons), newest first.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct RecordsQuery {
    /// Only those of this lesson widget (`<lesson slug>/<key>`).
    pub widget: Option<String>,
    /// Only those older than this id: the previous page's `next_before`.
    pub before: Option<i64>,
    /// Per page: default 20; a value below 1 or above 100 counts as that end.
    #[param(default = 20)]
    pub limit: Option<usize>,
}

impl RecordsQuery {
    pub fn limit(&self) -> usize {
        self.limit.unwrap_or(20).clamp(1, 100)
    }

    /// `widget`, for the lists that are always one widget's.
    pub fn required_widget(&self) -> Result<String, crate::web::ApiError> {
        self.widget.clone().ok_or_else(|| {
            crate::web::ApiError::bad_request("invalid_query", "falta widget, o id do widget (<lição>/<key>)")
                .with_field("widget")
        })
    }
}

/// The id after which the next page starts, when this one is full (`next_before` in a list's body).
pub(crate) fn next_before<T>(page: &[T], limit: usize, id: impl Fn(&T) -> i64) -> Option<i64> {
    (page.len() == limit).then(|| page.last().map(id)).flatten()
}

/// Job `id` if `reader` may see it: its owner, or the instructor. Anyone else gets the very 404 of a
/// job that does not exist, so nobody learns which ids belong to others.
pub(crate) async fn readable_job(
    state: &crate::web::AppState,
    reader: &crate::web::auth::Reader,
    id: i64,
) -> Result<crate::store::Job, crate::web::ApiError> {
    let job = state.jobs.with_store(move |s| s.get_job(id)).await?;
    if reader.may_read(&job.owner) {
        Ok(job)
    } else {
        Err(crate::store::StoreError::JobNotFound(id).into())
    }
}

/// Job `id` if `student` owns it (to act on it), else the 404 of a job that does not exist.
pub(crate) async fn owned_job(
    state: &crate::web::AppState,
    student: &crate::web::auth::Student,
    id: i64,
) -> Result<crate::store::Job, crate::web::ApiError> {
    readable_job(state, &crate::web::auth::Reader::Student(student.clone()), id).await
}
