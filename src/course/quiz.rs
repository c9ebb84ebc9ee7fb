//! The quizzes of the conceptual checklist items, one TOML file each in `lessons/quizzes/`.
//!
//! Each attempt draws `ask` questions from the pool, in a random order, each with its options in
//! a random order ([`Quiz::draw`]). The browser gets the drawn questions without knowing which
//! option is right ([`Quiz::public`]); the server grades the answers against the drawing it kept
//! ([`Quiz::grade`]) and only then shows, for each question, whether the answer was right and the
//! lesson's explanation (never which option is right: that would be a key to the next attempt).

use rand::seq::SliceRandom;
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::CourseError;

/// The four recorded curves of lesson 4 (`static/data/curves.json`) a question may show.
pub const CURVE_KINDS: &[&str] = &["rising", "plateau", "falling", "noisy"];

/// A quiz as its file states it.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quiz {
    /// The file's stem.
    pub id: String,
    pub title: String,
    /// The slug of the lesson the quiz sits in.
    pub lesson: String,
    pub intro: String,
    /// Share of the drawn questions to answer right to pass, in percent.
    pub pass_percent: u32,
    /// Questions drawn per attempt.
    pub ask: usize,
    pub questions: Vec<Question>,
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Question {
    pub id: String,
    /// Inline Markdown (`code`, *emphasis*).
    pub prompt: String,
    /// One of [`CURVE_KINDS`]: the page draws that recorded curve above the question.
    pub curve: Option<String>,
    /// Shown after submitting: why the right option is right, and where the lesson says so.
    pub why: String,
    pub options: Vec<QuizOption>,
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuizOption {
    pub text: String,
    #[serde(default)]
    pub correct: bool,
}

/// What an attempt drew: questions by id, each with its options' original indices in the order shown.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Drawn {
    pub questions: Vec<DrawnQuestion>,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct DrawnQuestion {
    pub id: String,
    pub order: Vec<usize>,
}

/// A drawn question as the browser sees it before answering.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct PublicQuestion {
    pub id: String,
    pub prompt: String,
    pub curve: Option<String>,
    /// In the order shown; the answer is an index into this list.
    pub options: Vec<String>,
}

/// One question after grading.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct GradedQuestion {
    pub id: String,
    /// The option chosen (an index into the shown options), if any.
    pub chosen: Option<usize>,
    /// Whether the chosen option was right. Which option is right is never said: the sheet would be a
    /// key for the next attempt, which draws from the same pool; `why` sends the student back to the lesson.
    pub right: bool,
    /// The lesson's explanation of the question.
    pub why: String,
}

/// An attempt's grade.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct Graded {
    pub correct: u32,
    pub total: u32,
    pub passed: bool,
    pub questions: Vec<GradedQuestion>,
}

impl Quiz {
    /// Reads and checks a quiz file; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Quiz, CourseError> {
        let error = |line: usize, message: String| CourseError {
            file: file.to_string(),
            line,
            message,
        };
        let quiz: Quiz = toml::from_str(text).map_err(|e| {
            let line = e.span().map_or(1, |s| text[..s.start].matches('\n').count() + 1);
            error(line, e.message().to_string())
        })?;
        let stem = file.rsplit('/').next().unwrap_or(file).trim_end_matches(".toml");
        if quiz.id != stem {
            return Err(error(
                1,
                format!("id = \"{}\", mas o arquivo se chama {stem}.toml", quiz.id),
            ));
        }
        if quiz.pass_percent == 0 || quiz.pass_percent > 100 {
            return Err(error(1, "pass_percent precisa ser de 1 a 100".into()));
        }
        if quiz.ask == 0 || quiz.ask > quiz.questions.len() {
            return Err(error(
                1,
                format!(
                    "ask = {} precisa ser de 1 ao tamanho do banco ({})",
                    quiz.ask,
                    quiz.questions.len()
                ),
            ));
        }
        let line_of = |id: &str| {
            text.find(&format!("id = \"{id}\""))
                .map_or(1, |at| text[..at].matches('\n').count() + 1)
        };
        let mut seen = std::collections::HashSet::new();
        for q in &quiz.questions {
            if !seen.insert(q.id.as_str()) {
                return Err(error(
                    line_of(&q.id),
                    format!("a pergunta \"{}\" aparece duas vezes", q.id),
                ));
            }
            let right = q.options.iter().filter(|o| o.correct).count();
            if right != 1 || q.options.len() < 2 {
                return Err(error(
                    line_of(&q.id),
                    format!(
                        "a pergunta \"{}\" precisa de pelo menos 2 opções e exatamente 1 correta",
                        q.id
                    ),
                ));
            }
            if let Some(curve) = &q.curve {
                if !CURVE_KINDS.contains(&curve.as_str()) {
                    return Err(error(
                        line_of(&q.id),
                        format!("curve = \"{curve}\" não existe; use uma de {}", CURVE_KINDS.join(", ")),
                    ));
                }
            }
        }
        Ok(quiz)
    }

    fn question(&self, id: &str) -> Option<&Question> {
        self.questions.iter().find(|q| q.id == id)
    }

    /// Draws an attempt: `ask` questions in a random order, their options shuffled.
    pub fn draw(&self, rng: &mut impl Rng) -> Drawn {
        let mut picked: Vec<&Question> = self.questions.iter().collect();
        picked.shuffle(rng);
        picked.truncate(self.ask);
        Drawn {
            questions: picked
                .into_iter()
                .map(|q| {
                    let mut order: Vec<usize> = (0..q.options.len()).collect();
                    order.shuffle(rng);
                    DrawnQuestion {
                        id: q.id.clone(),
                        order,
                    }
                })
                .collect(),
        }
    }

    /// The drawn questions without their answers. Questions no longer in the pool are left out.
    pub fn public(&self, drawn: &Drawn) -> Vec<PublicQuestion> {
        drawn
            .questions
            .iter()
            .filter_map(|d| {
                let q = self.question(&d.id)?;
                Some(PublicQuestion {
                    id: q.id.clone(),
                    prompt: q.prompt.clone(),
                    curve: q.curve.clone(),
                    options: d
                        .order
                        .iter()
                        .filter_map(|&i| q.options.get(i).map(|o| o.text.clone()))
                        .collect(),
                })
            })
            .collect()
    }

    /// Grades `answers` (by question id: the index chosen among the shown options) against `drawn`.
    pub fn grade(&self, drawn: &Drawn, answers: &std::collections::HashMap<String, usize>) -> Graded {
        let questions: Vec<GradedQuestion> = drawn
            .questions
            .iter()
            .filter_map(|d| {
                let q = self.question(&d.id)?;
                let answer = d
                    .order
                    .iter()
                    .position(|&i| q.options.get(i).is_some_and(|o| o.correct))?;
                let chosen = answers.get(&d.id).copied().filter(|&c| c < d.order.len());
                Some(GradedQuestion {
                    id: d.id.clone(),
                    chosen,
                    right: chosen == Some(answer),
                    why: q.why.clone(),
                })
            })
            .collect();
        let total = questions.len() as u32;
        let correct = questions.iter().filter(|q| q.right).count() as u32;
        Graded {
            passed: total > 0 && correct * 100 >= self.pass_percent * total,
            correct,
            total,
            questions,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use rand::SeedableRng;

    use super::*;

    fn quiz() -> Quiz {
        let mut text =
            String::from("id = \"q\"\ntitle = \"T\"\nlesson = \"l\"\nintro = \"i\"\npass_percent = 80\nask = 5\n");
        for i in 0..8 {
            text.push_str(&format!(
                "[[questions]]\nid = \"p{i}\"\nprompt = \"?\"\nwhy = \"porque\"\noptions = [\n  {{ text = \"a{i}\", correct = true }},\n  {{ text = \"b{i}\" }},\n  {{ text = \"c{i}\" }},\n]\n"
            ));
        }
        Quiz::parse("lessons/quizzes/q.toml", &text).unwrap()
    }

    #[test]
    fn an_attempt_draws_ask_questions_and_the_public_view_hides_the_answer() {
        let q = quiz();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
        let drawn = q.draw(&mut rng);
        assert_eq!(drawn.questions.len(), 5);
        let public = q.public(&drawn);
        let json = serde_json::to_string(&public).unwrap();
        assert!(!json.contains("correct") && !json.contains("porque"), "{json}");
        let other = q.draw(&mut rng);
        assert_ne!(drawn, other, "two draws differ");
    }

    #[test]
    fn grading_counts_the_right_option_in_the_shown_order() {
        let q = quiz();
        let drawn = q.draw(&mut rand_pcg::Pcg64::seed_from_u64(2));
        let right: HashMap<String, usize> = drawn
            .questions
            .iter()
            .map(|d| (d.id.clone(), d.order.iter().position(|&i| i == 0).unwrap()))
            .collect();
        let g = q.grade(&drawn, &right);
        assert_eq!((g.correct, g.total, g.passed), (5, 5, true));
        let mut one_wrong = right.clone();
        let first = drawn.questions[0].id.clone();
        *one_wrong.get_mut(&first).unwrap() = (right[&first] + 1) % 3;
        let g = q.grade(&drawn, &one_wrong);
        assert_eq!((g.correct, g.passed), (4, true), "4 of 5 is 80 %");
        let mut two_wrong = one_wrong;
        let second = drawn.questions[1].id.clone();
        *two_wrong.get_mut(&second).unwrap() = (right[&second] + 1) % 3;
        let graded = q.grade(&drawn, &two_wrong);
        assert!(!graded.passed, "3 of 5 is 60 %");
        // The sheet says which answers were wrong and why, never which option was right.
        let sheet = serde_json::to_value(&graded).unwrap();
        for g in sheet["questions"].as_array().unwrap() {
            let mut keys: Vec<&str> = g.as_object().unwrap().keys().map(String::as_str).collect();
            keys.sort_unstable();
            assert_eq!(keys, ["chosen", "id", "right", "why"], "{g}");
        }
        assert_eq!(sheet["questions"][0]["right"], false);
        assert_eq!(sheet["questions"][0]["why"], "porque");
        assert_eq!(q.grade(&drawn, &HashMap::new()).correct, 0, "no answers, no points");
    }

    #[test]
    fn a_question_without_exactly_one_right_option_is_refused_with_its_line() {
        let text = "id = \"q\"\ntitle = \"T\"\nlesson = \"l\"\nintro = \"i\"\npass_percent = 80\nask = 1\n\
            [[questions]]\nid = \"dois\"\nprompt = \"?\"\nwhy = \"w\"\noptions = [{ text = \"a\", correct = true }, { text = \"b\", correct = true }]\n";
        let e = Quiz::parse("lessons/quizzes/q.toml", text).unwrap_err();
        assert_eq!(e.line, 8, "{e}");
        assert!(e.message.contains("exatamente 1 correta"), "{e}");
    }
}
