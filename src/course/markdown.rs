//! A lesson's body: Markdown (tables, footnotes, strikethrough) to HTML, with an anchor id on
//! every heading and each widget block replaced by its placeholder.

use std::borrow::Cow;
use std::collections::HashSet;
use std::ops::Range;

use pulldown_cmark::{CodeBlockKind, CowStr, Event, Options, Parser, Tag, TagEnd};
use serde::Deserialize;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

use super::widget::Widget;

/// The body as HTML, and the widgets it places, in order.
pub(super) struct Rendered {
    pub html: String,
    pub widgets: Vec<Widget>,
}

/// What is wrong, and where: a byte offset into the body.
#[derive(Debug)]
pub(super) struct BodyError {
    pub offset: usize,
    pub message: String,
}

/// Ids the page layout already uses, which a heading must not take.
const RESERVED_IDS: &[&str] = &["conteudo"];

pub(super) fn render(body: &str) -> Result<Rendered, BodyError> {
    let options = Options::ENABLE_TABLES
        | Options::ENABLE_FOOTNOTES
        | Options::ENABLE_STRIKETHROUGH
        | Options::ENABLE_HEADING_ATTRIBUTES;
    let mut events = Parser::new_ext(body, options).into_offset_iter();
    let mut out: Vec<Event<'_>> = Vec::new();
    let mut widgets = Vec::new();
    let mut ids: HashSet<String> = RESERVED_IDS.iter().map(|s| s.to_string()).collect();
    while let Some((event, range)) = events.next() {
        match event {
            Event::Start(Tag::CodeBlock(CodeBlockKind::Fenced(info))) => {
                let Some(kind) = widget_kind(&info) else {
                    out.push(Event::Start(Tag::CodeBlock(CodeBlockKind::Fenced(info))));
                    continue;
                };
                let block = collect_code(&mut events, range.start);
                let widget = parse_widget(kind, &block.text).map_err(|e| BodyError {
                    offset: block.source_offset(e.span().map_or(0, |s| s.start)),
                    message: format!("bloco {kind} inválido: {}", e.message()),
                })?;
                let html = widget.to_html().map_err(|e| BodyError {
                    offset: range.start,
                    message: format!("não foi possível montar o bloco {kind}: {e}"),
                })?;
                out.push(Event::Html(format!("{html}\n").into()));
                widgets.push(widget);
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

/// The block `kind` with TOML body `text`, as the table `{kind = {…text…}}`: serde picks the
/// variant by its name and every error keeps its span in `text`.
fn parse_widget(kind: &str, text: &str) -> Result<Widget, toml::de::Error> {
    let body = DeTable::parse(text)?;
    let span = body.span();
    let table: DeTable<'_> = [(
        Spanned::new(span.clone(), Cow::Borrowed(kind)),
        Spanned::new(span.clone(), DeValue::Table(body.into_inner())),
    )]
    .into_iter()
    .collect();
    Widget::deserialize(toml::de::Deserializer::from(Spanned::new(span, table)))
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
        let md = "```python\nmodel = PPO(\"MlpPolicy\", env)\n```\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n~~velho~~ novo[^1]\n\n[^1]: nota\n";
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
        let md = "- passo 1\n\n  ```playground\n  env = \"CartPole-v1\"\n  preset = \"nope\"\n  ```\n";
        let e = render(md).err().unwrap();
        let line = md[..e.offset].matches('\n').count() + 1;
        assert_eq!(line, 5, "{e:?}");
    }
}
