//! The lesson widget a request says it comes from (`"widget": "<lesson slug>/<key>"`): it must be
//! one of the course's, of a kind that records what the request makes, so that a widget's work is
//! found again by the widget and counted for its lesson.

use crate::course::{Course, LessonWidget, Widget};
use crate::web::error::ApiError;

/// What a request records under a widget.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WidgetUse {
    /// A training job: a playground's, a stepper's quick training, or the script editor's.
    Job,
    /// An experiment's record and jobs.
    Experiment,
    /// An evaluation of a job.
    Evaluation,
    /// Policies compared on the same seeds.
    Comparison,
}

impl WidgetUse {
    fn fits(self, widget: &Widget) -> bool {
        matches!(
            (self, widget),
            (
                WidgetUse::Job,
                Widget::Playground(_) | Widget::Stepper(_) | Widget::ScriptEditor(_)
            ) | (WidgetUse::Experiment, Widget::Experiment(_))
                | (WidgetUse::Evaluation, Widget::Evaluate(_))
                | (WidgetUse::Comparison, Widget::Compare(_))
        )
    }

    fn kinds(self) -> &'static str {
        match self {
            WidgetUse::Job => "playground, stepper ou script-editor",
            WidgetUse::Experiment => "experiment",
            WidgetUse::Evaluation => "evaluate",
            WidgetUse::Comparison => "compare",
        }
    }
}

/// The widget `id` of `course`, if it records `what`; else 422 `invalid_widget` (`field`: `widget`).
pub fn lesson_widget<'a>(course: &'a Course, id: &str, what: WidgetUse) -> Result<&'a LessonWidget, ApiError> {
    let invalid = |message: String| ApiError::unprocessable("invalid_widget", message).with_field("widget");
    let (_, widget) = course.widget(id).ok_or_else(|| {
        invalid(format!(
            "o widget \"{id}\" não existe; o id de um widget é <lição>/<key>, como \"02-instalacao-e-primeiro-codigo/curso\""
        ))
    })?;
    if !what.fits(&widget.widget) {
        return Err(invalid(format!(
            "o widget \"{id}\" é um {}; isto só se guarda num widget {}",
            widget.widget.kind(),
            what.kinds()
        )));
    }
    Ok(widget)
}
