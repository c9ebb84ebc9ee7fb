//! A lesson's body: Markdown (tables, footnotes, strikethrough) to HTML, with an anchor id on
//! every heading, each widget block replaced by its placeholder, and every Python block's mark
//! checked (see [`CodeMark`]).

use std::borrow::Cow;
use std::collections::HashSet;
use std::ops::Range;

use pulldown_cmark::{CodeBlockKind, CowStr, Event, Options, Parser, Tag, TagEnd};
use serde::Deserialize;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

use super::widget::{LessonWidget, Widget, WidgetKey};

/// The body as HTML, and the widgets it places, in order.
pub(super) struct Rendered {
    pub html: String,
    pub widgets: Vec<LessonWidget>,
}

/// What is wrong, and where: a byte offset into the body.
#[derive(Debug)]
pub(super) struct BodyError {
    pub offset: usize,
    pub message: String,
}

/// Ids the page layout already uses, which a heading must not take.
const RESERVED_IDS: &[&str] = &["conteudo"];

/// Renders `body`; `slug` is the lesson's, the first half of each widget's id.
pub(super) fn render(body: &str, slug: &str) -> Result<Rendered, BodyError> {
    let options = Options::ENABLE_TABLES
        | Options::ENABLE_FOOTNOTES
        | Options::ENABLE_STRIKETHROUGH
        | Options::ENABLE_HEADING_ATTRIBUTES;
    let mut events = Parser::new_ext(body, options).into_offset_iter();
    let mut out: Vec<Event<'_>> = Vec::new();
    let mut widgets = Vec::new();
    let mut ids: HashSet<String> = RESERVED_IDS.iter().map(|s| s.to_string()).collect();
    // A `continues` block goes on from a `run` block earlier in the lesson.
    let mut program = false;
    while let Some((event, range)) = events.next() {
        match event {
            Event::Start(Tag::CodeBlock(CodeBlockKind::Fenced(info))) => {
                let Some(kind) = widget_kind(&info) else {
                    let info =
                        match CodeMark::language_of(&info) {
                            Some(language) => {
                                let mark = CodeMark::parse(&info).map_err(|message| BodyError {
                                    offset: range.start,
                                    message,
                                })?;
                                match mark.kind {
                                    CodeKind::Run => program = true,
                                    CodeKind::Continues if !program => return Err(BodyError {
                                        offset: range.start,
                                        message:
                                            "um bloco python continues continua um programa: ele precisa de um bloco \
                                                  python run antes, nesta lição"
                                                .into(),
                                    }),
                                    _ => {}
                                }
                                // The page shows the code, not how the lesson-code bench treats it.
                                CowStr::from(language.to_string())
                            }
                            None => info,
                        };
                    out.push(Event::Start(Tag::CodeBlock(CodeBlockKind::Fenced(info))));
                    continue;
                };
                let block = collect_code(&mut events, range.start);
                let error = |e: toml::de::Error| BodyError {
                    offset: block.source_offset(e.span().map_or(0, |s| s.start)),
                    message: format!("bloco {kind} inválido: {}", e.message()),
                };
                let (key, widget) = parse_widget(kind, &block.text).map_err(error)?;
                let key = key.ok_or_else(|| BodyError {
                    offset: range.start,
                    message: format!(
                        "falta key no bloco {kind}: o nome do widget na lição (letras minúsculas, dígitos e hífens, \
                         como key = \"{kind}\"), que guarda o trabalho de cada aluno neste widget"
                    ),
                })?;
                if let Some(earlier) = widgets.iter().find(|w: &&LessonWidget| w.key == *key.get_ref()) {
                    return Err(BodyError {
                        offset: block.source_offset(key.span().start),
                        message: format!(
                            "key = \"{}\" já é a de outro widget desta lição ({}); cada widget precisa de uma key própria",
                            earlier.key,
                            earlier.widget.kind()
                        ),
                    });
                }
                let placed = LessonWidget {
                    id: format!("{slug}/{}", key.get_ref().0),
                    key: key.into_inner().0,
                    widget,
                };
                let html = placed.to_html().map_err(|e| BodyError {
                    offset: range.start,
                    message: format!("não foi possível montar o bloco {kind}: {e}"),
                })?;
                out.push(Event::Html(format!("{html}\n").into()));
                widgets.push(placed);
            }
            Event::Start(Tag::Heading {
                level,
                id,
                classes,
                attrs,
            }) => {
                let mut inner = Vec::new();
                let mut text = String::new();
                for (e, _) in events.by_ref() {
                    match &e {
                        Event::End(TagEnd::Heading(_)) => break,
                        Event::Text(t) | Event::Code(t) => text.push_str(t),
                        _ => {}
                    }
                    inner.push(e);
                }
                let id = unique_id(&mut ids, id.map_or_else(|| slugify(&text), |id| id.to_string()));
                out.push(Event::Start(Tag::Heading {
                    level,
                    id: Some(CowStr::from(id)),
                    classes,
                    attrs,
                }));
                out.extend(inner);
                out.push(Event::End(TagEnd::Heading(level)));
            }
            e => out.push(e),
        }
    }
    let mut html = String::with_capacity(body.len() * 3 / 2);
    pulldown_cmark::html::push_html(&mut html, out.into_iter());
    // pulldown-cmark aligns table cells with a style attribute, which the Content-Security-Policy
    // refuses: a class of the stylesheet says the same.
    for side in ["left", "center", "right"] {
        html = html.replace(
            &format!(" style=\"text-align: {side}\""),
            &format!(" class=\"align-{side}\""),
        );
    }
    Ok(Rendered { html, widgets })
}

/// The widget kind named by a fenced block's info string (its first word), if it is one.
fn widget_kind(info: &str) -> Option<&'static str> {
    let word = info.split_whitespace().next()?;
    Widget::KINDS.iter().copied().find(|k| *k == word)
}

/// A code block's text, and where each piece of it sits in the body (a block inside a list or a
/// quote is not contiguous in the source).
struct CodeText {
    text: String,
    /// (offset in `text`, offset in the body) of each piece.
    pieces: Vec<(usize, usize)>,
    fence: usize,
}

impl CodeText {
    fn source_offset(&self, at: usize) -> usize {
        match self.pieces.iter().rev().find(|(start, _)| *start <= at) {
            Some((start, source)) => source + (at - start),
            None => self.fence,
        }
    }
}

fn collect_code<'a>(events: &mut impl Iterator<Item = (Event<'a>, Range<usize>)>, fence: usize) -> CodeText {
    let mut block = CodeText {
        text: String::new(),
        pieces: Vec::new(),
        fence,
    };
    for (e, r) in events {
        match e {
            Event::Text(t) => {
                block.pieces.push((block.text.len(), r.start));
                block.text.push_str(&t);
            }
            Event::End(TagEnd::CodeBlock) => break,
            _ => {}
        }
    }
    block
}

/// The block `kind` with TOML body `text`: its `key`, and the rest as the table
/// `{kind = {…text…}}`, so that serde picks the variant by its name and every error keeps its
/// span in `text`.
fn parse_widget(kind: &str, text: &str) -> Result<(Option<Spanned<WidgetKey>>, Widget), toml::de::Error> {
    let body = DeTable::parse(text)?;
    let span = body.span();
    let mut fields = body.into_inner();
    let key = fields
        .remove("key")
        .map(|value| Spanned::<WidgetKey>::deserialize(toml::de::ValueDeserializer::from(value)))
        .transpose()?;
    let table: DeTable<'_> = [(
        Spanned::new(span.clone(), Cow::Borrowed(kind)),
        Spanned::new(span.clone(), DeValue::Table(fields)),
    )]
    .into_iter()
    .collect();
    let widget = Widget::deserialize(toml::de::Deserializer::from(Spanned::new(span, table)))?;
    Ok((key, widget))
}

/// How the lesson-code bench (`bench/lesson_code.sh`) treats a Python block, written after the
/// language in its info string: `python <kind> [file=NAME.py] [wrong=TEXT]`.
///
/// - `run`: a program the student runs as is; it starts a new program.
/// - `continues`: a fragment that goes on from the lesson's current program (the last `run`
///   block and the `continues` blocks after it); they run together, as one program.
/// - `sketch`: pseudo-code that illustrates an idea; only checked to be valid Python.
/// - `ros2`: needs ROS 2; only checked to be valid Python.
/// - `file=NAME.py` (with `run`): the lesson tells the student to save the block under that name.
/// - `wrong=TEXT` (with `run` or `continues`): wrong on purpose; the program must fail, with
///   `TEXT` in its error output, as the lesson says it does.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CodeMark {
    pub kind: CodeKind,
    pub file: Option<String>,
    pub wrong: Option<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CodeKind {
    Run,
    Continues,
    Sketch,
    Ros2,
}

impl CodeMark {
    /// Languages whose blocks carry a mark.
    const MARKED: &'static [&'static str] = &["python"];

    /// The language of a fenced block whose blocks carry a mark.
    fn language_of(info: &str) -> Option<&'static str> {
        let word = info.split_whitespace().next()?;
        Self::MARKED.iter().copied().find(|l| *l == word)
    }

    /// The mark of a marked block's info string, or what is wrong with it.
    pub fn parse(info: &str) -> Result<CodeMark, String> {
        const HELP: &str = "um bloco python diz ao banco de testes do código das lições o que ele é: \
            python run | continues | sketch | ros2, e opcionalmente file=NOME.py (com run) e wrong=ERRO (com run ou continues)";
        let mut words = info.split_whitespace().skip(1);
        let kind = match words.next() {
            Some("run") => CodeKind::Run,
            Some("continues") => CodeKind::Continues,
            Some("sketch") => CodeKind::Sketch,
            Some("ros2") => CodeKind::Ros2,
            Some(other) => return Err(format!("\"{other}\" não é um tipo de bloco python; {HELP}")),
            None => return Err(format!("bloco python sem marca; {HELP}")),
        };
        let mut mark = CodeMark {
            kind,
            file: None,
            wrong: None,
        };
        for word in words {
            match word.split_once('=') {
                Some(("file", name)) if kind == CodeKind::Run && name.ends_with(".py") && name.len() > 3 => {
                    mark.file = Some(name.to_string())
                }
                Some(("wrong", text)) if matches!(kind, CodeKind::Run | CodeKind::Continues) && !text.is_empty() => {
                    mark.wrong = Some(text.to_string())
                }
                _ => return Err(format!("\"{word}\" não vale aqui; {HELP}")),
            }
        }
        Ok(mark)
    }
}

/// A heading's anchor: lower case, Portuguese accents folded to ASCII, words joined by `-`.
fn slugify(text: &str) -> String {
    let mut slug = String::with_capacity(text.len());
    for c in text.chars().flat_map(char::to_lowercase) {
        let c = fold_accent(c);
        if c.is_alphanumeric() {
            slug.push(c);
        } else if (c.is_whitespace() || c == '-' || c == '_') && !slug.is_empty() && !slug.ends_with('-') {
            slug.push('-');
        }
    }
    while slug.ends_with('-') {
        slug.pop();
    }
    if slug.is_empty() {
        slug.push_str("secao");
    }
    slug
}

fn fold_accent(c: char) -> char {
    match c {
        'á' | 'à' | 'â' | 'ã' | 'ä' => 'a',
        'é' | 'è' | 'ê' | 'ë' => 'e',
        'í' | 'ì' | 'î' | 'ï' => 'i',
        'ó' | 'ò' | 'ô' | 'õ' | 'ö' => 'o',
        'ú' | 'ù' | 'û' | 'ü' => 'u',
        'ç' => 'c',
        'ñ' => 'n',
        c => c,
    }
}

/// `id`, or `id-2`, `id-3`, … when a heading before took it.
fn unique_id(taken: &mut HashSet<String>, id: String) -> String {
    let mut candidate = id.clone();
    let mut n = 2;
    while taken.contains(&candidate) {
        candidate = format!("{id}-{n}");
        n += 1;
    }
    taken.insert(candidate.clone());
    candidate
}

#[cfg(test)]
mod tests {
    use super::*;

    fn render(body: &str) -> Result<Rendered, BodyError> {
        super::render(body, "01-teste")
    }

    #[test]
    fn headings_get_unique_ascii_ids() {
        let r = render("## Como ler a curva\n\n## Como ler a curva\n\n### Função de valor `V(s)`\n\n## Conteúdo\n")
            .unwrap();
        assert!(r.html.contains(r#"<h2 id="como-ler-a-curva">"#), "{}", r.html);
        assert!(r.html.contains(r#"<h2 id="como-ler-a-curva-2">"#), "{}", r.html);
        assert!(r.html.contains(r#"<h3 id="funcao-de-valor-vs">"#), "{}", r.html);
        assert!(
            r.html.contains(r#"<h2 id="conteudo-2">"#),
            "the layout's id is reserved: {}",
            r.html
        );
    }

    #[test]
    fn explicit_heading_ids_are_kept() {
        let r = render("## Início {#inicio}\n").unwrap();
        assert!(r.html.contains(r#"<h2 id="inicio">Início</h2>"#), "{}", r.html);
    }

    #[test]
    fn code_blocks_keep_their_language_and_extensions_are_on() {
        let md = "```python run\nmodel = PPO(\"MlpPolicy\", env)\n```\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n~~velho~~ novo[^1]\n\n[^1]: nota\n";
        let r = render(md).unwrap();
        assert!(
            r.html
                .contains(r#"<pre><code class="language-python">model = PPO("MlpPolicy", env)"#),
            "{}",
            r.html
        );
        assert!(r.html.contains("<table>"), "{}", r.html);
        assert!(r.html.contains("<del>velho</del>"), "{}", r.html);
        assert!(r.html.contains("footnote-definition"), "{}", r.html);
        assert!(r.widgets.is_empty());
    }

    #[test]
    fn a_widget_inside_a_list_points_errors_at_its_line() {
        let md = "- passo 1\n\n  ```playground\n  key = \"a\"\n  env = \"CartPole-v1\"\n  preset = \"nope\"\n  ```\n";
        let e = render(md).err().unwrap();
        let line = md[..e.offset].matches('\n').count() + 1;
        assert_eq!(line, 6, "{e:?}");
    }

    #[test]
    fn python_marks_are_checked_and_left_out_of_the_page() {
        let mark = |info: &str| CodeMark::parse(info);
        assert_eq!(
            mark("python run file=robo.py").unwrap(),
            CodeMark {
                kind: CodeKind::Run,
                file: Some("robo.py".into()),
                wrong: None
            }
        );
        assert_eq!(
            mark("python continues wrong=AttributeError").unwrap().wrong.as_deref(),
            Some("AttributeError")
        );
        assert_eq!(mark("python sketch").unwrap().kind, CodeKind::Sketch);
        assert_eq!(mark("python ros2").unwrap().kind, CodeKind::Ros2);
        for bad in [
            "python",
            "python rodar",
            "python sketch wrong=X",
            "python continues file=a.py",
            "python run file=robo",
            "python run x=1",
        ] {
            assert!(mark(bad).is_err(), "{bad}");
        }
        let r = render("```python run\nx = 1\n```\n\n```python continues wrong=ValueError\ny = x\n```\n").unwrap();
        assert!(r.html.contains(r#"<code class="language-python">y = x"#), "{}", r.html);
        let e = render("```python sketch\nx = 1\n```\n\n```python continues\ny = x\n```\n")
            .err()
            .unwrap();
        assert!(
            e.message.contains("python run antes"),
            "a continues needs a run before it: {e:?}"
        );
        let e = render("texto\n\n```python\nx = 1\n```\n").err().unwrap();
        assert_eq!(e.offset, 7, "points at the fence: {e:?}");
        assert!(e.message.contains("sem marca"), "{e:?}");
        assert!(render("```bash\nls\n```\n").is_ok(), "other languages carry no mark");
    }

    #[test]
    fn widgets_need_a_key_of_their_own() {
        let e = render("```stepper\nenv = \"CartPole-v1\"\n```\n").err().unwrap();
        assert!(e.message.contains("falta key"), "{e:?}");
        let e = render("```stepper\nkey = \"Passo 1\"\nenv = \"CartPole-v1\"\n```\n")
            .err()
            .unwrap();
        assert!(e.message.contains("minúsculas"), "{e:?}");
        let md = "```stepper\nkey = \"a\"\nenv = \"CartPole-v1\"\n```\n\n```curves\nkey = \"a\"\n```\n";
        let e = render(md).err().unwrap();
        assert_eq!(
            md[..e.offset].matches('\n').count() + 1,
            7,
            "the second key's line: {e:?}"
        );
        assert!(e.message.contains("stepper"), "names the widget that has it: {e:?}");
        let r = render("```curves\nkey = \"curvas\"\n```\n").unwrap();
        assert_eq!(r.widgets[0].id, "01-teste/curvas");
        assert!(r.html.contains(r#"data-widget-id="01-teste/curvas""#), "{}", r.html);
    }
}
