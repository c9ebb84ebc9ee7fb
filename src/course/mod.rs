//! The course: the lessons in `lessons/*.md`, embedded in the binary so that the server runs from
//! anywhere, offline.
//!
//! A lesson file starts with TOML front matter between `+++` lines, then Markdown:
//!
//! ```text
//! +++
//! title = "Playground: treine um agente"
//! order = 0
//! summary = "Uma frase para o índice."
//! part = "Parte 1"            # optional
//! +++
//!
//! O texto da lição, em Markdown…
//! ```
//!
//! Everything is checked when the course loads — front matter, widget blocks, env ids, presets —
//! and an error names the file and the line, so a broken lesson stops the server at start-up
//! instead of failing in a student's browser.

pub mod checklist;
pub mod grading;
mod markdown;
pub mod quiz;
pub mod ros2;
pub mod scripts;
pub mod widget;

use rust_embed::RustEmbed;
use serde::Deserialize;
use toml::Spanned;

pub use markdown::{CodeKind, CodeMark};
pub use widget::{Control, LessonWidget, Playground, Widget};

#[derive(RustEmbed)]
#[folder = "lessons/"]
struct LessonFiles;

/// A lesson that cannot be loaded: where, and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct CourseError {
    /// The path as the author sees it, e.g. `lessons/00-playground.md`.
    pub file: String,
    /// 1-based.
    pub line: usize,
    pub message: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FrontMatter {
    title: String,
    order: Spanned<i64>,
    summary: String,
    part: Option<String>,
}

/// One lesson, ready to serve.
#[derive(Clone, Debug, PartialEq)]
pub struct Lesson {
    /// The file name without `.md`: the lesson's URL is `/lessons/{slug}`.
    pub slug: String,
    pub title: String,
    /// Position in the course; lessons are listed by it.
    pub order: i64,
    /// One sentence for the course index.
    pub summary: String,
    /// The label of the part of the course the lesson belongs to, e.g. "Parte 1".
    pub part: Option<String>,
    /// The body, rendered; widgets are placeholders for `static/lesson.js`.
    pub html: String,
    /// The widgets the body places, in order.
    pub widgets: Vec<LessonWidget>,
}

/// Every lesson, in order.
#[derive(Clone, Debug, Default)]
pub struct Course {
    lessons: Vec<Lesson>,
    quizzes: Vec<quiz::Quiz>,
}

impl Course {
    /// The lessons embedded from `lessons/`.
    pub fn load() -> Result<Course, CourseError> {
        let mut sources = Vec::new();
        for name in LessonFiles::iter().filter(|name| name.ends_with(".md")) {
            let file = format!("lessons/{name}");
            let data = LessonFiles::get(&name).map(|f| f.data.into_owned()).unwrap_or_default();
            let text = String::from_utf8(data).map_err(|e| CourseError {
                line: line_at(e.as_bytes(), e.utf8_error().valid_up_to()),
                file: file.clone(),
                message: "o arquivo não está em UTF-8".into(),
            })?;
            sources.push((file, text));
        }
        let mut course = Course::from_sources(sources)?;
        for name in LessonFiles::iter().filter(|name| name.starts_with("quizzes/") && name.ends_with(".toml")) {
            let file = format!("lessons/{name}");
            let data = LessonFiles::get(&name).map(|f| f.data.into_owned()).unwrap_or_default();
            let text = String::from_utf8_lossy(&data);
            let quiz = quiz::Quiz::parse(&file, &text)?;
            if course.lessons.iter().all(|l| l.slug != quiz.lesson) {
                return Err(CourseError {
                    file,
                    line: 1,
                    message: format!("lesson = \"{}\" não é uma lição do curso", quiz.lesson),
                });
            }
            course.quizzes.push(quiz);
        }
        course.quizzes.sort_by(|a, b| a.id.cmp(&b.id));
        for lesson in &course.lessons {
            for w in &lesson.widgets {
                if let Widget::Quiz(q) = &w.widget {
                    if course.quiz(&q.quiz).is_none() {
                        return Err(CourseError {
                            file: format!("lessons/{}.md", lesson.slug),
                            line: 1,
                            message: format!(
                                "o widget {} pede o quiz \"{}\", que não existe em lessons/quizzes/",
                                w.id, q.quiz
                            ),
                        });
                    }
                }
            }
        }
        Ok(course)
    }

    /// The quizzes, by id.
    pub fn quizzes(&self) -> &[quiz::Quiz] {
        &self.quizzes
    }

    pub fn quiz(&self, id: &str) -> Option<&quiz::Quiz> {
        self.quizzes.iter().find(|q| q.id == id)
    }

    /// The lessons from `(path, text)` pairs; a lesson's slug is its file name without `.md`.
    pub fn from_sources(sources: impl IntoIterator<Item = (String, String)>) -> Result<Course, CourseError> {
        let mut lessons: Vec<(String, Lesson, usize)> = Vec::new();
        for (file, text) in sources {
            let (lesson, order_line) = parse_lesson(&file, &text)?;
            if let Some((other, ..)) = lessons.iter().find(|(_, l, _)| l.order == lesson.order) {
                return Err(CourseError {
                    file,
                    line: order_line,
                    message: format!(
                        "order = {} já é o de {other}; cada lição precisa de um order próprio",
                        lesson.order
                    ),
                });
            }
            lessons.push((file, lesson, order_line));
        }
        let mut lessons: Vec<Lesson> = lessons.into_iter().map(|(_, l, _)| l).collect();
        lessons.sort_by_key(|l| l.order);
        Ok(Course {
            lessons,
            quizzes: Vec::new(),
        })
    }

    /// In order.
    pub fn lessons(&self) -> &[Lesson] {
        &self.lessons
    }

    /// The widget `id` (`<lesson slug>/<key>`) and its lesson.
    pub fn widget(&self, id: &str) -> Option<(&Lesson, &LessonWidget)> {
        let (slug, _) = id.split_once('/')?;
        let lesson = self.lessons.iter().find(|l| l.slug == slug)?;
        lesson.widgets.iter().find(|w| w.id == id).map(|w| (lesson, w))
    }

    /// The lesson `slug` with the ones before and after it.
    pub fn get(&self, slug: &str) -> Option<(Option<&Lesson>, &Lesson, Option<&Lesson>)> {
        let i = self.lessons.iter().position(|l| l.slug == slug)?;
        Some((
            i.checked_sub(1).map(|j| &self.lessons[j]),
            &self.lessons[i],
            self.lessons.get(i + 1),
        ))
    }
}

/// 1-based line of byte `offset` in `text`.
fn line_at(text: &[u8], offset: usize) -> usize {
    text[..offset.min(text.len())].iter().filter(|&&b| b == b'\n').count() + 1
}

/// The lesson in `text`, and the line of its `order` (to point at when another lesson has it).
fn parse_lesson(file: &str, text: &str) -> Result<(Lesson, usize), CourseError> {
    let error = |offset: usize, message: String| CourseError {
        file: file.to_string(),
        line: line_at(text.as_bytes(), offset),
        message,
    };
    let name = file.rsplit('/').next().unwrap_or(file);
    let slug = name.strip_suffix(".md").unwrap_or(name);
    if slug.is_empty()
        || !slug
            .bytes()
            .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-')
    {
        return Err(error(
            0,
            format!(
                "o nome \"{name}\" vira o endereço da lição: use só letras minúsculas sem acento, dígitos e hífens"
            ),
        ));
    }
    let (front, front_start, body_start) = split_front_matter(text).ok_or_else(|| {
        error(
            0,
            "a lição precisa começar com o front matter TOML entre duas linhas +++ (title, order, summary)".into(),
        )
    })?;
    let fm: FrontMatter = toml::from_str(front).map_err(|e| {
        error(
            front_start + e.span().map_or(0, |s| s.start),
            format!("front matter inválido: {}", e.message()),
        )
    })?;
    let body = &text[body_start..];
    let rendered = markdown::render(body, slug).map_err(|e| error(body_start + e.offset, e.message))?;
    let order_line = line_at(text.as_bytes(), front_start + fm.order.span().start);
    Ok((
        Lesson {
            slug: slug.to_string(),
            title: fm.title,
            order: fm.order.into_inner(),
            summary: fm.summary,
            part: fm.part,
            html: rendered.html,
            widgets: rendered.widgets,
        },
        order_line,
    ))
}

/// The front matter between the opening `+++` line and the next `+++` line, with the offsets of
/// its start and of the body.
fn split_front_matter(text: &str) -> Option<(&str, usize, usize)> {
    let mut offset = 0;
    let mut lines = text.split_inclusive('\n');
    let first = lines.next()?;
    if first.trim_end() != "+++" {
        return None;
    }
    offset += first.len();
    let front_start = offset;
    for line in lines {
        if line.trim_end() == "+++" {
            return Some((&text[front_start..offset], front_start, offset + line.len()));
        }
        offset += line.len();
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::ppo::Preset;

    fn one(text: &str) -> Result<Course, CourseError> {
        Course::from_sources([("lessons/01-teste.md".to_string(), text.to_string())])
    }

    fn lesson(text: &str) -> Lesson {
        one(text).unwrap_or_else(|e| panic!("{e}")).lessons()[0].clone()
    }

    fn err(text: &str) -> CourseError {
        one(text).expect_err("the lesson should be refused")
    }

    const FRONT: &str = "+++\ntitle = \"Teste\"\norder = 1\nsummary = \"Resumo.\"\n+++\n";

    #[test]
    fn every_embedded_lesson_loads() {
        let course = Course::load().unwrap_or_else(|e| panic!("{e}"));
        assert!(!course.lessons().is_empty());
        let (_, playground, _) = course.get("00-playground").expect("the playground lesson");
        assert_eq!(playground.widgets.len(), 2);
        for l in course.lessons() {
            assert!(!l.title.is_empty() && !l.summary.is_empty(), "{}", l.slug);
        }
        let orders: Vec<i64> = course.lessons().iter().map(|l| l.order).collect();
        assert!(orders.windows(2).all(|w| w[0] < w[1]), "{orders:?}");
    }

    #[test]
    fn front_matter_is_read() {
        let l = lesson("+++\ntitle = \"Teste\"\norder = 3\nsummary = \"Resumo.\"\npart = \"Parte 1\"\n+++\n\n# Oi\n");
        assert_eq!(
            (
                l.slug.as_str(),
                l.title.as_str(),
                l.order,
                l.summary.as_str(),
                l.part.as_deref()
            ),
            ("01-teste", "Teste", 3, "Resumo.", Some("Parte 1"))
        );
        assert!(l.html.contains(r#"<h1 id="oi">Oi</h1>"#), "{}", l.html);
    }

    #[test]
    fn front_matter_errors_name_the_line() {
        let e = err("# sem front matter\n");
        assert_eq!((e.file.as_str(), e.line), ("lessons/01-teste.md", 1));
        assert!(e.message.contains("+++"), "{e}");
        let e = err("+++\ntitle = \"Teste\"\norder = \"um\"\nsummary = \"R\"\n+++\n");
        assert_eq!(e.line, 3, "{e}");
        let e = err("+++\ntitle = \"Teste\"\norder = 1\nsummary = \"R\"\ntitel = \"x\"\n+++\n");
        assert_eq!(e.line, 5, "{e}");
        assert!(e.message.contains("titel"), "{e}");
        let e = err("+++\ntitle = \"Teste\"\norder = 1\n");
        assert_eq!(e.line, 1, "unclosed front matter: {e}");
        assert!(e.to_string().starts_with("lessons/01-teste.md:"), "{e}");
    }

    #[test]
    fn a_playground_block_becomes_a_placeholder() {
        let md = format!(
            "{FRONT}\nTexto.\n\n```playground\nenv = \"ReachGoal-v1\"\npreset = \"tuned\"\ntotal_timesteps = 50000\ncontrols = [\"reward\", \"robot\"]\nkey = \"treino\"\n```\n"
        );
        let l = lesson(&md);
        assert_eq!(
            l.widgets,
            vec![LessonWidget {
                id: "01-teste/treino".into(),
                key: "treino".into(),
                widget: Widget::Playground(Playground {
                    env: widget::EnvId("ReachGoal-v1"),
                    preset: Preset::Tuned,
                    total_timesteps: std::num::NonZeroU64::new(50_000),
                    controls: vec![Control::Reward, Control::Robot],
                    stop: None,
                })
            }]
        );
        for attr in [
            r#"class="widget playground""#,
            r#"data-widget="playground""#,
            r#"data-env="ReachGoal-v1""#,
            r#"data-preset="tuned""#,
            r#"data-total-timesteps="50000""#,
            r#"data-controls="reward robot""#,
            r#"data-widget-id="01-teste/treino""#,
        ] {
            assert!(l.html.contains(attr), "{attr} in {}", l.html);
        }
        assert!(!l.html.contains("<code"), "{}", l.html);
    }

    #[test]
    fn playground_defaults() {
        let l = lesson(&format!(
            "{FRONT}```playground\nkey = \"p\"\nenv = \"CartPole-v1\"\n```\n"
        ));
        let Widget::Playground(p) = &l.widgets[0].widget else {
            panic!("{:?}", l.widgets)
        };
        assert_eq!(p.preset, Preset::Course);
        assert_eq!(p.total_timesteps, None);
        assert_eq!(p.controls, Control::DEFAULT.to_vec());
        assert!(
            l.html
                .contains(r#"data-controls="hyperparameters reward losses robot""#),
            "{}",
            l.html
        );
        assert!(
            l.html.contains(r#"data-total-timesteps="100000""#),
            "the server's default: {}",
            l.html
        );
    }

    #[test]
    fn a_playground_can_offer_to_stop_when_solved() {
        let l = lesson(&format!(
            "{FRONT}```playground\nkey = \"p\"\nenv = \"CartPole-v1\"\npreset = \"tuned\"\nstop_at_reward = 500\n\
             n_eval_episodes = 20\neval_freq = 500\nstop_when_solved = true\n```\n"
        ));
        let Widget::Playground(p) = &l.widgets[0].widget else {
            panic!("{:?}", l.widgets)
        };
        assert_eq!(
            p.stop,
            Some(widget::StopWhenSolved {
                stop_at_reward: 500.0,
                n_eval_episodes: 20,
                eval_freq: 500,
                checked: true,
            })
        );
        assert!(
            l.html.contains(
                r#"data-controls="hyperparameters reward losses robot" data-stop-at-reward="500" data-n-eval-episodes="20" data-eval-freq="500" data-stop-when-solved="true">"#
            ),
            "{}",
            l.html
        );

        // Only stop_at_reward: SB3's EvalCallback defaults, and the checkbox starts unticked.
        let l = lesson(&format!(
            "{FRONT}```playground\nkey = \"p\"\nenv = \"CartPole-v1\"\nstop_at_reward = 475.5\n```\n"
        ));
        let Widget::Playground(p) = &l.widgets[0].widget else {
            panic!("{:?}", l.widgets)
        };
        assert_eq!(
            p.stop,
            Some(widget::StopWhenSolved {
                stop_at_reward: 475.5,
                n_eval_episodes: crate::rl::callbacks::DEFAULT_N_EVAL_EPISODES,
                eval_freq: crate::rl::callbacks::DEFAULT_EVAL_FREQ,
                checked: false,
            })
        );
        for attr in [
            r#"data-stop-at-reward="475.5""#,
            r#"data-n-eval-episodes="5""#,
            r#"data-eval-freq="10000""#,
            r#"data-stop-when-solved="false""#,
        ] {
            assert!(l.html.contains(attr), "{attr} in {}", l.html);
        }

        // Without stop_at_reward there is no checkbox to offer, nor any of its attributes.
        let l = lesson(&format!(
            "{FRONT}```playground\nkey = \"p\"\nenv = \"CartPole-v1\"\n```\n"
        ));
        let Widget::Playground(p) = &l.widgets[0].widget else {
            panic!("{:?}", l.widgets)
        };
        assert_eq!(p.stop, None);
        assert!(
            l.html
                .contains(r#"data-controls="hyperparameters reward losses robot">"#),
            "{}",
            l.html
        );
        assert!(
            !l.html.contains("data-stop") && !l.html.contains("data-eval"),
            "{}",
            l.html
        );
    }

    #[test]
    fn stop_when_solved_errors_name_the_line_and_what_is_allowed() {
        // FRONT is 5 lines, the fence is line 7, env is line 8, the key under test line 9.
        let block = |body: &str| {
            err(&format!(
                "{FRONT}\n```playground\nenv = \"CartPole-v1\"\n{body}key = \"p\"\n```\n"
            ))
        };
        // A value of the wrong type is pointed at on its own line.
        for (body, says) in [
            ("stop_at_reward = 500\neval_freq = -3\n", "-3"),
            ("stop_at_reward = 500\nstop_when_solved = \"sim\"\n", "bool"),
            ("stop_at_reward = 500\nparar = true\n", "parar"),
        ] {
            let e = block(body);
            assert_eq!(e.line, 10, "{body}: {e}");
            assert!(e.message.contains(says), "{body}: {e}");
        }
        // A value out of the jobs API's range is refused with the API's own message, at the block.
        for (body, says) in [
            ("stop_at_reward = 500\nn_eval_episodes = 0\n", "100"),
            ("stop_at_reward = 500\nn_eval_episodes = 101\n", "100"),
            ("stop_at_reward = 500\neval_freq = 0\n", "eval_freq"),
            ("stop_at_reward = nan\n", "stop_at_reward"),
            ("stop_at_reward = -inf\n", "stop_at_reward"),
        ] {
            let e = block(body);
            assert!((7..=8).contains(&e.line), "{body}: {e}");
            assert!(e.message.contains(says), "{body}: {e}");
        }
        assert_eq!(block("stop_at_reward = \"500\"\n").line, 9, "a string");
        // The evaluation settings alone: there is no threshold to stop at.
        let e = block("n_eval_episodes = 20\nstop_when_solved = true\n");
        assert!(
            e.message.contains("n_eval_episodes, stop_when_solved") && e.message.contains("stop_at_reward"),
            "{e}"
        );
        assert!((7..=8).contains(&e.line), "{e}");
    }

    #[test]
    fn widget_errors_name_the_line_and_what_is_allowed() {
        // FRONT is 5 lines, the fence is line 7, the body starts at line 8.
        let block = |body: &str| err(&format!("{FRONT}\n```playground\n{body}key = \"p\"\n```\n"));
        let e = block("env = \"CartPole-v1\"\npreset = \"turbo\"\n");
        assert_eq!(e.line, 9, "{e}");
        assert!(e.message.contains("course") && e.message.contains("tuned"), "{e}");
        let e = block("env = \"MountainCar-v0\"\n");
        assert_eq!(e.line, 8, "{e}");
        assert!(e.message.contains("CartPole-v1"), "{e}");
        let e = block("env = \"CartPole-v1\"\n\ncontrols = [\"reward\", \"grafico\"]\n");
        assert_eq!(e.line, 10, "{e}");
        assert!(e.message.contains("grafico") && e.message.contains("losses"), "{e}");
        let e = block("env = \"CartPole-v1\"\nenv_id = 3\n");
        assert_eq!(e.line, 9, "{e}");
        let e = block("env = CartPole\n");
        assert_eq!(e.line, 8, "bad TOML: {e}");
        let e = block("env = \"CartPole-v1\"\ntotal_timesteps = 0\n");
        assert_eq!(e.line, 9, "{e}");
        let e = block("preset = \"course\"\n");
        assert!(e.message.contains("env"), "missing env: {e}");
        assert!((7..=8).contains(&e.line), "{e}");
    }

    #[test]
    fn other_code_blocks_stay_code() {
        let l = lesson(&format!(
            "{FRONT}```python sketch\nenv = gym.make(\"CartPole-v1\")\n```\n\n```toml\nenv = 1\n```\n"
        ));
        assert!(l.widgets.is_empty());
        assert!(l.html.contains(r#"<code class="language-python">"#), "{}", l.html);
        assert!(l.html.contains(r#"<code class="language-toml">"#), "{}", l.html);
    }

    #[test]
    fn lessons_are_ordered_and_orders_and_names_are_checked() {
        let lesson = |order: i64| format!("+++\ntitle = \"L{order}\"\norder = {order}\nsummary = \"R\"\n+++\n");
        let c = Course::from_sources([
            ("lessons/b.md".to_string(), lesson(2)),
            ("lessons/a.md".to_string(), lesson(1)),
            ("lessons/c.md".to_string(), lesson(3)),
        ])
        .unwrap();
        let slugs: Vec<&str> = c.lessons().iter().map(|l| l.slug.as_str()).collect();
        assert_eq!(slugs, ["a", "b", "c"]);
        let (prev, l, next) = c.get("b").unwrap();
        assert_eq!(
            (prev.map(|l| l.order), l.order, next.map(|l| l.order)),
            (Some(1), 2, Some(3))
        );
        assert!(c.get("d").is_none());

        let e = Course::from_sources([
            ("lessons/a.md".to_string(), lesson(1)),
            ("lessons/b.md".to_string(), lesson(1)),
        ])
        .unwrap_err();
        assert_eq!((e.file.as_str(), e.line), ("lessons/b.md", 3));
        assert!(e.message.contains("lessons/a.md"), "{e}");

        let e = Course::from_sources([("lessons/Lição 1.md".to_string(), lesson(1))]).unwrap_err();
        assert!(e.message.contains("minúsculas"), "{e}");
    }

    #[test]
    fn placeholder_names_are_the_lesson_names() {
        for c in [Control::Checkpoints].into_iter().chain(Control::DEFAULT) {
            let parsed: Vec<Control> = toml::from_str::<toml::Table>(&format!("c = [\"{}\"]", c.as_str())).unwrap()
                ["c"]
                .clone()
                .try_into()
                .unwrap();
            assert_eq!(parsed, vec![c]);
        }
        for preset in [Preset::Course, Preset::Tuned] {
            let p = Playground {
                env: widget::EnvId("CartPole-v1"),
                preset,
                total_timesteps: None,
                controls: vec![],
                stop: None,
            };
            assert_eq!(p.preset_name().parse::<Preset>().unwrap(), preset);
        }
    }

    #[test]
    fn every_widget_kind_renders_its_options_as_data_attributes() {
        let blocks = [
            (
                "stepper",
                "env = \"ReachGoal-v1\"\nseed = 3\nshow_spaces = true\n",
                &[
                    r#"data-widget="stepper""#,
                    r#"data-env="ReachGoal-v1""#,
                    r#"data-seed="3""#,
                    r#"data-show-spaces="true""#,
                ][..],
            ),
            (
                "check-env",
                "envs = [\"ReachGoal-v0\", \"ReachGoal-v1\"]\n",
                &[r#"data-envs="ReachGoal-v0 ReachGoal-v1""#][..],
            ),
            ("curves", "", &[r#"data-widget="curves""#][..]),
            (
                "evaluate",
                "env = \"CartPole-v1\"\nn_eval_episodes = 20\n",
                &[r#"data-n-eval-episodes="20""#][..],
            ),
            (
                "ros2",
                "env = \"ObstacleAvoid-v0\"\n",
                &[r#"data-widget="ros2""#, r#"data-env="ObstacleAvoid-v0""#][..],
            ),
            (
                "experiment",
                "env = \"CartPole-v1\"\nparameter = \"n_envs\"\nvalues = [1, 4, 8]\ntotal_timesteps = 30000\n",
                &[
                    r#"data-preset="course""#,
                    r#"data-parameter="n_envs""#,
                    r#"data-values="1 4 8""#,
                    r#"data-total-timesteps="30000""#,
                ][..],
            ),
            (
                "compare",
                "env = \"ObstacleAvoid-v0\"\npolicies = [\"random\", \"potential\", \"trained\"]\n",
                &[r#"data-policies="random potential trained""#][..],
            ),
        ];
        for (kind, body, attrs) in blocks {
            let l = lesson(&format!("{FRONT}```{kind}\n{body}key = \"w\"\n```\n"));
            assert_eq!(l.widgets.len(), 1, "{kind}");
            for attr in attrs {
                assert!(l.html.contains(attr), "{attr} in {}", l.html);
            }
        }
    }

    #[test]
    fn widget_options_are_checked_against_the_envs_presets_and_policies() {
        let block = |kind: &str, body: &str| err(&format!("{FRONT}\n```{kind}\n{body}key = \"w\"\n```\n"));
        let e = block(
            "experiment",
            "env = \"CartPole-v1\"\nparameter = \"learning_rate\"\nvalues = [0.001]\n",
        );
        assert!(e.message.contains("2 a 4"), "{e}");
        let e = block(
            "experiment",
            "env = \"CartPole-v1\"\nparameter = \"taxa\"\nvalues = [1, 2]\n",
        );
        assert!(e.message.contains("learning_rate"), "lists the known names: {e}");
        let e = block(
            "experiment",
            "env = \"CartPole-v1\"\nparameter = \"batch_size\"\nvalues = [64, 0]\n",
        );
        assert!(e.message.contains("batch_size"), "{e}");
        let e = block("compare", "env = \"ReachGoal-v1\"\npolicies = [\"potential\"]\n");
        assert!(e.message.contains("proportional"), "names the policies that fit: {e}");
        let e = block("ros2", "env = \"CartPole-v1\"\n");
        assert!(e.message.contains("LIDAR"), "{e}");
        let e = block("check-env", "envs = []\n");
        assert!(e.message.contains("ao menos"), "{e}");
        let e = block("stepper", "env = \"CartPole-v1\"\nspeed = 2\n");
        assert_eq!(e.line, 9, "{e}");
        let e = block("evaluate", "env = \"CartPole-v1\"\nn_eval_episodes = 0\n");
        assert_eq!(e.line, 9, "{e}");
    }

    #[test]
    fn widget_kinds_match_the_enum() {
        // serde lists the variants it accepts when the tag is unknown: that list must be KINDS.
        let e = toml::from_str::<Widget>("[nao-existe]\n").unwrap_err();
        let expected: Vec<String> = Widget::KINDS.iter().map(|k| format!("`{k}`")).collect();
        let listed = e.message().split("expected").nth(1).unwrap_or_default();
        for k in &expected {
            assert!(
                listed.contains(k.as_str()),
                "{k} missing from serde's list: {}",
                e.message()
            );
        }
        assert_eq!(listed.matches('`').count(), 2 * expected.len(), "{}", e.message());
    }
}
